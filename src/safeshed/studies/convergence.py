"""Step convergence: bus voltages at several integration steps against a finer reference run."""

from __future__ import annotations

import numpy as np

from safeshed.errors import InputError
from safeshed.settings.simulation import SimulationSettings
from safeshed.sim.simulator import Fault, Simulator


def step_convergence(case, settings: SimulationSettings, fault: Fault, horizon_s: float,
                     steps_s: list[float], reference_step_s: float) -> list[dict]:
    """For each step of ``steps_s``: the largest difference of any bus voltage magnitude (pu)
    from the run at ``reference_step_s``, over the instants both runs share up to
    ``horizon_s``, with the time and bus where it occurs.

    Every step must be a whole multiple of the reference step, so that the instants line up
    without interpolation.
    """
    ratios = check_steps(steps_s, reference_step_s)
    reference = Simulator(case, settings.with_(step_s=reference_step_s)).simulate(fault, horizon_s)
    rows = []
    for step_s, ratio in zip(steps_s, ratios, strict=True):
        run = Simulator(case, settings.with_(step_s=step_s)).simulate(fault, horizon_s)
        n = min(len(run.t_s), (len(reference.t_s) - 1) // ratio + 1)
        diff = np.abs(run.v_pu[:n] - reference.v_pu[::ratio][:n])
        k, b = np.unravel_index(int(diff.argmax()), diff.shape)
        rows.append({"step_s": step_s, "max_dv_pu": float(diff[k, b]), "t_s": float(run.t_s[k]),
                     "bus": int(run.bus[b])})
    return rows


def check_steps(steps_s: list[float], reference_step_s: float, field: str = "steps_s"
                ) -> list[int]:
    """How many reference steps each of ``steps_s`` is; an error unless a whole number."""
    ratios = []
    for step_s in steps_s:
        ratio = int(round(step_s / reference_step_s))
        if ratio < 1 or abs(ratio * reference_step_s - step_s) > 1e-12:
            raise InputError(f"must be a whole multiple of the reference step "
                             f"{reference_step_s} s", field=field, value=step_s)
        ratios.append(ratio)
    return ratios
