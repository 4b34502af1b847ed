"""WECC single-phase A/C compressor "performance model" ACMTBLU1 (motor D, PSLF ld1pac).

Numba kernels for one motor record (one load record carrying the model); many motors are rows
of 2-D arrays. The equations are those of docs/models.md section 6, with its recommended choices.

Units and conventions
---------------------
* ``par`` (``pack_acmotor_params``) holds the 35 CONs as given, columns ``P_*``.
* ``cst`` (``init_acmotor``) holds everything the kernels need, columns ``C_*``: derived
  constants on the motor base ``S_m``, the conversion ``c_ms = S_m / SBASE``, and copies of the
  CONs after the validity fixes.
* ``state`` (``init_acmotor``) holds the states, columns ``S_*``. Columns ``0 .. N_CONT - 1``
  are the continuous states (Vm, fm, thetaA, thetaB); ``acmotor_derivatives`` writes
  ``out[k] = d state[k] / dt`` for them. The rest is discrete memory updated only by
  ``acmotor_post_step`` and ``acmotor_shed``; flags are 0.0 / 1.0.
* Voltages and currents seen by the network are complex, in per unit on the system base; the
  current flows from the network into the load, so the network injection is its negative.

Network interface (docs/models.md 6.9, 7.2)
--------------------------------------
``acmotor_current`` returns the current of the whole load record: the motor aggregate plus the
mismatch shunt ``Y_comp`` (scaled by ``F_on``). The network therefore sees one injection per
motor record and must NOT also put ``Y_comp`` into its admittance matrix. The constant anchor
``Y_a = c_ms Y_st`` (``cst[C_YA_RE]``, ``cst[C_YA_IM]``) may be put into the matrix, with the
injection ``Y_a V - I(V)``, as a good approximation of ``dI/dV`` for fixed-point iterations.

Within a network solution the running region (I, II, III), the run/stall flags and all
fractions are frozen at their state values; ``acmotor_post_step`` re-classifies after each
accepted step. The one exception is the convergent logic (``C_CONVERGENT``, the setting
``simulation.motor_logic``), where the contactor fraction follows the stage value of the
measured voltage V_m (see ``contactor_seen``). A frozen region's curve evaluated outside its
voltage interval is continued as a constant admittance from the nearest end of the interval.
That keeps the current continuous in V (for Newton) and finite as V -> 0 (a bolted fault
during the step before re-classification), where the region-I formula itself would be
undefined (negative base, fractional exponent).
"""

from __future__ import annotations

import math
import numbers
import warnings

import numpy as np
from numba import njit

# Kernels on the stepping path are compiled with _nrt=False (no reference counting; see
# safeshed.sim.model): they take arrays from their caller and do not allocate.
from safeshed.errors import InputError
from safeshed.sim.blocks import clip, lag, magnitude

# ---- columns of the packed CON array (pack_acmotor_params) -------------------------------
P_TSTALL = 0
P_TRESTART = 1
P_TV = 2
P_TF = 3
P_COMP_LF = 4
P_COMP_PF = 5
P_VSTALL = 6
P_RSTALL = 7
P_XSTALL = 8
P_LFADJ = 9
P_KP1 = 10
P_NP1 = 11
P_KQ1 = 12
P_NQ1 = 13
P_KP2 = 14
P_NP2 = 15
P_KQ2 = 16
P_NQ2 = 17
P_VBRK = 18
P_FRST = 19
P_VRST = 20
P_CMPKPF = 21
P_CMPKQF = 22
P_VC1OFF = 23
P_VC2OFF = 24
P_VC1ON = 25
P_VC2ON = 26
P_TTH = 27
P_TH1T = 28
P_TH2T = 29
P_FUVR = 30
P_UVTR1 = 31
P_TTR1 = 32
P_UVTR2 = 33
P_TTR2 = 34
N_PAR = 35

# Dictionary keys in column order (the project's data file uses these names).
PARAM_KEYS = (
    "tstall_s", "trestart_s", "tv_s", "tf_s", "comp_lf", "comp_pf", "vstall_pu", "rstall_pu",
    "xstall_pu", "lfadj", "kp1", "np1", "kq1", "nq1", "kp2", "np2", "kq2", "nq2", "vbrk_pu",
    "frst", "vrst_pu", "cmpkpf", "cmpkqf", "vc1off_pu", "vc2off_pu", "vc1on_pu", "vc2on_pu",
    "tth_s", "th1t", "th2t", "fuvr", "uvtr1_pu", "ttr1_s", "uvtr2_pu", "ttr2_s",
)

# ---- columns of the constant array (init_acmotor) ----------------------------------------
C_SM_MVA = 0        # motor base S_m
C_CMS = 1           # S_m / SBASE: motor-base pu -> system pu
C_PINIT = 2         # initial motor P on S_m (= load factor)
C_TANPHI = 3        # tan(arccos(CompPF))
C_V0 = 4            # power-flow voltage the record was initialised at
C_VSTALL = 5        # V'stall (after the load-factor adjustment)
C_VBRK = 6          # V'brk
C_VSTALLBRK = 7
C_P0 = 8
C_Q0 = 9
C_GST = 10          # Y_st = G_st - j B_st on S_m
C_BST = 11
C_RSTALL = 12
C_YCOMP_RE = 13     # mismatch shunt, system pu, before F_on
C_YCOMP_IM = 14
C_YA_RE = 15        # anchor admittance c_ms * Y_st, system pu
C_YA_IM = 16
C_TSTALL = 17
C_TRESTART = 18
C_TV = 19
C_TF = 20
C_KP1 = 21
C_NP1 = 22
C_KQ1 = 23
C_NQ1 = 24
C_KP2 = 25
C_NP2 = 26
C_KQ2 = 27
C_NQ2 = 28
C_FRST = 29
C_VRST = 30
C_KPF = 31
C_KQF = 32
C_VC1OFF = 33
C_VC2OFF = 34
C_VC1ON = 35
C_VC2ON = 36
C_TTH = 37
C_TH1T = 38
C_TH2T = 39
C_THERMAL_ON = 40   # 1.0 when 0 < Th1t < Th2t, else thermal tripping is off
C_FUVR = 41
C_UVTR1 = 42
C_TTR1 = 43
C_UVTR2 = 44
C_TTR2 = 45
C_B_RESTALL = 46    # 1.0: part B has its own stall timer after it restarts
C_CONVERGENT = 47   # 1.0: the convergent motor logic (integrator.step); 0.0: once per step
C_CONTACTOR_GRIDPACK = 48  # 1.0: GridPACK's contactor rule; 0.0: WECC's (set_contactor_rule)
C_THERMAL_GRIDPACK = 49  # 1.0: GridPACK's thermal protection; 0.0: WECC's (set_thermal_rule)
N_CST = 50

# ---- columns of the state array ----------------------------------------------------------
S_VM = 0            # measured voltage (lag Tv), drives contactor and UV relay
S_FM = 1            # measured frequency (lag Tf), pu of nominal
S_THA = 2           # temperature of part A (non-restartable)
S_THB = 3           # temperature of part B (restartable)
N_CONT = 4
S_REGION = 4        # region of the running parts: REGION_I, REGION_II or REGION_III
S_RUN_A = 5
S_RUN_B = 6
S_T_STALL = 7
S_T_RESTART = 8
S_T_UV1 = 9
S_T_UV2 = 10
S_FTH_A = 11
S_FTH_B = 12
S_KCON = 13
S_KUV = 14
S_FON = 15
S_VMIN = 16         # contactor memory: V_min (WECC) or the last V_m below Vc1off (GridPACK)
S_SA_POST = 17      # |P + jQ| of part A's running curve at the last post-step (GridPACK thermal)
N_STATE = 18

REGION_I = 0
REGION_II = 1
REGION_III = 2

# The timers add h each step; without this guard a delay that is an exact multiple of h
# would trip one step early or late depending on the rounding of the sum.
_T_EPS_S = 1e-9

# The contactor rules (simulation.contactor_rule; docs/models.md 6.7).
CONTACTOR_RULES = ("wecc", "gridpack")
# The thermal-protection rules (simulation.motor_thermal; docs/models.md 6.6).
THERMAL_RULES = ("wecc", "gridpack")
# GridPACK's running current |S| / V at V = 0 (a bolted fault): the smallest V it divides by.
_THERMAL_V_FLOOR_PU = 1e-9

# Search interval and resolution of V_stallbrk (docs/models.md 6.3 item 6).
_VSTALLBRK_LOW_PU = 0.4
_VSTALLBRK_TOL_PU = 1e-5

# ---- parameter packing -------------------------------------------------------------------
_NONNEG = ("tstall_s", "trestart_s", "tv_s", "tf_s", "comp_lf", "rstall_pu", "xstall_pu",
           "vc1off_pu", "vc2off_pu", "vc1on_pu", "vc2on_pu", "uvtr1_pu", "ttr1_s", "uvtr2_pu",
           "ttr2_s")
# Exponents must be positive so that both running curves meet at Vbrk.
_POSITIVE = ("tth_s", "vstall_pu", "vbrk_pu", "vrst_pu", "np1", "nq1", "np2", "nq2")
_FRACTIONS = ("frst", "fuvr")


def _bad(key: str, value: object, why: str) -> InputError:
    return InputError(f"ACMTBLU1: {why}", field=key, value=value)


def pack_acmotor_params(params: dict) -> np.ndarray:
    """Check the 35 ACMTBLU1 parameters and pack them into a float64 array (columns ``P_*``).

    ``params`` must have exactly the keys of ``PARAM_KEYS``. CompLF = 0 is kept as 0 here and
    read as 1.0 by ``init_acmotor``. Raises ValueError (``InputError``) naming the key and the
    value for a missing or extra key, a non-number, a non-finite number, a negative time,
    voltage, impedance or load factor, a non-positive Tth, Vstall, Vbrk, Vrst or exponent,
    CompPF outside (0, 1], Frst or Fuvr outside [0, 1], Rstall = Xstall = 0, Vstall >= Vbrk,
    or a load-factor adjustment that makes the adjusted voltages non-positive.
    """
    missing = [k for k in PARAM_KEYS if k not in params]
    if missing:
        raise _bad(missing[0], None, f"missing parameter {missing[0]!r}")
    extra = sorted(k for k in params if k not in PARAM_KEYS)
    if extra:
        raise _bad(str(extra[0]), params[extra[0]], f"unknown parameter {extra[0]!r}")
    par = np.empty(N_PAR)
    for col, key in enumerate(PARAM_KEYS):
        value = params[key]
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise _bad(key, value, "must be a number")
        value = float(value)
        if not math.isfinite(value):
            raise _bad(key, value, "must be finite")
        if key in _NONNEG and value < 0.0:
            raise _bad(key, value, "must be >= 0")
        if key in _POSITIVE and value <= 0.0:
            raise _bad(key, value, "must be > 0")
        if key in _FRACTIONS and not 0.0 <= value <= 1.0:
            raise _bad(key, value, "a fraction must lie in [0, 1]")
        if key == "comp_pf" and not 0.0 < value <= 1.0:
            raise _bad(key, value, "a power factor must lie in (0, 1]")
        par[col] = value
    if par[P_RSTALL] == 0.0 and par[P_XSTALL] == 0.0:
        raise _bad("rstall_pu", 0.0, "rstall_pu and xstall_pu cannot both be 0")
    if par[P_VSTALL] >= par[P_VBRK]:
        raise _bad("vstall_pu", par[P_VSTALL], f"must be below vbrk_pu = {par[P_VBRK]}")
    if _lf_adjust(par) <= 0.0:
        raise _bad("lfadj", par[P_LFADJ], "makes the adjusted Vstall and Vbrk non-positive")
    return par


def _load_factor(par: np.ndarray) -> float:
    return par[P_COMP_LF] if par[P_COMP_LF] != 0.0 else 1.0


def _lf_adjust(par: np.ndarray) -> float:
    return 1.0 + par[P_LFADJ] * (_load_factor(par) - 1.0)


# ---- curves ------------------------------------------------------------------------------
# The curve functions run in every Newton evaluation of the network; they are inlined into
# their callers (forceinline), which spares passing their array arguments as structures.
@njit(cache=True, _nrt=False, forceinline=True)
def _pow_slope(x, n):
    """x**n and its derivative for x >= 0, n > 0.

    At x = 0 the slope is 1 for n = 1 and 0 otherwise; for n < 1 the true one-sided slope is
    infinite, and 0 keeps a Newton block finite at that single point.
    """
    if x > 0.0:
        # The WECC default exponents of region I are 1 and 2, where pow costs more than the
        # whole rest of the curve.
        if n == 1.0:
            return x, 1.0
        if n == 2.0:
            return x * x, 2.0 * x
        xn = x ** n
        return xn, n * xn / x
    return 0.0, 1.0 if n == 1.0 else 0.0


@njit(cache=True, _nrt=False, forceinline=True)
def _bracket(v_pu, cst, region):
    """P and Q of a running part (motor base, before frequency factors) and dP/dV, dQ/dV,
    for V inside the interval of ``region`` (REGION_I or REGION_II)."""
    if region == REGION_I:
        xp, sp = _pow_slope(v_pu - cst[C_VBRK], cst[C_NP1])
        xq, sq = _pow_slope(v_pu - cst[C_VBRK], cst[C_NQ1])
        return (cst[C_P0] + cst[C_KP1] * xp, cst[C_Q0] + cst[C_KQ1] * xq,
                cst[C_KP1] * sp, cst[C_KQ1] * sq)
    xp, sp = _pow_slope(cst[C_VBRK] - v_pu, cst[C_NP2])
    xq, sq = _pow_slope(cst[C_VBRK] - v_pu, cst[C_NQ2])
    return (cst[C_P0] + cst[C_KP2] * xp, cst[C_Q0] + cst[C_KQ2] * xq,
            -cst[C_KP2] * sp, -cst[C_KQ2] * sq)


@njit(cache=True, _nrt=False, forceinline=True)
def _part_admittance(v_pu, cst, region, running, fp, fq):
    """(g, b, dg/dV, db/dV) of one part on the motor base, where its power is (g + jb) V^2.

    Working in admittance form keeps every quantity finite at V = 0. Regions I and II meet
    continuously at V'brk, so the running curve follows V across that boundary inside a
    network iteration; only the jump into region III (Q is discontinuous at Vstallbrk)
    waits for the post-step re-classification.
    """
    if running == 0.0 or region == REGION_III:
        return cst[C_GST], cst[C_BST], 0.0, 0.0
    region = REGION_I if v_pu >= cst[C_VBRK] else REGION_II
    if region == REGION_I:
        v_lo = cst[C_VBRK]
        v_hi = np.inf
    else:
        v_lo = cst[C_VSTALLBRK]
        v_hi = cst[C_VBRK]
    if v_pu < v_lo or v_pu > v_hi:
        v_end = v_lo if v_pu < v_lo else v_hi
        p, q, _, _ = _bracket(v_end, cst, region)
        return p * fp / v_end ** 2, q * fq / v_end ** 2, 0.0, 0.0
    p, q, dp, dq = _bracket(v_pu, cst, region)
    g = p * fp / v_pu ** 2
    b = q * fq / v_pu ** 2
    return g, b, dp * fp / v_pu ** 2 - 2.0 * g / v_pu, dq * fq / v_pu ** 2 - 2.0 * b / v_pu


@njit(cache=True, _nrt=False, forceinline=True)
def _motor_admittance(v_mag_pu, cst, state, freq_dev_pu):
    """(g, b, dg/dV, db/dV) of the motor aggregate in system pu (power (g + jb) V^2),
    without Y_comp."""
    fp = 1.0 + cst[C_KPF] * freq_dev_pu
    fq = 1.0 + cst[C_KQF] * freq_dev_pu
    region = int(state[S_REGION])
    ga, ba, dga, dba = _part_admittance(v_mag_pu, cst, region, state[S_RUN_A], fp, fq)
    if state[S_RUN_B] == state[S_RUN_A]:  # the same curve: spare its power-law evaluations
        gb, bb, dgb, dbb = ga, ba, dga, dba
    else:
        gb, bb, dgb, dbb = _part_admittance(v_mag_pu, cst, region, state[S_RUN_B], fp, fq)
    wa = (1.0 - cst[C_FRST]) * state[S_FTH_A]
    wb = cst[C_FRST] * state[S_FTH_B]
    k = cst[C_CMS] * state[S_FON] * state[S_KUV] * contactor_seen(cst, state)
    return (k * (wa * ga + wb * gb), k * (wa * ba + wb * bb),
            k * (wa * dga + wb * dgb), k * (wa * dba + wb * dbb))


@njit(cache=True, _nrt=False, forceinline=True)
def _record_admittance(v_mag_pu, cst, state, freq_dev_pu):
    """Equivalent admittance I / V of the record (motor plus F_on Y_comp) and its d/d|V|."""
    g, b, dg, db = _motor_admittance(v_mag_pu, cst, state, freq_dev_pu)
    y = (g - 1j * b) + state[S_FON] * (cst[C_YCOMP_RE] + 1j * cst[C_YCOMP_IM])
    return y, dg - 1j * db


@njit(cache=True)
def acmotor_current(v, cst, state, freq_dev_pu):
    """Current (system pu, network into load) of the motor record at terminal voltage ``v``.

    Includes the mismatch shunt F_on Y_comp, so this is the record's only network injection
    (with a minus sign). Region, flags and fractions are frozen at their state values.
    ``freq_dev_pu`` is f_m - 1: pass ``state[S_FM] - 1`` or the integrator's stage value of
    f_m, so continuous stage states need not be written into ``state``.
    """
    y, _ = _record_admittance(magnitude(v), cst, state, freq_dev_pu)
    return y * v


@njit(cache=True, _nrt=False, forceinline=True)
def acmotor_current_and_jacobian(v, cst, state, freq_dev_pu):
    """``acmotor_current`` and its real 2x2 block dI/d(Vr, Vi) (docs/models.md 7.2 Method B)
    from one evaluation of the motor curves, for the network Newton iteration.

    Returns (I, dRe I/dVr, dRe I/dVi, dIm I/dVr, dIm I/dVi), with everything frozen as in
    ``acmotor_current``.
    """
    v_mag = magnitude(v)
    y, dy = _record_admittance(v_mag, cst, state, freq_dev_pu)
    d_vr = y
    d_vi = 1j * y
    if v_mag > 0.0:
        d_vr += v * dy * (v.real / v_mag)
        d_vi += v * dy * (v.imag / v_mag)
    return y * v, d_vr.real, d_vi.real, d_vr.imag, d_vi.imag


@njit(cache=True)
def acmotor_current_jacobian(v, cst, state, freq_dev_pu):
    """Real 2x2 block dI/d(Vr, Vi) of ``acmotor_current``: (dRe I/dVr, dRe I/dVi,
    dIm I/dVr, dIm I/dVi)."""
    _, d_rr, d_ri, d_ir, d_ii = acmotor_current_and_jacobian(v, cst, state, freq_dev_pu)
    return d_rr, d_ri, d_ir, d_ii


@njit(cache=True)
def acmotor_power(v, cst, state, freq_dev_pu):
    """Complex power S = P + jQ (system pu, consumed) of the record, motor plus F_on Y_comp."""
    v_mag = magnitude(v)
    y, _ = _record_admittance(v_mag, cst, state, freq_dev_pu)
    return y.conjugate() * v_mag**2


@njit(cache=True)
def acmotor_motor_power(v, cst, state, freq_dev_pu):
    """Complex power (system pu, consumed) of the motor aggregate alone, without Y_comp."""
    v_mag = magnitude(v)
    g, b, _, _ = _motor_admittance(v_mag, cst, state, freq_dev_pu)
    return (g + 1j * b) * v_mag**2


# ---- continuous states -------------------------------------------------------------------
@njit(cache=True, _nrt=False, forceinline=True)
def _heat_gridpack(v_mag_pu, cst, state):
    """The heating inputs I^2 Rstall of parts A and B as GridPACK's acmotor.cpp computes them
    (predictor and corrector, GridOPTICS/GridPACK bea5ce1a; docs/models.md 6.6).

    A stalled part: |Y_st| V, as WECC. A running part A: |S| / V with S its power at the last
    post-step (``state[S_SA_POST]``) and V the present |V|, so that a voltage collapse within
    a step (a fault) divides the pre-fault |S| by a voltage near 0 and the temperature jumps far
    above Th2t. A running part B: 0 (GridPACK assigns its current to A's variable).
    """
    y2 = cst[C_GST] ** 2 + cst[C_BST] ** 2
    if state[S_RUN_A] == 0.0:
        heat_a = y2 * v_mag_pu ** 2 * cst[C_RSTALL]
    else:
        heat_a = (state[S_SA_POST] / max(v_mag_pu, _THERMAL_V_FLOOR_PU)) ** 2 * cst[C_RSTALL]
    heat_b = 0.0 if state[S_RUN_B] != 0.0 else y2 * v_mag_pu ** 2 * cst[C_RSTALL]
    return heat_a, heat_b


@njit(cache=True, _nrt=False, forceinline=True)
def _part_current_sq(v_mag_pu, cst, region, running, fp, fq):
    """Squared current of one part (motor base), the heating input of its thermal lag."""
    g, b, _, _ = _part_admittance(v_mag_pu, cst, region, running, fp, fq)
    return (g * g + b * b) * v_mag_pu ** 2


@njit(cache=True, _nrt=False)
def acmotor_derivatives(v_mag_pu, cst, state, f_bus_pu, out):
    """Write d state[k] / dt for the continuous states k < N_CONT into ``out[k]``.

    ``v_mag_pu`` is the unfiltered terminal magnitude (it also drives the thermal current),
    ``f_bus_pu`` the bus frequency in pu of nominal. A zero Tv or Tf makes that measurement
    algebraic: its derivative is 0 and ``acmotor_post_step`` sets it.
    """
    _, out[S_VM] = lag(state[S_VM], v_mag_pu, cst[C_TV])
    _, out[S_FM] = lag(state[S_FM], f_bus_pu, cst[C_TF])
    fp = 1.0 + cst[C_KPF] * (state[S_FM] - 1.0)
    fq = 1.0 + cst[C_KQF] * (state[S_FM] - 1.0)
    region = int(state[S_REGION])
    if cst[C_THERMAL_GRIDPACK] != 0.0:
        heat_a, heat_b = _heat_gridpack(v_mag_pu, cst, state)
    else:
        heat_a = _part_current_sq(v_mag_pu, cst, region, state[S_RUN_A], fp, fq) * cst[C_RSTALL]
        if state[S_RUN_B] == state[S_RUN_A]:  # the same curve, as in _motor_admittance
            heat_b = heat_a
        else:
            heat_b = (_part_current_sq(v_mag_pu, cst, region, state[S_RUN_B], fp, fq)
                      * cst[C_RSTALL])
    _, out[S_THA] = lag(state[S_THA], heat_a, cst[C_TTH])
    _, out[S_THB] = lag(state[S_THB], heat_b, cst[C_TTH])


# ---- discrete logic ----------------------------------------------------------------------
@njit(cache=True, _nrt=False)
def _ramp(x, lo, hi):
    """clip((x - lo) / (hi - lo), 0, 1); a step at hi when the ramp has no width."""
    if hi > lo:
        return clip((x - lo) / (hi - lo), 0.0, 1.0)
    return 1.0 if x >= hi else 0.0


@njit(cache=True, _nrt=False)
def _classify(v_mag_pu, cst):
    if v_mag_pu >= cst[C_VBRK]:
        return REGION_I
    if v_mag_pu > cst[C_VSTALLBRK]:
        return REGION_II
    return REGION_III


@njit(cache=True, _nrt=False)
def _stall_restart(v_mag_pu, dt_s, cst, state):
    # Part A never restarts, so by default the stall timer stops once A has stalled and a
    # restarted B cannot stall again (GridPACK / InterPSS behaviour).
    stall_watch = state[S_RUN_A] != 0.0 or (cst[C_B_RESTALL] != 0.0 and state[S_RUN_B] != 0.0)
    if stall_watch:
        if v_mag_pu < cst[C_VSTALL]:
            state[S_T_STALL] += dt_s
        else:
            state[S_T_STALL] = 0.0
        if state[S_T_STALL] > cst[C_TSTALL] + _T_EPS_S:
            state[S_RUN_A] = 0.0
            state[S_RUN_B] = 0.0
            state[S_T_STALL] = 0.0
            state[S_T_RESTART] = 0.0
    if state[S_RUN_B] == 0.0 and cst[C_FRST] > 0.0:
        if v_mag_pu > cst[C_VRST]:
            state[S_T_RESTART] += dt_s
        else:
            state[S_T_RESTART] = 0.0
        if state[S_T_RESTART] > cst[C_TRESTART] + _T_EPS_S:
            state[S_RUN_B] = 1.0
            state[S_T_RESTART] = 0.0


@njit(cache=True, _nrt=False)
def _thermal_trip(cst, state):
    # min() form: thermally tripped motors do not reconnect when they cool down.
    if cst[C_THERMAL_ON] == 0.0:
        return
    if cst[C_THERMAL_GRIDPACK] != 0.0:
        _thermal_trip_gridpack(cst, state)
        return
    span = cst[C_TH2T] - cst[C_TH1T]
    left_a = clip((cst[C_TH2T] - state[S_THA]) / span, 0.0, 1.0)
    left_b = clip((cst[C_TH2T] - state[S_THB]) / span, 0.0, 1.0)
    state[S_FTH_A] = min(state[S_FTH_A], left_a)
    state[S_FTH_B] = min(state[S_FTH_B], left_b)


@njit(cache=True, _nrt=False)
def _thermal_trip_gridpack(cst, state):
    """GridPACK's trip fractions: set only while the part is stalled and above Th1t, to
    max(0, (Th2t - theta) / (Th2t - Th1t)), without the min() (a part may come back as it
    cools)."""
    span = cst[C_TH2T] - cst[C_TH1T]
    if state[S_RUN_A] == 0.0 and state[S_THA] > cst[C_TH1T]:
        state[S_FTH_A] = max(0.0, (cst[C_TH2T] - state[S_THA]) / span)
    if state[S_RUN_B] == 0.0 and state[S_THB] > cst[C_TH1T]:
        state[S_FTH_B] = max(0.0, (cst[C_TH2T] - state[S_THB]) / span)


@njit(cache=True, _nrt=False)
def _running_power_a(v_mag_pu, cst, state, f_bus_pu):
    """|P + jQ| (motor base) of part A's running curve at ``v_mag_pu`` in the region that
    voltage lies in, the frequency factors at the bus frequency (GridPACK's PA, QA)."""
    fp = 1.0 + cst[C_KPF] * (f_bus_pu - 1.0)
    fq = 1.0 + cst[C_KQF] * (f_bus_pu - 1.0)
    g, b, _, _ = _part_admittance(v_mag_pu, cst, _classify(v_mag_pu, cst), 1.0, fp, fq)
    return math.sqrt(g * g + b * b) * v_mag_pu ** 2


@njit(cache=True, _nrt=False)
def _contactor_fraction(vm_pu, v_mem_pu, k_prev, cst):
    """Fraction still connected at measured voltage ``vm_pu``, with the memory ``v_mem_pu``
    and the fraction ``k_prev`` of the last post-step (docs/models.md 6.7).

    WECC (the default): the memory V_min fixes the fraction that dropped out; while
    recovering, only that fraction recloses (along the reclose ramp), instead of following
    the dropout ramp back. GridPACK: ``_contactor_fraction_gridpack``.
    """
    if cst[C_CONTACTOR_GRIDPACK] != 0.0:
        return _contactor_fraction_gridpack(vm_pu, v_mem_pu, k_prev, cst)
    v_min = min(v_mem_pu, vm_pu)
    if vm_pu >= cst[C_VC1ON]:
        return 1.0
    if vm_pu <= v_min:
        return _ramp(vm_pu, cst[C_VC2OFF], cst[C_VC1OFF])
    f_trip = 1.0 - _ramp(v_min, cst[C_VC2OFF], cst[C_VC1OFF])
    return 1.0 - f_trip + f_trip * _ramp(vm_pu, cst[C_VC2ON], cst[C_VC1ON])


@njit(cache=True, _nrt=False)
def _contactor_fraction_gridpack(vm_pu, v_mem_pu, k_prev, cst):
    """GridPACK's contactor (``AcmotorLoad::dynamicload_post_process`` in acmotor.cpp,
    GridOPTICS/GridPACK bea5ce1a), written with a voltage memory M in place of its tripped
    fraction: M <- V_m while V_m < Vc1off, else M is kept; f_trip = 1 - r_off(M), and

        K = 1                             V_m >= Vc1on
        K = 1 - f_trip (1 - r_on(V_m))    Vc2on <= V_m < Vc1on
        K = 1 - f_trip = r_off(V_m)       V_m < Vc2on and V_m < Vc1off
        K = k_prev                        Vc1off <= V_m < Vc2on (GridPACK: "no change")

    Unlike WECC's, the tripped fraction follows the dropout ramp whenever V_m lies below
    Vc1off, rising too, so a recovering motor reconnects along the dropout ramp before the
    reclose ramp starts; and M is not reset above Vc1on, so a later excursion into the
    reclose band trips the fraction of the last dip again.
    """
    v_mem = vm_pu if vm_pu < cst[C_VC1OFF] else v_mem_pu
    f_trip = 1.0 - _ramp(v_mem, cst[C_VC2OFF], cst[C_VC1OFF])
    if vm_pu >= cst[C_VC1ON]:
        return 1.0
    if vm_pu >= cst[C_VC2ON]:
        return 1.0 - f_trip * (1.0 - _ramp(vm_pu, cst[C_VC2ON], cst[C_VC1ON]))
    if vm_pu < cst[C_VC1OFF]:
        return _ramp(vm_pu, cst[C_VC2OFF], cst[C_VC1OFF])  # = 1 - f_trip, as M = V_m here
    return k_prev


@njit(cache=True, _nrt=False)
def _contactor_memory(vm_pu, v_mem_pu, cst):
    """The contactor memory after a post-step at ``vm_pu`` (see ``_contactor_fraction``)."""
    if cst[C_CONTACTOR_GRIDPACK] != 0.0:
        return vm_pu if vm_pu < cst[C_VC1OFF] else v_mem_pu
    return vm_pu if vm_pu >= cst[C_VC1ON] else min(v_mem_pu, vm_pu)


@njit(cache=True, _nrt=False)
def _contactor(vm_pu, cst, state):
    state[S_KCON] = _contactor_fraction(vm_pu, state[S_VMIN], state[S_KCON], cst)
    state[S_VMIN] = _contactor_memory(vm_pu, state[S_VMIN], cst)


@njit(cache=True, _nrt=False)
def contactor_seen(cst, state):
    """The contactor fraction the network sees.

    Once per step (the default, as in PSS/E and GridPACK): the fraction that
    ``acmotor_post_step`` set at the end of the last step. Convergent: the fraction at
    ``state[S_VM]``, which the engine keeps at the integrator's stage value, so that the
    fraction follows V_m within the step instead of lagging it by one step. The memory
    can wait for ``acmotor_post_step``: updating it leaves this fraction unchanged (under
    either contactor rule).
    """
    if cst[C_CONVERGENT] != 0.0:
        return _contactor_fraction(state[S_VM], state[S_VMIN], state[S_KCON], cst)
    return state[S_KCON]


@njit(cache=True, _nrt=False)
def _uv_relay(vm_pu, dt_s, cst, state):
    # Both stages trip the same fraction F_uvr (not cumulative), latched.
    if cst[C_FUVR] <= 0.0:
        return
    state[S_T_UV1] = state[S_T_UV1] + dt_s if vm_pu < cst[C_UVTR1] else 0.0
    state[S_T_UV2] = state[S_T_UV2] + dt_s if vm_pu < cst[C_UVTR2] else 0.0
    if (state[S_T_UV1] > cst[C_TTR1] + _T_EPS_S) or (state[S_T_UV2] > cst[C_TTR2] + _T_EPS_S):
        state[S_KUV] = 1.0 - cst[C_FUVR]


@njit(cache=True, _nrt=False)
def acmotor_post_step(v_mag_pu, dt_s, cst, state, f_bus_pu):
    """Discrete update after an accepted step of length ``dt_s`` with the converged |V|.

    Order (docs/models.md 6.5 to 6.8): algebraic measurements (Tv = 0: V_m = |V|; Tf = 0:
    f_m = f_bus), region re-classification, stall timer and latching stall of A and B,
    restart of B, thermal trip fractions, contactor (on V_m), UV relay (on V_m).
    Returns True when something ``acmotor_current`` reads from ``state`` changed (region,
    run flags, fractions), i.e. when the network solution at the same states must be redone.
    """
    before = (state[S_REGION], state[S_RUN_A], state[S_RUN_B], state[S_FTH_A],
              state[S_FTH_B], contactor_seen(cst, state), state[S_KUV])
    if cst[C_TV] <= 0.0:
        state[S_VM] = v_mag_pu
    if cst[C_TF] <= 0.0:
        state[S_FM] = f_bus_pu
    state[S_REGION] = _classify(v_mag_pu, cst)
    _stall_restart(v_mag_pu, dt_s, cst, state)
    _thermal_trip(cst, state)
    _contactor(state[S_VM], cst, state)
    _uv_relay(state[S_VM], dt_s, cst, state)
    if cst[C_THERMAL_GRIDPACK] != 0.0:
        state[S_SA_POST] = _running_power_a(v_mag_pu, cst, state, f_bus_pu)
    after = (state[S_REGION], state[S_RUN_A], state[S_RUN_B], state[S_FTH_A],
             state[S_FTH_B], contactor_seen(cst, state), state[S_KUV])
    return before != after


@njit(cache=True, _nrt=False)
def acmotor_reclassify(v_mag_pu, cst, state):
    """Set the running region from |V| alone (the region part of ``acmotor_post_step``,
    no timer advanced); True when it changed.

    The convergent logic calls it at t+ after an event (fault switched, load shed), so that
    the region matches the voltage the event left instead of the one before it for a step.
    """
    region = float(_classify(v_mag_pu, cst))
    if region == state[S_REGION]:
        return False
    state[S_REGION] = region
    return True


@njit(cache=True, _nrt=False)
def measured_voltage_after(vm_pu, v0_pu, v1_pu, h_s, cst):
    """V_m after a step ``h_s``, exact for a terminal |V| going linearly from ``v0_pu`` to
    ``v1_pu`` over the step: the convergent logic's integration of the lag Tv.

    With Tv = 20 ms and a 5-ms step, modified Euler misses about 1 % of the gap to |V| per
    step after a voltage jump, and the steep reclose ramp of the contactor (10 per pu)
    turns that into the largest error of a 5-ms step after fault clearing.
    Tv = 0 (algebraic): ``v1_pu``.
    """
    if cst[C_TV] <= 0.0:
        return v1_pu
    a = h_s / cst[C_TV]
    e = math.exp(-a)
    return e * vm_pu + (1.0 - e) * v0_pu + (v1_pu - v0_pu) * (1.0 - (1.0 - e) / a)


@njit(cache=True)
def acmotor_shed(cst, state, fraction):
    """Shed ``fraction`` of the record: F_on <- clip(F_on - fraction, 0, 1).

    F_on scales the motor power and Y_comp alike, so the whole record (one injection, see
    ``acmotor_current``) drops by ``fraction`` of its unshed value from the next network
    solution on; states and timers are untouched. ``cst`` is not needed and is taken so that
    every kernel has the (cst, state) calling convention. Returns the decrease of F_on
    actually applied (after clamping); the shed MW is that times the unshed motor P.
    """
    f_on = state[S_FON]
    state[S_FON] = clip(f_on - fraction, 0.0, 1.0)
    return f_on - state[S_FON]


# ---- initialisation ----------------------------------------------------------------------
def _classify_running(v_pu: float, v_brk: float) -> int:
    return REGION_I if v_pu >= v_brk else REGION_II


def _find_vstallbrk(p0: float, g_st: float, v_brk: float, v_stall: float, kp2: float,
                    np2: float) -> float:
    """Lowest V in [0.4, V'stall] where region-II P no longer exceeds the locked-rotor P
    (docs/models.md 6.3 item 6), by bisection; V'stall if there is none."""
    def excess(v):
        return p0 + kp2 * (v_brk - v) ** np2 - g_st * v * v

    lo, hi = _VSTALLBRK_LOW_PU, v_stall
    if hi <= lo or excess(hi) > 0.0:
        return v_stall
    if excess(lo) <= 0.0:
        return lo
    while hi - lo > _VSTALLBRK_TOL_PU:
        mid = 0.5 * (lo + hi)
        if excess(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return hi


def set_contactor_rule(cst: np.ndarray, rule: str) -> None:
    """Select the contactor rule of motor records (``cst`` one record's constants or rows of
    them): "wecc" (docs/models.md 6.7, the default) or "gridpack" (GridPACK's acmotor.cpp,
    ``_contactor_fraction_gridpack``). Raises ValueError (``InputError``) for another rule."""
    if rule not in CONTACTOR_RULES:
        raise InputError(f"ACMTBLU1: must be one of {', '.join(CONTACTOR_RULES)}",
                         field="contactor_rule", value=rule)
    cst[..., C_CONTACTOR_GRIDPACK] = 1.0 if rule == "gridpack" else 0.0


def set_thermal_rule(cst: np.ndarray, rule: str) -> None:
    """Select the thermal protection of motor records (``cst`` one record's constants or rows
    of them): "wecc" (docs/models.md 6.6, the default) or "gridpack" (GridPACK's acmotor.cpp:
    ``_heat_gridpack``, ``_thermal_trip_gridpack``). Raises ValueError (``InputError``) for
    another rule."""
    if rule not in THERMAL_RULES:
        raise InputError(f"ACMTBLU1: must be one of {', '.join(THERMAL_RULES)}",
                         field="motor_thermal", value=rule)
    cst[..., C_THERMAL_GRIDPACK] = 1.0 if rule == "gridpack" else 0.0


def init_acmotor(par: np.ndarray, p_mw: float, q_mvar: float, v0_pu: float, base_mva: float,
                 q0_rule: str = "a", b_restall: bool = False,
                 convergent: bool = False, contactor_rule: str = "wecc",
                 thermal_rule: str = "wecc") -> tuple[np.ndarray, np.ndarray]:
    """Constants (columns ``C_*``) and initial state (columns ``S_*``) of one motor record.

    The motor takes the full P of the load record (``p_mw``); ``q_mvar`` is matched through
    the shunt Y_comp, so the record's S at ``v0_pu`` is reproduced exactly. ``q0_rule``:
    "a" (WECC/PowerWorld, CompPF holds at V = 1, default) or "b" (GridPACK, CompPF holds at
    V0). ``b_restall`` gives a restarted part B its own stall timer (off by default, as in
    GridPACK and InterPSS). ``convergent`` selects the convergent motor logic
    (``C_CONVERGENT``; off: once per step, as in PSS/E). ``contactor_rule``: "wecc"
    (default) or "gridpack" (``set_contactor_rule``); ``thermal_rule`` likewise
    (``set_thermal_rule``). Warns when V0 < V'brk, where P0
    and Q0 come from the region-II curve. Raises ValueError for a bad argument.
    """
    par = np.asarray(par, dtype=np.float64)
    if par.shape != (N_PAR,):
        raise ValueError(f"ACMTBLU1: par must have shape ({N_PAR},), not {par.shape}")
    for name, value in (("p_mw", p_mw), ("v0_pu", v0_pu), ("base_mva", base_mva)):
        if not (math.isfinite(value) and value > 0.0):
            raise InputError("ACMTBLU1: must be finite and > 0", field=name, value=value)
    if not math.isfinite(q_mvar):
        raise InputError("ACMTBLU1: must be finite", field="q_mvar", value=q_mvar)
    if q0_rule not in ("a", "b"):
        raise InputError("ACMTBLU1: must be 'a' or 'b'", field="q0_rule", value=q0_rule)

    lf = _load_factor(par)
    s_m = p_mw / lf
    tan_phi = math.tan(math.acos(par[P_COMP_PF]))
    v_stall = par[P_VSTALL] * _lf_adjust(par)
    v_brk = par[P_VBRK] * _lf_adjust(par)
    if v0_pu < v_brk:
        warnings.warn(f"ACMTBLU1: V0 = {v0_pu} pu is below V'brk = {v_brk} pu; P0 and Q0 "
                      "are taken from the region-II curve", RuntimeWarning, stacklevel=2)
    z2 = par[P_RSTALL] ** 2 + par[P_XSTALL] ** 2
    g_st = par[P_RSTALL] / z2
    b_st = par[P_XSTALL] / z2
    c_ms = s_m / base_mva

    vc2off = par[P_VC2OFF]
    if vc2off > par[P_VC1OFF]:
        warnings.warn("ACMTBLU1: vc2off_pu > vc1off_pu; vc2off_pu set to 0", RuntimeWarning,
                      stacklevel=2)
        vc2off = 0.0
    vc2on = par[P_VC2ON]
    if vc2on > par[P_VC1ON]:
        warnings.warn("ACMTBLU1: vc2on_pu > vc1on_pu; vc2on_pu set to vc1on_pu - 0.1",
                      RuntimeWarning, stacklevel=2)
        vc2on = par[P_VC1ON] - 0.1

    cst = np.zeros(N_CST)
    cst[C_SM_MVA] = s_m
    cst[C_CMS] = c_ms
    cst[C_PINIT] = lf
    cst[C_TANPHI] = tan_phi
    cst[C_V0] = v0_pu
    cst[C_VSTALL] = v_stall
    cst[C_VBRK] = v_brk
    cst[C_GST] = g_st
    cst[C_BST] = b_st
    cst[C_RSTALL] = par[P_RSTALL]
    cst[C_YA_RE] = c_ms * g_st
    cst[C_YA_IM] = -c_ms * b_st
    for c_col, p_col in ((C_TSTALL, P_TSTALL), (C_TRESTART, P_TRESTART), (C_TV, P_TV),
                         (C_TF, P_TF), (C_KP1, P_KP1), (C_NP1, P_NP1), (C_KQ1, P_KQ1),
                         (C_NQ1, P_NQ1), (C_KP2, P_KP2), (C_NP2, P_NP2), (C_KQ2, P_KQ2),
                         (C_NQ2, P_NQ2), (C_FRST, P_FRST), (C_VRST, P_VRST),
                         (C_KPF, P_CMPKPF), (C_KQF, P_CMPKQF), (C_VC1OFF, P_VC1OFF),
                         (C_VC1ON, P_VC1ON), (C_TTH, P_TTH), (C_TH1T, P_TH1T),
                         (C_TH2T, P_TH2T), (C_FUVR, P_FUVR), (C_UVTR1, P_UVTR1),
                         (C_TTR1, P_TTR1), (C_UVTR2, P_UVTR2), (C_TTR2, P_TTR2)):
        cst[c_col] = par[p_col]
    cst[C_VC2OFF] = vc2off
    cst[C_VC2ON] = vc2on
    cst[C_THERMAL_ON] = 1.0 if 0.0 < par[P_TH1T] < par[P_TH2T] else 0.0
    cst[C_B_RESTALL] = 1.0 if b_restall else 0.0
    cst[C_CONVERGENT] = 1.0 if convergent else 0.0
    set_contactor_rule(cst, contactor_rule)
    set_thermal_rule(cst, thermal_rule)

    # C_P0 and C_Q0 are still 0, so _bracket gives the bare K (V - V'brk)^N terms, from the
    # region the voltage lies in.
    v_q = 1.0 if q0_rule == "a" else v0_pu
    p_term = _bracket(v0_pu, cst, _classify_running(v0_pu, v_brk))[0]
    q_term = _bracket(v_q, cst, _classify_running(v_q, v_brk))[1]
    cst[C_P0] = lf - p_term
    cst[C_Q0] = lf * tan_phi - q_term
    cst[C_VSTALLBRK] = _find_vstallbrk(cst[C_P0], g_st, v_brk, v_stall, par[P_KP2], par[P_NP2])

    state = np.zeros(N_STATE)
    state[S_VM] = v0_pu
    state[S_FM] = 1.0
    state[S_REGION] = _classify(v0_pu, cst)
    for col in (S_RUN_A, S_RUN_B, S_FTH_A, S_FTH_B, S_KCON, S_KUV, S_FON):
        state[col] = 1.0
    state[S_VMIN] = v0_pu
    theta0 = _part_current_sq(v0_pu, cst, int(state[S_REGION]), 1.0, 1.0, 1.0) * par[P_RSTALL]
    state[S_THA] = theta0
    state[S_THB] = theta0
    state[S_SA_POST] = _running_power_a(v0_pu, cst, state, 1.0)

    # Y_comp from the model's own S at V0 (Y_comp is still 0 here), so the record is matched
    # exactly even when V0 lies outside region I.
    s_rec = complex(p_mw, q_mvar) / base_mva
    s_m0 = complex(acmotor_motor_power(complex(v0_pu, 0.0), cst, state, 0.0))
    y_comp = (s_rec - s_m0).conjugate() / v0_pu ** 2
    cst[C_YCOMP_RE] = y_comp.real
    cst[C_YCOMP_IM] = y_comp.imag
    return cst, state
