"""Tests of the ACMTBLU1 (motor D) kernels against docs/models.md section 6."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from safeshed.sim import acmotor as m

# docs/models.md 6.1, "Default" column.
DEFAULTS = dict(
    tstall_s=0.033, trestart_s=0.40, tv_s=0.02, tf_s=0.05, comp_lf=0.8, comp_pf=0.97,
    vstall_pu=0.60, rstall_pu=0.124, xstall_pu=0.114, lfadj=0.0, kp1=0.0, np1=1.0, kq1=6.0,
    nq1=2.0, kp2=12.0, np2=3.2, kq2=11.0, nq2=2.5, vbrk_pu=0.86, frst=0.0, vrst_pu=0.90,
    cmpkpf=1.0, cmpkqf=-3.3, vc1off_pu=0.45, vc2off_pu=0.35, vc1on_pu=0.50, vc2on_pu=0.40,
    tth_s=10.0, th1t=1.3, th2t=4.3, fuvr=0.0, uvtr1_pu=0.80, ttr1_s=0.20, uvtr2_pu=0.90,
    ttr2_s=5.0,
)
# ieee39-fidvr-case.md, ACMTBLU1 section.
CASE = dict(
    tstall_s=0.033, trestart_s=0.40, tv_s=0.02, tf_s=0.05, comp_lf=0.0, comp_pf=0.98,
    vstall_pu=0.50, rstall_pu=0.124, xstall_pu=0.114, lfadj=0.3, kp1=0.0, np1=1.0, kq1=6.0,
    nq1=2.0, kp2=12.0, np2=3.2, kq2=11.0, nq2=2.5, vbrk_pu=0.86, frst=0.20, vrst_pu=0.95,
    cmpkpf=1.0, cmpkqf=-3.3, vc1off_pu=0.50, vc2off_pu=0.40, vc1on_pu=0.65, vc2on_pu=0.55,
    tth_s=15.0, th1t=1.0, th2t=2.9, fuvr=0.0, uvtr1_pu=0.5, ttr1_s=0.02, uvtr2_pu=0.90,
    ttr2_s=5.0,
)
BASE_MVA = 100.0
H_S = 0.005  # GridPACK step of the paper

KERNELS = ("acmotor_current", "acmotor_current_jacobian", "acmotor_power",
           "acmotor_motor_power", "acmotor_derivatives", "acmotor_post_step", "acmotor_shed",
           "acmotor_reclassify", "contactor_seen", "measured_voltage_after")


@pytest.fixture(params=["compiled", "py_func"])
def k(request):
    """The kernels, either compiled or as their pure-Python originals."""
    funcs = {}
    for name in KERNELS:
        func = getattr(m, name)
        funcs[name.removeprefix("acmotor_")] = func if request.param == "compiled" else func.py_func
    return SimpleNamespace(**funcs)


def make(overrides=None, base=CASE, p_mw=200.0, q_mvar=73.6, v0_pu=1.0, q0_rule="a",
         b_restall=False, convergent=False, contactor_rule="wecc", thermal_rule="wecc"):
    params = dict(base)
    params.update(overrides or {})
    par = m.pack_acmotor_params(params)
    return m.init_acmotor(par, p_mw, q_mvar, v0_pu, BASE_MVA, q0_rule, b_restall, convergent,
                          contactor_rule, thermal_rule)


def step(k, cst, state, v_pu, dt_s=H_S, f_bus_pu=1.0):
    """One Heun step of the continuous states at constant |V|, then the post-step."""
    k1 = np.zeros(m.N_CONT)
    k2 = np.zeros(m.N_CONT)
    k.derivatives(v_pu, cst, state, f_bus_pu, k1)
    stage = state.copy()
    stage[:m.N_CONT] += dt_s * k1
    k.derivatives(v_pu, cst, stage, f_bus_pu, k2)
    state[:m.N_CONT] += 0.5 * dt_s * (k1 + k2)
    return k.post_step(v_pu, dt_s, cst, state, f_bus_pu)


def hold(k, cst, state, v_pu, n, dt_s=H_S):
    for _ in range(n):
        step(k, cst, state, v_pu, dt_s)


def stall(k, cst, state):
    hold(k, cst, state, 0.3, 10)
    assert state[m.S_RUN_A] == 0.0 and state[m.S_RUN_B] == 0.0


def excess_p(cst, v):
    """Region-II P above the locked-rotor P (motor base)."""
    return cst[m.C_P0] + cst[m.C_KP2] * (cst[m.C_VBRK] - v) ** cst[m.C_NP2] - cst[m.C_GST] * v * v


# ---- initialisation ----------------------------------------------------------------------
@pytest.mark.parametrize("q0_rule", ["a", "b"])
@pytest.mark.parametrize("v0_pu", [0.93, 0.98138, 1.05])
@pytest.mark.parametrize("base, p_mw, q_mvar", [(CASE, 200.0, 73.6), (CASE, 63.2, 45.3),
                                                 (DEFAULTS, 80.0, -12.0)])
def test_initial_power_reproduces_record(k, base, p_mw, q_mvar, v0_pu, q0_rule):
    cst, state = make(base=base, p_mw=p_mw, q_mvar=q_mvar, v0_pu=v0_pu, q0_rule=q0_rule)
    target = complex(p_mw, q_mvar) / BASE_MVA
    v = v0_pu * np.exp(-0.25j)
    s = k.power(v, cst, state, 0.0)
    assert abs(s - target) < 1e-10
    assert abs(v * np.conj(k.current(v, cst, state, 0.0)) - target) < 1e-10
    # The whole P is motor, so Y_comp carries only the reactive mismatch.
    assert abs(k.motor_power(v, cst, state, 0.0).real - p_mw / BASE_MVA) < 1e-10
    assert abs(cst[m.C_YCOMP_RE]) < 1e-12


def test_initial_power_reproduces_record_below_vbrk(k):
    with pytest.warns(RuntimeWarning, match="region-II"):
        cst, state = make(v0_pu=0.8)
    assert state[m.S_REGION] == m.REGION_II
    assert abs(k.power(0.8 + 0j, cst, state, 0.0) - complex(2.0, 0.736)) < 1e-10
    assert abs(k.motor_power(0.8 + 0j, cst, state, 0.0).real - 2.0) < 1e-10


def test_sanity_values_of_defaults():
    cst, state = make(base=DEFAULTS, p_mw=80.0, q_mvar=20.0)
    assert cst[m.C_SM_MVA] == pytest.approx(100.0)
    assert cst[m.C_P0] == pytest.approx(0.8)
    assert cst[m.C_GST] == pytest.approx(4.3705, abs=5e-5)
    assert cst[m.C_BST] == pytest.approx(4.0180, abs=5e-5)
    assert cst[m.C_Q0] == pytest.approx(0.0829, abs=5e-5)
    assert cst[m.C_VSTALLBRK] == pytest.approx(0.520, abs=5e-4)
    assert state[m.S_THA] == pytest.approx(0.0843, abs=5e-5)
    assert state[m.S_THB] == state[m.S_THA]
    vsb = cst[m.C_VSTALLBRK]
    assert excess_p(cst, vsb) <= 0.0 < excess_p(cst, vsb - 1e-5)


def test_vstallbrk_is_vstall_without_crossing():
    cst, _ = make()
    assert excess_p(cst, cst[m.C_VSTALL]) > 0.0
    assert cst[m.C_VSTALLBRK] == cst[m.C_VSTALL] == 0.5


def test_load_factor_adjustment_and_complf_zero():
    cst, _ = make({"comp_lf": 0.8, "lfadj": 0.3}, base=DEFAULTS, p_mw=80.0, q_mvar=20.0)
    assert cst[m.C_VSTALL] == pytest.approx(0.6 * (1 - 0.3 * 0.2))
    assert cst[m.C_VBRK] == pytest.approx(0.86 * (1 - 0.3 * 0.2))
    cst, _ = make()
    assert cst[m.C_PINIT] == 1.0 and cst[m.C_SM_MVA] == 200.0 and cst[m.C_CMS] == 2.0


@pytest.mark.parametrize("q0_rule, v_pf_holds", [("a", 1.0), ("b", 0.95)])
def test_q0_rule_sets_where_comppf_holds(k, q0_rule, v_pf_holds):
    cst, state = make(v0_pu=0.95, q0_rule=q0_rule)
    s = k.motor_power(complex(v_pf_holds, 0.0), cst, state, 0.0)
    assert s.imag / s.real == pytest.approx(math.tan(math.acos(0.98)), rel=1e-12)
    other = k.motor_power(complex(1.95 - v_pf_holds, 0.0), cst, state, 0.0)
    assert other.imag / other.real != pytest.approx(math.tan(math.acos(0.98)), rel=1e-3)


def test_initial_state_is_steady(k):
    cst, state = make(v0_pu=0.98138)
    before = state.copy()
    out = np.full(m.N_CONT, np.nan)
    k.derivatives(0.98138, cst, state, 1.0, out)
    np.testing.assert_allclose(out, 0.0, atol=1e-14)
    assert not k.post_step(0.98138, H_S, cst, state, 1.0)
    np.testing.assert_array_equal(state, before)


def test_validity_fixes():
    with pytest.warns(RuntimeWarning) as record:
        cst, _ = make({"vc2off_pu": 0.6, "vc2on_pu": 0.7})
    assert len(record) == 2
    assert cst[m.C_VC2OFF] == 0.0
    assert cst[m.C_VC2ON] == pytest.approx(0.65 - 0.1)
    cst, _ = make({"th1t": 3.0, "th2t": 2.0})
    assert cst[m.C_THERMAL_ON] == 0.0


def test_thermal_off_never_trips(k):
    cst, state = make({"th1t": 3.0, "th2t": 2.0, "frst": 0.0})
    stall(k, cst, state)
    hold(k, cst, state, 1.0, 4000, dt_s=0.01)
    assert state[m.S_THA] > 3.0
    assert state[m.S_FTH_A] == 1.0


# ---- running curves ----------------------------------------------------------------------
def at_region(state, region):
    s = state.copy()
    s[m.S_REGION] = region
    return s


@pytest.mark.parametrize("freq_dev", [0.0, 0.02])
def test_running_curves_continuous_at_vbrk(k, freq_dev):
    cst, state = make({"kp1": 0.5}, base=DEFAULTS, p_mw=80.0, q_mvar=20.0)
    v_brk = cst[m.C_VBRK]
    above = k.motor_power(complex(v_brk + 1e-9), cst, at_region(state, m.REGION_I), freq_dev)
    below = k.motor_power(complex(v_brk - 1e-9), cst, at_region(state, m.REGION_II), freq_dev)
    assert abs(above - below) < 1e-7
    # and the curves are not flat there, so the test can see a jump
    far = k.motor_power(complex(v_brk - 0.05), cst, at_region(state, m.REGION_II), freq_dev)
    assert abs(far - below) > 1e-3


def test_p_continuous_at_vstallbrk_q_jumps(k):
    cst, state = make(base=DEFAULTS, p_mw=80.0, q_mvar=20.0)
    vsb = cst[m.C_VSTALLBRK]
    above = k.motor_power(complex(vsb + 1e-9), cst, at_region(state, m.REGION_II), 0.0)
    below = k.motor_power(complex(vsb - 1e-9), cst, at_region(state, m.REGION_III), 0.0)
    # bisection to 1e-5 on a curve with slope about 8 pu/pu
    assert abs(above.real - below.real) < 1e-4 * cst[m.C_CMS]
    assert abs(above.imag - below.imag) > 0.1 * cst[m.C_CMS]


@pytest.mark.parametrize("v, region", [(1.02, m.REGION_I), (0.7, m.REGION_II)])
def test_frequency_factors_scale_whole_bracket(k, v, region):
    cst, state = make(v0_pu=0.98)
    state = at_region(state, region)
    nominal = k.motor_power(complex(v), cst, state, 0.0)
    shifted = k.motor_power(complex(v), cst, state, 0.02)
    assert shifted.real == pytest.approx(nominal.real * (1 + 1.0 * 0.02), rel=1e-12)
    assert shifted.imag == pytest.approx(nominal.imag * (1 - 3.3 * 0.02), rel=1e-12)


def test_post_step_classifies_regions(k):
    cst, state = make({"tstall_s": 100.0})
    v_brk, vsb = cst[m.C_VBRK], cst[m.C_VSTALLBRK]
    for v, region in [(1.0, m.REGION_I), (v_brk, m.REGION_I), (0.7, m.REGION_II),
                      (vsb + 1e-6, m.REGION_II), (vsb, m.REGION_III), (0.2, m.REGION_III),
                      (1.0, m.REGION_I)]:
        k.post_step(v, H_S, cst, state, 1.0)
        assert state[m.S_REGION] == region, v


def test_running_curve_follows_v_across_vbrk_and_waits_for_region_iii(k):
    cst, state = make()
    assert state[m.S_REGION] == m.REGION_I
    # between Vstallbrk and Vbrk a part classified in region I follows the region-II curve
    v = 0.5 * (cst[m.C_VSTALLBRK] + cst[m.C_VBRK])
    in_ii = state.copy()
    in_ii[m.S_REGION] = m.REGION_II
    assert k.motor_power(complex(v), cst, state, 0.0) == pytest.approx(
        k.motor_power(complex(v), cst, in_ii, 0.0), rel=1e-12)
    # below Vstallbrk it continues as the admittance at Vstallbrk until re-classified to III
    v_sb = cst[m.C_VSTALLBRK]
    s_sb = k.motor_power(complex(v_sb), cst, state, 0.0)
    for v in (0.9 * v_sb, 0.1):
        s = k.motor_power(complex(v), cst, state, 0.0)
        assert s == pytest.approx(s_sb * (v / v_sb) ** 2, rel=1e-12)
    assert k.current(0j, cst, state, 0.0) == 0j


# ---- stall and restart -------------------------------------------------------------------
@pytest.mark.parametrize("tstall_s, dt_s, n_low, stalls", [
    (0.033, 0.005, 6, False), (0.033, 0.005, 7, True),
    (0.033, 1 / 120, 3, False), (0.033, 1 / 120, 4, True),   # docs/models.md 6.5: 4th step
    (0.030, 0.005, 6, False), (0.030, 0.005, 7, True),       # Tstall a whole number of steps
])
def test_stall_needs_dip_longer_than_tstall(k, tstall_s, dt_s, n_low, stalls):
    cst, state = make({"tstall_s": tstall_s})
    hold(k, cst, state, 0.45, n_low, dt_s)
    hold(k, cst, state, 1.0, 5, dt_s)
    assert state[m.S_RUN_A] == state[m.S_RUN_B] == (0.0 if stalls else 1.0)


def test_interrupted_dip_does_not_stall(k):
    cst, state = make()
    hold(k, cst, state, 0.45, 6)
    hold(k, cst, state, 0.6, 1)
    hold(k, cst, state, 0.45, 6)
    assert state[m.S_RUN_A] == 1.0


def test_post_step_reports_changes(k):
    cst, state = make()
    flags = [step(k, cst, state, 0.45) for _ in range(7)]
    assert flags[0]            # region I -> III
    assert not any(flags[1:6])
    assert flags[6]            # stall


@pytest.mark.parametrize("v", [1.0, 0.3, 0.7 * np.exp(-0.5j), 0.0])
def test_stalled_motor_is_the_stall_impedance(k, v):
    cst, state = make()
    stall(k, cst, state)
    state[m.S_KCON], state[m.S_FTH_A], state[m.S_FTH_B], state[m.S_FON] = 0.7, 0.5, 0.9, 0.8
    v = complex(v)
    weight = 0.8 * 0.7 * (0.8 * 0.5 + 0.2 * 0.9)
    expected = cst[m.C_CMS] * weight * v / complex(0.124, 0.114)
    y_comp = complex(cst[m.C_YCOMP_RE], cst[m.C_YCOMP_IM])
    motor = k.current(v, cst, state, 0.03) - state[m.S_FON] * y_comp * v
    assert abs(motor - expected) < 1e-12


def test_restart_of_part_b(k):
    cst, state = make()
    stall(k, cst, state)
    hold(k, cst, state, 1.0, 50)
    hold(k, cst, state, 0.9, 1)          # below Vrst = 0.95: restart timer resets
    hold(k, cst, state, 1.0, 80)         # 0.40 s, not yet more than Trestart
    assert state[m.S_RUN_B] == 0.0
    hold(k, cst, state, 1.0, 1)
    assert state[m.S_RUN_B] == 1.0 and state[m.S_RUN_A] == 0.0
    s = k.motor_power(1.0 + 0j, cst, state, 0.0)
    running = complex(1.0, math.tan(math.acos(0.98)))
    stalled = complex(cst[m.C_GST], cst[m.C_BST])
    assert abs(s - 2.0 * (0.8 * stalled + 0.2 * running)) < 1e-12
    hold(k, cst, state, 1.0, 200)
    assert state[m.S_RUN_A] == 0.0


@pytest.mark.parametrize("b_restall", [False, True])
def test_restarted_b_restalls_only_with_option(k, b_restall):
    cst, state = make(b_restall=b_restall)
    stall(k, cst, state)
    hold(k, cst, state, 1.0, 90)
    assert state[m.S_RUN_B] == 1.0
    hold(k, cst, state, 0.45, 8)
    assert state[m.S_RUN_B] == (0.0 if b_restall else 1.0)


def test_no_restart_without_frst(k):
    cst, state = make({"frst": 0.0})
    stall(k, cst, state)
    hold(k, cst, state, 1.0, 400)
    assert state[m.S_RUN_B] == 0.0 and state[m.S_T_RESTART] == 0.0


# ---- thermal protection ------------------------------------------------------------------
def test_thermal_trip_time_and_monotone_fraction(k):
    cst, state = make(base=DEFAULTS, p_mw=80.0, q_mvar=20.0)
    stall(k, cst, state)
    theta_start = state[m.S_THA]
    theta_inf = cst[m.C_GST]             # |Y_st|^2 R_st V^2 at V = 1
    expected_s = 10.0 * math.log((theta_inf - theta_start) / (theta_inf - 1.3))
    assert expected_s == pytest.approx(3.3, abs=0.1)   # docs/models.md 6.6
    fractions = []
    n = 0
    while state[m.S_FTH_A] == 1.0:
        step(k, cst, state, 1.0)
        n += 1
        assert n < 2000
    assert abs(n * H_S - expected_s) <= H_S
    while state[m.S_THA] < 2.8:
        step(k, cst, state, 1.0)
        fractions.append(state[m.S_FTH_A])
    # cooling down must not bring tripped motors back
    theta_hot = state[m.S_THA]
    hold_fraction = state[m.S_FTH_A]
    for _ in range(400):
        step(k, cst, state, 0.3)
        fractions.append(state[m.S_FTH_A])
    assert state[m.S_THA] < theta_hot - 0.1
    assert state[m.S_FTH_A] == hold_fraction == pytest.approx((4.3 - theta_hot) / 3.0, abs=0.01)
    assert np.all(np.diff(fractions) <= 0.0)


def test_thermal_full_trip_removes_part(k):
    cst, state = make({"frst": 0.0})
    stall(k, cst, state)
    hold(k, cst, state, 1.0, 1600, dt_s=0.0125)   # 20 s, theta -> Th2t = 2.9 at about 16 s
    assert state[m.S_FTH_A] == 0.0
    y_comp = complex(cst[m.C_YCOMP_RE], cst[m.C_YCOMP_IM])
    assert k.current(1.0 + 0j, cst, state, 0.0) == pytest.approx(y_comp, abs=1e-14)


# ---- GridPACK's thermal protection (simulation.motor_thermal) ----------------------------
@pytest.mark.parametrize("rule", m.THERMAL_RULES)
def test_thermal_rules_steady_state(k, rule):
    """At the initial voltage part A's temperature holds under either rule; GridPACK's
    running part B does not heat (its current goes into A's variable) and cools."""
    cst, state = make(thermal_rule=rule)
    theta0 = state[m.S_THA]
    s0 = abs(complex(k.motor_power(1.0 + 0j, cst, state, 0.0))) / cst[m.C_CMS]
    assert state[m.S_SA_POST] == pytest.approx(s0, rel=1e-12)
    assert theta0 == pytest.approx(s0 ** 2 * cst[m.C_RSTALL], rel=1e-12)
    hold(k, cst, state, 1.0, 200)
    assert state[m.S_SA_POST] == pytest.approx(s0, rel=1e-12)
    assert state[m.S_THA] == pytest.approx(theta0, rel=1e-12)
    if rule == "wecc":
        assert state[m.S_THB] == pytest.approx(theta0, rel=1e-12)
    else:
        assert state[m.S_THB] == pytest.approx(theta0 * math.exp(-1.0 / 15.0), rel=1e-4)


def test_gridpack_thermal_trips_part_a_on_a_bolted_fault_when_it_stalls(k):
    """A collapse to 1e-7 pu: under GridPACK's rule the running A heats with the pre-fault
    |S| over 1e-7 pu, far past Th2t, and trips completely on the step it stalls; B (running,
    no heating) keeps its fraction. Under WECC's rule nothing trips."""
    out = {}
    for rule in m.THERMAL_RULES:
        cst, state = make(thermal_rule=rule)
        hold(k, cst, state, 1.0, 5)
        fth_a = []
        for _ in range(10):
            step(k, cst, state, 1e-7)
            fth_a.append((state[m.S_RUN_A], state[m.S_FTH_A]))
        out[rule] = (fth_a, state.copy())
    fth_a, st = out["gridpack"]
    assert st[m.S_THA] > 1e6
    # running: untouched (GridPACK sets the fraction only while stalled); stalled: 0
    assert all(f == (1.0 if run else 0.0) for run, f in fth_a)
    assert fth_a[-1] == (0.0, 0.0) and st[m.S_FTH_B] == 1.0
    fth_a, st = out["wecc"]
    assert st[m.S_THA] < 1.0 and all(f == 1.0 for _, f in fth_a)


def test_gridpack_thermal_fraction_rises_again_as_it_cools(k):
    """GridPACK's fraction has no min(): a stalled part cooling from above Th1t comes back."""
    cst, state = make({"frst": 0.0}, thermal_rule="gridpack")
    stall(k, cst, state)
    state[m.S_THA] = 2.0                     # between Th1t = 1.0 and Th2t = 2.9
    step(k, cst, state, 0.3)
    first = state[m.S_FTH_A]
    assert 0.0 < first < 1.0
    hold(k, cst, state, 0.3, 200)            # cools towards |Y_st|^2 R_st 0.09 < Th1t
    assert state[m.S_FTH_A] > first


def test_set_thermal_rule_on_rows_and_a_bad_rule():
    cst, _ = make()
    rows = np.stack([cst, cst])
    m.set_thermal_rule(rows, "gridpack")
    assert (rows[:, m.C_THERMAL_GRIDPACK] == 1.0).all()
    m.set_thermal_rule(rows, "wecc")
    assert (rows[:, m.C_THERMAL_GRIDPACK] == 0.0).all()
    with pytest.raises(ValueError, match="'motor_thermal'.*'psse'"):
        m.set_thermal_rule(rows, "psse")


# ---- contactor ---------------------------------------------------------------------------
def test_contactor_dropout_memory_and_reclose(k):
    # Tv = 0 makes V_m the terminal voltage; a long Tstall keeps the stall logic out.
    cst, state = make({"tv_s": 0.0, "tstall_s": 100.0})
    sequence = [(1.0, 1.0), (0.45, 0.5), (0.42, 0.2),
                (0.48, 0.2),               # recovering below Vc2on: no reclose, no re-pickup
                (0.60, 0.2 + 0.8 * 0.5),   # reclose ramp Vc2on = 0.55 .. Vc1on = 0.65
                (0.58, 0.2 + 0.8 * 0.3),
                (0.66, 1.0),               # at Vc1on: all closed, memory reset
                (0.45, 0.5), (0.38, 0.0), (0.6, 0.5), (0.7, 1.0)]
    for v, expected in sequence:
        step(k, cst, state, v)
        assert state[m.S_VM] == v
        assert state[m.S_KCON] == pytest.approx(expected, abs=1e-12), v
    state[m.S_KCON] = 0.25
    s_motor = k.motor_power(0.7 + 0j, cst, state, 0.0)
    state[m.S_KCON] = 1.0
    assert s_motor == pytest.approx(0.25 * k.motor_power(0.7 + 0j, cst, state, 0.0), rel=1e-12)


def test_contactor_follows_filtered_voltage(k):
    cst, state = make({"tstall_s": 100.0})
    step(k, cst, state, 0.0)
    assert state[m.S_VM] > 0.5                  # 5 ms into a lag of 20 ms
    assert state[m.S_KCON] == 1.0
    hold(k, cst, state, 0.0, 20)
    assert state[m.S_VM] < 0.4 and state[m.S_KCON] == 0.0


@pytest.mark.parametrize("convergent", [False, True])
def test_contactor_seen_follows_the_stage_voltage_only_when_convergent(k, convergent):
    """Once per step the network sees the fraction the last post-step set; convergent, the
    fraction at the present V_m, with the memory of the last post-step."""
    cst, state = make({"tstall_s": 100.0}, convergent=convergent)
    hold(k, cst, state, 0.0, 40)                # dropped out entirely, memory near 0
    assert state[m.S_KCON] == 0.0
    for vm, on_ramp in [(0.50, 0.0), (0.60, 0.5), (0.63, 0.8), (0.70, 1.0)]:
        state[m.S_VM] = vm                      # a stage value, within a step
        expected = on_ramp if convergent else 0.0
        assert k.contactor_seen(cst, state) == pytest.approx(expected, abs=1e-12)


def test_convergent_contactor_is_the_one_the_post_step_sets(k):
    """Along a dip and a recovery, the fraction the convergent network sees at the end of a
    step equals what the post-step then stores (memory updated or not), so a moving
    contactor alone never calls for another network solution."""
    cst, state = make({"tstall_s": 100.0}, convergent=True)
    fractions = set()
    for v in [1.0, 0.6, 0.45, 0.42, 0.48, 0.58, 0.62, 0.66, 0.45, 0.38, 0.6, 0.7, 1.0]:
        for _ in range(3):
            step(k, cst, state, v)
            assert state[m.S_KCON] == k.contactor_seen(cst, state)
            fractions.add(round(state[m.S_KCON], 3))
    assert len(fractions) > 10  # the contactor went through its ramps, not only 0 and 1


# The case's contactor (Vc2off 0.40, Vc1off 0.50, Vc2on 0.55, Vc1on 0.65) along a dip, with
# the fraction each rule gives after each step (Tv = 0: V_m is the terminal voltage).
# WECC: docs/models.md 6.7. GridPACK: acmotor.cpp's post-process, computed by hand from it.
CONTACTOR_PATH = [
    # V_m, WECC, GridPACK
    (1.00, 1.0, 1.0),
    (0.45, 0.5, 0.5),            # falling on the dropout ramp: the rules agree
    (0.42, 0.2, 0.2),
    (0.48, 0.2, 0.8),            # rising below Vc1off: GridPACK reconnects on the dropout ramp
    (0.60, 0.2 + 0.8 * 0.5,      # reclose ramp; WECC recloses the 0.8 tripped at 0.42,
     1.0 - 0.2 * 0.5),           # GridPACK the 0.2 still tripped at 0.48
    (0.58, 0.2 + 0.8 * 0.3, 1.0 - 0.2 * 0.7),
    (0.66, 1.0, 1.0),            # above Vc1on: all closed
    (0.45, 0.5, 0.5),
    (0.38, 0.0, 0.0),            # all dropped out
    (0.60, 0.5, 0.5),            # straight into the reclose ramp: the rules agree
    (0.70, 1.0, 1.0),
    (0.52, 1.0, 1.0),            # between Vc1off and Vc2on: nothing trips
    (0.60, 1.0, 0.5),            # GridPACK still holds the fraction tripped at 0.38
]


@pytest.mark.parametrize("rule", m.CONTACTOR_RULES)
def test_contactor_rules_along_a_dip(k, rule):
    cst, state = make({"tv_s": 0.0, "tstall_s": 100.0}, contactor_rule=rule)
    for v, wecc, gridpack in CONTACTOR_PATH:
        step(k, cst, state, v)
        assert state[m.S_KCON] == pytest.approx(wecc if rule == "wecc" else gridpack,
                                                abs=1e-12), v


def test_contactor_rules_agree_on_a_fall_and_a_jump_back(k):
    """A fall through the dropout ramp to below Vc2off, then straight above Vc1on: every
    fraction the same bit for bit (the rules differ only on a recovery inside the ramps,
    and after it)."""
    runs = {}
    for rule in m.CONTACTOR_RULES:
        cst, state = make({"tv_s": 0.0, "tstall_s": 100.0}, contactor_rule=rule)
        fractions = []
        for v in [1.0] * 3 + [0.7, 0.55, 0.5, 0.47, 0.44, 0.41, 0.3, 0.2] + [1.0] * 5:
            step(k, cst, state, v)
            fractions.append(state[m.S_KCON])
        runs[rule] = np.array(fractions)
    assert len(set(np.round(runs["wecc"], 9))) == 5  # 1, 0.7, 0.4, 0.1 and 0: the ramp
    np.testing.assert_array_equal(runs["wecc"], runs["gridpack"])


@pytest.mark.parametrize("rule", m.CONTACTOR_RULES)
def test_convergent_contactor_is_the_one_the_post_step_sets_under_either_rule(k, rule):
    cst, state = make({"tstall_s": 100.0}, convergent=True, contactor_rule=rule)
    for v in [1.0, 0.45, 0.42, 0.48, 0.52, 0.58, 0.66, 0.38, 0.6, 0.7, 0.52, 0.6, 1.0]:
        for _ in range(3):
            step(k, cst, state, v)
            assert state[m.S_KCON] == k.contactor_seen(cst, state)


def test_set_contactor_rule_on_rows_and_a_bad_rule():
    cst, _ = make()
    rows = np.stack([cst, cst])
    m.set_contactor_rule(rows, "gridpack")
    assert (rows[:, m.C_CONTACTOR_GRIDPACK] == 1.0).all()
    m.set_contactor_rule(rows, "wecc")
    assert (rows[:, m.C_CONTACTOR_GRIDPACK] == 0.0).all()
    with pytest.raises(ValueError, match="'contactor_rule'.*'psse'"):
        m.set_contactor_rule(rows, "psse")
    with pytest.raises(ValueError, match="'contactor_rule'"):
        make(contactor_rule="GridPACK")


@pytest.mark.parametrize("v0, v1", [(0.0, 0.0), (0.86, 0.86), (0.2, 0.9), (0.9, 0.3)])
def test_measured_voltage_after_is_exact_for_a_linear_voltage(k, v0, v1):
    """Against the closed form of Tv dVm/dt = V(t) - Vm with V linear over the step."""
    cst, _ = make()
    tv, h, vm0 = cst[m.C_TV], H_S, 0.35
    slope = (v1 - v0) / h
    # Vm(t) = V(t) - slope Tv + (vm0 - v0 + slope Tv) exp(-t / Tv)
    exact = v1 - slope * tv + (vm0 - v0 + slope * tv) * math.exp(-h / tv)
    assert k.measured_voltage_after(vm0, v0, v1, h, cst) == pytest.approx(exact, abs=1e-14)


def test_measured_voltage_after_without_lag_is_the_voltage(k):
    cst, _ = make({"tv_s": 0.0})
    assert k.measured_voltage_after(0.35, 0.2, 0.9, H_S, cst) == 0.9


def test_reclassify_sets_the_region_of_the_voltage_only(k):
    cst, state = make()
    timers = state[m.S_T_STALL:].copy()
    assert k.reclassify(0.2, cst, state) is True and state[m.S_REGION] == m.REGION_III
    assert k.reclassify(0.3, cst, state) is False
    assert k.reclassify(0.75, cst, state) is True and state[m.S_REGION] == m.REGION_II
    assert k.reclassify(1.0, cst, state) is True and state[m.S_REGION] == m.REGION_I
    np.testing.assert_array_equal(state[m.S_T_STALL:], timers)
    assert state[m.S_RUN_A] == 1.0  # classification alone never stalls


# ---- undervoltage relay ------------------------------------------------------------------
def test_uv_relay_stage1_definite_time_latched(k):
    cst, state = make({"fuvr": 0.3, "tv_s": 0.0, "tstall_s": 100.0})
    hold(k, cst, state, 0.45, 4)                # 0.020 s, not more than Ttr1
    assert state[m.S_KUV] == 1.0
    hold(k, cst, state, 0.45, 1)
    assert state[m.S_KUV] == pytest.approx(0.7)
    hold(k, cst, state, 0.45, 600, dt_s=0.01)   # stage 2 too: the same fraction, not 0.4
    hold(k, cst, state, 1.0, 100)
    assert state[m.S_KUV] == pytest.approx(0.7)


def test_uv_relay_stage2(k):
    cst, state = make({"fuvr": 0.3, "tv_s": 0.0, "tstall_s": 100.0})
    hold(k, cst, state, 0.85, 500, dt_s=0.01)
    assert state[m.S_KUV] == 1.0
    hold(k, cst, state, 0.85, 1, dt_s=0.01)
    assert state[m.S_KUV] == pytest.approx(0.7)


def test_uv_relay_off_when_fuvr_zero(k):
    cst, state = make({"tv_s": 0.0, "tstall_s": 100.0})
    hold(k, cst, state, 0.3, 1000, dt_s=0.01)
    assert state[m.S_KUV] == 1.0
    assert state[m.S_T_UV1] == state[m.S_T_UV2] == 0.0


# ---- shedding ----------------------------------------------------------------------------
def test_shedding_scales_motor_and_ycomp(k):
    cst, state = make(p_mw=63.2, q_mvar=45.3, v0_pu=0.99)
    stall(k, cst, state)
    state[m.S_RUN_B] = 1.0     # one part running, one stalled
    state[m.S_REGION] = m.REGION_I
    v = 0.97 * np.exp(-0.3j)
    s0 = k.power(v, cst, state, 0.01)
    motor0 = k.motor_power(v, cst, state, 0.01)
    before = state.copy()
    assert k.shed(cst, state, 0.3) == pytest.approx(0.3)
    assert abs(k.power(v, cst, state, 0.01) - 0.7 * s0) < 1e-12
    assert abs(k.motor_power(v, cst, state, 0.01) - 0.7 * motor0) < 1e-12
    changed = np.flatnonzero(state != before)
    assert list(changed) == [m.S_FON]
    assert k.shed(cst, state, 0.5) == pytest.approx(0.5)
    assert k.shed(cst, state, 0.5) == pytest.approx(0.2)    # clamped at F_on = 0
    assert state[m.S_FON] == 0.0
    assert k.power(v, cst, state, 0.01) == 0j
    assert k.current(v, cst, state, 0.01) == 0j


# ---- Jacobian ----------------------------------------------------------------------------
@pytest.mark.parametrize("region, run_a, run_b, v", [
    (m.REGION_I, 1.0, 1.0, 1.02 * np.exp(0.3j)),
    (m.REGION_II, 1.0, 1.0, 0.7 * np.exp(-0.2j)),
    (m.REGION_III, 1.0, 1.0, 0.45 * np.exp(2.0j)),
    (m.REGION_I, 0.0, 1.0, 0.95 * np.exp(-1.0j)),
    (m.REGION_I, 1.0, 1.0, 0.6 * np.exp(0.1j)),     # frozen region I below Vbrk
    (m.REGION_II, 1.0, 1.0, 0.3 * np.exp(0.1j)),    # frozen region II below Vstallbrk
    (m.REGION_II, 1.0, 1.0, 0.95 * np.exp(0.1j)),   # frozen region II above Vbrk
])
def test_jacobian_matches_finite_difference(k, region, run_a, run_b, v):
    cst, state = make({"kp1": 0.3, "np1": 1.5}, v0_pu=0.98)
    state[m.S_REGION], state[m.S_RUN_A], state[m.S_RUN_B] = region, run_a, run_b
    state[m.S_FON], state[m.S_KCON] = 0.9, 0.8
    freq_dev = -0.01
    j_rr, j_ri, j_ir, j_ii = k.current_jacobian(complex(v), cst, state, freq_dev)
    h = 1e-6
    d_vr = (k.current(v + h, cst, state, freq_dev)
            - k.current(v - h, cst, state, freq_dev)) / (2 * h)
    d_vi = (k.current(v + 1j * h, cst, state, freq_dev)
            - k.current(v - 1j * h, cst, state, freq_dev)) / (2 * h)
    np.testing.assert_allclose([j_rr, j_ri, j_ir, j_ii],
                               [d_vr.real, d_vi.real, d_vr.imag, d_vi.imag], rtol=0, atol=1e-6)


# ---- measurement filters -----------------------------------------------------------------
def test_derivatives_of_filters_and_thermal(k):
    cst, state = make()
    stall(k, cst, state)
    out = np.zeros(m.N_CONT)
    k.derivatives(0.9, cst, state, 1.01, out)
    assert out[m.S_VM] == pytest.approx((0.9 - state[m.S_VM]) / 0.02)
    assert out[m.S_FM] == pytest.approx((1.01 - state[m.S_FM]) / 0.05)
    heat = cst[m.C_GST] * 0.81
    assert out[m.S_THA] == pytest.approx((heat - state[m.S_THA]) / 15.0)
    assert out[m.S_THB] == pytest.approx((heat - state[m.S_THB]) / 15.0)


def test_zero_time_constants_are_algebraic(k):
    cst, state = make({"tv_s": 0.0, "tf_s": 0.0})
    out = np.full(m.N_CONT, np.nan)
    k.derivatives(0.9, cst, state, 1.01, out)
    assert out[m.S_VM] == 0.0 and out[m.S_FM] == 0.0
    k.post_step(0.9, H_S, cst, state, 1.01)
    assert state[m.S_VM] == 0.9 and state[m.S_FM] == 1.01


def test_rows_of_2d_arrays():
    motors = [make(p_mw=200.0, q_mvar=73.6, v0_pu=0.981), make(p_mw=63.2, q_mvar=45.3)]
    cst = np.stack([c for c, _ in motors])
    state = np.stack([s for _, s in motors])
    for row, (c, s) in enumerate(motors):
        v = 0.9 * np.exp(0.2j)
        assert m.acmotor_current(v, cst[row], state[row], 0.0) == m.acmotor_current(v, c, s, 0.0)
        m.acmotor_post_step(0.3, H_S, cst[row], state[row], 1.0)
        assert state[row, m.S_REGION] == m.REGION_III


# ---- bad parameters ----------------------------------------------------------------------
@pytest.mark.parametrize("key, value", [
    ("tth_s", 0.0), ("tth_s", -1.0), ("comp_pf", 0.0), ("comp_pf", 1.01), ("frst", 1.5),
    ("fuvr", -0.1), ("tstall_s", -0.01), ("np2", 0.0), ("vstall_pu", 0.9), ("kp1", math.nan),
    ("kq1", "6"), ("frst", True), ("comp_lf", -0.5), ("vbrk_pu", 0.0),
])
def test_bad_parameter_raises_naming_key(key, value):
    params = dict(CASE, **{key: value})
    with pytest.raises(ValueError, match=f"'{key}'") as err:
        m.pack_acmotor_params(params)
    assert repr(value) in str(err.value) or str(value) in str(err.value)


def test_bad_parameter_combinations():
    with pytest.raises(ValueError, match="'lfadj'"):
        m.pack_acmotor_params(dict(CASE, comp_lf=0.5, lfadj=3.0))
    with pytest.raises(ValueError, match="'rstall_pu'"):
        m.pack_acmotor_params(dict(CASE, rstall_pu=0.0, xstall_pu=0.0))


def test_missing_and_extra_keys():
    params = dict(CASE)
    del params["ttr2_s"]
    with pytest.raises(ValueError, match="'ttr2_s'"):
        m.pack_acmotor_params(params)
    with pytest.raises(ValueError, match="'vstal_pu'"):
        m.pack_acmotor_params(dict(CASE, vstal_pu=0.5))


def test_packed_columns_follow_keys():
    assert len(m.PARAM_KEYS) == m.N_PAR
    par = m.pack_acmotor_params(CASE)
    assert par.dtype == np.float64 and par.shape == (m.N_PAR,)
    for col, key in enumerate(m.PARAM_KEYS):
        assert par[col] == CASE[key]
    assert par[m.P_TTH] == 15.0 and par[m.P_TTR2] == 5.0 and par[m.P_FRST] == 0.2


@pytest.mark.parametrize("name, kwargs", [
    ("p_mw", {"p_mw": 0.0}), ("v0_pu", {"v0_pu": -1.0}), ("base_mva", {"base_mva": 0.0}),
    ("q_mvar", {"q_mvar": math.inf}), ("q0_rule", {"q0_rule": "c"}),
])
def test_bad_init_arguments(name, kwargs):
    args = dict(p_mw=200.0, q_mvar=73.6, v0_pu=1.0, base_mva=BASE_MVA, q0_rule="a")
    args.update(kwargs)
    with pytest.raises(ValueError, match=f"'{name}'"):
        m.init_acmotor(m.pack_acmotor_params(CASE), **args)
