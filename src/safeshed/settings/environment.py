"""The ``environment`` section (control step, samples, history, the most a step sheds) and the
tasks of the ``faults`` section, which the load-shedding environment (safeshed.rl.env) runs."""

from __future__ import annotations

from collections.abc import Mapping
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

    @classmethod
    def from_section(cls, section: Mapping, simulation: SimulationSettings | None
                     ) -> EnvironmentSettings:
        """The checked ``environment`` section (safeshed.config, the one caller); with the
        simulation settings, also the rule between them: samples and control steps fall on
        integration steps (``environment_steps``)."""
        settings = cls(control_step_s=float(section["control_step_s"]),
                       sample_s=float(section["sample_s"]), history=section["history"],
                       max_shed_per_step=float(section["max_shed_per_step"]))
        if simulation is not None:
            environment_steps(simulation, settings)
        return settings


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


def training_tasks(faults: Mapping) -> tuple[Task, ...]:
    """The training tasks of the checked ``faults`` section: every bus with every duration,
    bus by bus (the order of a training log's columns)."""
    return tuple(Task(b, float(d)) for b in faults["training"]["buses"]
                 for d in faults["training"]["durations_s"])


def evaluation_tasks(faults: Mapping) -> tuple[Task, ...]:
    """The test faults of the checked ``faults`` section, in its order."""
    return tuple(Task(f["bus"], float(f["duration_s"])) for f in faults["evaluation"])


def grid_durations(faults: Mapping) -> tuple[float, ...]:
    """The fault durations of the generalisation grid (``faults.grid.durations_s``)."""
    return tuple(map(float, faults["grid"]["durations_s"]))
