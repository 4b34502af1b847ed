"""GENSAL: salient-pole machine, subtransient, quadratic saturation on the d axis only
(docs/models.md section 2a).

PSS/E DYR record (12 CONs, machine base MBASE):

    IBUS 'GENSAL' ID  T'do T''do T''qo H D Xd Xq X'd X''d Xl S(1.0) S(1.2) /

| key | unit | meaning |
|---|---|---|
| td0p_s | s | T'do, d-axis transient open-circuit time constant |
| td0pp_s | s | T''do, d-axis subtransient open-circuit time constant |
| tq0pp_s | s | T''qo, q-axis subtransient open-circuit time constant |
| h_s | s | H, inertia constant on MBASE |
| d_pu | pu | D, speed damping (as in the swing equation of GENROU) |
| xd_pu, xq_pu | pu | Xd, Xq, synchronous reactances |
| xdp_pu | pu | X'd, d-axis transient reactance (there is no q-axis transient circuit) |
| xdpp_pu | pu | X''d = X''q, subtransient reactance; the Norton reactance, = ZSORCE X |
| xl_pu | pu | Xl, stator leakage reactance |
| s10, s12 | - | S(1.0), S(1.2), saturation factor at E'q = 1.0 and 1.2 pu |

States delta, dw, E'q, psi_kd, psi''_q. Equations (PSS/E GENSAL; OpenIPSL
``Electrical/Machines/PSSE/GENSAL.mo``; GridPACK ``gensal.cpp``):

    psi''_d = E'q (X''d - Xl)/(X'd - Xl) + psi_kd (X'd - X''d)/(X'd - Xl)
    dE'q/dt    = (Efd - XadIfd) / T'do
    dpsi_kd/dt = (E'q - psi_kd - (X'd - Xl) Id) / T''do
    dpsi''_q/dt = (-psi''_q - (Xq - X''d) Iq) / T''qo
    XadIfd = E'q (1 + S(E'q)) + (Xd - X'd) (Id + (X'd - X''d)/(X'd - Xl)^2
                                              (E'q - psi_kd - (X'd - Xl) Id))

with S the PSS/E scaled quadratic through (1.0, S(1.0)) and (1.2, S(1.2)) (E S(E) = B (E - A)^2,
docs/models.md section 1), the stator behind Ra + jX''d and the swing equation as for GENROU.

These are GENROU's equations with X'q = X''d, T'qo = T''qo, no q-axis saturation (its share
g_qd = 0) and the d-axis saturation term E'q S(E'q) in place of psi''_d S(|psi''|): with X'q =
X''d, GENROU's E'd is -psi''_q and its q-axis damper psi_kq no longer enters any other
equation (a decoupled lag, kept so that the two models share one state layout). So a GENSAL
is packed into a row of the GENROU table (GENROU_SAT_ON_EQP = 1) and runs in the GENROU
kernels: one network interface, one exciter and governor coupling, one initialisation
(genrou_init from the power flow: delta from V + (Ra + jXq) I, then the flux states and
Efd0 = E'q0 (1 + S(E'q0)) + (Xd - X'd) Id0).

GridPACK departs from PSS/E in its saturation: its Sat(x) = B (x - A)^2 is fitted through
(1.0, S(1.0)), (1.2, S(1.2)) and multiplied by E'q, which agrees with PSS/E at those two
points only.
PSS/E's form is the default; ``simulation.machine_saturation: gridpack`` selects GridPACK's
(machines.finish_genrou_rows).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from safeshed.sim import machines as mc
from safeshed.sim.blocks import RULE_FINITE, RULE_NON_NEGATIVE, RULE_POSITIVE, read_records

GENSAL_PARAMS = ("td0p_s", "td0pp_s", "tq0pp_s", "h_s", "d_pu", "xd_pu", "xq_pu", "xdp_pu",
                 "xdpp_pu", "xl_pu", "s10", "s12")

_SPEC = (
    ("mbase_mva", mc.GENROU_MBASE_MVA, RULE_POSITIVE),
    ("r_source_pu", mc.GENROU_RA_PU, RULE_NON_NEGATIVE),
    ("x_source_pu", mc._GENROU_X_SOURCE, RULE_POSITIVE),
    ("td0p_s", mc.GENROU_TD0P_S, RULE_POSITIVE),
    ("td0pp_s", mc.GENROU_TD0PP_S, RULE_POSITIVE),
    ("tq0pp_s", mc.GENROU_TQ0PP_S, RULE_POSITIVE),
    ("h_s", mc.GENROU_H_S, RULE_POSITIVE),
    ("d_pu", mc.GENROU_D_PU, RULE_FINITE),
    ("xd_pu", mc.GENROU_XD_PU, RULE_POSITIVE),
    ("xq_pu", mc.GENROU_XQ_PU, RULE_POSITIVE),
    ("xdp_pu", mc.GENROU_XDP_PU, RULE_POSITIVE),
    ("xdpp_pu", mc.GENROU_XPP_PU, RULE_POSITIVE),
    ("xl_pu", mc.GENROU_XL_PU, RULE_NON_NEGATIVE),
    ("s10", mc._GENROU_S10, RULE_NON_NEGATIVE),
    ("s12", mc._GENROU_S12, RULE_NON_NEGATIVE),
)


def pack_gensal(records: Sequence[Mapping[str, object]], saturation: str = "psse"
                ) -> np.ndarray:
    """GENSAL units as rows of the GENROU table [n, GENROU_N_PARAMS] (see the module's
    docstring); the same checks and warnings as pack_genrou, naming GENSAL."""
    model = "GENSAL"
    table = read_records(model, records, _SPEC, mc._GENROU_S12 + 1, require_model=True)
    table[:, mc.GENROU_XQP_PU] = table[:, mc.GENROU_XPP_PU]
    table[:, mc.GENROU_TQ0P_S] = table[:, mc.GENROU_TQ0PP_S]
    table[:, mc.GENROU_SAT_ON_EQP] = 1.0
    return mc.finish_genrou_rows(model, table, saturation)
