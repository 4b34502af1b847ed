"""Turbine-governors TGOV1, IEEEG1, GAST and IEESGO as Numba kernels (docs/models.md section 5).

Input: the machine's speed deviation dw (pu) and the reference pref set by init. Output: the
mechanical power Pm in pu on the machine's MBASE, from <model>_pm (it may depend on dw and
pref directly when a lag has T = 0 or through turbine damping).

Common rules: every lag starts at its input, the reference absorbs the initial Pm0, and a
lag with T = 0 passes its input through (its state is frozen at its initial value and
ignored). Limits the initial point violates are widened for the run and flagged. The limits
in force are kept in the *_RUN columns so init can be repeated on a new operating point.
Non-windup limited states are frozen in the derivative and must be clipped after each
explicit stage with <model>_clip_states (IEESGO has only a static clamp and needs none).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence

import numpy as np
from numba import njit

# Kernels on the stepping path are compiled with _nrt=False (no reference counting; see
# safeshed.sim.model): they take arrays from their caller and do not allocate.
from safeshed.sim.blocks import (
    RULE_FINITE,
    RULE_NON_NEGATIVE,
    RULE_POSITIVE,
    bad_value,
    clip,
    deadband,
    lag,
    lead_lag,
    nonwindup_lag,
    nonwindup_rate,
    piecewise_linear,
    read_records,
    zero_small_lags,
)

# ---------------------------------------------------------------------------------------------
# TGOV1

TGOV1_R_PU = 0
TGOV1_T1_S = 1
TGOV1_VMAX_PU = 2
TGOV1_VMIN_PU = 3
TGOV1_T2_S = 4
TGOV1_T3_S = 5
TGOV1_DT_PU = 6
TGOV1_VMAX_RUN_PU = 7  # limits in force, set by tgov1_init
TGOV1_VMIN_RUN_PU = 8
TGOV1_N_PARAMS = 9

TGOV1_X1_PU = 0  # valve position (non-windup lag T1)
TGOV1_X2_PU = 1  # reheater lead-lag T2/T3 state
TGOV1_N_STATES = 2

TGOV1_FLAG_V_WIDENED = 1
TGOV1_FLAG_MESSAGES = {
    TGOV1_FLAG_V_WIDENED: "Pm0 outside [VMIN, VMAX]: limits widened to it for the run",
}

_TGOV1_SPEC = (
    ("r", TGOV1_R_PU, RULE_POSITIVE),
    ("t1_s", TGOV1_T1_S, RULE_NON_NEGATIVE),
    ("vmax_pu", TGOV1_VMAX_PU, RULE_FINITE),
    ("vmin_pu", TGOV1_VMIN_PU, RULE_FINITE),
    ("t2_s", TGOV1_T2_S, RULE_NON_NEGATIVE),
    ("t3_s", TGOV1_T3_S, RULE_NON_NEGATIVE),
    ("dt", TGOV1_DT_PU, RULE_FINITE),
)


def pack_tgov1(records: Sequence[Mapping[str, object]], min_lag_s: float = 0.0) -> np.ndarray:
    """TGOV1 parameter table [n, TGOV1_N_PARAMS]; T1, T3 below min_lag_s become 0 (warned)."""
    model = "TGOV1"
    table = read_records(model, records, _TGOV1_SPEC, TGOV1_N_PARAMS)
    _check_order(model, table, "vmin_pu", TGOV1_VMIN_PU, "vmax_pu", TGOV1_VMAX_PU)
    zero_small_lags(model, table, {"t1_s": TGOV1_T1_S, "t3_s": TGOV1_T3_S}, min_lag_s)
    table[:, TGOV1_VMAX_RUN_PU] = table[:, TGOV1_VMAX_PU]
    table[:, TGOV1_VMIN_RUN_PU] = table[:, TGOV1_VMIN_PU]
    return table


@njit(cache=True, _nrt=False)
def _tgov1_unit(x, p, i, dw, pref):
    """(Pm, dx1, dx2) of unit i."""
    x1, d1 = nonwindup_lag(x[i, TGOV1_X1_PU], (pref - dw) / p[i, TGOV1_R_PU], p[i, TGOV1_T1_S],
                           p[i, TGOV1_VMIN_RUN_PU], p[i, TGOV1_VMAX_RUN_PU])
    y, d2 = lead_lag(x[i, TGOV1_X2_PU], x1, p[i, TGOV1_T2_S], p[i, TGOV1_T3_S])
    return y - p[i, TGOV1_DT_PU] * dw, d1, d2


@njit(cache=True)
def tgov1_init(p, pm0):
    """Steady state for Pm0 (MBASE): (x0, pref, flags); writes the *_RUN columns of p."""
    n = p.shape[0]
    x0 = np.zeros((n, TGOV1_N_STATES))
    pref = np.empty(n)
    flags = np.zeros(n, dtype=np.int64)
    for i in range(n):
        flags[i] = _widen(p, i, TGOV1_VMIN_PU, TGOV1_VMAX_PU, TGOV1_VMIN_RUN_PU, TGOV1_VMAX_RUN_PU,
                          pm0[i], TGOV1_FLAG_V_WIDENED)
        x0[i, TGOV1_X1_PU] = pm0[i]
        x0[i, TGOV1_X2_PU] = pm0[i]
        pref[i] = p[i, TGOV1_R_PU] * pm0[i]
    return x0, pref, flags


@njit(cache=True, _nrt=False)
def tgov1_derivatives(x, p, dw, pref, dx):
    for i in range(x.shape[0]):
        _, dx[i, TGOV1_X1_PU], dx[i, TGOV1_X2_PU] = _tgov1_unit(x, p, i, dw[i], pref[i])


@njit(cache=True, _nrt=False)
def tgov1_pm(x, p, dw, pref, out_pm):
    for i in range(x.shape[0]):
        out_pm[i], _, _ = _tgov1_unit(x, p, i, dw[i], pref[i])


@njit(cache=True, _nrt=False)
def tgov1_clip_states(x, p):
    for i in range(x.shape[0]):
        x[i, TGOV1_X1_PU] = clip(x[i, TGOV1_X1_PU], p[i, TGOV1_VMIN_RUN_PU],
                                 p[i, TGOV1_VMAX_RUN_PU])


# ---------------------------------------------------------------------------------------------
# IEEEG1, single machine (JBUS = 0). The LP-shaft power (even K's) goes to the same machine.

IEEEG1_K_PU = 0  # 1/droop
IEEEG1_T1_S = 1
IEEEG1_T2_S = 2
IEEEG1_T3_S = 3
IEEEG1_UO_PU_S = 4
IEEEG1_UC_PU_S = 5
IEEEG1_PMAX_PU = 6
IEEEG1_PMIN_PU = 7
IEEEG1_T4_S = 8
IEEEG1_K1 = 9
IEEEG1_K2 = 10
IEEEG1_T5_S = 11
IEEEG1_K3 = 12
IEEEG1_K4 = 13
IEEEG1_T6_S = 14
IEEEG1_K5 = 15
IEEEG1_K6 = 16
IEEEG1_T7_S = 17
IEEEG1_K7 = 18
IEEEG1_K8 = 19
IEEEG1_PMAX_RUN_PU = 20  # valve limits in force, set by ieeeg1_init
IEEEG1_PMIN_RUN_PU = 21
# WSIEG1's additions (safeshed.sim.wsieg1); 0 in an IEEEG1 row
IEEEG1_DB1_PU = 22  # intentional deadband on the speed deviation
IEEEG1_GV_TABLE = 23  # n > 0: the first n points of the gate-valve table below map GV to the
# flow into the turbine (0: no table, the flow is GV)
IEEEG1_GV1_PU = 24  # GV1..GV5 in columns 24..28, PGV1..PGV5 in 29..33
IEEEG1_PGV1_PU = 29
IEEEG1_GV_POINTS = 5
IEEEG1_N_PARAMS = 34

IEEEG1_XLL_PU = 0  # lead-lag (T2/T1) state, on dw before the gain K
IEEEG1_GV_PU = 1  # valve position (non-windup integrator, rate limits Uo/Uc)
IEEEG1_X4_PU = 2  # turbine lags on the flow: GV itself, or WSIEG1's table of GV
IEEEG1_X5_PU = 3
IEEEG1_X6_PU = 4
IEEEG1_X7_PU = 5
IEEEG1_N_STATES = 6

IEEEG1_FLAG_P_WIDENED = 1
IEEEG1_FLAG_MESSAGES = {
    IEEEG1_FLAG_P_WIDENED: "GV0 outside [PMIN, PMAX]: limits widened to it for the run",
}

# ICONs read while packing, then dropped (only JBUS = 0 is supported); WSIEG1's pack reads
# its own after them, up to IEEEG1_READ_END.
_IEEEG1_JBUS = IEEEG1_N_PARAMS
_IEEEG1_M = IEEEG1_N_PARAMS + 1
IEEEG1_READ_END = IEEEG1_N_PARAMS + 2

IEEEG1_SPEC = (
    ("jbus", _IEEEG1_JBUS, RULE_FINITE),
    ("m", _IEEEG1_M, RULE_FINITE),
    ("k", IEEEG1_K_PU, RULE_NON_NEGATIVE),
    ("t1_s", IEEEG1_T1_S, RULE_NON_NEGATIVE),
    ("t2_s", IEEEG1_T2_S, RULE_NON_NEGATIVE),
    ("t3_s", IEEEG1_T3_S, RULE_POSITIVE),
    ("uo", IEEEG1_UO_PU_S, RULE_POSITIVE),
    ("uc", IEEEG1_UC_PU_S, RULE_FINITE),
    ("pmax_pu", IEEEG1_PMAX_PU, RULE_FINITE),
    ("pmin_pu", IEEEG1_PMIN_PU, RULE_FINITE),
    ("t4_s", IEEEG1_T4_S, RULE_NON_NEGATIVE),
    ("k1", IEEEG1_K1, RULE_NON_NEGATIVE),
    ("k2", IEEEG1_K2, RULE_NON_NEGATIVE),
    ("t5_s", IEEEG1_T5_S, RULE_NON_NEGATIVE),
    ("k3", IEEEG1_K3, RULE_NON_NEGATIVE),
    ("k4", IEEEG1_K4, RULE_NON_NEGATIVE),
    ("t6_s", IEEEG1_T6_S, RULE_NON_NEGATIVE),
    ("k5", IEEEG1_K5, RULE_NON_NEGATIVE),
    ("k6", IEEEG1_K6, RULE_NON_NEGATIVE),
    ("t7_s", IEEEG1_T7_S, RULE_NON_NEGATIVE),
    ("k7", IEEEG1_K7, RULE_NON_NEGATIVE),
    ("k8", IEEEG1_K8, RULE_NON_NEGATIVE),
)
_IEEEG1_EVEN_K = (IEEEG1_K2, IEEEG1_K4, IEEEG1_K6, IEEEG1_K8)
_IEEEG1_ALL_K = (IEEEG1_K1, IEEEG1_K3, IEEEG1_K5, IEEEG1_K7) + _IEEEG1_EVEN_K


def pack_ieeeg1(records: Sequence[Mapping[str, object]], min_lag_s: float = 0.0) -> np.ndarray:
    """IEEEG1 parameter table [n, IEEEG1_N_PARAMS]; T1, T4..T7 below min_lag_s become 0.

    Only JBUS = 0 (single machine) is accepted. Nonzero even K's (LP shaft) are added to the
    same machine, with a warning (docs/models.md 5.2 Rec.).
    """
    model = "IEEEG1"
    table = read_records(model, records, IEEEG1_SPEC, IEEEG1_READ_END)
    return finish_ieeeg1_rows(model, table, min_lag_s)


def finish_ieeeg1_rows(model: str, table: np.ndarray, min_lag_s: float) -> np.ndarray:
    """The checks of IEEEG1 (and WSIEG1, safeshed.sim.wsieg1) on a table read with the
    columns of IEEEG1_SPEC; the packing columns dropped, the lags below min_lag_s made 0."""
    for unit, row in enumerate(table):
        if row[_IEEEG1_JBUS] != 0.0:
            raise bad_value(model, unit, "jbus", row[_IEEEG1_JBUS],
                            "0 (cross-compound units are not supported)")
        if row[IEEEG1_UC_PU_S] >= 0.0:
            raise bad_value(model, unit, "uc", row[IEEEG1_UC_PU_S], "< 0")
        if sum(row[k] for k in _IEEEG1_ALL_K) <= 0.0:
            raise bad_value(model, unit, "k1", row[IEEEG1_K1], "such that K1 + ... + K8 > 0")
        if any(row[k] != 0.0 for k in _IEEEG1_EVEN_K):
            warnings.warn(f"{model} unit {unit}: JBUS = 0 with nonzero K2/K4/K6/K8: the LP-shaft "
                          "power is added to the same machine", RuntimeWarning, stacklevel=2)
    table = np.ascontiguousarray(table[:, :IEEEG1_N_PARAMS])
    _check_order(model, table, "pmin_pu", IEEEG1_PMIN_PU, "pmax_pu", IEEEG1_PMAX_PU)
    zero_small_lags(model, table, {"t1_s": IEEEG1_T1_S, "t4_s": IEEEG1_T4_S, "t5_s": IEEEG1_T5_S,
                                   "t6_s": IEEEG1_T6_S, "t7_s": IEEEG1_T7_S}, min_lag_s)
    table[:, IEEEG1_PMAX_RUN_PU] = table[:, IEEEG1_PMAX_PU]
    table[:, IEEEG1_PMIN_RUN_PU] = table[:, IEEEG1_PMIN_PU]
    return table


@njit(cache=True)
def _ieeeg1_shaft_sum(p, i):
    """Steady-state Pm / GV: every K, since both shafts drive this machine."""
    return (p[i, IEEEG1_K1] + p[i, IEEEG1_K2] + p[i, IEEEG1_K3] + p[i, IEEEG1_K4]
            + p[i, IEEEG1_K5] + p[i, IEEEG1_K6] + p[i, IEEEG1_K7] + p[i, IEEEG1_K8])


@njit(cache=True, _nrt=False)
def _ieeeg1_flow(p, i, gv):
    """The flow into the turbine at valve position gv: gv, or WSIEG1's table of it."""
    if p[i, IEEEG1_GV_TABLE] == 0.0:
        return gv
    return piecewise_linear(gv, p[i], IEEEG1_GV1_PU, IEEEG1_PGV1_PU, int(p[i, IEEEG1_GV_TABLE]))


@njit(cache=True, _nrt=False)
def _ieeeg1_unit(x, p, i, dw, pref):
    """(Pm, dxLL, dGV, dx4, dx5, dx6, dx7) of unit i."""
    db1 = p[i, IEEEG1_DB1_PU]
    dw_in = dw if db1 == 0.0 else deadband(dw, db1)
    y_ll, d_ll = lead_lag(x[i, IEEEG1_XLL_PU], dw_in, p[i, IEEEG1_T2_S], p[i, IEEEG1_T1_S])
    gv = x[i, IEEEG1_GV_PU]
    rate = clip((pref - p[i, IEEEG1_K_PU] * y_ll - gv) / p[i, IEEEG1_T3_S],
                p[i, IEEEG1_UC_PU_S], p[i, IEEEG1_UO_PU_S])
    d_gv = nonwindup_rate(gv, rate, p[i, IEEEG1_PMIN_RUN_PU], p[i, IEEEG1_PMAX_RUN_PU])
    x4, d4 = lag(x[i, IEEEG1_X4_PU], _ieeeg1_flow(p, i, gv), p[i, IEEEG1_T4_S])
    x5, d5 = lag(x[i, IEEEG1_X5_PU], x4, p[i, IEEEG1_T5_S])
    x6, d6 = lag(x[i, IEEEG1_X6_PU], x5, p[i, IEEEG1_T6_S])
    x7, d7 = lag(x[i, IEEEG1_X7_PU], x6, p[i, IEEEG1_T7_S])
    pm = ((p[i, IEEEG1_K1] + p[i, IEEEG1_K2]) * x4 + (p[i, IEEEG1_K3] + p[i, IEEEG1_K4]) * x5
          + (p[i, IEEEG1_K5] + p[i, IEEEG1_K6]) * x6 + (p[i, IEEEG1_K7] + p[i, IEEEG1_K8]) * x7)
    return pm, d_ll, d_gv, d4, d5, d6, d7


@njit(cache=True)
def ieeeg1_init(p, pm0):
    """Steady state for Pm0 (MBASE): (x0, pref, flags); writes the *_RUN columns of p."""
    n = p.shape[0]
    x0 = np.zeros((n, IEEEG1_N_STATES))
    pref = np.empty(n)
    flags = np.zeros(n, dtype=np.int64)
    for i in range(n):
        flow0 = pm0[i] / _ieeeg1_shaft_sum(p, i)
        # the valve position giving that flow (WSIEG1's table inverted; pack checks it is
        # increasing)
        gv0 = (flow0 if p[i, IEEEG1_GV_TABLE] == 0.0 else
               piecewise_linear(flow0, p[i], IEEEG1_PGV1_PU, IEEEG1_GV1_PU,
                                int(p[i, IEEEG1_GV_TABLE])))
        flags[i] = _widen(p, i, IEEEG1_PMIN_PU, IEEEG1_PMAX_PU, IEEEG1_PMIN_RUN_PU,
                          IEEEG1_PMAX_RUN_PU, gv0, IEEEG1_FLAG_P_WIDENED)
        x0[i, IEEEG1_GV_PU] = gv0
        x0[i, IEEEG1_X4_PU] = flow0
        x0[i, IEEEG1_X5_PU] = flow0
        x0[i, IEEEG1_X6_PU] = flow0
        x0[i, IEEEG1_X7_PU] = flow0
        pref[i] = gv0
    return x0, pref, flags


@njit(cache=True, _nrt=False)
def ieeeg1_derivatives(x, p, dw, pref, dx):
    for i in range(x.shape[0]):
        (_, dx[i, IEEEG1_XLL_PU], dx[i, IEEEG1_GV_PU], dx[i, IEEEG1_X4_PU], dx[i, IEEEG1_X5_PU],
         dx[i, IEEEG1_X6_PU], dx[i, IEEEG1_X7_PU]) = _ieeeg1_unit(x, p, i, dw[i], pref[i])


@njit(cache=True, _nrt=False)
def ieeeg1_pm(x, p, dw, pref, out_pm):
    for i in range(x.shape[0]):
        out_pm[i] = _ieeeg1_unit(x, p, i, dw[i], pref[i])[0]


@njit(cache=True, _nrt=False)
def ieeeg1_clip_states(x, p):
    for i in range(x.shape[0]):
        x[i, IEEEG1_GV_PU] = clip(x[i, IEEEG1_GV_PU], p[i, IEEEG1_PMIN_RUN_PU],
                                  p[i, IEEEG1_PMAX_RUN_PU])


# ---------------------------------------------------------------------------------------------
# GAST

GAST_R_PU = 0
GAST_T1_S = 1
GAST_T2_S = 2
GAST_T3_S = 3
GAST_AT_PU = 4  # ambient-temperature load limit
GAST_KT = 5
GAST_VMAX_PU = 6
GAST_VMIN_PU = 7
GAST_DTURB_PU = 8
GAST_VMAX_RUN_PU = 9  # limits in force, set by gast_init
GAST_VMIN_RUN_PU = 10
GAST_N_PARAMS = 11

GAST_X1_PU = 0  # fuel valve (non-windup lag T1)
GAST_X2_PU = 1  # fuel system / turbine (lag T2), the power output
GAST_X3_PU = 2  # exhaust-temperature measurement (lag T3)
GAST_N_STATES = 3

GAST_FLAG_V_WIDENED = 1
GAST_FLAG_LOAD_LIMIT_AT_INIT = 2
GAST_FLAG_MESSAGES = {
    GAST_FLAG_V_WIDENED: "Pm0 outside [VMIN, VMAX]: limits widened to it for the run",
    GAST_FLAG_LOAD_LIMIT_AT_INIT: "AT + KT*(AT - Pm0) < Pm0: the load limit, not the governor, "
                                  "is selected at t = 0 and the initial point is not steady",
}

_GAST_SPEC = (
    ("r", GAST_R_PU, RULE_POSITIVE),
    ("t1_s", GAST_T1_S, RULE_NON_NEGATIVE),
    ("t2_s", GAST_T2_S, RULE_NON_NEGATIVE),
    ("t3_s", GAST_T3_S, RULE_NON_NEGATIVE),
    ("at", GAST_AT_PU, RULE_FINITE),
    ("kt", GAST_KT, RULE_FINITE),
    ("vmax_pu", GAST_VMAX_PU, RULE_FINITE),
    ("vmin_pu", GAST_VMIN_PU, RULE_FINITE),
    ("dturb", GAST_DTURB_PU, RULE_FINITE),
)


def pack_gast(records: Sequence[Mapping[str, object]], min_lag_s: float = 0.0) -> np.ndarray:
    """GAST parameter table [n, GAST_N_PARAMS]; T1..T3 below min_lag_s become 0 (warned).

    At least one of T1, T2, T3 must stay > 0: with all three 0 the load-limit loop
    x1 -> x2 -> x3 -> LV gate -> x1 would be algebraic.
    """
    model = "GAST"
    table = read_records(model, records, _GAST_SPEC, GAST_N_PARAMS)
    _check_order(model, table, "vmin_pu", GAST_VMIN_PU, "vmax_pu", GAST_VMAX_PU)
    zero_small_lags(model, table, {"t1_s": GAST_T1_S, "t2_s": GAST_T2_S, "t3_s": GAST_T3_S},
                    min_lag_s)
    for unit, row in enumerate(table):
        if row[GAST_T1_S] == row[GAST_T2_S] == row[GAST_T3_S] == 0.0:
            raise bad_value(model, unit, "t3_s", 0.0, "> 0 when t1_s = t2_s = 0 (algebraic loop)")
    table[:, GAST_VMAX_RUN_PU] = table[:, GAST_VMAX_PU]
    table[:, GAST_VMIN_RUN_PU] = table[:, GAST_VMIN_PU]
    return table


@njit(cache=True, _nrt=False)
def _gast_unit(x, p, i, dw, pref):
    """(Pm, dx1, dx2, dx3) of unit i."""
    t1_s = p[i, GAST_T1_S]
    t2_s = p[i, GAST_T2_S]
    t3_s = p[i, GAST_T3_S]
    # The measured temperature comes from the last lag of the chain x1 -> x2 -> x3 with T > 0
    # (pack_gast guarantees one), which breaks the load-limit loop.
    if t3_s > 0.0:
        x3_loop = x[i, GAST_X3_PU]
    elif t2_s > 0.0:
        x3_loop = x[i, GAST_X2_PU]
    else:
        x3_loop = x[i, GAST_X1_PU]
    at = p[i, GAST_AT_PU]
    u = min(pref - dw / p[i, GAST_R_PU], at + p[i, GAST_KT] * (at - x3_loop))
    x1, d1 = nonwindup_lag(x[i, GAST_X1_PU], u, t1_s, p[i, GAST_VMIN_RUN_PU],
                           p[i, GAST_VMAX_RUN_PU])
    x2, d2 = lag(x[i, GAST_X2_PU], x1, t2_s)
    _, d3 = lag(x[i, GAST_X3_PU], x2, t3_s)
    return x2 - p[i, GAST_DTURB_PU] * dw, d1, d2, d3


@njit(cache=True)
def gast_init(p, pm0):
    """Steady state for Pm0 (MBASE): (x0, pref, flags); writes the *_RUN columns of p."""
    n = p.shape[0]
    x0 = np.zeros((n, GAST_N_STATES))
    pref = np.empty(n)
    flags = np.zeros(n, dtype=np.int64)
    for i in range(n):
        flags[i] = _widen(p, i, GAST_VMIN_PU, GAST_VMAX_PU, GAST_VMIN_RUN_PU, GAST_VMAX_RUN_PU,
                          pm0[i], GAST_FLAG_V_WIDENED)
        at = p[i, GAST_AT_PU]
        if at + p[i, GAST_KT] * (at - pm0[i]) < pm0[i]:
            flags[i] |= GAST_FLAG_LOAD_LIMIT_AT_INIT
        x0[i, GAST_X1_PU] = pm0[i]
        x0[i, GAST_X2_PU] = pm0[i]
        x0[i, GAST_X3_PU] = pm0[i]
        pref[i] = pm0[i]
    return x0, pref, flags


@njit(cache=True, _nrt=False)
def gast_derivatives(x, p, dw, pref, dx):
    for i in range(x.shape[0]):
        _, dx[i, GAST_X1_PU], dx[i, GAST_X2_PU], dx[i, GAST_X3_PU] = _gast_unit(x, p, i, dw[i],
                                                                                pref[i])


@njit(cache=True, _nrt=False)
def gast_pm(x, p, dw, pref, out_pm):
    for i in range(x.shape[0]):
        out_pm[i] = _gast_unit(x, p, i, dw[i], pref[i])[0]


@njit(cache=True, _nrt=False)
def gast_clip_states(x, p):
    for i in range(x.shape[0]):
        x[i, GAST_X1_PU] = clip(x[i, GAST_X1_PU], p[i, GAST_VMIN_RUN_PU], p[i, GAST_VMAX_RUN_PU])


# ---------------------------------------------------------------------------------------------
# IEESGO

IEESGO_T1_S = 0
IEESGO_T2_S = 1
IEESGO_T3_S = 2
IEESGO_T4_S = 3
IEESGO_T5_S = 4
IEESGO_T6_S = 5
IEESGO_K1_PU = 6  # 1/droop
IEESGO_K2 = 7  # IP fraction
IEESGO_K3 = 8  # LP fraction
IEESGO_PMAX_PU = 9
IEESGO_PMIN_PU = 10
IEESGO_PMAX_RUN_PU = 11  # clamp in force, set by ieesgo_init
IEESGO_PMIN_RUN_PU = 12
IEESGO_N_PARAMS = 13

IEESGO_Y1_PU = 0  # speed-measurement lag T1 (on K1*dw)
IEESGO_Y2_PU = 1  # lead-lag T2/T3 state
IEESGO_X4_PU = 2
IEESGO_X5_PU = 3
IEESGO_X6_PU = 4
IEESGO_N_STATES = 5

IEESGO_FLAG_P_WIDENED = 1
IEESGO_FLAG_MESSAGES = {
    IEESGO_FLAG_P_WIDENED: "Pm0 outside [PMIN, PMAX]: clamp widened to it for the run",
}

_IEESGO_SPEC = (
    ("t1_s", IEESGO_T1_S, RULE_NON_NEGATIVE),
    ("t2_s", IEESGO_T2_S, RULE_NON_NEGATIVE),
    ("t3_s", IEESGO_T3_S, RULE_NON_NEGATIVE),
    ("t4_s", IEESGO_T4_S, RULE_NON_NEGATIVE),
    ("t5_s", IEESGO_T5_S, RULE_NON_NEGATIVE),
    ("t6_s", IEESGO_T6_S, RULE_NON_NEGATIVE),
    ("k1", IEESGO_K1_PU, RULE_NON_NEGATIVE),
    ("k2", IEESGO_K2, RULE_FINITE),
    ("k3", IEESGO_K3, RULE_FINITE),
    ("pmax_pu", IEESGO_PMAX_PU, RULE_FINITE),
    ("pmin_pu", IEESGO_PMIN_PU, RULE_FINITE),
)


def pack_ieesgo(records: Sequence[Mapping[str, object]], min_lag_s: float = 0.0) -> np.ndarray:
    """IEESGO parameter table [n, IEESGO_N_PARAMS]; T1, T3..T6 below min_lag_s become 0."""
    model = "IEESGO"
    table = read_records(model, records, _IEESGO_SPEC, IEESGO_N_PARAMS)
    _check_order(model, table, "pmin_pu", IEESGO_PMIN_PU, "pmax_pu", IEESGO_PMAX_PU)
    zero_small_lags(model, table, {"t1_s": IEESGO_T1_S, "t3_s": IEESGO_T3_S, "t4_s": IEESGO_T4_S,
                                   "t5_s": IEESGO_T5_S, "t6_s": IEESGO_T6_S}, min_lag_s)
    table[:, IEESGO_PMAX_RUN_PU] = table[:, IEESGO_PMAX_PU]
    table[:, IEESGO_PMIN_RUN_PU] = table[:, IEESGO_PMIN_PU]
    return table


@njit(cache=True, _nrt=False)
def _ieesgo_unit(x, p, i, dw, pref):
    """(Pm, dy1, dy2, dx4, dx5, dx6) of unit i."""
    k2 = p[i, IEESGO_K2]
    k3 = p[i, IEESGO_K3]
    y1, d1 = lag(x[i, IEESGO_Y1_PU], p[i, IEESGO_K1_PU] * dw, p[i, IEESGO_T1_S])
    y2, d2 = lead_lag(x[i, IEESGO_Y2_PU], y1, p[i, IEESGO_T2_S], p[i, IEESGO_T3_S])
    u = clip(pref - y2, p[i, IEESGO_PMIN_RUN_PU], p[i, IEESGO_PMAX_RUN_PU])
    x4, d4 = lag(x[i, IEESGO_X4_PU], u, p[i, IEESGO_T4_S])
    x5, d5 = lag(x[i, IEESGO_X5_PU], k2 * x4, p[i, IEESGO_T5_S])
    x6, d6 = lag(x[i, IEESGO_X6_PU], k3 * x5, p[i, IEESGO_T6_S])
    return (1.0 - k2) * x4 + (1.0 - k3) * x5 + x6, d1, d2, d4, d5, d6


@njit(cache=True)
def ieesgo_init(p, pm0):
    """Steady state for Pm0 (MBASE): (x0, pref, flags); writes the *_RUN columns of p."""
    n = p.shape[0]
    x0 = np.zeros((n, IEESGO_N_STATES))
    pref = np.empty(n)
    flags = np.zeros(n, dtype=np.int64)
    for i in range(n):
        flags[i] = _widen(p, i, IEESGO_PMIN_PU, IEESGO_PMAX_PU, IEESGO_PMIN_RUN_PU,
                          IEESGO_PMAX_RUN_PU, pm0[i], IEESGO_FLAG_P_WIDENED)
        x0[i, IEESGO_X4_PU] = pm0[i]
        x0[i, IEESGO_X5_PU] = p[i, IEESGO_K2] * pm0[i]
        x0[i, IEESGO_X6_PU] = p[i, IEESGO_K2] * p[i, IEESGO_K3] * pm0[i]
        pref[i] = pm0[i]
    return x0, pref, flags


@njit(cache=True, _nrt=False)
def ieesgo_derivatives(x, p, dw, pref, dx):
    for i in range(x.shape[0]):
        (_, dx[i, IEESGO_Y1_PU], dx[i, IEESGO_Y2_PU], dx[i, IEESGO_X4_PU], dx[i, IEESGO_X5_PU],
         dx[i, IEESGO_X6_PU]) = _ieesgo_unit(x, p, i, dw[i], pref[i])


@njit(cache=True, _nrt=False)
def ieesgo_pm(x, p, dw, pref, out_pm):
    for i in range(x.shape[0]):
        out_pm[i] = _ieesgo_unit(x, p, i, dw[i], pref[i])[0]


# ---------------------------------------------------------------------------------------------
# Shared helpers


def _check_order(model: str, table: np.ndarray, low_key: str, low: int, high_key: str,
                 high: int) -> None:
    for unit, row in enumerate(table):
        if row[low] > row[high]:
            raise bad_value(model, unit, low_key, row[low], f"<= {high_key} = {row[high]}")


@njit(cache=True)
def _widen(p, i, low, high, low_run, high_run, value, flag):
    """Set the run limits of unit i from the data, widened to include value; returns flag
    if they had to be widened, else 0."""
    p[i, low_run] = min(p[i, low], value)
    p[i, high_run] = max(p[i, high], value)
    return flag if (value < p[i, low] or value > p[i, high]) else 0
