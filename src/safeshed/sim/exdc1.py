"""EXDC1: IEEE type DC1A excitation system (IEEE Std 421.5), PSS/E's EXDC1 (docs/models.md
section 4a).

PSS/E DYR record (16 CONs; voltages per unit, Efd on the machine's MBASE):

    IBUS 'EXDC1' ID  TR KA TA TB TC VRMAX VRMIN KE TE KF TF1 SWITCH E1 SE(E1) E2 SE(E2) /

| key | unit | meaning |
|---|---|---|
| tr_s | s | TR, voltage transducer time constant (0: algebraic) |
| ka | pu | KA, regulator gain |
| ta_s | s | TA, regulator time constant (0: algebraic) |
| tb_s | s | TB, lead-lag lag time constant (0: no lead-lag) |
| tc_s | s | TC, lead-lag lead time constant |
| vrmax_pu, vrmin_pu | pu | VRMAX, VRMIN, regulator limits (non-windup; VRMAX = 0 derives them) |
| ke | pu | KE, exciter self-excitation constant (0: computed by the PSS/E rule) |
| te_s | s | TE, exciter time constant |
| kf | pu | KF, rate-feedback gain |
| tf_s | s | TF1, rate-feedback time constant |
| switch | - | SWITCH; only 0 is accepted |
| e1_pu, se1, e2_pu, se2 | pu, -, pu, - | exciter saturation points E1, SE(E1), E2, SE(E2) |

Equations, with the error into the lead-lag and the rate feedback VF from Efd:

    Vm = |Vt| / (1 + sTR)
    VLL = (1 + sTC)/(1 + sTB) (Vref - Vm - VF)
    VR = KA/(1 + sTA) VLL,  VRMIN <= VR <= VRMAX (non-windup)
    TE dEfd/dt = VR - (KE + SE(Efd)) Efd
    VF = sKF/(1 + sTF1) Efd

That is IEEET1 (safeshed.sim.exciters) with the lead-lag; the two share its kernels: an
EXDC1 is packed into a row of the IEEET1 table, with TB and TC. The data rules (VRMAX = 0,
KE = 0) and the initialisation are IEEET1's (as OpenIPSL's ESDC1A applies them to DC1A).
Sources: IEEE Std 421.5 type DC1A; OpenIPSL ``Electrical/Controls/PSSE/ES/ESDC1A.mo``;
GridPACK ``exdc1.cpp``. GridPACK applies neither data rule, and passes (TA, TB) to its
lead-lag where PSS/E has (TC, TB); neither matters for data with TB = TC = 0, KE > 0 and
VRMAX > 0 such as its own 39-bus case. PSS/E's behaviour is the one here.

ANDES's IEEEX1 (derived from its EXDC2) has the same blocks but limits VR to VRMAX*|Vt| and
VRMIN*|Vt|; the two agree only while the limits are not reached.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from safeshed.sim import exciters as ex
from safeshed.sim.blocks import RULE_NON_NEGATIVE

EXDC1_PARAMS = ("tr_s", "ka", "ta_s", "tb_s", "tc_s", "vrmax_pu", "vrmin_pu", "ke", "te_s", "kf",
                "tf_s", "switch", "e1_pu", "se1", "e2_pu", "se2")

_SPEC = (ex.IEEET1_SPEC[:3]
         + (("tb_s", ex.IEEET1_TB_S, RULE_NON_NEGATIVE),
            ("tc_s", ex.IEEET1_TC_S, RULE_NON_NEGATIVE))
         + ex.IEEET1_SPEC[3:])


def pack_exdc1(records: Sequence[Mapping[str, object]], min_lag_s: float = 0.0) -> np.ndarray:
    """EXDC1 units as rows of the IEEET1 table [n, IEEET1_N_PARAMS]; IEEET1's checks, and
    TB below min_lag_s made 0 (no lead-lag) with a warning, like TR and TA."""
    return ex.pack_dc_exciter("EXDC1", records, _SPEC, min_lag_s, switch_values=(0.0,))
