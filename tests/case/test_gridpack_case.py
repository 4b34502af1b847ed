"""The GridPACK case (config/gridpack.yaml over config/config.yaml, the tables of
config/case/gridpack39): its network, its motor records, its power flow, and the stale
solution its source file stores (config/case/gridpack39/README.md)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from safeshed.case.build import make_case, power_balance_error
from safeshed.case.network import build_network
from safeshed.case.powerflow import bus_load_pu, injections, solve_power_flow
from safeshed.case.ybus import build_ybus, check_connected
from safeshed.config import read_config
from safeshed.linalg import polar
from safeshed.settings.simulation import SimulationSettings
from safeshed.sim import acmotor as am
from safeshed.sim import integrator as ig
from safeshed.sim import machines as mc
from safeshed.sim import model as md
from safeshed.sim.simulator import Simulator
from safeshed.yamlfile import read_yaml

from conftest import ROOT


@pytest.fixture(scope="module")
def config():
    return read_config([ROOT / "config" / "config.yaml", ROOT / "config" / "gridpack.yaml"])


@pytest.fixture(scope="module")
def net(config):
    network = build_network(config.case, config.source)
    check_connected(network, str(config.case.tables_dir))
    return network


@pytest.fixture(scope="module")
def pf(config, net):
    return solve_power_flow(net, tolerance_pu=config.case.pf_tolerance_pu,
                            max_iterations=config.case.pf_max_iterations)


def test_the_overlay_selects_the_case_and_gridpack_s_choices(config, project_config):
    assert config.case.tables_dir.name == "gridpack39"
    assert config.case.load_centre == ()
    assert config.case.motor_share == 0.43
    sim: SimulationSettings = config.simulation
    assert (sim.q0_rule, sim.motor_logic, sim.contactor_rule, sim.motor_thermal,
            sim.machine_base_rule, sim.machine_saturation, sim.swing_equation, sim.b_restall,
            sim.fault_x_pu) == ("b", "per_step", "gridpack", "gridpack", "gridpack", "gridpack",
                                "power", False, 1e-9)
    # everything else is the default configuration's
    assert sim.with_(q0_rule="a", motor_logic="convergent", contactor_rule="wecc",
                     motor_thermal="wecc", machine_base_rule="psse", machine_saturation="psse",
                     fault_x_pu=1e-6) == project_config.simulation
    # outputs of their own
    mine, default = config.as_dict(), project_config.as_dict()
    assert config.case.name != project_config.case.name
    for key in ("results_dir", "logs_dir", "figures_dir", "paper_pdf"):
        assert mine[key].startswith("results/gridpack"), key
        assert not default[key].startswith("results/gridpack"), key
    # its paper's data and published trainings are committed, in a folder of their own
    assert mine["paper_data_dir"] == "paper/data/gridpack" != default["paper_data_dir"]
    assert mine["trained_methods"] == ["ars", "sars"] and len(mine["seeds"]) == 10


def test_each_sensitivity_variant_of_the_case_changes_it(config):
    """The overlay's variants all change the checked configuration (none repeats one of
    this case's own GridPACK choices); every other variant is a no-op here, needs records
    these tables lack (gen31_restored), or sizes the default case's record '2'
    (motor_share_0.172: GridPACK's sizing where a bus has three records; here the single
    record is sized so already)."""
    from safeshed.eval.sensitivity import variant_config
    from safeshed.settings.sensitivity import VARIANTS, variant_of

    chosen = config.sensitivity.variants
    assert chosen[0] == "default"
    for name in chosen[1:]:
        assert variant_config(config, variant_of(name)).as_dict() != config.as_dict(), name
    for variant in VARIANTS:
        if variant.name in chosen:
            continue
        if variant.name == "gen31_restored":
            assert not list(config.case.tables_dir.glob("*_commented_out.*"))
            continue
        if variant.name == "motor_share_0.172":
            assert config.case.motor_share == 0.43
            continue
        assert variant_config(config, variant).as_dict() == config.as_dict(), variant.name


def test_the_tables_hold_the_network_of_the_source_file(net):
    assert net.n_bus == 43 and len(net.gen_bus) == 10
    assert net.branch_is_transformer.sum() == 16 and (~net.branch_is_transformer).sum() == 34
    ends = {(int(net.bus[f]), int(net.bus[t])): k
            for k, (f, t) in enumerate(zip(net.branch_from, net.branch_to, strict=True))}
    for parent, centre in ((4, 504), (7, 507), (8, 508), (18, 518)):
        k = ends[(parent, centre)]
        assert net.branch_is_transformer[k]
        assert (net.branch_r_pu[k], net.branch_x_pu[k], net.branch_ratio_pu[k]) == (0, 0.003, 1)
    # where GridPACK's file departs from the default case's data
    k = ends[(20, 34)]
    assert (net.branch_r_pu[k], net.branch_x_pu[k], net.branch_ratio_pu[k]) == (0, 0.018, 1)
    assert net.gen_mbase_mva[list(net.bus[net.gen_bus]).index(39)] == 2000.0
    # one load record per load-centre bus, none left at 4, 7 and 8
    buses = set(net.bus[net.load_bus].tolist())
    assert {504, 507, 508, 518} <= buses and not {4, 7, 8} & buses


def test_the_motor_records_are_gridpack_s_share_of_the_single_records(net):
    """At 504, 507 and 518 the motor takes acload_perc = 0.43 of the record's P (and, for
    Y_comp, of its Q); the static rest keeps 0.57; 508 has no motor."""
    records = {500.0: 504, 233.8: 507, 163.2: 518}
    q_of = {504: 184.0, 507: 114.6, 518: 112.6}
    for p_mw, bus in records.items():
        at = net.bus[net.load_bus] == bus
        motor = at & (net.load_kind == "motor")
        static = at & (net.load_kind == "static")
        assert motor.sum() == 1 and static.sum() == 1
        assert net.load_p_mw[motor][0] == pytest.approx(0.43 * p_mw, rel=1e-15)
        assert net.load_q_mvar[motor][0] == pytest.approx(0.43 * q_of[bus], rel=1e-15)
        assert net.load_p_mw[at].sum() == pytest.approx(p_mw, rel=1e-15)
    at_508 = net.bus[net.load_bus] == 508
    assert list(net.load_kind[at_508]) == ["static"]


def test_power_flow_converges_and_balances(net, pf):
    assert pf.iterations <= 6 and pf.max_mismatch_pu < 1e-10
    assert abs(power_balance_error(net, pf.v)) < 1e-10
    # measured values of this solution (regression, to 1e-5 pu and 1e-3 deg)
    v = dict(zip(net.bus.tolist(), pf.v_pu, strict=True))
    a = dict(zip(net.bus.tolist(), pf.angle_deg, strict=True))
    assert (v[4], a[4]) == (pytest.approx(0.98699, abs=1e-5), pytest.approx(-13.204, abs=1e-3))
    assert (v[504], a[504]) == (pytest.approx(0.98125, abs=1e-5),
                                pytest.approx(-14.091, abs=1e-3))
    assert v[508] == pytest.approx(0.96523, abs=1e-5)
    swing = list(net.bus[net.gen_bus]).index(31)
    assert pf.gen_p_mw[swing] == pytest.approx(683.715, abs=1e-3)
    assert pf.gen_q_mvar[swing] == pytest.approx(290.144, abs=1e-3)


def test_the_solution_stored_in_the_source_file_is_stale(net, pf):
    """The raw file's bus voltages (buses.csv's guesses) do not solve its data: they leave
    mismatches of more than 15 pu, and differ from the solution by up to 0.035 pu (at 508)
    and 3.2 degrees; the load-centre buses differ most."""
    v_stored = polar(net.v_guess_pu, np.radians(net.angle_guess_deg))
    p_gen = np.zeros(net.n_bus)
    np.add.at(p_gen, net.gen_bus, net.gen_p_mw / net.base_mva)
    mismatch = injections(build_ybus(net).toarray(), v_stored) - (p_gen - bus_load_pu(net))
    assert np.abs(mismatch.real[net.bus_type != 3]).max() > 15.0
    dv = np.abs(pf.v_pu - net.v_guess_pu)
    assert dv.max() == pytest.approx(0.03505, abs=1e-5)
    assert int(net.bus[np.argmax(dv)]) == 508
    assert np.abs(pf.angle_deg - net.angle_guess_deg).max() == pytest.approx(3.204, abs=1e-3)


def test_the_constant_admittance_rest_is_gridpack_s_static_load(config, net, pf):
    """GridPACK (dsf_components.cpp) makes the bus's load less the motor's initial P and Q
    (Q from CompPF) one constant admittance; here the static record and the motor record's
    Y_comp add up to the same admittance at the power-flow voltage."""
    par = am.pack_acmotor_params(read_yaml(config.case.tables_dir / "motor.yaml")["params"])
    tan_phi = math.tan(math.acos(par[am.P_COMP_PF]))
    for bus in (504, 507, 518):
        i = net.index_of(bus)
        v0 = float(pf.v_pu[i])
        at = net.bus[net.load_bus] == bus
        motor = int(np.flatnonzero(at & (net.load_kind == "motor"))[0])
        static = int(np.flatnonzero(at & (net.load_kind == "static"))[0])
        cst, _ = am.init_acmotor(par, float(net.load_p_mw[motor]), float(net.load_q_mvar[motor]),
                                 v0, net.base_mva, q0_rule="b")
        y_rest = (complex(net.load_p_mw[static], -net.load_q_mvar[static]) / net.base_mva
                  / v0 ** 2 + complex(cst[am.C_YCOMP_RE], cst[am.C_YCOMP_IM]))
        p_motor = net.load_p_mw[motor]
        s_gridpack = complex(net.load_p_mw[at].sum() - p_motor,
                             net.load_q_mvar[at].sum() - p_motor * tan_phi) / net.base_mva
        assert y_rest == pytest.approx(s_gridpack.conjugate() / v0 ** 2, rel=1e-12)



def test_the_one_line_diagram_reads_the_case(config):
    """Every bus, the load-centre buses among them, has drawing coordinates, and every
    branch of the tables is drawn (the load centre adds none)."""
    from safeshed.figures.oneline import read_diagram

    diagram = read_diagram(config.as_dict(), ROOT)
    assert len(diagram.buses) == 43 and {504, 507, 508, 518} <= set(diagram.buses)
    assert diagram.load_centre_buses == () and len(diagram.branches) == 50


@pytest.fixture(scope="module")
def gridpack_case(config):
    return make_case(config)


@pytest.mark.parametrize("rule", ["gridpack", "psse"])
def test_gridpack_s_machine_base_rule_and_the_equilibrium_under_it(config, gridpack_case,
                                                                   rule):
    """Under GridPACK's rule units 30 and 31, above their MBASE in the power flow, run on
    1.2 |S| and the eight others on their MBASE; under PSS/E's all on their MBASE. The
    initial point is an equilibrium to 1e-10 either way. WSIEG1's valve limit PMAX = 1.01 is
    violated at the start (unit 31 at Pm0 = 1.12 pu of 612 MVA, widened with a warning) only
    without the rule: with it a unit the rule rebases starts below 1/1.2 pu and the others
    below their |S|/MBASE <= 1, so GridPACK's own widening of a violated limit (to GV0 + 0.1,
    wsieg1.cpp) never acts in this case."""
    case = gridpack_case
    net = case.network
    settings = config.simulation.with_(machine_base_rule=rule, motors=False)
    if rule == "psse":
        with pytest.warns(RuntimeWarning, match="WSIEG1 unit 1: GV0 outside"):
            sim = Simulator(case, settings)
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            sim = Simulator(case, settings)
    m = sim.model
    s_mva = np.array([abs(complex(p, q)) for p, q in zip(case.gen_p_mw, case.gen_q_mvar,
                                                           strict=True)])
    above = s_mva > net.gen_mbase_mva
    assert list(net.bus[net.gen_bus[above]]) == [30, 31]
    expected = np.where(above & (rule == "gridpack"), 1.2 * s_mva, net.gen_mbase_mva)
    assert list(m.gr_bus) == list(net.gen_bus)
    assert np.array_equal(m.gr_p[:, mc.GENROU_MBASE_MVA], expected)
    assert sim.v0_error_pu < 1e-10
    ig.derivatives(m)
    assert np.abs(m.dxs[md.OFF_GR]).max() < 1e-10
    assert np.abs(m.dxs[md.OFF_G1]).max() < 1e-10
    pm0 = m.gr_pm0
    assert (pm0.max() > 1.01) == (rule == "psse")
    if rule == "gridpack":
        assert (pm0[above] < 1.0 / 1.2).all()


def test_the_machine_base_rule_of_one_unit():
    assert mc.machine_base_mva(612.0, 742.7, "gridpack") == pytest.approx(1.2 * 742.7)
    assert mc.machine_base_mva(612.0, 742.7, "psse") == 612.0
    assert mc.machine_base_mva(612.0, 612.0, "gridpack") == 612.0  # only above it
    assert mc.machine_base_mva(612.0, 500.0, "gridpack") == 612.0
    with pytest.raises(ValueError, match="'machine_base_rule'.*'PSSE'"):
        mc.machine_base_mva(612.0, 742.7, "PSSE")
