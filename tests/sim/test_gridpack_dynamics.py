"""GENSAL, EXDC1 and WSIEG1 together in a full case: the GridPACK 39-bus dynamic tables
(config/case/gridpack39: machines.csv, exciters.csv, governors.yaml) against the DYR records
they were typed from, then on the default case's network (its generators given GridPACK's
ZSORCE X = X''d = 0.2 pu and unit 39 its 2000-MVA base): the steady state from the power flow,
a flat run, and a faulted run.
"""

from __future__ import annotations

import csv
import shutil

import numpy as np
import pytest
import yaml

from safeshed.case.build import make_case
from safeshed.case.dynamics import EXDC1_PARAMS, GENSAL_PARAMS, GOVERNOR_PARAMS
from safeshed.export.psse import dyr_text
from safeshed.sim import exciters as ex
from safeshed.sim import integrator as ig
from safeshed.sim import model as md
from safeshed.sim.simulator import Fault, Simulator

from conftest import ROOT, checked

TABLES = ROOT / "config" / "case" / "gridpack39"
DYNAMIC_TABLES = ("machines.csv", "exciters.csv", "governors.yaml")

# GridPACK python/src/example/IEEE39bus_exdc1_gridpack.dyr (commit bea5ce1a): the record of
# unit 30 of each model (the ten units' records are identical), after "30, 'MODEL', 1,".
DYR = {
    "GENSAL": "7.00000, 0.300000E-01, 0.350000E-01, 3.00000, 1.00000, 1.20000, 0.80000, "
              "0.22000, 0.200000, 0.160000, 0.050000, 0.30000",
    "EXDC1": "0.0,40.0,0.1,0.0,0.0,1.0,-1.0,0.1,0.5,0.05,0.7,0.0,2.8,0.08,3.7,0.33",
    "WSIEG1": "0,0,25.0,0.0,0.0,0.1,1.0,-10.0,1.01,0.0,0.3,1.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,"
              "0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0",
}


def _dyr(model):
    return [float(v) for v in DYR[model].split(",")]


def _rows(name):
    with (TABLES / name).open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_the_tables_hold_the_dyr_records():
    units = [str(b) for b in range(30, 40)]
    machines = _rows("machines.csv")
    assert [r["gen_bus"] for r in machines] == units
    for r in machines:
        assert r["model"] == "GENSAL" and r["gen_id"] == "1"
        assert [float(r[k]) for k in GENSAL_PARAMS] == _dyr("GENSAL")
        assert r["tq0p_s"] == r["xqp_pu"] == ""
    exciters = _rows("exciters.csv")
    assert [r["gen_bus"] for r in exciters] == units
    for r in exciters:
        assert r["model"] == "EXDC1"
        assert [float(r[k]) for k in EXDC1_PARAMS] == _dyr("EXDC1")
    governors = yaml.safe_load((TABLES / "governors.yaml").read_text())
    assert [str(g["gen_bus"]) for g in governors] == units
    for g in governors:
        assert g["model"] == "WSIEG1" and list(g["params"]) == list(GOVERNOR_PARAMS["WSIEG1"])
        assert [float(v) for v in g["params"].values()] == _dyr("WSIEG1")


@pytest.fixture(scope="module")
def gridpack_dynamics_case(project_config, tmp_path_factory):
    """The default case's tables with GridPACK's dynamic tables and its generator sources."""
    tables = tmp_path_factory.mktemp("case") / "tables"
    shutil.copytree(project_config.case.tables_dir, tables)
    for name in DYNAMIC_TABLES:
        shutil.copy(TABLES / name, tables / name)
    with (tables / "generators.csv").open(newline="") as handle:
        generators = list(csv.DictReader(handle))
    for g in generators:
        g["x_source_pu"] = "0.2"
        if g["bus"] == "39":
            g["mbase_mva"] = "2000.0"
    with (tables / "generators.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(generators[0]))
        writer.writeheader()
        writer.writerows(generators)
    config = project_config.as_dict()
    config["case"]["tables_dir"] = str(tables)
    config = checked(config)
    return make_case(config), config.simulation


@pytest.fixture(scope="module")
def sim(gridpack_dynamics_case):
    case, settings = gridpack_dynamics_case
    with pytest.warns(RuntimeWarning, match="WSIEG1 unit 1: GV0 outside"):
        return Simulator(case, settings)  # unit 31, the swing, above PMAX = 1.01


def test_steady_state_from_the_power_flow(sim):
    """Every derivative of the three models below 1e-10 at the initial point, the
    regulator's in terms of its input (dVR/dt TA/KA: KA/TA = 400/s amplifies the network
    solution's 1e-12 pu residual, as it does in the default case's IEEET1)."""
    m = sim.model
    assert m.gr_p.shape[0] == 10 and m.g1_p.shape[0] == 10 and m.ex_p.shape[0] == 10
    assert sim.v0_error_pu < 1e-10
    ig.derivatives(m)
    assert np.abs(m.dxs[md.OFF_GR]).max() < 1e-10
    assert np.abs(m.dxs[md.OFF_G1]).max() < 1e-10
    d_ex = m.dxs[md.OFF_EX].copy()
    d_ex[:, ex.IEEET1_VR_PU] *= m.ex_p[:, ex.IEEET1_TA_S] / m.ex_p[:, ex.IEEET1_KA]
    assert np.abs(d_ex).max() < 1e-10


def test_flat_run_stays_at_the_initial_point(sim):
    tr = sim.simulate(None, horizon_s=5.0)
    assert tr.status == "ok"
    assert np.abs(tr.v_pu - tr.v_pu[0]).max() < 1e-10
    assert np.abs(tr.speed_dev_pu).max() < 1e-12


def test_a_bus4_fault_is_ridden_through_with_the_exciters_at_their_ceiling(sim):
    tr = sim.simulate(Fault(4, 0.1, 1.0), horizon_s=3.0)
    assert tr.status == "ok" and tr.lost_synchronism_s is None
    # VRMAX = 1 with KE = 0.1, TE = 0.5 s: Efd rises during and after the fault, at most
    # towards the ceiling VRMAX / (KE + SE(Efd)) < 10
    efd0 = tr.efd_pu[0]
    assert (tr.efd_pu.max(axis=0) > efd0 + 0.05).all()
    assert tr.efd_pu.max() < 1.0 / 0.1


def test_the_dyr_writer_gives_back_the_records(sim):
    """safeshed export-psse writes the three models' records as GridPACK's file has them."""
    records = [r.split() for r in dyr_text(sim.case, motors_as_static=True).split("/")
               if r.strip()]
    for model in DYR:
        mine = [r for r in records if r[1] == f"'{model}'"]
        assert [int(r[0]) for r in mine] == list(range(30, 40))
        for r in mine:
            assert r[2] == "'1'" and [float(v) for v in r[3:]] == _dyr(model)
