"""GENSAL (safeshed.sim.gensal) in the GENROU kernels: its PSS/E equations written out here
independently, its steady state, its short-circuit time constants, and its checks.

Data: GridPACK's 39-bus GENSAL record (``python/src/example/IEEE39bus_exdc1_gridpack.dyr``).
Every compiled kernel is exercised compiled and through its .py_func.
"""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from safeshed.sim import gensal as gs
from safeshed.sim import machines as mach
from safeshed.sim.blocks import fit_scaled_quadratic

BASE_MVA = 100.0
OMEGA_B = 2.0 * math.pi * 60.0
V0 = 1.02 * cmath.exp(0.2j)
S0_SYS = complex(6.5, 2.1)  # 650 MW, 210 MVAr on 100 MVA
MBASE = 1000.0

GRIDPACK = dict(zip(gs.GENSAL_PARAMS, (7.0, 0.03, 0.035, 3.0, 1.0, 1.2, 0.8, 0.22, 0.2, 0.16,
                                       0.05, 0.3), strict=True))


@pytest.fixture(params=["compiled", "py_func"])
def impl(request):
    return (lambda f: f) if request.param == "compiled" else (lambda f: f.py_func)


def record(**overrides) -> dict:
    return {"model": "GENSAL", "mbase_mva": MBASE, "r_source_pu": 0.003, "x_source_pu": 0.2,
            **GRIDPACK, **overrides}


def steady(p, impl):
    return impl(mach.genrou_init)(p, np.array([V0]), np.array([S0_SYS]), BASE_MVA)


def derivatives(p, x, v, efd, pm, impl):
    rot = np.empty(len(x), dtype=np.complex128)
    impl(mach.genrou_rotations)(x, rot)
    dx = np.empty_like(x)
    impl(mach.genrou_derivatives)(x, p, rot, v, efd, pm, OMEGA_B, BASE_MVA, dx)
    return dx


def gridpack_sat(x, s10, s12):
    """GridPACK's GensalGenerator::Sat (gensal.cpp at bea5ce1a), as written there."""
    a_ = s12 / s10 - 1.0
    b_ = -2 * s12 / s10 + 2.4
    c_ = s12 / s10 - 1.44
    a = (-b_ - math.sqrt(b_ * b_ - 4 * a_ * c_)) / (2 * a_)
    b = s10 / ((1.0 - a) * (1.0 - a))
    return b * max(x - a, 0.0) ** 2


def gensal_by_hand(state, v, efd, pm, c, saturation="psse"):
    """PSS/E GENSAL (the docstring of safeshed.sim.gensal), in its own states
    (delta, dw, E'q, psi_kd, psi''_q): their derivatives at terminal voltage v (machine
    base, network frame); ``saturation`` "gridpack": GridPACK's E'q Sat(E'q) in XadIfd."""
    delta, dw, eqp, psikd, psiqpp = state
    xd, xq, xdp, xpp, xl, ra = c["xd_pu"], c["xq_pu"], c["xdp_pu"], c["xdpp_pu"], c["xl_pu"], 0.003
    psidpp = eqp * (xpp - xl) / (xdp - xl) + psikd * (xdp - xpp) / (xdp - xl)
    # stator: (psi''_d + j psi''_q) e^{j delta} - V = (Ra + jX'') I;
    # I_d + j I_q = j I e^{-j delta}
    i_net = (complex(psidpp, psiqpp) * cmath.exp(1j * delta) - v) / complex(ra, xpp)
    i_dq = 1j * i_net * cmath.exp(-1j * delta)
    i_d, i_q = i_dq.real, i_dq.imag
    a, b = fit_scaled_quadratic(1.0, c["s10"], 1.2, c["s12"])
    sat_term = b * (eqp - a) ** 2 if eqp > a else 0.0  # E'q S(E'q)
    if saturation == "gridpack":
        sat_term = eqp * gridpack_sat(eqp, c["s10"], c["s12"])
    gamma_d = (xdp - xpp) / (xdp - xl) ** 2
    xadifd = eqp + sat_term + (xd - xdp) * (i_d + gamma_d * (eqp - psikd - (xdp - xl) * i_d))
    te = psidpp * i_q - psiqpp * i_d
    return np.array([
        OMEGA_B * dw,
        ((pm - c["d_pu"] * dw) / (1.0 + dw) - te) / (2.0 * c["h_s"]),
        (efd - xadifd) / c["td0p_s"],
        (eqp - psikd - (xdp - xl) * i_d) / c["td0pp_s"],
        (-psiqpp - (xq - xpp) * i_q) / c["tq0pp_s"],
    ])


def as_gensal_states(x_row):
    """GENSAL's states from a GENROU-table state row: psi''_q is -E'd (X'q = X''d)."""
    return np.array([x_row[mach.GENROU_DELTA_RAD], x_row[mach.GENROU_DW_PU],
                     x_row[mach.GENROU_EQP_PU], x_row[mach.GENROU_PSIKD_PU],
                     -x_row[mach.GENROU_EDP_PU]])


def test_steady_state_from_the_power_flow(impl):
    p = gs.pack_gensal([record()])
    x0, efd0, pm0 = steady(p, impl)
    dx = derivatives(p, x0, np.array([V0]), efd0, pm0, impl)
    assert np.max(np.abs(dx)) < 1e-12
    # the output of the power flow: S = V I* at the terminal, on the system base
    i_term = np.empty(1, dtype=np.complex128)
    rot = np.empty(1, dtype=np.complex128)
    impl(mach.genrou_rotations)(x0, rot)
    impl(mach.genrou_electrical)(x0, p, rot, np.array([V0]), BASE_MVA, i_term, np.empty(1),
                                 np.empty(1))
    assert abs(V0 * i_term[0].conjugate() - S0_SYS) < 1e-12
    # the q axis of a salient-pole machine: delta = arg(V + (Ra + jXq) I)
    i_t = (S0_SYS * BASE_MVA / MBASE / V0).conjugate()
    assert x0[0, mach.GENROU_DELTA_RAD] == pytest.approx(
        cmath.phase(V0 + complex(0.003, 0.8) * i_t), abs=1e-13)
    # Efd0 = E'q0 (1 + S(E'q0)) + (Xd - X'd) Id0, GENSAL's d-axis saturation
    a, b = fit_scaled_quadratic(1.0, 0.05, 1.2, 0.3)
    eqp0 = x0[0, mach.GENROU_EQP_PU]
    i_d0 = (1j * i_t * cmath.exp(-1j * x0[0, mach.GENROU_DELTA_RAD])).real
    assert efd0[0] == pytest.approx(eqp0 + b * (eqp0 - a) ** 2 + (1.2 - 0.22) * i_d0, rel=1e-13)


def test_derivatives_are_the_pss_e_equations(impl):
    """Away from equilibrium, every derivative against the equations written out by hand."""
    p = gs.pack_gensal([record()])
    x0, efd0, pm0 = steady(p, impl)
    rng = np.random.default_rng(7)
    for _ in range(5):
        x = x0 * (1.0 + 0.1 * rng.standard_normal(x0.shape))
        x[0, mach.GENROU_DW_PU] = 0.01 * rng.standard_normal()
        v = V0 * (0.7 + 0.3 * rng.random()) * cmath.exp(0.2j * rng.standard_normal())
        efd, pm = efd0 + 0.4 * rng.standard_normal(1), pm0 + 0.2 * rng.standard_normal(1)
        dx = derivatives(p, x, np.array([v]), efd, pm, impl)
        expected = gensal_by_hand(as_gensal_states(x[0]), v, efd[0], pm[0], GRIDPACK)
        np.testing.assert_allclose(as_gensal_states(dx[0]), expected, rtol=1e-12, atol=1e-12)


def test_saturation_acts_on_the_d_axis_only(impl):
    """GENSAL's E'd (= -psi''_q) equation has no saturation term; GENROU's with the same
    reactances has one."""
    p = gs.pack_gensal([record()])
    assert p[0, mach.GENROU_G_QD] == 0.0 and p[0, mach.GENROU_SAT_ON_EQP] == 1.0
    x0, efd0, pm0 = steady(p, impl)
    off = gs.pack_gensal([record(s10=0.0, s12=0.0)])
    dx_sat = derivatives(p, x0, np.array([V0]), efd0, pm0, impl)
    dx_off = derivatives(off, x0, np.array([V0]), efd0, pm0, impl)
    assert dx_sat[0, mach.GENROU_EDP_PU] == dx_off[0, mach.GENROU_EDP_PU]
    assert dx_sat[0, mach.GENROU_EQP_PU] != dx_off[0, mach.GENROU_EQP_PU]


def test_short_circuit_time_constants_at_a_stiff_terminal(impl):
    """With the terminal voltage and the rotor held, the flux states are linear (no
    saturation): the q axis decays with T''q = T''qo X''/Xq, and the d-axis pair's
    eigenvalues multiply to 1/(T'd T''d) = Xd/(X''d T'do T''do)."""
    p = gs.pack_gensal([record(s10=0.0, s12=0.0, r_source_pu=0.0)])
    x0, efd0, pm0 = steady(p, impl)
    cols = (mach.GENROU_EQP_PU, mach.GENROU_PSIKD_PU, mach.GENROU_EDP_PU)
    jac = np.empty((3, 3))
    eps = 1e-6
    for k, col in enumerate(cols):
        up, down = x0.copy(), x0.copy()
        up[0, col] += eps
        down[0, col] -= eps
        d_up = derivatives(p, up, np.array([V0]), efd0, pm0, impl)[0]
        d_down = derivatives(p, down, np.array([V0]), efd0, pm0, impl)[0]
        jac[:, k] = [(d_up[c] - d_down[c]) / (2 * eps) for c in cols]
    c = GRIDPACK
    assert jac[2, 2] == pytest.approx(-c["xq_pu"] / (c["xdpp_pu"] * c["tq0pp_s"]), rel=1e-8)
    assert jac[2, :2] == pytest.approx([0.0, 0.0], abs=1e-8)
    assert jac[:2, 2] == pytest.approx([0.0, 0.0], abs=1e-8)
    assert np.linalg.det(jac[:2, :2]) == pytest.approx(
        c["xd_pu"] / (c["xdpp_pu"] * c["td0p_s"] * c["td0pp_s"]), rel=1e-7)


def test_pack_names_gensal_and_its_keys():
    with pytest.raises(ValueError, match="GENSAL unit 0: key 'tq0pp_s'"):
        gs.pack_gensal([record(tq0pp_s=0.0)])
    with pytest.raises(ValueError, match="GENSAL unit 0: key 'xdpp_pu'"):
        gs.pack_gensal([record(xdpp_pu=0.25)])  # above X'd
    with pytest.raises(ValueError, match="GENSAL unit 0: missing key 'xl_pu'"):
        gs.pack_gensal([{k: v for k, v in record().items() if k != "xl_pu"}])
    with pytest.raises(ValueError, match="key 'model'"):
        gs.pack_gensal([record(model="GENROU")])
    with pytest.warns(RuntimeWarning, match="GENSAL unit 0: x_source_pu"):
        gs.pack_gensal([record(x_source_pu=0.3)])


@pytest.mark.parametrize("saturation", ["psse", "gridpack"])
def test_gridpack_s_saturation_form(impl, saturation):
    """simulation.machine_saturation: the steady state holds and every derivative away from
    it is the by-hand GENSAL with GridPACK's Sat written as gensal.cpp has it; the two forms
    meet at E'q = 1.0 and 1.2 and differ between."""
    p = gs.pack_gensal([record()], saturation=saturation)
    x0, efd0, pm0 = steady(p, impl)
    assert np.max(np.abs(derivatives(p, x0, np.array([V0]), efd0, pm0, impl))) < 1e-12
    rng = np.random.default_rng(11)
    for _ in range(5):
        x = x0 * (1.0 + 0.1 * rng.standard_normal(x0.shape))
        v = V0 * (0.7 + 0.3 * rng.random()) * cmath.exp(0.2j * rng.standard_normal())
        efd, pm = efd0 + 0.4 * rng.standard_normal(1), pm0 + 0.2 * rng.standard_normal(1)
        dx = derivatives(p, x, np.array([v]), efd, pm, impl)
        expected = gensal_by_hand(as_gensal_states(x[0]), v, efd[0], pm[0], GRIDPACK,
                                  saturation)
        np.testing.assert_allclose(as_gensal_states(dx[0]), expected, rtol=1e-12, atol=1e-12)
    a, b = fit_scaled_quadratic(1.0, 0.05, 1.2, 0.3)
    for x, same in ((1.0, True), (1.2, True), (1.1, False), (1.3, False)):
        psse = b * (x - a) ** 2
        gridpack = x * gridpack_sat(x, 0.05, 0.3)
        assert (abs(psse - gridpack) < 1e-12) == same, x


def test_gridpack_s_saturation_on_genrou(impl):
    """GridPACK's GENROU (genrou.cpp, LadIfd) saturates as its GENSAL: against the same
    GENROU unsaturated, only dE'q/dt differs, by -E'q Sat(E'q)/T'do."""
    genrou = dict(model="GENROU", mbase_mva=MBASE, r_source_pu=0.003, x_source_pu=0.2,
                  td0p_s=7.0, td0pp_s=0.03, tq0p_s=0.75, tq0pp_s=0.05, h_s=3.0, d_pu=1.0,
                  xd_pu=1.2, xq_pu=0.8, xdp_pu=0.22, xqp_pu=0.5, xdpp_pu=0.2, xl_pu=0.16,
                  s10=0.05, s12=0.3)
    p = mach.pack_genrou([genrou], saturation="gridpack")
    off = mach.pack_genrou([dict(genrou, s10=0.0, s12=0.0)])
    assert p[0, mach.GENROU_G_QD] == 0.0
    x0, efd0, pm0 = steady(p, impl)
    assert np.max(np.abs(derivatives(p, x0, np.array([V0]), efd0, pm0, impl))) < 1e-12
    x = x0 * 1.05
    dx, dx_off = (derivatives(q, x, np.array([V0]), efd0, pm0, impl) for q in (p, off))
    eqp = x[0, mach.GENROU_EQP_PU]
    changed = np.zeros(dx.shape[1], dtype=bool)
    changed[mach.GENROU_EQP_PU] = True
    np.testing.assert_array_equal(dx[0, ~changed], dx_off[0, ~changed])
    assert dx[0, mach.GENROU_EQP_PU] - dx_off[0, mach.GENROU_EQP_PU] == pytest.approx(
        -eqp * gridpack_sat(eqp, 0.05, 0.3) / 7.0, rel=1e-10)
    with pytest.raises(ValueError, match="'machine_saturation'"):
        mach.pack_genrou([genrou], saturation="GridPACK")
