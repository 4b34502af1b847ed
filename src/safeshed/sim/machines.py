"""GENROU and GENCLS synchronous machines as Numba kernels (docs/models.md sections 2 and 3).

Conventions (docs/models.md section 0):
* Inside a machine everything is per unit on its MBASE; at the network interface currents
  and admittances are per unit on the system base ``base_mva``. Voltages are the same per
  unit on both bases.
* The rotor angle is the angle of the q axis; F_net = (F_d + j F_q) e^{j(delta - pi/2)}.
* Swing equation in the PSS/E power form, 2H d(dw)/dt = (Pm - D dw)/(1 + dw) - Te, and no
  speed factor on psi'' (the PSS/E-validated choice).
* Network interface: a Norton current I_N (depends on the states only) behind the constant
  admittance Y_g, to be added to the Y-matrix diagonal. The terminal current injected into
  the network is I_N - Y_g V.

Parameter rows come from pack_genrou / pack_gencls; the column constants below let compiled
code index by name. States are rows of x[n_units, N_STATES].
"""

from __future__ import annotations

import math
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
    divide_by,
    fit_unit_saturation,
    magnitude,
    quotient_constants,
    read_records,
    scaled_quadratic,
)

# GENROU parameter columns.
GENROU_MBASE_MVA = 0
GENROU_RA_PU = 1
GENROU_TD0P_S = 2
GENROU_TD0PP_S = 3
GENROU_TQ0P_S = 4
GENROU_TQ0PP_S = 5
GENROU_H_S = 6
GENROU_D_PU = 7
GENROU_XD_PU = 8
GENROU_XQ_PU = 9
GENROU_XDP_PU = 10
GENROU_XQP_PU = 11
GENROU_XPP_PU = 12  # X''d = X''q: the subtransient and Norton reactance
GENROU_XL_PU = 13
GENROU_SAT_A_PU = 14  # scaled-quadratic fit of S(1.0), S(1.2)
GENROU_SAT_B = 15
GENROU_TORQUE_FORM = 16  # 1: ANDES-style torque-form swing equation; 0: PSS/E power form
# 1: saturation as GENSAL has it, E'q*S(E'q) on the d axis only (safeshed.sim.gensal); 0: GENROU's
# S(|psi''|) on both axes; 2: GridPACK's, E'q*S(E'q) on the d axis only with S(x) = B (x - A)^2
# (GENROU_SAT_A_PU, _B fitted so; simulation.machine_saturation, finish_genrou_rows)
GENROU_SAT_ON_EQP = 17
SAT_GRIDPACK = 2.0
# Constants of the equations, derived from the columns above by pack_genrou (genrou_derive)
GENROU_GAMMA_D = 18  # (X'd - X'') / (X'd - Xl)^2
GENROU_GAMMA_Q = 19  # (X'q - X'') / (X'q - Xl)^2
GENROU_G_QD = 20  # (Xq - Xl) / (Xd - Xl), the saturation's q-axis share (0 for GENSAL)
GENROU_QUOT_MAJOR = 21  # quotient_constants of Ra + jX'', the source impedance
GENROU_QUOT_RATIO = 22
GENROU_QUOT_DENOM = 23
GENROU_N_PARAMS = 24

# GENROU state columns.
GENROU_DELTA_RAD = 0
GENROU_DW_PU = 1
GENROU_EQP_PU = 2
GENROU_EDP_PU = 3
GENROU_PSIKD_PU = 4
GENROU_PSIKQ_PU = 5
GENROU_N_STATES = 6

# GENCLS parameter columns.
GENCLS_MBASE_MVA = 0
GENCLS_RA_PU = 1
GENCLS_XP_PU = 2  # X' = ZSORCE reactance
GENCLS_H_S = 3  # 0: infinite bus, the rotor angle never moves
GENCLS_D_PU = 4
GENCLS_E_PU = 5  # |E'|, a constant set by gencls_init
GENCLS_TORQUE_FORM = 6  # as GENROU_TORQUE_FORM
GENCLS_N_PARAMS = 7

# GENCLS state columns.
GENCLS_DELTA_RAD = 0
GENCLS_DW_PU = 1
GENCLS_N_STATES = 2

# Relative tolerance for ZSORCE X = X''d; PSS/E requires it (docs/models.md 2.1).
_X_SOURCE_RTOL = 1e-6

# Data read into columns past GENROU_N_PARAMS while packing, then dropped (GENSAL's pack
# uses them too).
_GENROU_X_SOURCE = GENROU_N_PARAMS
_GENROU_S10 = GENROU_N_PARAMS + 1
_GENROU_S12 = GENROU_N_PARAMS + 2

_GENROU_SPEC = (
    ("mbase_mva", GENROU_MBASE_MVA, RULE_POSITIVE),
    ("r_source_pu", GENROU_RA_PU, RULE_NON_NEGATIVE),
    ("x_source_pu", _GENROU_X_SOURCE, RULE_POSITIVE),
    ("td0p_s", GENROU_TD0P_S, RULE_POSITIVE),
    ("td0pp_s", GENROU_TD0PP_S, RULE_POSITIVE),
    ("tq0p_s", GENROU_TQ0P_S, RULE_POSITIVE),
    ("tq0pp_s", GENROU_TQ0PP_S, RULE_POSITIVE),
    ("h_s", GENROU_H_S, RULE_POSITIVE),
    ("d_pu", GENROU_D_PU, RULE_FINITE),
    ("xd_pu", GENROU_XD_PU, RULE_POSITIVE),
    ("xq_pu", GENROU_XQ_PU, RULE_POSITIVE),
    ("xdp_pu", GENROU_XDP_PU, RULE_POSITIVE),
    ("xqp_pu", GENROU_XQP_PU, RULE_POSITIVE),
    ("xdpp_pu", GENROU_XPP_PU, RULE_POSITIVE),
    ("xl_pu", GENROU_XL_PU, RULE_NON_NEGATIVE),
    ("s10", _GENROU_S10, RULE_NON_NEGATIVE),
    ("s12", _GENROU_S12, RULE_NON_NEGATIVE),
)

_GENCLS_SPEC = (
    ("mbase_mva", GENCLS_MBASE_MVA, RULE_POSITIVE),
    ("r_source_pu", GENCLS_RA_PU, RULE_NON_NEGATIVE),
    ("x_source_pu", GENCLS_XP_PU, RULE_POSITIVE),
    ("h_s", GENCLS_H_S, RULE_NON_NEGATIVE),
    ("d_pu", GENCLS_D_PU, RULE_FINITE),
)


# simulation.machine_base_rule: the base a GENROU or GENSAL runs on
MACHINE_BASE_RULES = ("psse", "gridpack")
# GridPACK's factor for a unit loaded above its MBASE (genrou.cpp and gensal.cpp, ``load``)
GRIDPACK_MBASE_FACTOR = 1.2


def machine_base_mva(mbase_mva: float, s_mva: float, rule: str) -> float:
    """The MVA base a GENROU or GENSAL runs on, its per-unit data unchanged on that base.

    ``rule`` "psse": the record's MBASE (PSS/E has no other). "gridpack": GridPACK's
    ``GenrouGenerator::load`` and ``GensalGenerator::load`` (``dynamic_simulation_full_y/
    model_classes/genrou.cpp`` lines 114-118 and ``gensal.cpp`` lines 86-89 at commit
    bea5ce1a, "Increase Machine base to 1.2*Sgen if Sgen > MBase") give a unit whose
    power-flow |S| = ``s_mva`` exceeds its MBASE the base 1.2 |S|, so its reactances and H in
    MVA terms grow with it (GridPACK's ``classical.cpp`` has no such rule: GENCLS is not
    passed here).
    """
    if rule not in MACHINE_BASE_RULES:
        raise ValueError(f"'machine_base_rule' must be one of {MACHINE_BASE_RULES}, not "
                         f"{rule!r}")
    if rule == "gridpack" and s_mva > mbase_mva:
        return GRIDPACK_MBASE_FACTOR * s_mva
    return mbase_mva


def pack_genrou(records: Sequence[Mapping[str, object]], saturation: str = "psse"
                ) -> np.ndarray:
    """GENROU parameter table [n, GENROU_N_PARAMS] from records with the project's keys,
    with its derived columns filled (genrou_derive).

    Raises ValueError (model, unit index, key) for a missing key or a bad value, including
    the reactance ordering Xl < X'' <= min(X'd, X'q), X'd <= Xd, X'q <= Xq that the
    equations need. A ZSORCE reactance other than X''d is replaced by X''d with a warning.
    """
    model = "GENROU"
    table = read_records(model, records, _GENROU_SPEC, _GENROU_S12 + 1, require_model=True)
    return finish_genrou_rows(model, table, saturation)


# simulation.machine_saturation: the saturation form of GENROU and GENSAL
MACHINE_SATURATIONS = ("psse", "gridpack")


def finish_genrou_rows(model: str, table: np.ndarray, saturation: str = "psse") -> np.ndarray:
    """Check a table read with the columns of _GENROU_SPEC (GENROU or GENSAL, whose pack fills
    its q-axis columns first), fit the saturation, drop the packing columns and fill the
    derived ones.

    ``saturation`` "psse": each model's PSS/E form, the scaled quadratic x S(x) = B (x - A)^2
    through (1.0, S(1.0)), (1.2, S(1.2)), of |psi''| on both axes for GENROU and of E'q on the
    d axis for GENSAL. "gridpack": GridPACK's form for both (``GenrouGenerator::Sat`` and
    ``GensalGenerator::Sat`` with the ``LadIfd`` lines of genrou.cpp and gensal.cpp at
    bea5ce1a): XadIfd gains E'q S(E'q) on the d axis only, with S(x) = B (x - A)^2 itself
    through the two points (so E'q S(E'q) meets the PSS/E term B (x - A)^2 at the two points
    only). It is fitted here as the scaled quadratic through (1.0, S(1.0)) and
    (1.2, S(1.2)/1.2), whose x S(x) is that B (x - A)^2; the kernels multiply by E'q again
    (GENROU_SAT_ON_EQP = SAT_GRIDPACK).
    """
    if saturation not in MACHINE_SATURATIONS:
        raise ValueError(f"'machine_saturation' must be one of {MACHINE_SATURATIONS}, not "
                         f"{saturation!r}")
    s12_scale = 1.0
    if saturation == "gridpack":
        table[:, GENROU_SAT_ON_EQP] = SAT_GRIDPACK
        s12_scale = 1.0 / 1.2
    for unit, row in enumerate(table):
        xl, xpp = row[GENROU_XL_PU], row[GENROU_XPP_PU]
        xdp, xqp = row[GENROU_XDP_PU], row[GENROU_XQP_PU]
        if not xl < xpp:
            raise bad_value(model, unit, "xl_pu", xl, f"< xdpp_pu = {xpp}")
        if not xpp <= min(xdp, xqp):
            raise bad_value(model, unit, "xdpp_pu", xpp,
                            f"<= min(xdp_pu, xqp_pu) = {min(xdp, xqp)}")
        if not xdp <= row[GENROU_XD_PU]:
            raise bad_value(model, unit, "xdp_pu", xdp, f"<= xd_pu = {row[GENROU_XD_PU]}")
        if not xqp <= row[GENROU_XQ_PU]:
            raise bad_value(model, unit, "xqp_pu", xqp, f"<= xq_pu = {row[GENROU_XQ_PU]}")
        x_source = row[_GENROU_X_SOURCE]
        if abs(x_source - xpp) > _X_SOURCE_RTOL * xpp:
            warnings.warn(f"{model} unit {unit}: x_source_pu = {x_source} differs from "
                          f"xdpp_pu = {xpp}; the Norton reactance uses xdpp_pu",
                          RuntimeWarning, stacklevel=3)
        row[GENROU_SAT_A_PU], row[GENROU_SAT_B] = fit_unit_saturation(
            model, unit, "s12", 1.0, row[_GENROU_S10], 1.2, row[_GENROU_S12] * s12_scale)
    table = np.ascontiguousarray(table[:, :GENROU_N_PARAMS])
    genrou_derive(table)
    return table


@njit(cache=True, _nrt=False)
def _eqp_saturation(eqp, p, i):
    """S(E'q) of a unit saturated on E'q: PSS/E's scaled quadratic, or GridPACK's
    B (E'q - A)^2 (finish_genrou_rows)."""
    sat = scaled_quadratic(eqp, p[i, GENROU_SAT_A_PU], p[i, GENROU_SAT_B])
    if p[i, GENROU_SAT_ON_EQP] == SAT_GRIDPACK:
        sat *= eqp
    return sat


@njit(cache=True)
def genrou_derive(p):
    """Fill the derived columns (GENROU_GAMMA_D to GENROU_QUOT_DENOM) of every unit.

    They are expressions of constants that the equations evaluated at every call; here they
    are evaluated once, by the same operations, so the equations give the same bits.
    """
    for row in p:
        xpp, xl = row[GENROU_XPP_PU], row[GENROU_XL_PU]
        row[GENROU_GAMMA_D] = (row[GENROU_XDP_PU] - xpp) / (row[GENROU_XDP_PU] - xl) ** 2
        row[GENROU_GAMMA_Q] = (row[GENROU_XQP_PU] - xpp) / (row[GENROU_XQP_PU] - xl) ** 2
        # GENSAL has no q-axis saturation: its share is 0
        row[GENROU_G_QD] = (0.0 if row[GENROU_SAT_ON_EQP] != 0.0
                            else (row[GENROU_XQ_PU] - xl) / (row[GENROU_XD_PU] - xl))
        major, ratio, denom = quotient_constants(row[GENROU_RA_PU], xpp)
        row[GENROU_QUOT_MAJOR] = major
        row[GENROU_QUOT_RATIO] = ratio
        row[GENROU_QUOT_DENOM] = denom


@njit(cache=True, _nrt=False, forceinline=True)
def _genrou_divide_by_source(a, p, i):
    """a / (Ra + jX'') of unit i."""
    return divide_by(a, p[i, GENROU_QUOT_MAJOR], p[i, GENROU_QUOT_RATIO],
                     p[i, GENROU_QUOT_DENOM])


def pack_gencls(records: Sequence[Mapping[str, object]]) -> np.ndarray:
    """GENCLS parameter table [n, GENCLS_N_PARAMS]; |E'| stays 0 until gencls_init."""
    return read_records("GENCLS", records, _GENCLS_SPEC, GENCLS_N_PARAMS, require_model=True)


@njit(cache=True, _nrt=False)
def swing_rate(pm, d, dw, te, h_s, torque_form):
    """d(dw)/dt. PSS/E form (docs/models.md 2.4): mechanical power divided by speed, damping on dw
    in the power numerator. Torque form (ANDES): 2H dw/dt = Pm - D dw - Te. They differ by
    about dw * Pm, which the peer comparison with ANDES needs to switch off."""
    if torque_form != 0.0:
        return (pm - d * dw - te) / (2.0 * h_s)
    return ((pm - d * dw) / (1.0 + dw) - te) / (2.0 * h_s)


@njit(cache=True, _nrt=False)
def _genrou_psi_pp(x, p, i):
    """(psi''_d, psi''_q) of unit i from its flux states."""
    xpp = p[i, GENROU_XPP_PU]
    xl = p[i, GENROU_XL_PU]
    xdp = p[i, GENROU_XDP_PU]
    xqp = p[i, GENROU_XQP_PU]
    psi_d = ((xpp - xl) * x[i, GENROU_EQP_PU] + (xdp - xpp) * x[i, GENROU_PSIKD_PU]) / (xdp - xl)
    psi_q = -((xpp - xl) * x[i, GENROU_EDP_PU] + (xqp - xpp) * x[i, GENROU_PSIKQ_PU]) / (xqp - xl)
    return psi_d, psi_q


@njit(cache=True, _nrt=False)
def _rotation(delta_rad):
    return complex(math.cos(delta_rad), math.sin(delta_rad))


@njit(cache=True, _nrt=False)
def _genrou_algebra(x, p, i, rot, v):
    """Stator solution of unit i at terminal voltage v; rot is its e^{j delta}.

    Returns I_d, I_q (machine base), Te, XadIfd, XaqI1q and the terminal current in the
    network frame on the machine base.
    """
    psi_d, psi_q = _genrou_psi_pp(x, p, i)
    i_net = _genrou_divide_by_source(complex(psi_d, psi_q) * rot - v, p, i)
    i_dq = 1j * i_net * rot.conjugate()
    i_d = i_dq.real
    i_q = i_dq.imag
    eqp = x[i, GENROU_EQP_PU]
    if p[i, GENROU_SAT_ON_EQP] != 0.0:  # GENSAL: E'q*S(E'q), d axis only (g_qd = 0)
        sat = _eqp_saturation(eqp, p, i)
        sat_d = eqp * sat
    else:
        sat = scaled_quadratic(magnitude(complex(psi_d, psi_q)), p[i, GENROU_SAT_A_PU],
                               p[i, GENROU_SAT_B])
        sat_d = psi_d * sat
    te = psi_d * i_q - psi_q * i_d
    xd = p[i, GENROU_XD_PU]
    xq = p[i, GENROU_XQ_PU]
    xdp = p[i, GENROU_XDP_PU]
    xqp = p[i, GENROU_XQP_PU]
    xl = p[i, GENROU_XL_PU]
    edp = x[i, GENROU_EDP_PU]
    gamma_d = p[i, GENROU_GAMMA_D]
    gamma_q = p[i, GENROU_GAMMA_Q]
    g_qd = p[i, GENROU_G_QD]
    xadifd = (eqp + (xd - xdp) * (i_d + gamma_d * (eqp - x[i, GENROU_PSIKD_PU] - (xdp - xl) * i_d))
              + sat_d)
    # -psi''_q is E''_d: the q-axis saturation acts on it, scaled by g_qd.
    xaqi1q = (edp - (xq - xqp) * (i_q - gamma_q * (edp - x[i, GENROU_PSIKQ_PU] + (xqp - xl) * i_q))
              - psi_q * g_qd * sat)
    return i_d, i_q, te, xadifd, xaqi1q, i_net


@njit(cache=True)
def genrou_admittance(p, base_mva):
    """Norton admittances Y_g (system pu) to add to the Y-matrix diagonal; constant."""
    n = p.shape[0]
    y_g = np.empty(n, dtype=np.complex128)
    for i in range(n):
        y_g[i] = ((p[i, GENROU_MBASE_MVA] / base_mva)
                  / complex(p[i, GENROU_RA_PU], p[i, GENROU_XPP_PU]))
    return y_g


@njit(cache=True, _nrt=False)
def genrou_rotations(x, out_rot):
    """e^{j delta} of every unit into out_rot, for genrou_norton, genrou_electrical and
    genrou_derivatives at the same states (one cos and sin per unit and state)."""
    for i in range(x.shape[0]):
        out_rot[i] = _rotation(x[i, GENROU_DELTA_RAD])


@njit(cache=True, _nrt=False)
def genrou_norton(x, p, rot, base_mva, out_i_n):
    """Norton currents I_N (system pu, network frame) into out_i_n; rot from genrou_rotations."""
    for i in range(x.shape[0]):
        psi_d, psi_q = _genrou_psi_pp(x, p, i)
        e_net = complex(psi_d, psi_q) * rot[i]
        out_i_n[i] = _genrou_divide_by_source((p[i, GENROU_MBASE_MVA] / base_mva) * e_net, p, i)


@njit(cache=True)
def genrou_electrical(x, p, rot, v_term, base_mva, out_i_term, out_te, out_xadifd):
    """Terminal current I_N - Y_g V (system pu), air-gap torque Te and field current XadIfd
    (both machine base) at terminal voltages v_term; rot from genrou_rotations."""
    for i in range(x.shape[0]):
        _, _, te, xadifd, _, i_net = _genrou_algebra(x, p, i, rot[i], v_term[i])
        out_i_term[i] = i_net * (p[i, GENROU_MBASE_MVA] / base_mva)
        out_te[i] = te
        out_xadifd[i] = xadifd


@njit(cache=True, _nrt=False)
def genrou_derivatives(x, p, rot, v_term, efd, pm, omega_b, base_mva, dx):
    """dx = f(x) with terminal voltages v_term (system frame), field voltages efd and
    mechanical powers pm (machine base), omega_b in rad/s; rot from genrou_rotations.

    base_mva is unused by the equations (they are on MBASE) and kept so that every machine
    kernel has the same interface.
    """
    for i in range(x.shape[0]):
        i_d, i_q, te, xadifd, xaqi1q, _ = _genrou_algebra(x, p, i, rot[i], v_term[i])
        dw = x[i, GENROU_DW_PU]
        dx[i, GENROU_DELTA_RAD] = omega_b * dw
        dx[i, GENROU_DW_PU] = swing_rate(pm[i], p[i, GENROU_D_PU], dw, te, p[i, GENROU_H_S],
                                         p[i, GENROU_TORQUE_FORM])
        dx[i, GENROU_EQP_PU] = (efd[i] - xadifd) / p[i, GENROU_TD0P_S]
        dx[i, GENROU_EDP_PU] = -xaqi1q / p[i, GENROU_TQ0P_S]
        dx[i, GENROU_PSIKD_PU] = ((x[i, GENROU_EQP_PU] - x[i, GENROU_PSIKD_PU]
                                   - (p[i, GENROU_XDP_PU] - p[i, GENROU_XL_PU]) * i_d)
                                  / p[i, GENROU_TD0PP_S])
        dx[i, GENROU_PSIKQ_PU] = ((x[i, GENROU_EDP_PU] - x[i, GENROU_PSIKQ_PU]
                                   + (p[i, GENROU_XQP_PU] - p[i, GENROU_XL_PU]) * i_q)
                                  / p[i, GENROU_TQ0PP_S])


@njit(cache=True)
def genrou_init(p, v0, s0_sys, base_mva):
    """Steady state from the power flow (docs/models.md 2.5): (x0, efd0, pm0).

    v0: terminal voltages (complex, pu); s0_sys: generated P + jQ (system pu). efd0 equals
    XadIfd0 and pm0 equals Te0 (both machine base).
    """
    n = p.shape[0]
    x0 = np.zeros((n, GENROU_N_STATES))
    efd0 = np.empty(n)
    pm0 = np.empty(n)
    for i in range(n):
        ra = p[i, GENROU_RA_PU]
        xd = p[i, GENROU_XD_PU]
        xq = p[i, GENROU_XQ_PU]
        xdp = p[i, GENROU_XDP_PU]
        xqp = p[i, GENROU_XQP_PU]
        xpp = p[i, GENROU_XPP_PU]
        xl = p[i, GENROU_XL_PU]
        i_t = (s0_sys[i] * (base_mva / p[i, GENROU_MBASE_MVA]) / v0[i]).conjugate()
        psi0 = v0[i] + complex(ra, xpp) * i_t
        psi_mag = abs(psi0)
        alpha = math.atan2(psi0.imag, psi0.real)
        beta = math.atan2(i_t.imag, i_t.real)
        sat0 = scaled_quadratic(psi_mag, p[i, GENROU_SAT_A_PU], p[i, GENROU_SAT_B])
        g_qd = p[i, GENROU_G_QD]
        b = (xq - xpp) * abs(i_t)
        phi = alpha - beta
        delta0 = alpha + math.atan2(b * math.cos(phi),
                                    (1.0 + g_qd * sat0) * psi_mag + b * math.sin(phi))
        unrot = _rotation(delta0).conjugate()
        psi_dq = psi0 * unrot
        i_rot = i_t * unrot
        i_q0 = i_rot.real
        i_d0 = -i_rot.imag
        eqp0 = psi_dq.real + (xdp - xpp) * i_d0
        edp0 = (xq - xqp) * i_q0 + g_qd * sat0 * psi_dq.imag  # -g_qd*S0*E''_d0, E''_d0 = -psi''_q0
        x0[i, GENROU_DELTA_RAD] = delta0
        x0[i, GENROU_EQP_PU] = eqp0
        x0[i, GENROU_EDP_PU] = edp0
        x0[i, GENROU_PSIKD_PU] = eqp0 - (xdp - xl) * i_d0
        x0[i, GENROU_PSIKQ_PU] = edp0 + (xqp - xl) * i_q0
        if p[i, GENROU_SAT_ON_EQP] != 0.0:  # GENSAL: E'q0 (1 + S(E'q0)) + (Xd - X'd) Id0
            efd0[i] = eqp0 * (1.0 + _eqp_saturation(eqp0, p, i)) + (xd - xdp) * i_d0
        else:
            efd0[i] = (1.0 + sat0) * psi_dq.real + (xd - xpp) * i_d0
        pm0[i] = (psi0 * i_t.conjugate()).real
    return x0, efd0, pm0


@njit(cache=True)
def gencls_admittance(p, base_mva):
    """Norton admittances Y_g (system pu); constant."""
    n = p.shape[0]
    y_g = np.empty(n, dtype=np.complex128)
    for i in range(n):
        y_g[i] = ((p[i, GENCLS_MBASE_MVA] / base_mva)
                  / complex(p[i, GENCLS_RA_PU], p[i, GENCLS_XP_PU]))
    return y_g


@njit(cache=True, _nrt=False)
def gencls_norton(x, p, base_mva, out_i_n):
    """Norton currents I_N (system pu, network frame) into out_i_n."""
    for i in range(x.shape[0]):
        e_net = p[i, GENCLS_E_PU] * _rotation(x[i, GENCLS_DELTA_RAD])
        out_i_n[i] = ((p[i, GENCLS_MBASE_MVA] / base_mva) * e_net
                      / complex(p[i, GENCLS_RA_PU], p[i, GENCLS_XP_PU]))


@njit(cache=True, _nrt=False)
def _gencls_current(x, p, i, v):
    """Terminal current (machine base, network frame) and Te of unit i."""
    e_net = p[i, GENCLS_E_PU] * _rotation(x[i, GENCLS_DELTA_RAD])
    i_net = (e_net - v) / complex(p[i, GENCLS_RA_PU], p[i, GENCLS_XP_PU])
    return i_net, (e_net * i_net.conjugate()).real


@njit(cache=True)
def gencls_electrical(x, p, v_term, base_mva, out_i_term, out_te):
    """Terminal current I_N - Y_g V (system pu) and Te (machine base)."""
    for i in range(x.shape[0]):
        i_net, te = _gencls_current(x, p, i, v_term[i])
        out_i_term[i] = i_net * (p[i, GENCLS_MBASE_MVA] / base_mva)
        out_te[i] = te


@njit(cache=True, _nrt=False)
def gencls_derivatives(x, p, v_term, pm, omega_b, base_mva, dx):
    """dx = f(x); H = 0 is an infinite bus (no swing equation). base_mva as for GENROU."""
    for i in range(x.shape[0]):
        h_s = p[i, GENCLS_H_S]
        if h_s <= 0.0:
            dx[i, GENCLS_DELTA_RAD] = 0.0
            dx[i, GENCLS_DW_PU] = 0.0
            continue
        _, te = _gencls_current(x, p, i, v_term[i])
        dw = x[i, GENCLS_DW_PU]
        dx[i, GENCLS_DELTA_RAD] = omega_b * dw
        dx[i, GENCLS_DW_PU] = swing_rate(pm[i], p[i, GENCLS_D_PU], dw, te, h_s,
                                         p[i, GENCLS_TORQUE_FORM])


@njit(cache=True)
def gencls_init(p, v0, s0_sys, base_mva):
    """Steady state from the power flow: (x0, pm0); writes |E'| into p[:, GENCLS_E_PU]."""
    n = p.shape[0]
    x0 = np.zeros((n, GENCLS_N_STATES))
    pm0 = np.empty(n)
    for i in range(n):
        i_t = (s0_sys[i] * (base_mva / p[i, GENCLS_MBASE_MVA]) / v0[i]).conjugate()
        e0 = v0[i] + complex(p[i, GENCLS_RA_PU], p[i, GENCLS_XP_PU]) * i_t
        p[i, GENCLS_E_PU] = abs(e0)
        x0[i, GENCLS_DELTA_RAD] = math.atan2(e0.imag, e0.real)
        pm0[i] = (e0 * i_t.conjugate()).real
    return x0, pm0
