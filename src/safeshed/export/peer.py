"""Peer check: the same fault in safeshed and in ANDES, compared after clearing."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from safeshed.case.artifact import Case
from safeshed.export.andes_run import run_andes
from safeshed.export.psse import write_dyr, write_raw
from safeshed.settings.simulation import SimulationSettings
from safeshed.sim.simulator import Fault, Simulator

# The peer check of tests/export/test_andes_peer_dynamics.py, which the paper quotes from
# here: a bus-4 fault of 0.15 s with a fault reactance of 1e-4 pu in both simulators, the
# motors as static loads, the same fixed step; bounds after clearing of about twice the
# agreement measured with ANDES's torque-form swing equation, so that a model error of that
# size does not pass; and the differences the test measured over 10 s with each form (the
# power form's exceed the bounds: the two conventions, not a model error).
PEER_CHECK = {
    "fault": {"bus": 4, "duration_s": 0.15, "start_s": 1.0, "x_pu": 1e-4},
    "bounds": {"max_dv_pu": 0.002, "max_dangle_deg": 0.3},
    "measured": {"torque": {"max_dv_pu": 0.00105, "max_dangle_deg": 0.128},
                 "power": {"max_dv_pu": 0.013, "max_dangle_deg": 9.4}},
}


@dataclass(frozen=True)
class PeerDifference:
    max_dv_pu: float  # largest |V| difference over all buses, after clearing
    worst_v_bus: int
    max_dangle_deg: float  # largest rotor-angle difference, angles relative to reference_gen
    worst_angle_gen: int
    reference_gen: int
    andes_wall_s: float


def compare_with_andes(case: Case, settings: SimulationSettings, fault: Fault,
                       reference_gen: int = 39, correct_governor_bases: bool = True,
                       andes_models: dict[str, str] | None = None) -> PeerDifference:
    """Run ``fault`` in both simulators with the motors as static loads and the same fixed
    step, and return the largest differences at the common step times after clearing.

    ``andes_models`` renames models in the DYR file ANDES reads, for a model it has under
    another name with the same record (EXDC1 as IEEEX1: their limits differ, see
    safeshed.sim.exdc1).
    """
    settings = settings.with_(motors=False, fault_r_pu=0.0)
    h = settings.step_s
    with tempfile.TemporaryDirectory() as folder:
        raw, dyr = Path(folder) / "case.raw", Path(folder) / "case.dyr"
        write_raw(case, raw, motors_as_static=True)
        write_dyr(case, dyr, motors_as_static=True)
        if andes_models:
            text = dyr.read_text()
            for ours, theirs in andes_models.items():
                text = text.replace(f" '{ours}' ", f" '{theirs}' ")
            dyr.write_text(text)
        peer = run_andes(raw, dyr, fault_bus=fault.bus, fault_start_s=fault.start_s,
                         fault_duration_s=fault.duration_s, fault_x_pu=settings.fault_x_pu,
                         horizon_s=settings.horizon_s, step_s=h,
                         correct_governor_bases=correct_governor_bases)
    ours = Simulator(case, settings).simulate(fault)
    step = np.round(peer["t"] / h).astype(int)
    # ANDES records event sub-steps too; keep the first record of each whole step
    first = np.zeros(len(step), dtype=bool)
    first[np.unique(step, return_index=True)[1]] = True
    keep = (peer["on_grid"] & first & (peer["t"] > fault.start_s + fault.duration_s + 1e-9)
            & (step <= ours.steps_taken))
    k = step[keep]
    columns = [int(np.flatnonzero(peer["bus"] == b)[0]) for b in ours.bus]
    dv = np.abs(peer["v"][keep][:, columns] - ours.v_pu[k])
    order = [int(np.flatnonzero(peer["gen_bus"] == b)[0]) for b in ours.machine_bus]
    ref_peer = int(np.flatnonzero(peer["gen_bus"] == reference_gen)[0])
    ref_ours = int(np.flatnonzero(ours.machine_bus == reference_gen)[0])
    angle_peer = peer["delta_rad"][keep] - peer["delta_rad"][keep][:, [ref_peer]]
    angle_ours = ours.delta_rad[k] - ours.delta_rad[k][:, [ref_ours]]
    dangle = np.degrees(np.abs(angle_peer[:, order] - angle_ours))
    return PeerDifference(
        max_dv_pu=float(dv.max()),
        worst_v_bus=int(ours.bus[dv.max(axis=0).argmax()]),
        max_dangle_deg=float(dangle.max()),
        worst_angle_gen=int(ours.machine_bus[dangle.max(axis=0).argmax()]),
        reference_gen=reference_gen,
        andes_wall_s=float(peer["wall_s"]),
    )
