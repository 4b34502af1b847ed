"""One motor record's states, step by step, in GridPACK and in safeshed; not run by CI.

usage: PYTHONPATH=src python tests/peer/gridpack/trace_motor.py DSF_TRACE_X WORK_DIR NAME
       [--bus 504] [--changes key=value ...]

DSF_TRACE_X is a dsf.x built with acmotor_trace.patch (build.sh; it writes the motor
records' states to $ACMOTOR_TRACE). NAME is a configuration of compare.py (CASE_CONFIGS or
CONFIGS). Writes WORK_DIR/NAME/gridpack_motor.csv (the patch's rows), WORK_DIR/NAME/
safeshed_motor.csv (the same quantities from the safeshed run) and prints, for the bus, the
first step where each quantity parts by more than a tolerance.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import compare  # noqa: E402

from safeshed.case.build import make_case  # noqa: E402
from safeshed.config import read_config  # noqa: E402
from safeshed.sim import acmotor as am  # noqa: E402

COLUMNS = ("vt", "volt_measured", "freq_measured", "statusA", "statusB", "stallTimer",
           "Kcon", "temperatureA", "temperatureB", "FthA", "FthB", "Pmotor_sys", "Qmotor_sys")
TOL = dict(vt=2e-3, volt_measured=2e-3, freq_measured=1e-4, statusA=0.5, statusB=0.5,
           stallTimer=1e-3, Kcon=1e-2, temperatureA=1e-3, temperatureB=1e-3, FthA=1e-3,
           FthB=1e-3, Pmotor_sys=2e-3, Qmotor_sys=2e-3)


def safeshed_rows(sim, tr, bus):
    """The trace's quantities from the safeshed run, one row per step (t = step * h)."""
    m = sim.model
    rows = []
    records = np.flatnonzero(tr.motor_bus == bus)
    col = int(np.flatnonzero(tr.bus == bus)[0])
    for r in records:
        cst = m.mo_cst[r]
        for k in range(1, tr.motor_state.shape[0]):
            st = tr.motor_state[k, r].copy()
            v = complex(tr.v[k, col])
            s = complex(am.acmotor_motor_power(v, cst, st, st[am.S_FM] - 1.0))
            rows.append(dict(n=k, t_s=round(tr.t_s[k], 6), vt=abs(v),
                             volt_measured=st[am.S_VM], freq_measured=st[am.S_FM],
                             statusA=st[am.S_RUN_A], statusB=st[am.S_RUN_B],
                             stallTimer=st[am.S_T_STALL], Kcon=st[am.S_KCON],
                             temperatureA=st[am.S_THA], temperatureB=st[am.S_THB],
                             FthA=st[am.S_FTH_A], FthB=st[am.S_FTH_B],
                             Pmotor_sys=s.real, Qmotor_sys=s.imag, region=st[am.S_REGION],
                             Fon=st[am.S_FON], Vstallbrk=cst[am.C_VSTALLBRK],
                             Vstall=cst[am.C_VSTALL], Vbrk=cst[am.C_VBRK],
                             MVABase=cst[am.C_SM_MVA]))
    return rows


def main(argv):
    parser = argparse.ArgumentParser()
    parser.add_argument("dsf_x")
    parser.add_argument("work")
    parser.add_argument("name")
    parser.add_argument("--bus", type=int, default=504)
    parser.add_argument("--changes", nargs="*", default=[])
    args = parser.parse_args(argv)
    extra = dict(c.split("=", 1) for c in args.changes)
    root = compare.ROOT
    if args.name in compare.CASE_CONFIGS:
        config = read_config([root / "config" / "config.yaml", root / "config" / "gridpack.yaml"])
        switches, changes, motors, bus, duration_s = compare.CASE_CONFIGS[args.name]
        single = True
    else:
        config = read_config([root / "config" / "config.yaml"])
        switches, changes, gp_switches, bus, duration_s = compare.CONFIGS[args.name]
        motors = gp_switches.get("motors", False)
        changes = {k: v for k, v in changes.items() if k != "motors"}
        single = False
    changes = {**changes, **extra}
    base = make_case(config)
    sim_settings = config.simulation
    folder = Path(args.work) / args.name
    folder.mkdir(parents=True, exist_ok=True)
    trace = folder / "gridpack_motor_raw.csv"
    os.environ["ACMOTOR_TRACE"] = str(trace.resolve())
    # run_both builds the Simulator itself; rebuild it here to reach its constants
    from safeshed.export.gridpack_run import variant
    from safeshed.sim.simulator import Fault, Simulator
    gp, tr, diff = compare.run_both(base, sim_settings, args.dsf_x, folder, switches=switches,
                                    changes=changes, motors=motors, bus=bus,
                                    duration_s=duration_s, horizon_s=compare.HORIZON_S,
                                    single_records=single)
    print("difference", diff)
    sw = dict(switches)
    sw.pop("wsieg1_t3_fix", None)
    sim = Simulator(variant(base, **sw),
                    sim_settings.with_(horizon_s=compare.HORIZON_S, motors=motors, **changes))
    tr = sim.simulate(Fault(bus, duration_s, sim_settings.fault_start_s))
    ss = safeshed_rows(sim, tr, args.bus)
    with (folder / "safeshed_motor.csv").open("w", newline="") as h:
        w = csv.DictWriter(h, fieldnames=list(ss[0]))
        w.writeheader()
        w.writerows(ss)
    with trace.open() as h:
        gprows = [r for r in csv.DictReader(h) if r["kind"] == "P" and int(r["bus"]) == args.bus]
    step = sim_settings.step_s
    print(f"GridPACK: {len(gprows)} rows at bus {args.bus}; first: Vstallbrk "
          f"{gprows[0]['Vstallbrk']} Vstall {gprows[0]['Vstall']} Vbrk {gprows[0]['Vbrk']} "
          f"MVABase {gprows[0]['MVABase']}; safeshed: Vstallbrk {ss[0]['Vstallbrk']:.4f} "
          f"Vstall {ss[0]['Vstall']:.4f} Vbrk {ss[0]['Vbrk']:.4f} MVABase {ss[0]['MVABase']:.3f}")
    # GridPACK's post-process n follows step n (its first call is the first step)
    by_n = {r["n"]: r for r in ss}
    first = {}
    for g in gprows:
        n = int(g["n"])
        s = by_n.get(n)
        if s is None:
            continue
        for c in COLUMNS:
            if c not in first and abs(float(g[c]) - float(s[c])) > TOL[c]:
                first[c] = (n, n * step, float(g[c]), float(s[c]))
    for c in COLUMNS:
        if c in first:
            n, t, a, b = first[c]
            print(f"{c:15s} parts at step {n} (t = {t:.3f} s): GridPACK {a:.5f} "
                  f"safeshed {b:.5f}")
        else:
            print(f"{c:15s} agrees within {TOL[c]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
