"""Named outputs of a run: the trajectory table and the voltage-recovery summary."""

from __future__ import annotations

import numpy as np
import pandas as pd

from safeshed.envelope import Envelope
from safeshed.linalg import magnitude
from safeshed.sim import acmotor as am
from safeshed.sim.simulator import Fault, Trajectory


def trajectory_table(tr: Trajectory) -> pd.DataFrame:
    """Columns t_s, v_<bus>_pu for every bus, delta_<gen>_deg for every machine."""
    columns = {"t_s": tr.t_s}
    for j, bus in enumerate(tr.bus):
        columns[f"v_{bus}_pu"] = magnitude(tr.v[:, j])
    for j, bus in enumerate(tr.machine_bus):
        columns[f"delta_{bus}_deg"] = np.degrees(tr.delta_rad[:, j])
    return pd.DataFrame(columns)


def recovery_summary(tr: Trajectory, fault: Fault | None, observed: np.ndarray,
                     envelope: Envelope) -> dict:
    """Recovery figures of a run: per observed bus and per motor record."""
    clearing_s = (fault.start_s + fault.duration_s) if fault else 0.0
    start_s = fault.start_s if fault else 0.0
    t = tr.t_s

    def at(time_s: float, v: np.ndarray) -> float | None:
        k = int(round(time_s / (t[1] - t[0])))
        return float(v[k]) if k < len(v) else None

    buses = {}
    for bus in observed:
        v = tr.v_of(int(bus))
        lowest = envelope.lowest_from_window(t - clearing_s, v)
        met_by_window = [None if np.isnan(low) else bool(low >= level)
                         for low, level in zip(lowest, envelope.min_v_pu, strict=True)]
        buses[int(bus)] = {
            "min_v_pu": float(v[t >= start_s].min()),
            "v_clearing_plus_0_5s_pu": at(clearing_s + 0.5, v),
            "v_clearing_plus_1_5s_pu": at(clearing_s + 1.5, v),
            "v_final_pu": float(v[-1]),
            "envelope_met_by_window": met_by_window,
            # a window the run ends before was never simulated: not met
            "envelope_met": all(m is True for m in met_by_window),
        }
    motors = []
    for r, bus in enumerate(tr.motor_bus):
        state = tr.motor_state[:, r, :]

        def first(mask: np.ndarray) -> float | None:
            return float(t[np.argmax(mask)]) if mask.any() else None

        motors.append({
            "bus": int(bus),
            "stalled_s": first(state[:, am.S_RUN_A] < 0.5),
            "restarted_b_s": first((state[:, am.S_RUN_A] < 0.5) & (state[:, am.S_RUN_B] > 0.5)),
            "thermal_trip_start_s": first(np.minimum(state[:, am.S_FTH_A], state[:, am.S_FTH_B])
                                          < 1.0),
            "final_thermal_fraction_a": float(state[-1, am.S_FTH_A]),
            "contactor_min_fraction": float(state[:, am.S_KCON].min()),
        })
    return {
        "fault": None if fault is None else {"bus": fault.bus, "duration_s": fault.duration_s,
                                             "start_s": fault.start_s},
        "status": tr.status,
        "lost_synchronism_s": tr.lost_synchronism_s,
        "envelope_met": all(b["envelope_met"] for b in buses.values()),
        "observed": buses,
        "motors": motors,
    }


def format_summary(summary: dict) -> str:
    fault = summary["fault"]
    where = "none" if fault is None else f"bus {fault['bus']}, {fault['duration_s']} s"
    lost = summary["lost_synchronism_s"]
    lines = [f"fault: {where}; status {summary['status']}; lost synchronism at "
             f"{'never' if lost is None else f'{lost:.3f} s'}; "
             f"envelope met: {summary['envelope_met']}"]
    lines.append("bus  min_v  v(+0.5s)  v(+1.5s)  v(end)  envelope")
    for bus, b in summary["observed"].items():
        def f(x):
            return "   -  " if x is None else f"{x:6.3f}"
        lines.append(f"{bus:>3} {f(b['min_v_pu'])}  {f(b['v_clearing_plus_0_5s_pu'])}    "
                     f"{f(b['v_clearing_plus_1_5s_pu'])}  {f(b['v_final_pu'])}  "
                     f"{b['envelope_met']}")
    for m in summary["motors"]:
        lines.append(f"motor at {m['bus']}: stalled at {m['stalled_s']}, thermal trip starts at "
                     f"{m['thermal_trip_start_s']}")
    return "\n".join(lines)
