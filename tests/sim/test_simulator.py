"""The simulator on the 39-bus FIDVR case: steady state, determinism, step convergence,
the compiled path against plain Python, FIDVR without and with shedding, synchronism."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from safeshed.case.build import make_case
from safeshed.errors import InputError
from safeshed.sim import acmotor as am
from safeshed.sim import integrator as ig
from safeshed.sim import model as md
from safeshed.sim import network as nw
from safeshed.sim.simulator import Fault, Simulator
from safeshed.studies.convergence import step_convergence
from safeshed.studies.report import recovery_summary

from conftest import ROOT, checked


@pytest.fixture(scope="module")
def case(project_config):
    return make_case(project_config)


@pytest.fixture(scope="module")
def settings(project_config):
    return project_config.simulation


@pytest.fixture(scope="module")
def sim(case, settings):
    return Simulator(case, settings)


def steps(seconds, settings):
    return int(round(seconds / settings.step_s))


def test_initial_network_solution_reproduces_the_power_flow(sim):
    assert sim.v0_error_pu < 1e-9


def test_flat_run_stays_at_the_initial_point(sim):
    tr = sim.simulate(None)
    assert tr.status == "ok" and tr.steps_taken == 2000
    # measured over 10 s: 7e-12 pu, 5e-15 pu and 4e-13 rad, the rounding of the initial
    # point; bounds about 15 to 25 times that, so a drift of a real model error shows
    assert np.abs(tr.v_pu - tr.v_pu[0]).max() < 1e-10
    assert np.abs(tr.speed_dev_pu).max() < 1e-13
    assert np.abs(tr.delta_rad - tr.delta_rad[0]).max() < 1e-11


def test_reset_makes_runs_independent_and_identical(case, settings, sim):
    first = sim.simulate(Fault(4, 0.15), horizon_s=2.0)
    sim.simulate(Fault(21, 0.28), horizon_s=2.0)
    again = sim.simulate(Fault(4, 0.15), horizon_s=2.0)
    fresh = Simulator(case, settings).simulate(Fault(4, 0.15), horizon_s=2.0)
    np.testing.assert_array_equal(first.v, again.v)
    np.testing.assert_array_equal(first.v, fresh.v)
    np.testing.assert_array_equal(first.motor_state, fresh.motor_state)


def _continue(sim, n_controls=15):
    """Samples and final states of n_controls more 0.1-s control steps, shedding at one."""
    rows = []
    for k in range(n_controls):
        if k == 3:
            sim.shed(np.array([0.2, 0.1, 0.0]))
        rows.append(sim.advance(20, 4))
    return np.vstack(rows), sim.model.x.copy(), sim.model.mo_state.copy(), sim.model.v.copy()


@pytest.mark.parametrize("impl", ["compiled", "py_func"])
def test_port_transfer_holds_the_entries_of_z_after_every_change(case, settings, impl):
    """The stepping loop reads Z through zp_re and zp_im: they must be its entries, bit for
    bit, after assembly, fault application, clearing, shedding and reset."""
    sim = Simulator(case, settings)
    m = sim.model
    sources = np.concatenate([m.gr_bus, m.gc_bus, m.nl_bus])

    def check(when):
        z = m.z[np.ix_(m.ports, sources)].T
        assert np.array_equal(m.zp_re, z.real) and np.array_equal(m.zp_im, z.imag), when
        if impl == "py_func":
            zp_re, zp_im = np.full_like(m.zp_re, np.nan), np.full_like(m.zp_im, np.nan)
            nw.port_transfer.py_func(m.z, m.ports, m.gr_bus, m.gc_bus, m.nl_bus, zp_re, zp_im)
            assert np.array_equal(zp_re, m.zp_re) and np.array_equal(zp_im, m.zp_im), when

    check("assembled")
    z0 = m.z.copy()
    sim.reset(Fault(4, 0.15))
    sim.advance(steps(1.05, settings), 4)
    assert m.fault[md.FAULT_ON] != 0.0
    check("fault on")
    sim.advance(steps(0.15, settings), 4)
    assert m.fault[md.FAULT_ON] == 0.0
    check("fault cleared")
    sim.shed(np.array([0.2, 0.0, 0.1]))
    assert not np.array_equal(m.z, z0)
    check("shed")
    sim.reset(None)
    assert np.array_equal(m.z, z0)
    check("reset")


def test_machine_injections_are_those_of_the_states_after_every_event(case, settings):
    """resolve (after fault switching, shedding and a motor's discrete change) reuses the
    machines' Norton currents and rotations of the last network solution: they must be
    those of the present machine states, bit for bit."""
    sim = Simulator(case, settings)
    m = sim.model
    names = ("gr_rot", "i_gr", "i_gc")

    def check(when):
        held = {name: getattr(m, name).copy() for name in names}
        nw.machine_injections(m)
        for name in names:
            assert np.array_equal(getattr(m, name), held[name]), (when, name)

    check("assembled")
    sim.reset(Fault(4, 0.15))
    changes = 0
    for k in range(30):  # 3 s: fault on at 1.0 s, cleared at 1.15 s, motors stalling
        if k == 12:
            sim.shed(np.array([0.2, 0.0, 0.1]))
            check("shed")
        mo_before = m.mo_state.copy()
        sim.advance(20, 4)
        changes += not np.array_equal(m.mo_state[:, am.N_CONT:], mo_before[:, am.N_CONT:])
        check(f"control step {k}")
    assert m.fault[md.FAULT_ON] == 0.0 and changes > 0


@pytest.mark.parametrize("impl", ["compiled", "py_func"])
def test_wrap_angle_is_the_modulo_formula_bit_for_bit(impl):
    wrap = ig.wrap_angle if impl == "compiled" else ig.wrap_angle.py_func
    pi = np.pi
    special = [0.0, -0.0, pi, -pi, np.nextafter(pi, 0.0), np.nextafter(-pi, 0.0),
               np.nextafter(pi, 4.0), np.nextafter(-pi, -4.0), 2 * pi, -2 * pi, 3 * pi, 1e-300,
               -1e-300, 1e3, -1e3, 1e17, np.inf, -np.inf, np.nan]
    angles = np.concatenate([special, np.random.default_rng(0).uniform(-10.0, 10.0, 2000)])
    for d in map(float, angles):
        expected = (d + math.pi) % (2.0 * math.pi) - math.pi if math.isfinite(d) else math.nan
        got = wrap(d)
        assert np.array_equal(np.float64(got), np.float64(expected), equal_nan=True), d
        assert math.copysign(1.0, got) == math.copysign(1.0, expected) or math.isnan(got), d


@pytest.mark.parametrize("impl", ["compiled", "py_func"])
def test_newton_residual_returns_its_largest_squared_magnitude(sim, impl):
    """The convergence test takes the root of the returned value: it must be the largest
    |G|^2, whose root is the largest |G| (sqrt is monotonic)."""
    residual = nw._residual if impl == "compiled" else nw._residual.py_func
    m = sim.model
    n_nl = len(m.nl_port)
    rng = np.random.default_rng(3)
    nl_first = len(m.gr_bus) + len(m.gc_bus)
    z_nn = (m.zp_re + 1j * m.zp_im)[nl_first:, m.nl_port].T
    for _ in range(20):
        nl_j, v_lin, nl_v = (rng.normal(size=n_nl) + 1j * rng.normal(size=n_nl)
                             for _ in range(3))
        rhs = np.zeros(2 * n_nl)
        worst = residual(m.zp_re, m.zp_im, nl_first, m.nl_port, nl_j, rhs, v_lin, nl_v)
        g = nl_v - v_lin - z_nn @ nl_j
        assert np.allclose(rhs, -np.column_stack([g.real, g.imag]).ravel(), rtol=1e-12)
        assert worst == pytest.approx(np.max(np.abs(g)) ** 2, rel=1e-12)
        assert math.sqrt(worst) == max(math.sqrt(-rhs[2 * s] * -rhs[2 * s]
                                                 + -rhs[2 * s + 1] * -rhs[2 * s + 1])
                                       for s in range(n_nl))


def test_fault_free_segment_restored_is_the_simulated_one(case, settings):
    fault = Fault(4, 0.15)
    direct = Simulator(case, settings)
    direct.reset(fault)
    direct_rows = direct.advance(200, 4)
    direct_rest = _continue(direct)
    sim = Simulator(case, settings)
    sim.reset(Fault(7, 0.28))
    sim.advance_fault_free(200, 4)  # simulated here, under another fault
    sim.reset(fault)
    restored_rows = sim.advance_fault_free(200, 4)  # restored
    assert sim.t_s == 1.0
    np.testing.assert_array_equal(restored_rows, direct_rows)
    for got, want in zip(_continue(sim), direct_rest, strict=True):
        np.testing.assert_array_equal(got, want)


def test_fault_free_segment_is_refused_where_it_is_not(case, settings):
    sim = Simulator(case, settings)
    sim.reset(Fault(4, 0.15))
    with pytest.raises(ValueError, match="reach the fault at step 200"):
        sim.advance_fault_free(220, 4)
    sim.shed(np.array([0.1, 0.0, 0.0]))
    with pytest.raises(ValueError, match="nothing shed"):
        sim.advance_fault_free(100, 4)
    sim.reset(None)
    sim.advance(20, 4)
    with pytest.raises(ValueError, match="reset simulator"):
        sim.advance_fault_free(100, 4)


def _max_difference(case, settings, fault, horizon_s, motors):
    rows = step_convergence(case, settings.with_(motors=motors), fault, horizon_s,
                            [settings.step_s], 0.001)
    return rows[0]["max_dv_pu"]


def test_step_convergence_without_motors(case, settings):
    """5 ms against 1 ms, bus-4 fault of 0.15 s, the whole 10 s."""
    assert _max_difference(case, settings, Fault(4, 0.15), 10.0, motors=False) < 0.005


def test_modified_euler_converges_at_second_order_without_motors(case, settings):
    """Halving the step divides the error by about 4 when every model is continuous."""
    rows = step_convergence(case, settings.with_(motors=False), Fault(4, 0.15), 2.0,
                            [0.01, 0.005, 0.0025], 0.0005)
    errors = [row["max_dv_pu"] for row in rows]
    assert errors[0] / errors[1] > 3.0 and errors[1] / errors[2] > 3.0


def test_step_convergence_refuses_a_step_that_is_no_multiple_of_the_reference(case, settings):
    with pytest.raises(InputError, match="whole multiple"):
        step_convergence(case, settings, Fault(4, 0.15), 0.1, [0.0015], 0.001)


@pytest.mark.parametrize("motor_logic", [
    pytest.param("per_step", marks=pytest.mark.xfail(strict=True, raises=AssertionError,
                                                      reason=(
        "known: with the motor logic once per step (PSS/E, GridPACK), the 5-ms run differs "
        "from the 1-ms run by 0.0061 pu at 1.18 s, just after clearing; the bound is 0.005 "
        "pu. The contactor lags V_m by a step and the regions change only at step ends, so "
        "the error falls only in proportion to the step (safeshed step-convergence)"))),
    "convergent"])
def test_step_convergence_with_motors_until_the_pole_slip(case, settings, motor_logic):
    """With motors the same fault ends in a pole slip of generator 31 at about 2.33 s, and
    trajectories of different steps cannot be compared point by point after it; before it
    (to 2.0 s) the 5-ms run agrees with the 1-ms run."""
    assert _max_difference(case, settings.with_(motor_logic=motor_logic), Fault(4, 0.15), 2.0,
                           motors=True) < 0.005


def test_only_the_convergent_motor_logic_converges_faster_than_first_order(case, settings):
    """Halving the step from 5 ms: the error falls by a factor of about 2 with the logic once
    per step, and by more with the convergent logic (against a 0.5-ms run, to 2 s)."""
    ratios = {}
    for logic in ("per_step", "convergent"):
        rows = step_convergence(case, settings.with_(motor_logic=logic), Fault(4, 0.15), 2.0,
                                [0.005, 0.0025], 0.0005)
        ratios[logic] = rows[0]["max_dv_pu"] / rows[1]["max_dv_pu"]
    assert ratios["per_step"] < 2.3
    assert ratios["convergent"] > 2.5


@pytest.mark.parametrize("motor_logic", ["per_step", "convergent"])
def test_convergent_logic_reclassifies_the_motors_at_fault_clearing(case, settings,
                                                                     motor_logic):
    """At t+ of clearing, the convergent logic leaves every motor in the region of its
    voltage; once per step, the motors that were in region III during the fault stay
    there for the first step after it."""
    sim = Simulator(case, settings.with_(motor_logic=motor_logic))
    fault = Fault(4, 0.15)
    sim.reset(fault)
    sim.advance(steps(settings.fault_start_s + fault.duration_s, settings), 4)
    m = sim.model
    assert (m.mo_state[:, am.S_REGION] == am.REGION_III).all()
    assert ig.set_fault(m, False)
    stale = [am.acmotor_reclassify(abs(m.v[m.nl_bus[m.mo_slot[r]]]), m.mo_cst[r],
                                   m.mo_state[r].copy()) for r in range(m.mo_cst.shape[0])]
    assert not any(stale) if motor_logic == "convergent" else all(stale)


def test_the_contactor_rule_reaches_the_motors(case, settings):
    """GridPACK's contactor rule on every motor row; on a bus-4 fault the runs agree bit for
    bit until the fault clears (the rules agree on a fall), then part: GridPACK's motors
    reconnect on the dropout ramp as the voltage recovers (docs/models.md 6.7)."""
    runs = {}
    for rule in ("wecc", "gridpack"):
        sim = Simulator(case, settings.with_(contactor_rule=rule))
        flag = 1.0 if rule == "gridpack" else 0.0
        assert (sim.model.mo_cst[:, am.C_CONTACTOR_GRIDPACK] == flag).all()
        runs[rule] = sim.simulate(Fault(4, 0.15), horizon_s=3.0)
    wecc, gridpack = runs["wecc"], runs["gridpack"]
    cleared = steps(settings.fault_start_s + 0.15, settings)
    np.testing.assert_array_equal(wecc.v[:cleared + 1], gridpack.v[:cleared + 1])
    k_wecc = wecc.motor_state[:, :, am.S_KCON]
    k_gridpack = gridpack.motor_state[:, :, am.S_KCON]
    assert k_wecc.min() == 0.0  # the contactors dropped out
    assert (k_gridpack - k_wecc).max() > 0.3  # GridPACK's reconnected earlier (0.40 here)
    assert np.abs(wecc.v_of(504) - gridpack.v_of(504)).max() > 0.05


def test_an_unknown_motor_logic_is_named(project_config):
    config = project_config.as_dict()
    config["simulation"]["motor_logic"] = "sometimes"
    with pytest.raises(InputError, match="simulation.motor_logic") as err:
        checked(config, "my.yaml")
    assert "my.yaml" in str(err.value) and "sometimes" in str(err.value)


def test_compiled_engine_equals_plain_python(tmp_path, case, settings):
    """The same 0.25-s run (fault at 0.1 s for 0.05 s, one shed) with NUMBA_DISABLE_JIT=1."""
    script = (
        "import json, sys, numpy as np\n"
        "from safeshed.config import read_config\n"
        "from safeshed.case.build import make_case\n"
        "from safeshed.sim.simulator import Fault, Simulator\n"
        "config = read_config(['config/config.yaml'])\n"
        "sim = Simulator(make_case(config), config.simulation)\n"
        "tr = sim.simulate(Fault(4, 0.05, 0.1), horizon_s=0.25,\n"
        "                  shed_schedule={40: np.array([0.2, 0.1, 0.0])})\n"
        "np.save(sys.argv[1], tr.v)\n"
    )
    out = tmp_path / "python.npy"
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    subprocess.run([sys.executable, "-c", script, str(out)], cwd=ROOT, env=env, check=True)
    compiled = Simulator(case, settings).simulate(
        Fault(4, 0.05, 0.1), horizon_s=0.25, shed_schedule={40: np.array([0.2, 0.1, 0.0])})
    np.testing.assert_allclose(np.load(out), compiled.v, rtol=0, atol=1e-10)


def _summary(sim, project_config, fault, schedule=None):
    tr = sim.simulate(fault, shed_schedule=schedule)
    net = sim.case.network
    return tr, recovery_summary(tr, fault, net.bus[net.observed_buses],
                                project_config.envelope)


@pytest.mark.parametrize("duration_s", [0.15, 0.28])
def test_bus4_fault_without_control_is_fidvr(sim, project_config, duration_s):
    tr, summary = _summary(sim, project_config, Fault(4, duration_s))
    stalled = {m["bus"]: m["stalled_s"] for m in summary["motors"]}
    # the motors next to the fault stall during it and stay stalled
    assert stalled[504] is not None and stalled[504] < 1.0 + duration_s
    assert stalled[507] is not None and stalled[507] < 1.0 + duration_s
    assert not summary["envelope_met"]
    for bus in (4, 7, 8, 18):
        assert summary["observed"][bus]["v_clearing_plus_1_5s_pu"] < 0.95


def test_prompt_full_shed_restores_the_envelope(sim, project_config, settings):
    """Shedding all controlled load at clearing meets the envelope on the 0.15-s bus-4 fault;
    20 % at clearing does not (the paper's per-step limit)."""
    clearing = steps(1.15, settings)
    _, full = _summary(sim, project_config, Fault(4, 0.15), {clearing: np.ones(3)})
    _, small = _summary(sim, project_config, Fault(4, 0.15), {clearing: np.full(3, 0.2)})
    assert full["envelope_met"] and full["lost_synchronism_s"] is None
    assert not small["envelope_met"]


def test_shedding_clamps_at_zero_and_reports_megawatts(sim, settings):
    sim.reset(None)
    shed = [sim.shed(np.array([0.2, 0.0, 0.5])) for _ in range(5)]
    np.testing.assert_array_equal(sim.remaining_fraction, [0.0, 1.0, 0.0])
    total = np.sum(shed, axis=0)
    net = sim.case.network
    p_504 = net.load_p_mw[net.bus[net.load_bus] == 504].sum()
    assert total[0] == pytest.approx(p_504) and total[1] == 0.0
    # the motor record follows the bus's remaining fraction
    assert sim.model.mo_state[0, am.S_FON] == pytest.approx(0.0, abs=1e-12)


def test_pole_slip_is_ridden_through_or_stops_the_run(case, settings):
    tr = Simulator(case, settings).simulate(Fault(4, 0.28))
    assert tr.status == "ok" and tr.steps_taken == 2000
    assert tr.lost_synchronism_s is not None and 1.28 < tr.lost_synchronism_s < 2.0
    assert np.isfinite(tr.v).all()
    stopped = Simulator(case, settings.with_(stop_on_loss_of_sync=True)).simulate(Fault(4, 0.28))
    assert stopped.status == "lost synchronism"
    assert stopped.steps_taken == steps(tr.lost_synchronism_s, settings)


def test_no_motor_case_keeps_synchronism_for_short_faults(case, settings):
    sim = Simulator(case, settings.with_(motors=False))
    for bus in (4, 7, 15, 21):
        tr = sim.simulate(Fault(bus, 0.15))
        assert tr.lost_synchronism_s is None, bus
        assert tr.v_of(4)[-1] > 0.95


def test_cli_simulate_writes_the_documented_columns(tmp_path):
    out = tmp_path / "traj.csv"
    summary = tmp_path / "summary.json"
    result = subprocess.run(
        [sys.executable, "-m", "safeshed.cli", "simulate", "--fault-bus", "4", "--duration",
         "0.15", "--horizon", "2.0", "--out", str(out), "--summary", "--summary-json",
         str(summary)], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "t_s"
    assert sum(h.startswith("v_") and h.endswith("_pu") for h in header) == 43
    assert sum(h.startswith("delta_") and h.endswith("_deg") for h in header) == 10
    assert "envelope met: False" in result.stdout
    assert json.loads(summary.read_text())["fault"]["bus"] == 4


def test_envelope_windows_are_half_open_after_clearing(project_config):
    envelope = project_config.envelope
    t_after = np.array([-0.1, 0.0, 1e-12, 0.005, 0.33, 0.335, 0.5, 0.505, 1.5, 1.505, 8.0])
    np.testing.assert_array_equal(envelope.window_of(t_after),
                                  [-1, -1, -1, 0, 0, 1, 1, 2, 2, 3, 3])


def test_critical_clearing_time_is_the_stability_boundary(case, settings):
    from safeshed.studies.stability import critical_clearing_time, keeps_synchronism

    sim = Simulator(case, settings.with_(motors=False, horizon_s=4.0))
    cct = critical_clearing_time(sim, 4, max_s=0.3)
    assert cct is not None and 0.1 < cct < 0.3
    assert keeps_synchronism(sim, 4, cct)
    assert not keeps_synchronism(sim, 4, cct + settings.step_s)


def test_network_failure_ends_the_run_with_its_status(case, settings):
    """Constant-power static loads kept down to 0.05 pu have no network solution under a
    bolted fault: the run stops at the fault with that status and no garbage rows."""
    sim = Simulator(case, settings.with_(static_p_power=1.0, static_q_power=1.0,
                                         impedance_below_pu=0.05))
    tr = sim.simulate(Fault(4, 0.15))
    assert tr.status == "network solution failed"
    assert tr.steps_taken == steps(1.0, settings)
    assert np.isfinite(tr.v).all() and len(tr.t_s) == tr.steps_taken + 1
    # and it is not counted as stable: no critical clearing time from failed runs
    from safeshed.studies.stability import critical_clearing_time, keeps_synchronism

    assert not keeps_synchronism(sim, 4, 0.15)
    assert critical_clearing_time(sim, 4, max_s=0.05) is None


def test_zip_static_loads_keep_the_steady_state(case, settings):
    sim = Simulator(case, settings.with_(static_p_current=0.3, static_p_power=0.2,
                                         static_q_current=0.1, static_q_power=0.4))
    assert sim.v0_error_pu < 1e-9
    tr = sim.simulate(None, horizon_s=2.0)
    assert np.abs(tr.v_pu - tr.v_pu[0]).max() < 1e-12  # measured 2e-14 pu over 2 s


def test_zip_static_loads_ride_through_a_bolted_fault(case, settings):
    """Constant-current and constant-power parts become impedance at low voltage, so the
    network has a solution with the faulted bus at 0 V."""
    sim = Simulator(case, settings.with_(static_p_current=0.3, static_p_power=0.3,
                                         static_q_current=0.3, static_q_power=0.3,
                                         horizon_s=2.0))
    tr = sim.simulate(Fault(4, 0.15))
    assert tr.status == "ok" and np.isfinite(tr.v).all()
    assert np.abs(tr.v_of(4)).min() < 1e-3  # the fault did hold the bus down


def test_shedding_then_advancing(sim, settings):
    sim.reset(Fault(4, 0.15))
    obs = sim.advance(steps(1.0, settings), 4)
    assert obs.shape == (50, 4) and sim.status == "ok"
    assert not sim.shed(np.zeros(3)).any()
    shed_mw = sim.shed(np.full(3, 0.2))
    obs = sim.advance(20, 4)
    assert obs.shape == (5, 4) and np.all(shed_mw > 0)
    np.testing.assert_allclose(sim.remaining_fraction, 0.8)


def test_a_window_is_judged_from_its_start_to_the_end_of_the_run(project_config):
    """A dip below 0.9 pu at +3.2 s fails the 0.9-pu window, though not inside its own
    interval; a run too short to reach a window has no value there."""
    envelope = project_config.envelope
    t_after = np.array([0.005, 0.2, 0.4, 0.6, 1.0, 2.0, 3.2, 5.0])
    v = np.array([[0.5, 0.85, 0.92, 0.96, 0.97, 0.96, 0.89, 0.97],
                  [0.5, 0.85, 0.92, 0.96, 0.97, 0.96, 0.96, 0.97]]).T
    lowest = envelope.lowest_from_window(t_after, v)
    levels = np.array(envelope.min_v_pu)
    k09 = list(envelope.min_v_pu).index(0.9)
    assert lowest[k09, 0] == 0.89 and lowest[k09, 1] == 0.96
    assert not lowest[k09, 0] >= levels[k09] and lowest[k09, 1] >= levels[k09]
    np.testing.assert_array_equal(lowest[:, 1], [v[t_after > t, 1].min()
                                                 for t in envelope.after_clearing_s])
    assert np.isnan(envelope.lowest_from_window(t_after[:2], v[:2])[-1]).all()
