"""ANDES (an independent simulator, optional) solves our exported case to our power flow."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("andes")

from safeshed.case.build import make_case  # noqa: E402
from safeshed.export.andes_run import andes_power_flow  # noqa: E402
from safeshed.export.psse import write_dyr, write_raw  # noqa: E402


@pytest.fixture(scope="module")
def exported(project_config, tmp_path_factory):
    case = make_case(project_config)
    folder = tmp_path_factory.mktemp("andes")
    write_raw(case, folder / "case.raw", motors_as_static=True)
    write_dyr(case, folder / "case.dyr", motors_as_static=True)
    write_dyr(case, folder / "case_motors.dyr", motors_as_static=False)
    return case, folder


def test_andes_power_flow_matches_ours(exported):
    case, folder = exported
    pf = andes_power_flow(folder / "case.raw", folder / "case.dyr")
    net = case.network
    order = [net.index_of(int(b)) for b in pf["bus"]]
    assert sorted(pf["bus"]) == sorted(int(b) for b in net.bus)
    # ANDES adds 1e-8 pu to every branch's R and X (Line: y = 1/((r+1e-8) + j(x+1e-8))),
    # which on the 0.003 pu load-centre transformers moves its solution by ~3e-7 pu and
    # ~3e-5 deg: inside these tolerances, not at solver precision.
    np.testing.assert_allclose(pf["v_pu"], np.abs(case.v0[order]), rtol=0, atol=1e-6)
    np.testing.assert_allclose(pf["angle_deg"], np.degrees(np.angle(case.v0[order])),
                               rtol=0, atol=1e-4)
    assert pf["max_dv_pu"] < 1e-6 and pf["max_dangle_deg"] < 1e-4  # against the RAW's VM/VA


@pytest.mark.parametrize("dyr", ["case.dyr", "case_motors.dyr"])
def test_andes_reads_every_dynamic_model(exported, dyr):
    """Every DYR record lands in the ANDES model of the same name; ANDES has no ACMTBLU1
    and drops the USRLOD records (with a warning), so the motor records stay PQ loads."""
    import andes

    _, folder = exported
    ss = andes.load(str(folder / "case.raw"), addfile=str(folder / dyr), setup=True,
                    no_output=True, default_config=True)
    assert ("USRLOD" in ss.dyr_dict) == (dyr == "case_motors.dyr")
    counts = {name: getattr(ss, name).n for name in
              ("GENROU", "GENCLS", "IEEET1", "TGOV1", "IEEEG1", "GAST", "IEESGO", "PQ",
               "PV", "Slack", "Line", "Bus")}
    assert counts == {"GENROU": 9, "GENCLS": 1, "IEEET1": 8, "TGOV1": 2, "IEEEG1": 3,
                      "GAST": 1, "IEESGO": 2, "PQ": 23, "PV": 9, "Slack": 1, "Line": 50,
                      "Bus": 43}


def test_run_andes_short_fault_on_a_fixed_grid(exported):
    """A short run: flat before the fault, deep dip at the faulted bus, a strict time grid."""
    from safeshed.export.andes_run import run_andes

    case, folder = exported
    step = 1 / 120
    out = run_andes(folder / "case.raw", folder / "case.dyr", fault_bus=4, fault_start_s=0.25,
                    fault_duration_s=0.1, fault_x_pu=1e-4, horizon_s=0.75, step_s=step)
    t, v = out["t"], out["v"]
    assert out["completed"]
    assert v.shape == (len(t), len(out["bus"])) == (len(t), case.network.n_bus)
    assert out["delta_rad"].shape == (len(t), 10) and list(out["gen_bus"]) == list(range(30, 40))
    # Every multiple of the step, plus ANDES's sub-steps 1e-4 s around the two events.
    np.testing.assert_allclose(t[out["on_grid"]], np.arange(91) * step, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.sort(t[~out["on_grid"]]), [0.2499, 0.2501, 0.3499, 0.3501],
                               atol=1e-12)
    before = t < 0.25 - 1e-9
    np.testing.assert_allclose(v[before], np.broadcast_to(v[0], v[before].shape), atol=1e-6)
    v4 = out["v_by_bus"][4]
    assert v4[(t > 0.25) & (t < 0.35)].max() < 0.05 < v4[t > 0.4].min()
