"""EXDC1 (safeshed.sim.exdc1) in the IEEET1 kernels: steady state, the lead-lag's step
response, IEEET1 as its TB = 0 case bit for bit, and the checks.

Data: GridPACK's 39-bus EXDC1 record (``python/src/example/IEEE39bus_exdc1_gridpack.dyr``).
Every compiled kernel is exercised compiled and through its .py_func.
"""

from __future__ import annotations

import numpy as np
import pytest

from safeshed.sim import exciters as exc
from safeshed.sim import exdc1 as xd

GRIDPACK = dict(zip(xd.EXDC1_PARAMS, (0.0, 40.0, 0.1, 0.0, 0.0, 1.0, -1.0, 0.1, 0.5, 0.05, 0.7,
                                      0.0, 2.8, 0.08, 3.7, 0.33), strict=True))
EFD0 = np.array([1.9])
VT0 = np.array([1.03])


@pytest.fixture(params=["compiled", "py_func"])
def impl(request):
    return (lambda f: f) if request.param == "compiled" else (lambda f: f.py_func)


def record(**overrides) -> dict:
    return {"model": "EXDC1", **GRIDPACK, **overrides}


def derivatives(p, x, vt, vref, impl):
    dx = np.empty_like(x)
    impl(exc.ieeet1_derivatives)(x, p, vt, vref, dx)
    return dx


@pytest.mark.parametrize("overrides", [{}, {"tb_s": 1.0, "tc_s": 0.3, "tr_s": 0.02}])
def test_steady_state(overrides, impl):
    p = xd.pack_exdc1([record(**overrides)])
    x0, vref, flags = impl(exc.ieeet1_init)(p, EFD0, VT0)
    assert flags[0] == 0
    assert x0[0, exc.IEEET1_EFD_PU] == EFD0[0]
    assert np.max(np.abs(derivatives(p, x0, VT0, vref, impl))) < 1e-12
    # VR0 = (KE + SE(Efd0)) Efd0, the lead-lag's input and output VR0/KA
    vr0 = x0[0, exc.IEEET1_VR_PU]
    assert x0[0, exc.IEEET1_XLL_PU] == pytest.approx(vr0 / 40.0, rel=1e-15)
    assert vref[0] == pytest.approx(VT0[0] + vr0 / 40.0, rel=1e-15)


def test_the_lead_lag_passes_tc_over_tb_of_a_step_at_once(impl):
    """A step -dv in |Vt|: the regulator's input steps by KA (TC/TB) dv, and the lead-lag
    state starts towards the error at the rate dv/TB."""
    tb, tc, ta, ka, dv = 1.0, 0.3, 0.1, 40.0, 0.01
    p = xd.pack_exdc1([record(tb_s=tb, tc_s=tc, vrmax_pu=5.0, vrmin_pu=-5.0)])
    x0, vref, _ = impl(exc.ieeet1_init)(p, EFD0, VT0)
    dx = derivatives(p, x0, VT0 - dv, vref, impl)
    assert dx[0, exc.IEEET1_VR_PU] == pytest.approx(ka * (tc / tb) * dv / ta, rel=1e-9)
    assert dx[0, exc.IEEET1_XLL_PU] == pytest.approx(dv / tb, rel=1e-9)


def test_without_lead_lag_exdc1_is_ieeet1_bit_for_bit(impl):
    ieeet1 = {k: v for k, v in record().items() if k not in ("tb_s", "tc_s")}
    p_x = xd.pack_exdc1([record()])
    p_t = exc.pack_ieeet1([dict(ieeet1, model="IEEET1")])
    np.testing.assert_array_equal(p_x, p_t)
    x0, vref, _ = impl(exc.ieeet1_init)(p_x, EFD0, VT0)
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = x0 * (1.0 + 0.2 * rng.standard_normal(x0.shape))
        vt = VT0 * (0.6 + 0.5 * rng.random())
        d_x, d_t = derivatives(p_x, x, vt, vref, impl), derivatives(p_t, x, vt, vref, impl)
        assert d_x.tobytes() == d_t.tobytes()


def test_vr_is_held_at_its_limits(impl):
    p = xd.pack_exdc1([record()])
    x0, vref, _ = impl(exc.ieeet1_init)(p, EFD0, VT0)
    x = x0.copy()
    x[0, exc.IEEET1_VR_PU] = 1.0  # at VRMAX
    assert derivatives(p, x, VT0 - 0.2, vref, impl)[0, exc.IEEET1_VR_PU] == 0.0
    x[0, exc.IEEET1_VR_PU] = 3.0
    impl(exc.ieeet1_clip_states)(x, p)
    assert x[0, exc.IEEET1_VR_PU] == 1.0


def test_pack_names_exdc1_and_its_keys():
    with pytest.raises(ValueError, match="EXDC1 unit 0: key 'switch'"):
        xd.pack_exdc1([record(switch=1.0)])
    with pytest.raises(ValueError, match="EXDC1 unit 0: key 'tb_s'"):
        xd.pack_exdc1([record(tb_s=-0.1)])
    with pytest.raises(ValueError, match="EXDC1 unit 0: missing key 'tc_s'"):
        xd.pack_exdc1([{k: v for k, v in record().items() if k != "tc_s"}])
    with pytest.warns(RuntimeWarning, match="EXDC1 unit 0: tb_s"):
        p = xd.pack_exdc1([record(tb_s=0.004, tc_s=0.1)], min_lag_s=0.01)
    assert p[0, exc.IEEET1_TB_S] == 0.0
