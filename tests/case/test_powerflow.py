"""The power flow: against pandapower on MATPOWER case39, and the FIDVR case's check values."""

from __future__ import annotations

import numpy as np
import pytest

from safeshed.case.build import make_case, power_balance_error
from safeshed.case.network import build_network
from safeshed.case.powerflow import solve_power_flow

from conftest import checked


def _write_case39_tables(directory):
    """MATPOWER case39 as pandapower solves it, written as safeshed case tables.

    The tables come from pandapower's own internal branch model (``net._ppc``), so both
    solvers see the same network; the comparison is of the power-flow solutions.
    """
    pp = pytest.importorskip("pandapower")
    pn = pytest.importorskip("pandapower.networks")
    net = pn.case39()
    pp.runpp(net, init="flat", tolerance_mva=1e-11, calculate_voltage_angles=True,
             enforce_q_lims=False)
    ppc = net._ppc
    lookup = net._pd2ppc_lookups["bus"]
    number = {int(lookup[b]): int(b) + 1 for b in net.bus.index}
    bus = ppc["bus"].real.tolist()
    branch = ppc["branch"].real.tolist()
    gen = ppc["gen"].real.tolist()
    assert all(row[4] == row[5] == 0.0 for row in bus), "no bus shunts: the tables carry none"
    assert all(row[9] == 0.0 for row in branch), "case39 has no phase shifters"
    directory.mkdir()
    (directory / "system.yaml").write_text(f"name: case39\nbase_mva: {ppc['baseMVA']}\n"
                                           "frequency_hz: 60.0\n")
    with open(directory / "buses.csv", "w") as f:
        f.write("bus,base_kv,type,v_guess_pu,angle_guess_deg\n")
        for row in bus:
            f.write(f"{number[int(row[0])]},{row[9]!r},{int(row[1])},1.0,0.0\n")
    with open(directory / "lines.csv", "w") as f, open(directory / "transformers.csv", "w") as g:
        f.write("from_bus,to_bus,circuit,r_pu,x_pu,b_pu\n")
        g.write("from_bus,to_bus,circuit,r_pu,x_pu,ratio_pu\n")
        for k, row in enumerate(branch):
            fb, tb = number[int(row[0])], number[int(row[1])]
            r, x, b, tap = (row[i] for i in (2, 3, 4, 8))
            if tap in (0.0, 1.0):
                f.write(f"{fb},{tb},{k},{r!r},{x!r},{b!r}\n")
            else:
                assert b == 0.0
                g.write(f"{fb},{tb},{k},{r!r},{x!r},{tap!r}\n")
    with open(directory / "generators.csv", "w") as f:
        f.write("bus,gen_id,p_mw,v_set_pu,mbase_mva,r_source_pu,x_source_pu\n")
        for row in gen:
            f.write(f"{number[int(row[0])]},1,{row[1]!r},{row[5]!r},100.0,0.0,0.2\n")
    with open(directory / "loads.csv", "w") as f:
        f.write("bus,load_id,p_mw,q_mvar\n")
        for row in bus:
            if row[2] or row[3]:
                f.write(f"{number[int(row[0])]},1,{row[2]!r},{row[3]!r}\n")
    return net


def _plain_spec(config, tables):
    config = config.as_dict()
    # a plain power flow: no motors; one controlled and one observed bus, as the schema
    # requires, which the power flow does not read
    config["case"].update(tables_dir=str(tables), motor_buses=[], controlled_buses=[4],
                          observed_buses=[4])
    config["case"]["load_centre"]["buses"] = []
    return checked({"case": config["case"]}).case


def test_case39_matches_pandapower(project_config, tmp_path):
    tables = tmp_path / "case39"
    pp_net = _write_case39_tables(tables)
    spec = _plain_spec(project_config, tables)
    net = build_network(spec)
    result = solve_power_flow(net, tolerance_pu=1e-11, max_iterations=30)
    expected = pp_net.res_bus.sort_index()
    order = [net.index_of(int(b) + 1) for b in expected.index]
    np.testing.assert_allclose(result.v_pu[order], expected.vm_pu.to_numpy(), rtol=0, atol=1e-6)
    np.testing.assert_allclose(result.angle_deg[order], expected.va_degree.to_numpy(), rtol=0,
                               atol=1e-4)


def test_fidvr_case_reproduces_reference_check_values(project_config):
    """Check values of the case reference: |V| in pu and angles in degrees to 1e-4.

    The reference states the swing output to one decimal ("about 686.2 MW, 290.4 MVAr"),
    so those are checked to half of that last digit.
    """
    case = make_case(project_config)
    net = case.network
    v = {int(b): case.v0[i] for i, b in enumerate(net.bus)}
    assert abs(v[4]) == pytest.approx(0.98713, abs=1e-4)
    assert np.degrees(np.angle(v[4])) == pytest.approx(-13.254, abs=1e-4)
    assert abs(v[504]) == pytest.approx(0.98138, abs=1e-4)
    assert np.degrees(np.angle(v[504])) == pytest.approx(-14.141, abs=1e-4)
    assert abs(v[8]) == pytest.approx(0.97315, abs=1e-4)
    swing = list(net.bus[net.gen_bus]).index(31)
    assert case.gen_p_mw[swing] == pytest.approx(686.2, abs=0.05)
    assert case.gen_q_mvar[swing] == pytest.approx(290.4, abs=0.05)


def test_power_balance_closes(project_config):
    case = make_case(project_config)
    assert abs(power_balance_error(case.network, case.v0)) < 1e-8
    # and the injections are the specified ones: generation minus load at every bus
    assert case.meta["power_flow"]["max_mismatch_pu"] < 1e-8


def test_fidvr_modification_is_configuration(project_config):
    """The 4AC variant and another motor share change only what they should."""
    config = project_config.as_dict()
    config["case"]["motor_buses"] = [504, 507, 508, 518]
    config["case"]["motor_share"] = 0.25
    case = make_case(checked(config))
    net = case.network
    motors = net.load_kind == "motor"
    assert sorted(net.bus[net.load_bus[motors]]) == [504, 507, 508, 518]
    at_508 = net.bus[net.load_bus] == 508
    assert net.load_p_mw[at_508 & motors].sum() == pytest.approx(0.25 * 522.0)
    assert net.load_p_mw[at_508].sum() == pytest.approx(522.0)
    # constant-power loads: the split does not change the power flow
    base = make_case(project_config)
    np.testing.assert_allclose(case.v0, base.v0, atol=1e-12)
