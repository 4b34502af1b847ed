"""The ``environment`` section (control step, samples, history, the most a step sheds) and the
tasks of the ``faults`` section, which the load-shedding environment (safeshed.rl.env) runs."""

from __future__ import annotations

from dataclasses import dataclass

from safeshed.errors import InputError
from safeshed.settings.simulation import SimulationSettings


@dataclass(frozen=True)
class Task:
    """A fault scenario: a bolted fault at ``bus`` for ``duration_s`` (0: no fault)."""

    bus: int
    duration_s: float


@dataclass(frozen=True)
class EnvironmentSettings:
    control_step_s: float  # the agent acts once every control step
    sample_s: float  # the observed voltages are sampled this often
    history: int  # samples of the observation, the latest last
    max_shed_per_step: float  # the most a control step sheds, a fraction of the initial load


def environment_steps(settings: SimulationSettings, params: EnvironmentSettings
                      ) -> tuple[int, int]:
    """(integration steps per control step, per sample): both whole numbers, and a control
    step a whole number of samples, else an InputError naming the environment's key."""
    per_control = settings.steps(params.control_step_s, "environment.control_step_s")
    per_sample = settings.steps(params.sample_s, "environment.sample_s")
    if per_control % per_sample:
        raise InputError(f"must be a whole number of samples (environment.sample_s = "
                         f"{params.sample_s} s)", field="environment.control_step_s",
                         value=params.control_step_s)
    return per_control, per_sample
