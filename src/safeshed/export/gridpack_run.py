"""Run an exported case in GridPACK's full-Y dynamic simulation (``dsf.x``), a peer of safeshed.

GridPACK is not a dependency: ``tests/peer/gridpack/build.sh`` builds ``dsf.x`` from a
snapshot of its repository (commit :data:`GRIDPACK_COMMIT`) with the small patch beside it
(``dsf_main_voltages.patch``), which makes its ``main`` write the observed bus voltages and
generator speeds and angles after every step to a CSV file. This module writes GridPACK's
inputs and reads that file back; the test data under ``tests/data/gridpack/`` were made with
it, and the tests compare safeshed against those data without needing GridPACK.

Inputs (:func:`write_inputs`):

* RAW: ``safeshed export-psse``'s v33 file (:func:`safeshed.export.psse.write_raw`), read
  by GridPACK as written.
* DYR: ``write_dyr``'s records, each put on one line with comma-separated values and ended
  by ``/`` (GridPACK's reader takes a record per line); :func:`variant` removes the
  governors (GridPACK has no IEEEG1 or IEESGO by these names) or the exciters. Each ACMTBLU1
  record (``USRLOD``) gets a 47th token, ``AC_PERC``: the share of its load record that GridPACK
  makes the motor (GridPACK's own default is 0.43; 1.0 makes the whole record the motor, as
  in safeshed and PSS/E).
* XML: the power flow (the RAW's solution is the starting point: GridPACK solves it again),
  the DYR, the step and horizon, and the fault as GridPACK's ``<faultEvent>``: a bus fault at
  the first bus of ``<faultBranch>`` (in GridPACK's ``dsf_components.cpp``, mode ``onFY``,
  the bus's Y-matrix diagonal minus j 1e9 pu, a bolted fault), on from ``beginFault`` and
  off at ``endFault``; ``faultBranch`` must name a branch of the RAW in its written order
  (from bus, to bus), whose other end is irrelevant.

Timing (GridPACK's ``DSFullApp::executeOneSimuStep``): step k advances from k h to (k+1) h
and uses the faulted matrix for k h in [start, end); the voltages the patch writes after
step k (time (k+1) h) come from its corrector's network solution, with the matrix of step
k: at the fault's start and end times they are the values just before the event.
"""

from __future__ import annotations

import os
import re
import subprocess
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from safeshed.atomic import atomic_path
from safeshed.case.artifact import Case
from safeshed.case.network import MOTOR, STATIC
from safeshed.errors import InputError
from safeshed.export.psse import dyr_text, write_raw
from safeshed.sim.machines import machine_base_mva

# The GridPACK snapshot the build script was checked with and the data were made with.
GRIDPACK_COMMIT = "bea5ce1a5e2769b2173f8d7b47fe13481b7bbb8f"

# USRLOD 'ACMTBLU1' record: IBUS 'USRLOD' ID 'ACMTBLU1' and 7 header integers, then 35 CONs.
_USRLOD_TOKENS = 4 + 7 + 35

_RUN_ENV = {
    # PETSc's link line needs libhdf5 from here (tests/peer/gridpack/build.sh)
    "LD_LIBRARY_PATH": "/usr/lib/x86_64-linux-gnu/hdf5/openmpi",
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_plm_rsh_agent": "",
}


# WSIEG1 record tokens: IBUS 'WSIEG1' ID JBUS M K T1 T2 T3 ...
_WSIEG1_T1, _WSIEG1_T2, _WSIEG1_T3 = 6, 7, 8


def gridpack_dyr(case: Case, *, motors: bool, ac_perc: float = 1.0,
                 wsieg1_t3_fix: bool = False) -> str:
    """The case's DYR text as GridPACK reads it: one record per line, comma-separated.

    ``wsieg1_t3_fix``: GridPACK's DYR parser at :data:`GRIDPACK_COMMIT`
    (``parser/parser_classes/wsieg1.hpp`` line 98, "GOVERNOR_T3": ``addValue(GOVERNOR_T3,
    data_struct.gv_t2, ...)``) stores a WSIEG1's T2 as its T3, so the GridPACK case's units
    run with T3 = 0 s and ``wsieg1.cpp`` divides the valve error by it: a valve that moves
    at its rate limits UO, UC from the first step. With T1 = 0 GridPACK leaves T2 unused
    (its lead-lag needs T1 and T2 nonzero), so writing T2 = T3 gives GridPACK the record's
    T3 without changing its model; a record with T1 != 0 is refused.
    """
    if not 0.0 < ac_perc <= 1.0:
        raise InputError("AC_PERC must be in (0, 1]", field="ac_perc", value=ac_perc)
    text = dyr_text(case, motors_as_static=not motors)
    lines = []
    for record in _records(text):
        tokens = record.split()
        if wsieg1_t3_fix and len(tokens) > 1 and tokens[1] == "'WSIEG1'":
            if float(tokens[_WSIEG1_T1]) != 0.0:
                raise InputError("the WSIEG1 T3 workaround needs T1 = 0 (GridPACK then leaves "
                                 "T2 unused)", field="dyr", value=record[:40])
            tokens[_WSIEG1_T2] = tokens[_WSIEG1_T3]
        if len(tokens) > 1 and tokens[1] == "'USRLOD'":
            if len(tokens) != _USRLOD_TOKENS:
                raise InputError(f"a USRLOD record has {len(tokens)} tokens, expected "
                                 f"{_USRLOD_TOKENS}", field="dyr", value=record[:40])
            tokens.append(repr(float(ac_perc)))
        lines.append(", ".join(tokens) + " /\n")
    return "".join(lines)


def _records(text: str) -> list[str]:
    """DYR records (text between '/' terminators), whitespace-joined."""
    parts = text.split("/")
    if parts[-1].strip():
        raise InputError("DYR text does not end with '/'", field="dyr", value=parts[-1][:40])
    return [" ".join(p.split()) for p in parts[:-1] if p.strip()]


def variant(case: Case, *, governors: bool = True, exciters: bool = True,
            classical: bool = False, gridpack_mbase: bool = False,
            saturation: bool = True) -> Case:
    """The case with models switched, the same for both simulators.

    * ``governors`` / ``exciters`` False: no governor (constant Pm) / no exciter (constant
      Efd) on any unit.
    * ``classical``: every GENROU replaced by a GENCLS with its H and D and X' = X'd as
      ZSORCE (what both simulators' GENCLS use), so only the network, the swing equation
      and the fault are compared.
    * ``gridpack_mbase``: GridPACK's rule in ``genrou.cpp`` and ``gensal.cpp`` (``load``)
      written into the case's MBASE (safeshed.sim.machines.machine_base_mva, which
      ``simulation.machine_base_rule: gridpack`` applies in the simulator without changing
      the case): a GENROU whose power-flow |S| exceeds its MBASE runs on MBASE = 1.2 |S|, its
      parameters unchanged per unit of the new base (reactances and H scale with it). PSS/E
      has no such rule. GridPACK reading the varied case gives the same run (the rule does
      not fire again), which is how the data check it.
    * ``saturation`` False: S(1.0) = S(1.2) = 0 on every GENROU (both simulators then skip
      the machines' saturation; their saturation functions differ, docs/simulator.md). Not
      on GENSAL: GridPACK's ``GensalGenerator::Sat`` fits its curve without checking for
      S(1.0) = S(1.2) = 0 and divides 0 by 0 there.
    """
    net = case.network
    dynamics = dict(case.dynamics)
    if not governors:
        dynamics["governors"] = []
    if not exciters:
        dynamics["exciters"] = []
    x_source = np.array(net.gen_x_source_pu, dtype=float)
    r_source = np.array(net.gen_r_source_pu, dtype=float)
    mbase = np.array(net.gen_mbase_mva, dtype=float)
    row = {(int(net.bus[b]), str(g)): k
           for k, (b, g) in enumerate(zip(net.gen_bus, net.gen_id, strict=True))}
    machines = []
    for record in dynamics["machines"]:
        k = row[(int(record["gen_bus"]), str(record["gen_id"]))]
        if record["model"] in ("GENROU", "GENSAL") and gridpack_mbase:
            mbase[k] = machine_base_mva(float(mbase[k]),
                                        abs(complex(case.gen_p_mw[k], case.gen_q_mvar[k])),
                                        "gridpack")
        if record["model"] == "GENROU" and not saturation:
            record = {**record, "params": {**record["params"], "s10": 0.0, "s12": 0.0}}
        if record["model"] == "GENROU" and classical:
            params = record["params"]
            x_source[k] = float(params["xdp_pu"])
            record = {**record, "model": "GENCLS",
                      "params": {"h_s": params["h_s"], "d_pu": params["d_pu"]}}
        machines.append(record)
    dynamics["machines"] = machines
    if classical:
        # GENCLS drives no exciter or governor in either simulator
        dynamics["exciters"] = []
        dynamics["governors"] = []
    network = replace(net, gen_x_source_pu=x_source, gen_r_source_pu=r_source,
                      gen_mbase_mva=mbase)
    return replace(case, network=network, dynamics=dynamics)


def single_motor_records(case: Case) -> tuple[Case, float]:
    """The case with each motor bus's load records merged into one motor record, as
    GridPACK's own inputs have them, and the AC_PERC that gives the case's motor share.

    The case splits a motor bus's load into a motor record and a static one
    (``case.motor_share``); GridPACK's 39-bus RAW has one record per bus and its ACMTBLU1 takes
    AC_PERC of it, the rest of the record a constant admittance (``acmotor.cpp``,
    ``dsf_components.cpp``). Both give the same model; this writes it GridPACK's way. The
    merged record keeps the static record's ID. Raises if the motor buses' shares differ (one
    AC_PERC serves all) or a motor bus has records of another kind.
    """
    net = case.network
    kinds = np.asarray(net.load_kind).astype(str)
    motor_buses = sorted({int(b) for b in np.asarray(net.load_bus)[kinds == MOTOR]})
    keep, shares = [], []
    p_mw = np.array(net.load_p_mw, dtype=float)
    q_mvar = np.array(net.load_q_mvar, dtype=float)
    kind_out = kinds.copy()
    for b in motor_buses:
        rows = np.flatnonzero(np.asarray(net.load_bus) == b)
        motor = [r for r in rows if kinds[r] == MOTOR]
        static = [r for r in rows if kinds[r] == STATIC]
        if len(motor) != 1 or len(static) > 1 or len(motor) + len(static) != len(rows):
            raise InputError("a motor bus needs one motor record and at most one static one",
                             field="load records", value=int(net.bus[b]))
        first = (static or motor)[0]
        shares.append(p_mw[motor[0]] / p_mw[rows].sum())
        p_mw[first], q_mvar[first] = p_mw[rows].sum(), q_mvar[rows].sum()
        kind_out[first] = MOTOR
        keep.append(first)
    drop = {int(r) for b in motor_buses
            for r in np.flatnonzero(np.asarray(net.load_bus) == b)} - set(keep)
    rows = np.array([r for r in range(len(net.load_bus)) if r not in drop], dtype=np.int64)
    if shares and max(shares) - min(shares) > 1e-12:
        raise InputError("the motor buses' motor shares differ; GridPACK's AC_PERC is one "
                         "number here", field="case.motor_share", value=shares)
    network = replace(net, load_bus=np.asarray(net.load_bus)[rows],
                      load_id=np.asarray(net.load_id)[rows], load_kind=kind_out[rows],
                      load_p_mw=p_mw[rows], load_q_mvar=q_mvar[rows])
    # 12 digits: the share as configured (0.43), not its product's rounding
    return replace(case, network=network), (round(float(shares[0]), 12) if shares else 1.0)


def fault_branch(case: Case, bus: int) -> tuple[int, int]:
    """The (from, to) pair GridPACK's faultEvent needs for a fault at ``bus``: the first
    branch written in the RAW (lines, then transformers) whose from bus is ``bus``."""
    net = case.network
    number = np.asarray(net.bus)
    order = np.concatenate([np.flatnonzero(~net.branch_is_transformer),
                            np.flatnonzero(net.branch_is_transformer)])
    for k in order:
        if int(number[net.branch_from[k]]) == bus:
            return bus, int(number[net.branch_to[k]])
    raise InputError("GridPACK's faultEvent needs a branch written from the fault bus; "
                     "none is", field="fault bus", value=bus)


def input_xml(*, raw_name: str, dyr_name: str, fault: tuple[int, int], start_s: float,
              end_s: float, horizon_s: float, step_s: float, buses: Sequence[int],
              generators: Sequence[tuple[int, str]], output_name: str) -> str:
    """GridPACK's input XML (the form ``dsf.x``'s main reads)."""
    observations = "".join(
        f"      <observation><type>bus</type><busID>{b}</busID></observation>\n"
        for b in buses)
    observations += "".join(
        f"      <observation><type>generator</type><busID>{b}</busID>"
        f"<generatorID>{g}</generatorID></observation>\n" for b, g in generators)
    solver = ("        -ksp_type preonly\n        -pc_type lu\n"
              "        -pc_factor_mat_ordering_type amd\n        -pc_factor_shift_type NONZERO\n")
    return f"""<?xml version="1.0" encoding="utf-8"?>
<Configuration>
  <Powerflow>
    <networkConfiguration_v33>{raw_name}</networkConfiguration_v33>
    <maxIteration>50</maxIteration>
    <tolerance>1.0e-10</tolerance>
    <qLimit>false</qLimit>
    <UseNonLinear>false</UseNonLinear>
    <LinearSolver>
      <PETScOptions>
{solver}      </PETScOptions>
    </LinearSolver>
  </Powerflow>
  <Dynamic_simulation>
    <generatorParameters>{dyr_name}</generatorParameters>
    <simulationTime>{horizon_s!r}</simulationTime>
    <timeStep>{step_s!r}</timeStep>
    <voltageFile>{output_name}</voltageFile>
    <Events>
      <faultEvent>
        <beginFault>{start_s!r}</beginFault>
        <endFault>{end_s!r}</endFault>
        <faultBranch>{fault[0]} {fault[1]}</faultBranch>
        <timeStep>{step_s!r}</timeStep>
      </faultEvent>
    </Events>
    <observations>
{observations}    </observations>
    <suppressWatchFiles>true</suppressWatchFiles>
    <LinearSolver>
      <SolutionTolerance>1.0E-12</SolutionTolerance>
      <ForceSerial>true</ForceSerial>
      <InitialGuessZero>true</InitialGuessZero>
      <SerialMatrixConstant>true</SerialMatrixConstant>
      <PETScOptions>
{solver}      </PETScOptions>
    </LinearSolver>
  </Dynamic_simulation>
</Configuration>
"""


def write_inputs(case: Case, folder: str | Path, *, fault_bus: int, fault_start_s: float,
                 fault_duration_s: float, horizon_s: float, step_s: float, motors: bool,
                 ac_perc: float = 1.0, wsieg1_t3_fix: bool = False) -> Path:
    """Write ``case.raw``, ``case.dyr`` and ``input.xml`` into ``folder``; return the XML."""
    for name, value in (("fault_start_s", fault_start_s), ("fault_duration_s",
                                                           fault_duration_s),
                        ("horizon_s", horizon_s), ("step_s", step_s)):
        if not (np.isfinite(value) and value > 0.0):
            raise InputError("must be a positive number", field=name, value=value)
    if fault_start_s + fault_duration_s >= horizon_s:
        raise InputError("the fault must be cleared before the horizon", field="horizon_s",
                         value=horizon_s)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    net = case.network
    write_raw(case, folder / "case.raw", motors_as_static=not motors)
    dyr = gridpack_dyr(case, motors=motors, ac_perc=ac_perc, wsieg1_t3_fix=wsieg1_t3_fix)
    # GridPACK counts the steps of each interval between events by truncation,
    # (int)((t_next - t) / h) (DSFullApp::solvePreInitialize): 0.15 / 0.005 gives 29 steps, a
    # fault 5 ms short. A thousandth of a step past each event time gives the intended counts.
    eps_s = 1e-3 * step_s
    xml = input_xml(raw_name="case.raw", dyr_name="case.dyr",
                    fault=fault_branch(case, fault_bus), start_s=fault_start_s + eps_s,
                    end_s=fault_start_s + fault_duration_s + 2.0 * eps_s,
                    horizon_s=horizon_s + 3.0 * eps_s,
                    step_s=step_s, buses=[int(b) for b in net.bus],
                    generators=[(int(net.bus[b]), str(g))
                                for b, g in zip(net.gen_bus, net.gen_id, strict=True)],
                    output_name="voltages.csv")
    for name, text in (("case.dyr", dyr), ("input.xml", xml)):
        with atomic_path(folder / name) as tmp:
            tmp.write_text(text, encoding="ascii")
    return folder / "input.xml"


def run_gridpack(dsf_x: str | Path, xml: str | Path, *, timeout_s: float = 600.0) -> dict:
    """Run ``dsf.x`` on ``xml`` (in its folder) and read the patched main's output.

    Returns ``t_s`` (n_t,), ``bus`` (n_bus,), ``v_pu`` and ``angle_rad`` (n_t, n_bus),
    ``gen_bus``, ``speed_pu`` and ``delta_rad`` (n_t, n_gen), ``log`` (GridPACK's output).
    """
    xml = Path(xml)
    env = {**os.environ, **_RUN_ENV}
    proc = subprocess.run([str(dsf_x), xml.name], cwd=xml.parent, env=env,
                          capture_output=True, text=True, timeout=timeout_s, check=False)
    out = xml.parent / "voltages.csv"
    if proc.returncode != 0 or not out.exists():
        raise RuntimeError(f"dsf.x failed ({proc.returncode}): {proc.stderr[-2000:]}"
                           f"{proc.stdout[-2000:]}")
    result = read_output(out)
    result["log"] = proc.stdout
    return result


def read_output(path: str | Path) -> dict:
    """The patched ``dsf.x``'s CSV (or a trajectory file of tests/data/gridpack) as arrays."""
    path = Path(path)
    with path.open(encoding="ascii") as handle:
        header = handle.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if header[0] != "t_s" or data.shape[1] != len(header):
        raise InputError("not a GridPACK trajectory file (header t_s, v<bus>_pu, ...)",
                         field=str(path), value=header[:3])

    def columns(prefix: str, unit: str) -> tuple[np.ndarray, np.ndarray]:
        pattern = re.compile(rf"^{prefix}(\d+)_{unit}$")
        keep = [(k, int(m.group(1))) for k, h in enumerate(header)
                if (m := pattern.match(h))]
        index = [k for k, _ in keep]
        return np.array([b for _, b in keep], dtype=np.int64), data[:, index]

    bus, v = columns("v", "pu")
    _, angle = columns("a", "rad")
    gen_bus, speed = columns("w", "pu")
    _, delta = columns("d", "rad")
    return {"t_s": data[:, 0], "bus": bus, "v_pu": v, "angle_rad": angle,
            "gen_bus": gen_bus, "speed_pu": speed, "delta_rad": delta}


def difference(gp: dict, t_s: np.ndarray, bus: np.ndarray, v_pu: np.ndarray, *,
               start_s: float, end_s: float, step_s: float) -> dict:
    """Largest |V| differences between a GridPACK run and a safeshed one after clearing.

    ``t_s``, ``bus``, ``v_pu`` are safeshed's (``Trajectory.t_s``, ``.bus``, ``.v_pu``).
    Compared at the common step times after clearing (GridPACK's row for the clearing time
    is the pre-clearing value and is left out), over every bus:

    * ``raw``: the voltages as simulated;
    * ``aligned``: each simulator's voltages minus its own value at GridPACK's last row
      before the fault, bus by bus (GridPACK's initialisation leaves it a few ten-thousandths
      of a pu off its power flow by then; safeshed's is exact to 1e-10).

    Returns ``pre_fault_drift_pu`` (GridPACK's largest |V| change from its first step to
    the fault) and, for ``raw`` and ``aligned``, the largest difference (``*_max_dv_pu``), its
    bus and its time after clearing.
    """
    k_gp = np.round(gp["t_s"] / step_s).astype(int)
    keep = k_gp <= len(t_s) - 1
    k_gp = k_gp[keep]
    columns = [int(np.flatnonzero(gp["bus"] == b)[0]) for b in bus]
    v_gp = gp["v_pu"][keep][:, columns]
    v_ss = v_pu[k_gp]
    k_start, k_end = round(start_s / step_s), round(end_s / step_s)
    before = np.flatnonzero(k_gp < k_start)  # GridPACK's last row before the fault
    if not len(before):
        raise ValueError("the GridPACK run has no row before the fault")
    pre_gp = v_gp[before[-1]]
    pre_ss = v_pu[k_gp[before[-1]]]
    after = k_gp > k_end
    t_after = k_gp[after] * step_s - end_s
    out = {"pre_fault_drift_pu": float(np.abs(pre_gp - v_gp[0]).max())}
    for name, d in (("raw", np.abs(v_gp[after] - v_ss[after])),
                    ("aligned", np.abs((v_gp[after] - pre_gp) - (v_ss[after] - pre_ss)))):
        i, j = np.unravel_index(int(np.argmax(d)), d.shape)
        out.update({f"{name}_max_dv_pu": float(d[i, j]), f"{name}_bus": int(bus[j]),
                    f"{name}_after_clearing_s": round(float(t_after[i]), 6)})
    return out

