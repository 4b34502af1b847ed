"""WSIEG1 (safeshed.sim.wsieg1) in the IEEEG1 kernels: IEEEG1 as its reduced case bit for
bit, the steady state through a gate-valve table, the intentional deadband, and the checks.

Every compiled kernel is exercised compiled and through its .py_func.
"""

from __future__ import annotations

import numpy as np
import pytest

from safeshed.case.dynamics import GOVERNOR_PARAMS
from safeshed.sim import governors as gov
from safeshed.sim import wsieg1 as wg
from safeshed.sim.blocks import piecewise_linear

IEEEG1 = {"jbus": 0, "m": 0, "k": 20.0, "t1_s": 0.4, "t2_s": 0.1, "t3_s": 0.1, "uo": 0.1,
          "uc": -0.5, "pmax_pu": 1.0, "pmin_pu": 0.2, "t4_s": 0.3, "k1": 0.3, "k2": 0.0,
          "t5_s": 7.0, "k3": 0.3, "k4": 0.0, "t6_s": 0.6, "k5": 0.4, "k6": 0.0, "t7_s": 0.0,
          "k7": 0.0, "k8": 0.0}
NO_TABLE = {f"{axis}{k}_pu": 0.0 for k in range(1, 6) for axis in ("gv", "pgv")}
# The identity with every segment's ends within a factor 2: the table returns its input itself.
IDENTITY = {f"{axis}{k}_pu": x for k, x in enumerate((0.0, 0.25, 0.5, 1.0, 2.0), start=1)
            for axis in ("gv", "pgv")}
CURVED = {**{f"gv{k}_pu": x for k, x in enumerate((0.0, 0.3, 0.6, 0.8, 1.2), start=1)},
          **{f"pgv{k}_pu": y for k, y in enumerate((0.0, 0.45, 0.75, 0.9, 1.1), start=1)}}
# PSS/E and GridPACK data that fill only the first points: GV4 = PGV4 = GV5 = PGV5 = 0 unused.
SHORT_POINTS = ((0.1, 0.15), (0.5, 0.6), (1.0, 1.05))
SHORT = {**NO_TABLE, **{f"{axis}{k}_pu": point[j] for k, point in enumerate(SHORT_POINTS, 1)
                        for j, axis in enumerate(("gv", "pgv"))}}
PM0 = np.array([0.7])


@pytest.fixture(params=["compiled", "py_func"])
def impl(request):
    return (lambda f: f) if request.param == "compiled" else (lambda f: f.py_func)


def record(table=NO_TABLE, **overrides) -> dict:
    return {"model": "WSIEG1", **IEEEG1, "db1": 0.0, "err": 0.0, "db2": 0.0, **table,
            "iblock": 0, **overrides}


def run(p, dw_pu, impl, n_steps=3000, dt_s=0.005):
    """Modified Euler with clipping from the steady state at PM0, the speed held at dw_pu;
    returns the states and Pm at every step."""
    x, pref, _ = impl(gov.ieeeg1_init)(p, PM0)
    dw = np.array([dw_pu])
    derivatives, pm_of, clip = (impl(gov.ieeeg1_derivatives), impl(gov.ieeeg1_pm),
                                impl(gov.ieeeg1_clip_states))
    dx1, dx2, pm = np.empty_like(x), np.empty_like(x), np.empty(1)
    xs, pms = [], []
    for _ in range(n_steps):
        derivatives(x, p, dw, pref, dx1)
        x_pred = x + dt_s * dx1
        clip(x_pred, p)
        derivatives(x_pred, p, dw, pref, dx2)
        x = x + 0.5 * dt_s * (dx1 + dx2)
        clip(x, p)
        pm_of(x, p, dw, pref, pm)
        xs.append(x.copy())
        pms.append(pm[0])
    return np.array(xs), np.array(pms)


@pytest.mark.parametrize("table", [NO_TABLE, IDENTITY], ids=["no table", "identity table"])
def test_reduced_wsieg1_is_ieeeg1_bit_for_bit(table, impl):
    p_w = wg.pack_wsieg1([record(table)])
    p_g = gov.pack_ieeeg1([dict(IEEEG1, model="IEEEG1")])
    assert p_w[0, gov.IEEEG1_GV_TABLE] == (0.0 if table is NO_TABLE else 5.0)
    for dw_pu in (0.004, -0.03):  # the second reaches the valve's rate and position limits
        x_w, pm_w = run(p_w, dw_pu, impl)
        x_g, pm_g = run(p_g, dw_pu, impl)
        assert x_w.tobytes() == x_g.tobytes()
        assert pm_w.tobytes() == pm_g.tobytes()
    assert x_g[:, 0, gov.IEEEG1_GV_PU].max() == 1.0  # PMAX reached: the limits were exercised


def test_steady_state_through_the_gate_valve_table(impl):
    p = wg.pack_wsieg1([record(CURVED)])
    x0, pref, flags = impl(gov.ieeeg1_init)(p, PM0)
    assert flags[0] == 0
    # flow 0.7 lies on the segment (0.6, 0.75)-(0.3, 0.45): GV0 = 0.3 + (0.7 - 0.45) * 0.3/0.3
    assert x0[0, gov.IEEEG1_GV_PU] == pytest.approx(0.55, rel=1e-14)
    assert pref[0] == x0[0, gov.IEEEG1_GV_PU]
    assert x0[0, gov.IEEEG1_X4_PU] == pytest.approx(0.7, rel=1e-15)
    dx, pm = np.empty_like(x0), np.empty(1)
    impl(gov.ieeeg1_derivatives)(x0, p, np.zeros(1), pref, dx)
    impl(gov.ieeeg1_pm)(x0, p, np.zeros(1), pref, pm)
    assert np.max(np.abs(dx)) < 1e-12
    assert pm[0] == pytest.approx(PM0[0], abs=1e-12)
    # a speed rise of 0.002 closes the valve by K * 0.002 = 0.04: the flow follows the table
    _, pms = run(p, 0.002, impl, n_steps=12000, dt_s=0.01)
    assert pms[-1] == pytest.approx(0.45 + (0.51 - 0.3) * 1.0, abs=1e-6)


def test_trailing_pairs_of_zeros_are_unused_points(impl):
    """A table of three points and two pairs of zeros is the table of its three points, the
    ends extended linearly: the same F bit for bit, and the steady state inverts it."""
    p = wg.pack_wsieg1([record(SHORT)])
    assert p[0, gov.IEEEG1_GV_TABLE] == 3.0
    points = np.array([x for point in SHORT_POINTS for x in point])  # x0 y0 x1 y1 x2 y2
    three = np.concatenate([points[0::2], points[1::2]])  # x0 x1 x2 y0 y1 y2
    flow = impl(gov._ieeeg1_flow)
    for u in (-0.2, 0.0, 0.1, 0.3, 0.5, 0.77, 1.0, 1.4):
        expected = piecewise_linear.py_func(u, three, 0, 3, 3)
        assert flow(p, 0, u) == expected
        if 0.1 <= u <= 1.0:
            assert expected == pytest.approx(np.interp(u, three[:3], three[3:]), rel=1e-14)
    # beyond the last used point the last segment goes on, not a segment to the zeros
    assert flow(p, 0, 1.4) == pytest.approx(1.05 + 0.4 * 0.45 / 0.5, rel=1e-14)
    x0, pref, flags = impl(gov.ieeeg1_init)(p, PM0)
    assert flags[0] == 0
    assert flow(p, 0, x0[0, gov.IEEEG1_GV_PU]) == pytest.approx(0.7, rel=1e-14)
    dx = np.empty_like(x0)
    impl(gov.ieeeg1_derivatives)(x0, p, np.zeros(1), pref, dx)
    assert np.max(np.abs(dx)) < 1e-12


@pytest.mark.parametrize(("table", "message"), [
    ({**SHORT, "gv2_pu": 0.0, "pgv2_pu": 0.0}, "key 'gv2_pu' = 0.0: must be set with pgv2_pu: "
     "a pair of zeros within the table"),
    ({**SHORT, "gv2_pu": 0.0, "pgv2_pu": 0.0, "gv3_pu": 0.0, "pgv3_pu": 0.0},
     "key 'gv2_pu' = 0.0: must be set with pgv2_pu: a table needs two points"),
    ({**SHORT, "pgv4_pu": 1.2}, "key 'gv4_pu' = 0.0: must be > gv3_pu = 1.0"),
])
def test_zeros_within_the_table_are_refused(table, message):
    with pytest.raises(ValueError, match=f"WSIEG1 unit 0: {message}"):
        wg.pack_wsieg1([record(table)])


def test_the_intentional_deadband(impl):
    p = wg.pack_wsieg1([record(db1=0.001)])
    _, inside = run(p, 0.0008, impl)
    assert np.max(np.abs(inside - PM0[0])) < 1e-12
    _, outside = run(p, -0.003, impl, n_steps=12000, dt_s=0.01)
    assert outside[-1] == pytest.approx(PM0[0] + 20.0 * 0.002, abs=1e-6)


@pytest.mark.parametrize(("key", "value", "message"), [
    ("err", 0.001, "key 'err'"), ("db2", 0.01, "key 'db2'"), ("iblock", 1, "key 'iblock'"),
    ("db1", -0.001, "key 'db1'"), ("gv3_pu", 0.3, "key 'gv3_pu'"),
    ("pgv5_pu", 0.9, "key 'pgv5_pu'"),
])
def test_pack_refuses_what_is_not_modelled(key, value, message):
    with pytest.raises(ValueError, match=f"WSIEG1 unit 0: {message}"):
        wg.pack_wsieg1([record(CURVED, **{key: value})])


def test_the_case_tables_and_the_model_name_the_same_parameters():
    assert GOVERNOR_PARAMS["WSIEG1"] == wg.WSIEG1_PARAMS
    assert len(wg.WSIEG1_PARAMS) == 36  # 2 + 33 + 1 as in the DYR record
