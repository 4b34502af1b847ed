"""safeshed against GridPACK's dsf.x (issue 23 part 4), on the runs of tests/data/gridpack.

GridPACK is not needed: the data were made by tests/peer/gridpack/compare.py --data with
GridPACK at GRIDPACK_COMMIT (built by tests/peer/gridpack/build.sh). Here: the inputs the
driver writes today are the committed ones (so the data stay tied to the code), and the
aligned |V| difference after clearing is within each run's bound (docs/simulator.md), or,
for a known disagreement, as large as measured.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from safeshed.case.build import make_case
from safeshed.config import read_config
from safeshed.errors import InputError
from safeshed.export.gridpack_run import (
    GRIDPACK_COMMIT,
    difference,
    gridpack_dyr,
    read_output,
    single_motor_records,
    variant,
    write_inputs,
)
from safeshed.sim.simulator import Fault, Simulator

from conftest import ROOT

DATA = Path(__file__).resolve().parents[1] / "data" / "gridpack"
RUNS = json.loads((DATA / "runs.json").read_text())
CONFIGURATIONS = RUNS["configurations"]  # as tests/peer/gridpack/compare.py ran them

# Bound on the aligned |V| difference after clearing where the two should agree: the
# difference measured (runs.json, docs/simulator.md) plus about half again, set from the
# measurement, never widened to pass. None: a known disagreement kept as evidence
# (docs/simulator.md, findings 1 and 2), which must stay over twice the largest bound.
BOUNDS_PU = {
    "classical_bus16": 0.008,  # measured 0.0053 pu
    "genrou_nosat_mbase_bus21": 0.008,  # measured 0.0054 pu
    "exc_nosat_mbase_bus15": 0.008,  # measured 0.0052 pu
    "exc_mbase_bus15": None,  # GENROU saturation, each its own form: 0.0208 pu
    "no_gov_bus15": None,  # without GridPACK's MBASE rule in safeshed: 0.0178 pu
    # exc_mbase_bus15 with machine_base_rule and machine_saturation: gridpack in safeshed
    "exc_mbase_gpsat_bus15": 0.008,  # measured 0.0052 pu
    # the GridPACK case, its own settings, motors on (findings 5, 6): 0.027 and 0.060 pu
    "gpcase_bus4": None,
    "gpcase_bus7": None,
    # its GENSAL and EXDC1 without the governors, motors static: measured 0.0062 pu (bus 35);
    # 0.0085 keeps twice the largest bound below no_gov_bus15's 0.0178
    "gpcase_static_nogov_bus16": 0.0085,
    # every model, motors static, GridPACK given WSIEG1's T3 past its parser's slip:
    # measured 0.0058 pu (bus 35)
    "gpcase_t3fix_static_bus16": 0.0085,
}


@pytest.fixture(scope="module")
def case(project_config):
    return make_case(project_config)


@pytest.fixture(scope="module")
def gridpack_config():
    return read_config([ROOT / "config" / "config.yaml", ROOT / "config" / "gridpack.yaml"])


@pytest.fixture(scope="module")
def gridpack_case(gridpack_config):
    return make_case(gridpack_config)


@pytest.fixture
def run_setup(request, case, project_config):
    """(case as varied, configuration) of a run: the default case, or the GridPACK case
    (``"case": "gridpack"``)."""
    def setup(run):
        if run.get("case") == "gridpack":
            return (variant(request.getfixturevalue("gridpack_case"), **run["variant"]),
                    request.getfixturevalue("gridpack_config"))
        return variant(case, **run["variant"]), project_config
    return setup


def test_dyr_has_one_record_per_line_and_the_motor_share(case):
    text = gridpack_dyr(variant(case, governors=False), motors=True, ac_perc=1.0)
    lines = text.splitlines()
    assert all(line.endswith(" /") and line.count("/") == 1 for line in lines)
    motors = [line for line in lines if "'USRLOD'" in line]
    assert len(motors) == sum(str(k) == "motor" for k in case.network.load_kind)
    # 4 + 7 header tokens, 35 CONs, then AC_PERC
    assert all(len(m.split(", ")) == 47 and m.split(", ")[-1] == "1.0 /" for m in motors)
    assert not any("'IEEEG1'" in line or "'IEESGO'" in line for line in lines)
    static = gridpack_dyr(case, motors=False)
    assert "'USRLOD'" not in static and "'IEESGO'" in static


def test_the_data_record_the_gridpack_commit():
    assert RUNS["gridpack_commit"] == GRIDPACK_COMMIT
    assert set(RUNS["measured"]) == set(CONFIGURATIONS) == set(BOUNDS_PU)


@pytest.mark.parametrize("name", sorted(CONFIGURATIONS))
def test_committed_inputs_are_what_the_driver_writes(run_setup, name, tmp_path):
    run = CONFIGURATIONS[name]
    run_case, config = run_setup(run)
    sim = config.simulation
    # the GridPACK case as GridPACK's own inputs have it: one record per motor bus
    gp_case, ac_perc = (single_motor_records(run_case) if run.get("case") == "gridpack"
                        else (run_case, 1.0))
    write_inputs(gp_case, tmp_path, fault_bus=run["fault_bus"],
                 fault_start_s=sim.fault_start_s, fault_duration_s=run["duration_s"],
                 horizon_s=run["horizon_s"], step_s=sim.step_s, motors=run["motors"],
                 ac_perc=ac_perc, **run.get("gridpack", {}))
    for f in ("case.raw", "case.dyr", "input.xml"):
        assert (tmp_path / f).read_text() == (DATA / name / f).read_text(), f


@pytest.mark.parametrize("name", sorted(CONFIGURATIONS))
def test_safeshed_against_gridpack(run_setup, name):
    run = CONFIGURATIONS[name]
    run_case, config = run_setup(run)
    sim = config.simulation
    settings = sim.with_(horizon_s=run["horizon_s"], motors=run["motors"], **run["settings"])
    tr = Simulator(run_case, settings).simulate(
        Fault(run["fault_bus"], run["duration_s"], sim.fault_start_s))
    gp = read_output(DATA / name / "voltages.csv")
    diff = difference(gp, tr.t_s, tr.bus, tr.v_pu, start_s=sim.fault_start_s,
                      end_s=sim.fault_start_s + run["duration_s"], step_s=sim.step_s)
    # what docs/simulator.md quotes is what this measures
    assert diff["aligned_max_dv_pu"] == pytest.approx(
        RUNS["measured"][name]["aligned_max_dv_pu"], rel=0.02, abs=1e-5), diff
    if BOUNDS_PU[name] is not None:
        assert diff["aligned_max_dv_pu"] < BOUNDS_PU[name], diff
    else:
        # a known disagreement: far outside what the agreeing configurations reach
        bounds = [b for b in BOUNDS_PU.values() if b is not None]
        assert diff["aligned_max_dv_pu"] > 2 * max(bounds), diff


def test_single_motor_records_are_gridpack_s_load_records(gridpack_case):
    """The GridPACK case's split motor buses merged back into the source file's single
    records, the motor at AC_PERC = 0.43 of each, every other record as it was."""
    net = gridpack_case.network
    merged, ac_perc = single_motor_records(gridpack_case)
    out = merged.network
    assert ac_perc == 0.43
    for b in set(net.motor_buses.tolist()):
        rows = net.load_bus == b
        one = out.load_bus == b
        assert one.sum() == 1 and rows.sum() == 2
        assert str(out.load_kind[one][0]) == "motor" and str(out.load_id[one][0]) == "1"
        assert out.load_p_mw[one][0] == pytest.approx(net.load_p_mw[rows].sum(), rel=1e-15)
        assert out.load_q_mvar[one][0] == pytest.approx(net.load_q_mvar[rows].sum(), rel=1e-15)
        motor = rows & (net.load_kind == "motor")
        assert net.load_p_mw[motor][0] == pytest.approx(0.43 * out.load_p_mw[one][0])
    others = ~np.isin(net.load_bus, net.motor_buses)
    assert np.array_equal(out.load_p_mw[~np.isin(out.load_bus, net.motor_buses)],
                          net.load_p_mw[others])


def test_the_wsieg1_t3_workaround_changes_only_t2(gridpack_case):
    """GridPACK's parser stores WSIEG1's T2 as T3; with T1 = 0 the workaround writes T2 = T3
    (which GridPACK then leaves unused) and nothing else; a record with T1 != 0 is refused."""
    plain = gridpack_dyr(gridpack_case, motors=False).splitlines()
    fixed = gridpack_dyr(gridpack_case, motors=False, wsieg1_t3_fix=True).splitlines()
    assert len(plain) == len(fixed)
    n_wsieg1 = 0
    for a, b in zip(plain, fixed, strict=True):
        ta, tb = a.split(", "), b.split(", ")
        if ta[1] != "'WSIEG1'":
            assert a == b
            continue
        n_wsieg1 += 1
        assert float(ta[6]) == 0.0 and float(ta[7]) == 0.0 and float(ta[8]) == 0.1
        assert tb[7] == ta[8] and tb[:7] + tb[8:] == ta[:7] + ta[8:]
    assert n_wsieg1 == 10
    dynamics = dict(gridpack_case.dynamics)
    dynamics["governors"] = [{**g, "params": {**g["params"], "t1_s": 0.2}}
                             for g in dynamics["governors"]]
    with pytest.raises(InputError, match="T1 = 0"):
        gridpack_dyr(replace(gridpack_case, dynamics=dynamics), motors=False,
                     wsieg1_t3_fix=True)
