"""EXDC1 against ANDES's IEEEX1 on a fault (issue 23).

IEEEX1 reads EXDC1's DYR record and has the same blocks, but limits VR to VRMAX |Vt| and
VRMIN |Vt| where EXDC1 limits it to VRMAX and VRMIN (safeshed.sim.exdc1): the two are compared
with limits neither run reaches. The default case with each IEEET1 made an EXDC1 with a
lead-lag (TC = 0.2 s, TB = 0.4 s), the peer check's fault, bounds and torque-form swing
equation (safeshed.export.peer.PEER_CHECK).
"""

from __future__ import annotations

import copy

import pytest

pytest.importorskip("andes")

from safeshed.case.build import make_case  # noqa: E402
from safeshed.case.dynamics import EXDC1_PARAMS  # noqa: E402
from safeshed.export.peer import PEER_CHECK, compare_with_andes  # noqa: E402
from safeshed.sim.simulator import Fault  # noqa: E402

FAULT = Fault(PEER_CHECK["fault"]["bus"], PEER_CHECK["fault"]["duration_s"],
              PEER_CHECK["fault"]["start_s"])
# |VR| <= KA (TC/TB) |error| <= 40 * 0.5 * 0.6 = 12 in this run; VRMAX |Vt| with the lowest
# generator terminal voltage during the fault (about 0.5 pu) stays above 25
LIMIT_PU = 50.0


def test_exdc1_agrees_with_andes_ieeex1_below_the_limits(project_config):
    case = copy.deepcopy(make_case(project_config))
    exciters = []
    for record in case.dynamics["exciters"]:
        assert record["model"] == "IEEET1"
        params = dict(record["params"], tb_s=0.4, tc_s=0.2, vrmax_pu=LIMIT_PU,
                      vrmin_pu=-LIMIT_PU)
        exciters.append(dict(record, model="EXDC1",
                             params={name: params[name] for name in EXDC1_PARAMS}))
    case.dynamics["exciters"] = exciters
    settings = project_config.simulation.with_(fault_x_pu=PEER_CHECK["fault"]["x_pu"],
                                               swing_equation="torque", horizon_s=5.0)
    diff = compare_with_andes(case, settings, FAULT, andes_models={"EXDC1": "IEEEX1"})
    assert diff.max_dv_pu < PEER_CHECK["bounds"]["max_dv_pu"], diff
    assert diff.max_dangle_deg < PEER_CHECK["bounds"]["max_dangle_deg"], diff
