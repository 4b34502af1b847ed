"""ARS and safe ARS, independent of the grid: LQR optimum, determinism, resume, lambda rules."""

from __future__ import annotations

from dataclasses import dataclass, replace

import joblib
import numpy as np
import pytest

from safeshed.errors import InputError
from safeshed.rl.ars import ARSArgs, Rollout, load_checkpoint, train
from safeshed.rl.lqr import LQRProblem, double_integrator

LQR_ARGS = ARSArgs(seed=3, iterations=60, directions=8, top_directions=4, step_size=0.05,
                   noise=0.1, decay=1.0, hidden=(), normalize_observations=False,
                   checkpoint_every=2)


def test_ars_finds_the_lqr_optimum():
    problem = double_integrator()
    optimum = problem.mean_cost(problem.optimal_gain())
    assert problem.mean_cost(np.zeros((1, 2))) > 10 * optimum  # there is something to learn
    state = train(LQR_ARGS, problem)
    assert problem.mean_cost(state.theta.reshape(1, 2)) < 1.05 * optimum


def test_mlp_policy_with_normalisation_runs_and_improves():
    problem = double_integrator()
    args = replace(LQR_ARGS, hidden=(8,), normalize_observations=True, iterations=15,
                   init_scale=0.1, step_size=0.02, noise=0.05)
    state = train(args, problem)
    log = state.log
    assert log[-1]["reward_mean"] > log[0]["reward_mean"]
    assert state.normaliser.count == 15 * 16 * 3 * 60


@pytest.mark.parametrize(("backend", "n_jobs"), [("loky", 2), ("threading", 2), ("loky", 1)])
def test_same_policy_whatever_the_workers_and_backend(backend, n_jobs):
    problem = double_integrator()
    args = replace(LQR_ARGS, iterations=4, hidden=(4,), normalize_observations=True,
                   init_scale=0.1)
    reference = train(args, problem, n_jobs=1)
    with joblib.parallel_config(backend=backend):
        other = train(args, problem, n_jobs=n_jobs)
    np.testing.assert_array_equal(reference.theta, other.theta)
    np.testing.assert_array_equal(reference.normaliser.total, other.normaliser.total)


def test_killed_training_resumes_to_the_same_policy(tmp_path):
    problem = double_integrator()
    args = replace(LQR_ARGS, iterations=7)
    uninterrupted = train(args, problem)

    class Killed(Exception):
        pass

    def kill_at_5(row):
        if row["iteration"] == 5:
            raise Killed

    checkpoint = tmp_path / "ckpt.npz"
    with pytest.raises(Killed):
        train(args, problem, checkpoint=checkpoint, problem_key="lqr", on_iteration=kill_at_5)
    assert load_checkpoint(checkpoint)[1].iteration == 4  # the last checkpoint
    resumed = train(args, problem, checkpoint=checkpoint, problem_key="lqr")
    np.testing.assert_array_equal(resumed.theta, uninterrupted.theta)
    assert [r["iteration"] for r in resumed.log] == list(range(1, 8))


@pytest.mark.parametrize(("changes", "key"), [({"seed": 4}, "lqr"), ({"noise": 0.2}, "lqr"),
                                             ({}, "another problem")])
def test_checkpoint_of_other_settings_is_moved_aside_never_used(tmp_path, changes, key,
                                                                caplog):
    problem = double_integrator()
    checkpoint = tmp_path / "ckpt.npz"
    train(replace(LQR_ARGS, iterations=2), problem, checkpoint=checkpoint, problem_key="lqr")
    old = checkpoint.read_bytes()
    args = replace(LQR_ARGS, iterations=3, **changes)
    with caplog.at_level("WARNING", logger="safeshed.rl.ars"):
        state = train(args, problem, checkpoint=checkpoint, problem_key=key)
    [record] = caplog.records
    assert "other settings" in record.getMessage() and "ckpt.stale-" in record.getMessage()
    assert "\n" not in record.getMessage()
    fresh = train(args, problem)
    np.testing.assert_array_equal(state.theta, fresh.theta)
    assert state.log[0]["return_mean"] == fresh.log[0]["return_mean"]
    stale = list(tmp_path.glob("ckpt.stale-*.npz"))
    assert len(stale) == 1 and stale[0].read_bytes() == old
    assert load_checkpoint(checkpoint)[1].iteration == 3


def test_longer_run_resumes_and_shorter_one_is_refused(tmp_path):
    problem = double_integrator()
    checkpoint = tmp_path / "ckpt.npz"
    train(replace(LQR_ARGS, iterations=4), problem, checkpoint=checkpoint, problem_key="lqr")
    longer = train(replace(LQR_ARGS, iterations=6), problem, checkpoint=checkpoint,
                   problem_key="lqr")
    np.testing.assert_array_equal(longer.theta, train(replace(LQR_ARGS, iterations=6),
                                                      problem).theta)
    with pytest.raises(InputError, match=r"ckpt\.npz.*holds 6 iterations.*ars\.iterations = 3"
                       r".*delete"):
        train(replace(LQR_ARGS, iterations=3), problem, checkpoint=checkpoint,
              problem_key="lqr")


def test_damaged_checkpoint_is_refused_with_the_fix(tmp_path):
    checkpoint = tmp_path / "ckpt.npz"
    checkpoint.write_bytes(b"not a checkpoint")
    with pytest.raises(InputError, match=r"not a ARS checkpoint \(\.npz\).*delete it to start"):
        train(replace(LQR_ARGS, iterations=4), double_integrator(), checkpoint=checkpoint,
              problem_key="lqr")


@dataclass(frozen=True)
class _ConstantSafety:
    """A one-step problem whose rollouts all report the same safety value."""

    safety_value: float
    obs_dim: int = 1
    act_dim: int = 1
    squash: bool = True

    def tasks(self):
        return [0]

    def rollout(self, policy, task):
        u = policy(np.ones(1))
        return Rollout(reward=-float(u @ u), safety=self.safety_value,
                       violated=self.safety_value < 0, obs_count=1, obs_sum=np.ones(1),
                       obs_sumsq=np.ones(1))


SAFE = ARSArgs(seed=0, iterations=5, directions=2, top_directions=1, hidden=(), safe=True,
               lambda_init=1.0, lambda_min=0.25, lambda_max=8.0, normalize_observations=False)


def test_heuristic_lambda_doubles_on_violation_and_halves_otherwise():
    violating = train(SAFE, _ConstantSafety(-1.0))
    assert [r["lambda"] for r in violating.log] == [1.0, 2.0, 4.0, 8.0, 8.0]
    safe = train(SAFE, _ConstantSafety(0.5))
    assert [r["lambda"] for r in safe.log] == [1.0, 0.5, 0.25, 0.25, 0.25]


def test_dual_gradient_lambda_steps_against_the_mean_safety():
    args = replace(SAFE, lambda_rule="dual_gradient", lambda_step=0.5, lambda_init=1.0)
    state = train(args, _ConstantSafety(-2.0))
    assert [r["lambda"] for r in state.log] == [1.0, 2.0, 3.0, 4.0, 5.0]
    assert train(args, _ConstantSafety(4.0)).lam == 0.25  # held at lambda_min


def test_standard_ars_has_no_lambda():
    state = train(replace(SAFE, safe=False), _ConstantSafety(-1.0))
    assert all(r["lambda"] == 0.0 for r in state.log)


class _RepeatedStart(LQRProblem):
    """An LQR problem that tells ARS which of its tasks share a start state."""

    def episode_key(self, task):
        return self.initial_states[task]


def _repeated_start(problem_class):
    base = double_integrator()
    return problem_class(base.a, base.b, base.q, base.r,
                         base.initial_states + base.initial_states[:1], base.horizon)


def test_tasks_of_one_episode_key_run_once_and_count_for_each(monkeypatch):
    calls = []
    rollout = LQRProblem.rollout

    def counted(self, policy, task):
        calls.append(task)
        return rollout(self, policy, task)

    monkeypatch.setattr(LQRProblem, "rollout", counted)
    args = replace(LQR_ARGS, iterations=3)
    plain = train(args, _repeated_start(LQRProblem))
    n_plain, n_tasks = len(calls), len(_repeated_start(LQRProblem).tasks())
    keyed = train(args, _repeated_start(_RepeatedStart))
    np.testing.assert_array_equal(plain.theta, keyed.theta)
    np.testing.assert_array_equal(plain.normaliser.total, keyed.normaliser.total)
    assert plain.normaliser.count == keyed.normaliser.count
    rollouts_per_task = args.iterations * 2 * args.directions
    assert n_plain == rollouts_per_task * n_tasks
    assert len(calls) - n_plain == rollouts_per_task * (n_tasks - 1)


@pytest.mark.parametrize(("changes", "field"), [
    ({"directions": 4, "top_directions": 8}, "ars.top_directions"),
    ({"hidden": (0,)}, "ars.hidden"),
    ({"lambda_rule": "magic"}, "ars.lambda_rule"),
    ({"iterations": 0}, "ars.iterations"),
])
def test_bad_settings_are_named(changes, field):
    with pytest.raises(InputError, match=field.replace(".", r"\.")):
        train(replace(LQR_ARGS, **changes), double_integrator())


def test_same_policy_on_a_local_dask_cluster():
    distributed = pytest.importorskip("distributed")
    problem = double_integrator()
    args = replace(LQR_ARGS, iterations=3, hidden=(4,), normalize_observations=True,
                   init_scale=0.1)
    reference = train(args, problem, n_jobs=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster), joblib.parallel_config(backend="dask"):
        on_dask = train(args, problem, n_jobs=2)
    np.testing.assert_array_equal(reference.theta, on_dask.theta)


def test_same_policy_on_a_local_ray_cluster():
    ray = pytest.importorskip("ray")
    from ray.util.joblib import register_ray

    problem = double_integrator()
    args = replace(LQR_ARGS, iterations=3, hidden=(4,), normalize_observations=True,
                   init_scale=0.1)
    reference = train(args, problem, n_jobs=1)
    register_ray()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        with joblib.parallel_config(backend="ray"):
            on_ray = train(args, problem, n_jobs=2)
    finally:
        ray.shutdown()
    np.testing.assert_array_equal(reference.theta, on_ray.theta)
    np.testing.assert_array_equal(reference.normaliser.total, on_ray.normaliser.total)
