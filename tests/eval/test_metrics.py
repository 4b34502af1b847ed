"""Metrics of a run, checked by hand on made-up trajectories; statistics over seeds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from safeshed.envelope import Envelope
from safeshed.eval.episodes import Run
from safeshed.eval.metrics import envelope_margin_pu, run_metrics
from safeshed.eval.stats import fraction_interval, mean_interval
from safeshed.rl.env import Task
from safeshed.sim.simulator import Trajectory

ENVELOPE = Envelope((0.0, 0.33, 0.5, 1.5), (0.7, 0.8, 0.9, 0.95))
H = 0.005
OBSERVED = np.array([4, 7, 8, 18])


def trajectory(v_pu: np.ndarray, remaining: np.ndarray, status: str = "ok") -> Trajectory:
    n = len(v_pu)
    return Trajectory(t_s=np.arange(n) * H, bus=OBSERVED, v=v_pu.astype(complex),
                      machine_bus=np.zeros(0, int), delta_rad=np.zeros((n, 0)),
                      speed_dev_pu=np.zeros((n, 0)), efd_pu=np.zeros((n, 0)),
                      motor_bus=np.zeros(0, int), motor_state=np.zeros((n, 0, 17)),
                      controlled_bus=np.array([504, 507]), remaining_fraction=remaining,
                      status=status, steps_taken=n - 1, lost_synchronism_s=None)


BUS4 = Task(4, 0.15)


def metrics(v, remaining=None, status="ok", task=BUS4):
    n = len(v)
    remaining = np.ones((n, 2)) if remaining is None else remaining
    run = Run(task, trajectory(v, remaining, status), {}, -12.5)
    return run_metrics(run, ENVELOPE, 1.5, OBSERVED, np.array([100.0, 50.0]), 1.0, 0.02)


def flat(n=2001):
    return np.ones((n, 4))


def step_of(t_s):
    return int(round(t_s / H))


def test_a_flat_run_meets_everything():
    m = metrics(flat())
    assert m["envelope_met"] and all(m[f"envelope_met_bus{b}"] for b in OBSERVED)
    assert all(m[f"envelope_met_window{k}"] for k in range(4))
    # f = r^2 - (1 - c)^2 in the last window: c = 1.225, r = 0.275
    assert m["f_min"] == pytest.approx(0.275**2 - 0.225**2)
    assert m["violating_samples"] == 0
    assert m["shed_mw"] == 0 and math.isnan(m["last_shed_s"]) and m["return"] == -12.5


@pytest.mark.parametrize("window, at_after_s, v_low", [
    (0, 0.1, 0.69), (1, 0.4, 0.79), (2, 1.0, 0.89), (3, 2.0, 0.94)])
def test_a_dip_below_one_window_fails_that_window_and_bus_only(window, at_after_s, v_low):
    v = flat()
    k = step_of(1.15 + at_after_s)
    v[k, 2] = v_low  # bus 8, one step
    m = metrics(v)
    assert not m["envelope_met"] and not m["envelope_met_bus8"]
    assert m["envelope_met_bus4"] and m["envelope_met_bus7"] and m["envelope_met_bus18"]
    assert [m[f"envelope_met_window{j}"] for j in range(4)] == [j != window for j in range(4)]


def test_the_margin_is_the_worst_window_and_bus():
    assert envelope_margin_pu(metrics(flat()), ENVELOPE, OBSERVED) == pytest.approx(0.05)
    v = flat()
    v[step_of(1.15 + 1.0), 1] = 0.86  # bus 7 in window 2 (0.9): 0.04 short
    assert envelope_margin_pu(metrics(v), ENVELOPE, OBSERVED) == pytest.approx(-0.04)
    assert math.isnan(envelope_margin_pu(metrics(flat(), status="diverged"), ENVELOPE,
                                         OBSERVED))


def test_the_same_dip_just_inside_the_next_window_passes():
    v = flat()
    v[step_of(1.15 + 0.33), 2] = 0.75  # the boundary belongs to window 0 (>= 0.7 suffices)
    v[step_of(1.15 + 0.33) + 1, 2] = 0.81  # window 1 asks for 0.8
    assert metrics(v)["envelope_met"]


def test_during_the_fault_nothing_is_judged():
    v = flat()
    v[step_of(1.0):step_of(1.15) + 1] = 0.0  # the clearing step's sample is the t- state
    m = metrics(v)
    assert m["envelope_met"] and m["violating_samples"] == 0


def test_safety_counts_samples_below_the_envelope():
    v = flat()
    # 0.85 pu on bus 18 from +0.6 s to +0.7 s (window 2, level 0.9): samples every 0.02 s
    v[step_of(1.75):step_of(1.85) + 1, 3] = 0.85
    m = metrics(v)
    assert m["violating_samples"] == 5  # the samples at 1.76, 1.78, 1.80, 1.82, 1.84 s
    c, r = 0.5 * (0.9 + 1.5), 0.5 * (1.5 - 0.9)
    assert m["f_min"] == pytest.approx(r**2 - (0.85 - c) ** 2)


def test_failed_simulation_never_meets_the_envelope():
    m = metrics(flat(), status="diverged")
    assert not m["envelope_met"] and not m["envelope_met_bus4"]


def test_shed_load_and_last_shed_time():
    remaining = np.ones((2001, 2))
    remaining[step_of(1.2) + 1:, 0] = 0.8
    remaining[step_of(1.5) + 1:, 0] = 0.6
    remaining[step_of(1.3) + 1:, 1] = 0.9
    m = metrics(flat(), remaining)
    assert m["shed_mw_bus504"] == pytest.approx(40.0)
    assert m["shed_mw_bus507"] == pytest.approx(5.0)
    assert m["shed_mw"] == pytest.approx(45.0)
    assert m["last_shed_s"] == pytest.approx(1.5)


def test_clopper_pearson_against_known_values():
    assert fraction_interval(0, 5, 0.95) == pytest.approx((0.0, 0.5218), abs=1e-4)
    assert fraction_interval(5, 5, 0.95) == pytest.approx((0.4782, 1.0), abs=1e-4)
    low, high = fraction_interval(3, 5, 0.95)
    assert (low, high) == pytest.approx((0.1466, 0.9473), abs=1e-4)


def test_mean_interval_is_student_t():
    mean, low, high = mean_interval(np.array([1.0, 2.0, 3.0]), 0.95)
    half = 4.302652729911275 * 1.0 / math.sqrt(3)
    assert (mean, low, high) == pytest.approx((2.0, 2.0 - half, 2.0 + half))
    assert math.isnan(mean_interval(np.array([1.0]), 0.95)[1])


def test_a_window_the_run_ends_before_is_not_met():
    """1.15 s + 1.5 s is past a 2-s run: the last window has no sample, so is not met, nor
    is any bus or the run (the configuration check refuses such a horizon besides)."""
    m = metrics(flat(step_of(2.0) + 1))
    assert all(m[f"envelope_met_window{k}"] for k in range(3))
    assert not m["envelope_met_window3"]
    assert not m["envelope_met"] and not any(m[f"envelope_met_bus{b}"] for b in OBSERVED)
