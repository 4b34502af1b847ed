"""GridPACK against safeshed, model by model (issue 23 part 4); not run by CI.

usage: PYTHONPATH=src python tests/peer/gridpack/compare.py DSF_X WORK_DIR [--data]

For each configuration of CONFIGS: the case varied alike for both simulators
(safeshed.export.gridpack_run.variant), GridPACK's inputs written and dsf.x run in
WORK_DIR/<name>, the same fault in safeshed, and the largest |V| difference over every bus
after clearing (where and when), both as simulated and after alignment (each simulator's
own drift before the fault subtracted bus by bus: GridPACK starts from its power flow
without an exact dynamic equilibrium). Writes tests/data/gridpack/findings.csv (the table
docs/simulator.md quotes); with --data also the trajectories of DATA_RUNS with their inputs
(tests/data/gridpack/<name>/), which tests/export/test_gridpack_peer.py compares against.
With --only NAME..., only those configurations or data runs, the others kept as the files
have them.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
import sys
from pathlib import Path

import numpy as np

from safeshed.atomic import atomic_path
from safeshed.case.build import make_case
from safeshed.config import read_config
from safeshed.export.gridpack_run import (
    GRIDPACK_COMMIT,
    difference,
    read_output,
    run_gridpack,
    single_motor_records,
    variant,
    write_inputs,
)
from safeshed.sim.simulator import Fault, Simulator

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data" / "gridpack"

# name: (variant switches, safeshed settings changes, GridPACK switches, fault bus, duration)
NOGOV = dict(governors=False)
# GridPACK's simulation choices, as config/gridpack.yaml selects them
GRIDPACK_CHOICES = dict(q0_rule="b", motor_logic="per_step", contactor_rule="gridpack",
                        motor_thermal="gridpack", machine_base_rule="gridpack")
STATIC = dict(motors=False)
MOTORS = dict(motors=True)
CONFIGS = {
    # every machine classical: the network, the swing equation and the fault
    "classical": (dict(classical=True), STATIC, {}, 4, 0.15),
    # GENROU without saturation, constant Efd; with and without GridPACK's MBASE rule
    "genrou_nosat": (dict(NOGOV, exciters=False, saturation=False), STATIC, {}, 4, 0.15),
    "genrou_nosat_mbase": (dict(NOGOV, exciters=False, saturation=False, gridpack_mbase=True),
                           STATIC, {}, 4, 0.15),
    # + IEEET1
    "exc_nosat_mbase": (dict(NOGOV, saturation=False, gridpack_mbase=True), STATIC, {}, 4,
                        0.15),
    # + GENROU saturation (each simulator its own)
    "exc_mbase": (dict(NOGOV, gridpack_mbase=True), STATIC, {}, 4, 0.15),
    # the configuration: the default case without governors, motors static
    "no_gov": (NOGOV, STATIC, {}, 4, 0.15),
    "no_gov_torque": (NOGOV, dict(motors=False, swing_equation="torque"), {}, 4, 0.15),
    # motors on (the whole record as motor)
    "motors": (NOGOV, MOTORS, MOTORS, 4, 0.15),
    "motors_mbase": (dict(NOGOV, gridpack_mbase=True), MOTORS, MOTORS, 4, 0.15),
    "motors_mbase_nosat": (dict(NOGOV, gridpack_mbase=True, saturation=False), MOTORS, MOTORS,
                           4, 0.15),
    # + GridPACK's motor choices that safeshed offers: q0 rule b, logic once per step
    "motors_mbase_q0b_perstep": (dict(NOGOV, gridpack_mbase=True),
                                 dict(MOTORS, q0_rule="b", motor_logic="per_step"), MOTORS,
                                 4, 0.15),
    "motors_mbase_nosat_q0b_perstep": (dict(NOGOV, gridpack_mbase=True, saturation=False),
                                       dict(MOTORS, q0_rule="b", motor_logic="per_step"),
                                       MOTORS, 4, 0.15),
    # GENROU saturation in GridPACK's form in safeshed too (simulation.machine_saturation)
    "exc_mbase_gpsat": (NOGOV, dict(STATIC, machine_base_rule="gridpack",
                                    machine_saturation="gridpack"), {}, 4, 0.15),
    # + GridPACK's contactor rule, the MBASE rule as safeshed's setting (the case unchanged)
    "motors_gridpack_choices": (NOGOV, dict(MOTORS, **GRIDPACK_CHOICES), MOTORS, 4, 0.15),
    # + GridPACK's saturation form: every GridPACK choice safeshed offers
    "motors_gridpack_choices_gpsat": (NOGOV, dict(MOTORS, **GRIDPACK_CHOICES,
                                                  machine_saturation="gridpack"), MOTORS, 4,
                                      0.15),
}
# The GridPACK case (config/gridpack.yaml, whose simulation settings are GridPACK's choices),
# every model on: name: (variant switches, safeshed settings changes, motors, fault bus,
# duration). GridPACK reads it as its own inputs have it, one load record per motor bus with
# AC_PERC = the case's motor share, 0.43 (gridpack_run.single_motor_records).
CASE_CONFIGS = {
    "gpcase_bus4": ({}, {}, True, 4, 0.15),
    "gpcase_bus7": ({}, {}, True, 7, 0.15),
    # GridPACK given WSIEG1's T3 past its parser's slip (gridpack_run.gridpack_dyr)
    "gpcase_t3fix_bus4": (dict(wsieg1_t3_fix=True), {}, True, 4, 0.15),
    "gpcase_t3fix_bus7": (dict(wsieg1_t3_fix=True), {}, True, 7, 0.15),
    "gpcase_t3fix_static_bus4": (dict(wsieg1_t3_fix=True), {}, False, 4, 0.15),
    # the motors as static loads in both: the machines, exciters and governors alone
    "gpcase_static_bus4": ({}, {}, False, 4, 0.15),
    # and without the governors, then without the exciters too: where the 0.026 pu is
    "gpcase_static_nogov_bus4": (NOGOV, {}, False, 4, 0.15),
    "gpcase_static_noexc_bus4": (dict(NOGOV, exciters=False), {}, False, 4, 0.15),
    # safeshed without the MBASE rule (PSS/E's MBASE) or without GridPACK's saturation
    # form, GridPACK as always
    "gpcase_psse_base_bus4": ({}, dict(machine_base_rule="psse"), True, 4, 0.15),
    "gpcase_psse_sat_bus4": ({}, dict(machine_saturation="psse"), True, 4, 0.15),
}
# Runs kept under tests/data/gridpack/<name>/ (inputs and GridPACK's voltages) for
# tests/export/test_gridpack_peer.py, on faults no test tunes to: three configurations where
# the simulators should agree, and two known disagreements kept as evidence
# (docs/simulator.md). Written to runs.json with what was measured.
DATA_RUNS = {
    "classical_bus16": dict(variant=dict(classical=True), settings={}, motors=False,
                            fault_bus=16, duration_s=0.10, horizon_s=5.0),
    "genrou_nosat_mbase_bus21": dict(
        variant=dict(governors=False, exciters=False, saturation=False, gridpack_mbase=True),
        settings={}, motors=False, fault_bus=21, duration_s=0.12, horizon_s=5.0),
    "exc_nosat_mbase_bus15": dict(
        variant=dict(governors=False, saturation=False, gridpack_mbase=True), settings={},
        motors=False, fault_bus=15, duration_s=0.10, horizon_s=5.0),
    "exc_mbase_bus15": dict(variant=dict(governors=False, gridpack_mbase=True), settings={},
                            motors=False, fault_bus=15, duration_s=0.10, horizon_s=5.0),
    "no_gov_bus15": dict(variant=dict(governors=False), settings={}, motors=False,
                         fault_bus=15, duration_s=0.10, horizon_s=5.0),
    # exc_mbase_bus15 with GridPACK's MBASE rule and saturation form as safeshed's settings
    "exc_mbase_gpsat_bus15": dict(
        variant=dict(governors=False), settings=dict(machine_base_rule="gridpack",
                                                     machine_saturation="gridpack"),
        motors=False, fault_bus=15, duration_s=0.10, horizon_s=5.0),
    # the GridPACK case with its own settings, every model on, the motors at AC_PERC 0.43
    # of single load records (a known difference: WSIEG1 T3 slip, the reclose transient)
    "gpcase_bus4": dict(case="gridpack", variant={}, settings={}, motors=True, fault_bus=4,
                        duration_s=0.15, horizon_s=5.0),
    "gpcase_bus7": dict(case="gridpack", variant={}, settings={}, motors=True, fault_bus=7,
                        duration_s=0.15, horizon_s=5.0),
    # the GridPACK case with WSIEG1's T3 given to GridPACK past its parser, motors static
    "gpcase_t3fix_static_bus16": dict(case="gridpack", variant={},
                                      gridpack=dict(wsieg1_t3_fix=True), settings={},
                                      motors=False, fault_bus=16, duration_s=0.10,
                                      horizon_s=5.0),
    # the GridPACK case's GENSAL and EXDC1 (no governors, motors static), where they agree
    "gpcase_static_nogov_bus16": dict(case="gridpack", variant=dict(governors=False),
                                      settings={}, motors=False, fault_bus=16,
                                      duration_s=0.10, horizon_s=5.0),
}
HORIZON_S = 5.0
EVERY = 2  # data files keep every second step (10 ms)


def at_1_35(gp, tr, end_s, step_s):
    """Buses 4 and 7 in both, 1.35 s after clearing (the issue's numbers)."""
    k = round((end_s + 1.35) / step_s)
    i = int(np.flatnonzero(np.round(gp["t_s"] / step_s) == k)[0])
    out = {}
    for b in (4, 7):
        out[f"v{b}_gridpack_1.35s_pu"] = round(float(gp["v_pu"][i, list(gp["bus"]).index(b)]),
                                               4)
        out[f"v{b}_safeshed_1.35s_pu"] = round(float(tr.v_of(b)[k]), 4)
    return out


def run_both(base, sim, dsf_x, folder, *, switches, changes, motors, bus, duration_s,
             horizon_s, single_records=False):
    switches = dict(switches)
    t3_fix = switches.pop("wsieg1_t3_fix", False)  # GridPACK's input only (DATA_RUNS: "gridpack")
    case = variant(base, **switches)
    gp_case, ac_perc = single_motor_records(case) if single_records else (case, 1.0)
    xml = write_inputs(gp_case, folder, fault_bus=bus, fault_start_s=sim.fault_start_s,
                       fault_duration_s=duration_s, horizon_s=horizon_s, step_s=sim.step_s,
                       motors=motors, ac_perc=ac_perc, wsieg1_t3_fix=t3_fix)
    gp = run_gridpack(dsf_x, xml)
    settings = sim.with_(horizon_s=horizon_s, motors=motors, **changes)
    tr = Simulator(case, settings).simulate(Fault(bus, duration_s, sim.fault_start_s))
    end_s = sim.fault_start_s + duration_s
    diff = difference(gp, tr.t_s, tr.bus, tr.v_pu, start_s=sim.fault_start_s, end_s=end_s,
                      step_s=sim.step_s)
    return gp, tr, diff


def write_voltages(source: Path, target: Path, every: int) -> None:
    """GridPACK's CSV reduced to the bus voltages, every ``every``-th step, 1e-6 pu."""
    lines = source.read_text().splitlines()
    header = lines[0].split(",")
    keep = [0] + [k for k, h in enumerate(header) if h.startswith("v")]
    rows = [",".join(header[k] for k in keep)]
    for n, line in enumerate(lines[1:], start=1):
        if n % every:
            continue
        values = line.split(",")
        rows.append(",".join([values[0]] + [f"{float(values[k]):.6f}" for k in keep[1:]]))
    target.write_text("\n".join(rows) + "\n")


def write_findings(rows: list[dict], step_s: float) -> None:
    """findings.csv with ``rows``: CONFIGS and CASE_CONFIGS order; a row not run now (--only)
    is kept from the file as it was."""
    path = DATA / "findings.csv"
    old = {}
    if path.exists():
        lines = [x for x in path.read_text().splitlines() if not x.startswith("#")]
        old = {r["config"]: r for r in csv.DictReader(lines)}
    new = {r["config"]: r for r in rows}
    order = [n for n in [*CONFIGS, *CASE_CONFIGS] if n in new or n in old]
    with atomic_path(path) as tmp, tmp.open("w", newline="") as handle:
        handle.write(f"# GridPACK {GRIDPACK_COMMIT}; tests/peer/gridpack/compare.py; "
                     f"{step_s} s steps, {HORIZON_S} s\n")
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(new.get(n, old.get(n)) for n in order)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("dsf_x")
    parser.add_argument("work")
    parser.add_argument("--data", action="store_true")
    parser.add_argument("--only", nargs="*")
    args = parser.parse_args(argv)
    config = read_config([ROOT / "config" / "config.yaml"])
    base = make_case(config)
    sim = config.simulation
    rows = []
    gp_config = read_config([ROOT / "config" / "config.yaml", ROOT / "config" / "gridpack.yaml"])
    gp_base = make_case(gp_config)
    for name, (switches, changes, motors, bus, duration_s) in CASE_CONFIGS.items():
        if args.data or (args.only and name not in args.only):
            continue
        gp_sim = gp_config.simulation
        gp, tr, diff = run_both(gp_base, gp_sim, args.dsf_x, Path(args.work) / name,
                                switches=switches, changes=changes, motors=motors, bus=bus,
                                duration_s=duration_s, horizon_s=HORIZON_S,
                                single_records=True)
        rows.append({"config": name, "fault_bus": bus, "duration_s": duration_s, **diff,
                     **at_1_35(gp, tr, gp_sim.fault_start_s + duration_s, gp_sim.step_s)})
        print(rows[-1], flush=True)
    for name, (switches, changes, gp_switches, bus, duration_s) in CONFIGS.items():
        if args.data or (args.only and name not in args.only):
            continue
        motors = gp_switches.get("motors", False)
        changes = {k: v for k, v in changes.items() if k != "motors"}
        gp, tr, diff = run_both(base, sim, args.dsf_x, Path(args.work) / name,
                                switches=switches, changes=changes, motors=motors, bus=bus,
                                duration_s=duration_s, horizon_s=HORIZON_S)
        row = {"config": name, "fault_bus": bus, "duration_s": duration_s, **diff,
               **at_1_35(gp, tr, sim.fault_start_s + duration_s, sim.step_s)}
        print(row, flush=True)
        rows.append(row)
    if rows:
        write_findings(rows, sim.step_s)
    if args.data:
        old = json.loads((DATA / "runs.json").read_text()) if args.only else {}
        measured = {k: v for k, v in old.get("measured", {}).items() if k in DATA_RUNS}
        for name, run in DATA_RUNS.items():
            if args.only and name not in args.only:
                continue
            gridpack_case = run.get("case") == "gridpack"
            run_base, sim = ((gp_base, gp_config.simulation) if gridpack_case
                             else (base, config.simulation))
            folder = Path(args.work) / f"data_{name}"
            _, _, diff = run_both(run_base, sim, args.dsf_x, folder,
                                  switches={**run["variant"], **run.get("gridpack", {})},
                                  changes=run["settings"], motors=run["motors"],
                                  bus=run["fault_bus"], duration_s=run["duration_s"],
                                  horizon_s=run["horizon_s"], single_records=gridpack_case)
            target = DATA / name
            target.mkdir(parents=True, exist_ok=True)
            for f in ("case.raw", "case.dyr", "input.xml"):
                shutil.copy(folder / f, target / f)
            write_voltages(folder / "voltages.csv", target / "voltages.csv", EVERY)
            # the measured difference against the stored (reduced) data, as the test sees it
            gp = read_output(target / "voltages.csv")
            settings = sim.with_(horizon_s=run["horizon_s"], motors=run["motors"],
                                 **run["settings"])
            tr = Simulator(variant(run_base, **run["variant"]), settings).simulate(
                Fault(run["fault_bus"], run["duration_s"], sim.fault_start_s))
            diff = difference(gp, tr.t_s, tr.bus, tr.v_pu, start_s=sim.fault_start_s,
                              end_s=sim.fault_start_s + run["duration_s"], step_s=sim.step_s)
            print(name, diff, flush=True)
            measured[name] = diff
        (DATA / "runs.json").write_text(json.dumps(
            {"gridpack_commit": GRIDPACK_COMMIT,
             "made_by": "tests/peer/gridpack/compare.py --data",
             "stored_every_steps": EVERY, "configurations": DATA_RUNS, "measured": measured},
            indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
