"""IEEET1 (IEEE Type 1) exciter as Numba kernels (docs/models.md section 4); the same kernels
run EXDC1 (IEEE DC1A, safeshed.sim.exdc1), which is IEEET1 with a lead-lag (1 + sTC)/(1 + sTB)
between the voltage error and the regulator: an IEEET1 row has TB = 0, which passes the error
through (the lead-lag state frozen).

Input |Vt| (pu), output Efd (pu on the machine's MBASE): Efd is the state column
IEEET1_EFD_PU, so the machine reads x[:, IEEET1_EFD_PU] directly. No load compensation and no
PSS (VS = 0). VR has non-windup limits.

TR = 0 (the case data) makes the transducer algebraic: Vm = |Vt|, the IEEET1_VM_PU state is
frozen at its initial value |Vt0| and ignored, and its derivative is 0. TA = 0 likewise makes
VR = clip(KA * error) with the IEEET1_VR_PU state frozen.

ieeet1_init applies the PSS/E data rules (VRMAX = 0 derives the limits from E2, KE = 0 computes
KE by the VRMAX/10 rule, a VR0 outside the limits widens them). The values in force are kept
in the *_RUN columns, so the data columns stay as read and init can be repeated on a new
operating point.
"""

from __future__ import annotations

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
    fit_unit_saturation,
    lag,
    lead_lag,
    nonwindup_lag,
    read_records,
    scaled_quadratic,
    zero_small_lags,
)

# Parameter columns.
IEEET1_TR_S = 0
IEEET1_KA = 1
IEEET1_TA_S = 2
IEEET1_VRMAX_PU = 3  # as in the data; 0 asks for the PSS/E rule
IEEET1_VRMIN_PU = 4
IEEET1_KE = 5  # as in the data; 0 asks for the PSS/E rule
IEEET1_TE_S = 6
IEEET1_KF = 7
IEEET1_TF_S = 8
IEEET1_E2_PU = 9
IEEET1_SAT_A_PU = 10  # scaled-quadratic fit of (E1, SE(E1)), (E2, SE(E2))
IEEET1_SAT_B = 11
IEEET1_KE_RUN = 12  # KE, VRMAX, VRMIN in force, set by ieeet1_init
IEEET1_VRMAX_RUN_PU = 13
IEEET1_VRMIN_RUN_PU = 14
IEEET1_TB_S = 15  # lead-lag (1 + sTC)/(1 + sTB) before the regulator; 0 for IEEET1 (EXDC1 only)
IEEET1_TC_S = 16
IEEET1_N_PARAMS = 17

# State columns.
IEEET1_VM_PU = 0
IEEET1_VR_PU = 1
IEEET1_EFD_PU = 2
IEEET1_XF_PU = 3  # rate-feedback lag state; VF = KF/TF * (Efd - xF)
IEEET1_XLL_PU = 4  # lead-lag TC/TB state (EXDC1); frozen when TB = 0, as for every IEEET1
IEEET1_N_STATES = 5

# Bits of the flags returned by ieeet1_init.
IEEET1_FLAG_VRMAX_DERIVED = 1
IEEET1_FLAG_KE_COMPUTED = 2
IEEET1_FLAG_VR_WIDENED = 4
IEEET1_FLAG_MESSAGES = {
    IEEET1_FLAG_VRMAX_DERIVED: ("VRMAX = 0 in the data: VRMAX derived from E2, SE(E2) and "
                                "VRMIN = -VRMAX"),
    IEEET1_FLAG_KE_COMPUTED: "KE = 0 in the data: KE computed by the PSS/E rule VR0 = VRMAX/10",
    IEEET1_FLAG_VR_WIDENED: "initial VR outside [VRMIN, VRMAX]: limits widened to it for the run",
}

# Data read while packing, then dropped (SWITCH is unused by PSS/E's IEEET1; E1, SE(E1),
# SE(E2) live on in the saturation fit).
SWITCH = IEEET1_N_PARAMS  # the packing columns, also read by safeshed.sim.exdc1
_E1 = IEEET1_N_PARAMS + 1
_SE1 = IEEET1_N_PARAMS + 2
_SE2 = IEEET1_N_PARAMS + 3

IEEET1_SPEC = (
    ("tr_s", IEEET1_TR_S, RULE_NON_NEGATIVE),
    ("ka", IEEET1_KA, RULE_POSITIVE),
    ("ta_s", IEEET1_TA_S, RULE_NON_NEGATIVE),
    ("vrmax_pu", IEEET1_VRMAX_PU, RULE_NON_NEGATIVE),
    ("vrmin_pu", IEEET1_VRMIN_PU, RULE_FINITE),
    ("ke", IEEET1_KE, RULE_FINITE),
    ("te_s", IEEET1_TE_S, RULE_POSITIVE),
    ("kf", IEEET1_KF, RULE_NON_NEGATIVE),
    ("tf_s", IEEET1_TF_S, RULE_NON_NEGATIVE),
    ("switch", SWITCH, RULE_FINITE),
    ("e1_pu", _E1, RULE_POSITIVE),
    ("se1", _SE1, RULE_NON_NEGATIVE),
    ("e2_pu", IEEET1_E2_PU, RULE_POSITIVE),
    ("se2", _SE2, RULE_NON_NEGATIVE),
)


def pack_ieeet1(records: Sequence[Mapping[str, object]], min_lag_s: float = 0.0) -> np.ndarray:
    """IEEET1 parameter table [n, IEEET1_N_PARAMS].

    Raises ValueError (model, unit index, key) for a missing key or a bad value. TR and TA
    below min_lag_s are made algebraic with a warning (docs/models.md section 1: T < 2h).
    """
    return pack_dc_exciter("IEEET1", records, IEEET1_SPEC, min_lag_s)


def pack_dc_exciter(model: str, records: Sequence[Mapping[str, object]],
                    spec: Sequence[tuple[str, int, str]], min_lag_s: float,
                    switch_values: tuple[float, ...] | None = None) -> np.ndarray:
    """Rows of the IEEET1 table for IEEET1 or EXDC1 (safeshed.sim.exdc1) records read with
    ``spec``: the checks, the saturation fit and the lags made algebraic of both;
    ``switch_values``, when given, the SWITCH values accepted."""
    table = read_records(model, records, spec, _SE2 + 1)
    for unit, row in enumerate(table):
        if switch_values is not None and row[SWITCH] not in switch_values:
            raise bad_value(model, unit, "switch", row[SWITCH],
                            f"one of {switch_values} (the SWITCH modelled)")
        if row[IEEET1_VRMAX_PU] != 0.0 and row[IEEET1_VRMIN_PU] > row[IEEET1_VRMAX_PU]:
            raise bad_value(model, unit, "vrmin_pu", row[IEEET1_VRMIN_PU],
                            f"<= vrmax_pu = {row[IEEET1_VRMAX_PU]}")
        if row[IEEET1_KF] > 0.0 and row[IEEET1_TF_S] == 0.0:
            raise bad_value(model, unit, "tf_s", 0.0, "> 0 when kf > 0")
        row[IEEET1_SAT_A_PU], row[IEEET1_SAT_B] = fit_unit_saturation(
            model, unit, "se2", row[_E1], row[_SE1], row[IEEET1_E2_PU], row[_SE2])
    table = np.ascontiguousarray(table[:, :IEEET1_N_PARAMS])
    zero_small_lags(model, table, {"tr_s": IEEET1_TR_S, "ta_s": IEEET1_TA_S, "tb_s": IEEET1_TB_S},
                    min_lag_s)
    table[:, IEEET1_KE_RUN] = table[:, IEEET1_KE]
    table[:, IEEET1_VRMAX_RUN_PU] = table[:, IEEET1_VRMAX_PU]
    table[:, IEEET1_VRMIN_RUN_PU] = table[:, IEEET1_VRMIN_PU]
    return table


@njit(cache=True, _nrt=False)
def _saturation(p, i, efd):
    return scaled_quadratic(efd, p[i, IEEET1_SAT_A_PU], p[i, IEEET1_SAT_B])


@njit(cache=True)
def ieeet1_init(p, efd0, vt0):
    """Steady state for field voltages efd0 and terminal voltage magnitudes vt0.

    Returns (x0, vref, flags); writes the *_RUN columns of p. flags holds IEEET1_FLAG_* bits
    (see IEEET1_FLAG_MESSAGES and blocks.warn_init_flags).
    """
    n = p.shape[0]
    x0 = np.zeros((n, IEEET1_N_STATES))
    vref = np.empty(n)
    flags = np.zeros(n, dtype=np.int64)
    for i in range(n):
        efd = efd0[i]
        ke = p[i, IEEET1_KE]
        vrmax = p[i, IEEET1_VRMAX_PU]
        vrmin = p[i, IEEET1_VRMIN_PU]
        if vrmax == 0.0:
            # Uses the data KE, before the KE rule below (OpenIPSL order).
            e2 = p[i, IEEET1_E2_PU]
            vrmax = (ke + _saturation(p, i, e2)) * e2 if ke > 0.0 else _saturation(p, i, e2) * e2
            vrmin = -vrmax
            flags[i] |= IEEET1_FLAG_VRMAX_DERIVED
        if ke == 0.0:
            if efd <= 0.0:
                raise ValueError("IEEET1: the KE = 0 rule needs Efd0 > 0")
            ke = vrmax / (10.0 * efd) - _saturation(p, i, efd)
            flags[i] |= IEEET1_FLAG_KE_COMPUTED
        vr0 = (ke + _saturation(p, i, efd)) * efd
        if vr0 > vrmax:
            vrmax = vr0
            flags[i] |= IEEET1_FLAG_VR_WIDENED
        if vr0 < vrmin:
            vrmin = vr0
            flags[i] |= IEEET1_FLAG_VR_WIDENED
        p[i, IEEET1_KE_RUN] = ke
        p[i, IEEET1_VRMAX_RUN_PU] = vrmax
        p[i, IEEET1_VRMIN_RUN_PU] = vrmin
        x0[i, IEEET1_VM_PU] = vt0[i]
        x0[i, IEEET1_VR_PU] = vr0
        x0[i, IEEET1_EFD_PU] = efd
        x0[i, IEEET1_XF_PU] = efd
        x0[i, IEEET1_XLL_PU] = vr0 / p[i, IEEET1_KA]
        vref[i] = vt0[i] + vr0 / p[i, IEEET1_KA]
    return x0, vref, flags


@njit(cache=True, _nrt=False)
def ieeet1_derivatives(x, p, vt, vref, dx):
    """dx = f(x) for terminal voltage magnitudes vt and references vref (pu)."""
    for i in range(x.shape[0]):
        vm, dx[i, IEEET1_VM_PU] = lag(x[i, IEEET1_VM_PU], vt[i], p[i, IEEET1_TR_S])
        efd = x[i, IEEET1_EFD_PU]
        tf_s = p[i, IEEET1_TF_S]
        # tf_s = 0 only with kf = 0 (pack_ieeet1): no rate feedback then.
        vf = p[i, IEEET1_KF] / tf_s * (efd - x[i, IEEET1_XF_PU]) if tf_s > 0.0 else 0.0
        # TB = 0 (every IEEET1) passes the error through, bit for bit
        v_ll, dx[i, IEEET1_XLL_PU] = lead_lag(x[i, IEEET1_XLL_PU], vref[i] - vm - vf,
                                               p[i, IEEET1_TC_S], p[i, IEEET1_TB_S])
        vr, dx[i, IEEET1_VR_PU] = nonwindup_lag(
            x[i, IEEET1_VR_PU], p[i, IEEET1_KA] * v_ll, p[i, IEEET1_TA_S],
            p[i, IEEET1_VRMIN_RUN_PU], p[i, IEEET1_VRMAX_RUN_PU])
        dx[i, IEEET1_EFD_PU] = ((vr - (p[i, IEEET1_KE_RUN] + _saturation(p, i, efd)) * efd)
                                / p[i, IEEET1_TE_S])
        _, dx[i, IEEET1_XF_PU] = lag(x[i, IEEET1_XF_PU], efd, tf_s)


@njit(cache=True, _nrt=False)
def ieeet1_clip_states(x, p):
    """Hold VR inside its limits after an explicit integration stage."""
    for i in range(x.shape[0]):
        x[i, IEEET1_VR_PU] = clip(x[i, IEEET1_VR_PU], p[i, IEEET1_VRMIN_RUN_PU],
                                  p[i, IEEET1_VRMAX_RUN_PU])
