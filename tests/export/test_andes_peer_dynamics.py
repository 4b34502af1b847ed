"""Peer check of the dynamics against ANDES (issue: simulator, test 6).

The exported case with the A/C motors as static loads, a bus-4 fault of 0.15 s with a fault
reactance of 1e-4 pu in both simulators, the same fixed step. Bounds after clearing: every
bus voltage within 0.01 pu, rotor angles (relative to generator 39) within 2 degrees.
"""

from __future__ import annotations

import copy

import pytest

pytest.importorskip("andes")

from safeshed.case.build import make_case  # noqa: E402
from safeshed.export.peer import compare_with_andes  # noqa: E402
from safeshed.sim.settings import parse_settings  # noqa: E402
from safeshed.sim.simulator import Fault  # noqa: E402

FAULT = Fault(4, 0.15, 1.0)


@pytest.fixture(scope="module")
def case(project_config):
    return make_case(project_config)


@pytest.fixture(scope="module")
def settings(project_config):
    return parse_settings(project_config).with_(fault_x_pu=1e-4)


def test_machines_exciters_tgov1_gast_agree_with_andes_in_its_swing_convention(case, settings):
    """With ANDES's torque-form swing equation and without IEEEG1 and IEESGO, the models
    agree within the bounds: GENROU, GENCLS, IEEET1, TGOV1, GAST, network, fault."""
    peer_case = copy.deepcopy(case)
    peer_case.dynamics["governors"] = [g for g in case.dynamics["governors"]
                                       if g["model"] in ("TGOV1", "GAST")]
    diff = compare_with_andes(peer_case, settings.with_(swing_equation="torque", horizon_s=5.0),
                              FAULT)
    assert diff.max_dv_pu < 0.01, diff
    assert diff.max_dangle_deg < 2.0, diff


@pytest.mark.xfail(strict=True, reason=(
    "known: the full case differs from ANDES by 0.039 pu and 22 deg. Two causes found: the "
    "swing equation (PSS/E power form here, torque form in ANDES: alone 0.038 pu, 16 deg on "
    "an all-GENCLS case, 0.0013 pu and 0.5 deg once matched) and the IEEEG1 and IEESGO "
    "governors (0.016 pu, 10 deg and 0.025 pu, 16 deg when added alone)"))
def test_full_case_agrees_with_andes(case, settings):
    diff = compare_with_andes(case, settings, FAULT)
    assert diff.max_dv_pu < 0.01 and diff.max_dangle_deg < 2.0, diff
