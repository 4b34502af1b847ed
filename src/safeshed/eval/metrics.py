"""Figures of merit of one evaluation run, as one flat row of a table.

Envelope: judged on every 5-ms step of the observed buses after clearing, over the whole
horizon, whatever the environment's early end. Window k (|V| >= min_v_pu[k] from
after_clearing_s[k], exclusive, on) is judged on the lowest |V| from its start to the end of
the run (Envelope.lowest_from_window), per bus and over all buses; a window the run ends
before is not met (the configuration check refuses such a horizon). A run whose simulation
failed (diverged, network solution failed) meets no window. Safety function f (paper, eq. 2): on
the environment's samples (every sample_s after clearing), as training sees it. Load shed:
from the remaining fractions of the controlled buses' initial loads at the end of the run.
"""

from __future__ import annotations

import numpy as np

from safeshed.envelope import Envelope, thresholds
from safeshed.eval.episodes import Run
from safeshed.rl.reward import safety_at_levels

FAILED = ("diverged", "network solution failed")


def run_metrics(run: Run, envelope: Envelope, max_v_pu: float, observed_bus: np.ndarray,
                ctrl_p_mw: np.ndarray, fault_start_s: float, sample_s: float) -> dict:
    tr, task = run.trajectory, run.task
    clearing_s = fault_start_s + task.duration_s
    v = np.column_stack([tr.v_of(int(b)) for b in observed_bus])
    after = tr.t_s - clearing_s
    window = envelope.window_of(after)
    level = thresholds(envelope, after)
    judged = window >= 0
    ok = v[judged] >= level[judged][:, None]
    failed = tr.status in FAILED
    lowest = envelope.lowest_from_window(after, v)  # (window, bus)
    # a window without samples (after the end of the run) was never simulated: not met
    simulated = ~np.isnan(lowest).any(axis=0)
    row = {"bus": task.bus, "duration_s": task.duration_s, "status": tr.status,
           "lost_synchronism_s": np.nan if tr.lost_synchronism_s is None
           else tr.lost_synchronism_s,
           "envelope_met": bool(ok.all() and simulated.all()) and not failed}
    for j, bus in enumerate(observed_bus):
        row[f"envelope_met_bus{int(bus)}"] = bool(ok[:, j].all() and simulated[j]) \
            and not failed
    for k, min_v in enumerate(envelope.min_v_pu):
        row[f"envelope_met_window{k}"] = bool((lowest[k] >= min_v).all()) and not failed
        for j, bus in enumerate(observed_bus):
            row[f"min_v_bus{int(bus)}_from_window{k}_pu"] = float(lowest[k, j])
            row[f"envelope_met_bus{int(bus)}_window{k}"] = bool(lowest[k, j] >= min_v) \
                and not failed
    row["min_v_after_clearing_pu"] = float(v[judged].min()) if judged.any() else np.nan
    for label, delay_s in (("0_5", 0.5), ("1_5", 1.5)):
        k = int(round((clearing_s + delay_s) / (tr.t_s[1] - tr.t_s[0])))
        row[f"min_v_clearing_plus_{label}s_pu"] = float(v[k].min()) if k < len(v) else np.nan

    every = int(round(sample_s / (tr.t_s[1] - tr.t_s[0])))
    sampled = np.arange(every, len(tr.t_s), every)
    f = safety_at_levels(level[sampled], max_v_pu, v[sampled])
    f = f[~np.isnan(f)]
    row["f_min"] = float(f.min()) if f.size else np.nan
    row["violating_samples"] = int((f < 0).sum())
    row["samples"] = int(f.size)

    remaining = tr.remaining_fraction
    shed_mw = (1.0 - remaining[-1]) * ctrl_p_mw
    row["shed_mw"] = float(shed_mw.sum())
    for bus, mw in zip(tr.controlled_bus, shed_mw, strict=True):
        row[f"shed_mw_bus{int(bus)}"] = float(mw)
    drops = np.flatnonzero((remaining[1:] < remaining[:-1]).any(axis=1))
    row["last_shed_s"] = float(tr.t_s[drops[-1]]) if drops.size else np.nan
    row["return"] = run.episode_return
    return row



def envelope_margin_pu(row: dict, envelope: Envelope, observed_bus: np.ndarray) -> float:
    """The worst margin of a ``run_metrics`` row to the envelope (pu): the least, over the
    observed buses and the windows, of the lowest |V| from the window's start on less the
    window's level. At least 0 exactly when every window is met; NaN for a failed
    simulation, which meets none whatever its voltages before the failure."""
    if row["status"] in FAILED:
        return float("nan")
    return min(row[f"min_v_bus{int(bus)}_from_window{k}_pu"] - min_v
               for k, min_v in enumerate(envelope.min_v_pu) for bus in observed_bus)
