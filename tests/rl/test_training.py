"""Training on the grid task: a tiny run end to end, its files, and bad policy files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from safeshed.case.build import make_case
from safeshed.errors import InputError
from safeshed.manifest import git_state
from safeshed.rl.env import Task
from safeshed.rl.faults import read_tasks, write_fault_sets
from safeshed.rl.problem import LoadSheddingProblem
from safeshed.rl.training import load_policy, train_policy

from conftest import checked


@pytest.fixture(scope="module")
def tiny_config(project_config):
    mapping = project_config.as_dict()
    mapping["ars"].update(iterations=2, directions=2, top_directions=1, hidden=[4, 4],
                          checkpoint_every=1)
    return checked(mapping)


def test_tiny_training_writes_policy_log_and_params(tmp_path, tiny_config):
    tasks = [Task(4, 0.0), Task(4, 0.15)]
    out = {name: tmp_path / name for name in ("policy.npz", "log.csv", "params.json",
                                              "ckpt.npz")}
    state = train_policy(tiny_config, "sars", 0, tasks, out["policy.npz"], out["log.csv"],
                         out["params.json"], out["ckpt.npz"], n_jobs=1)
    theta, mean, std, meta = load_policy(out["policy.npz"], 70, 3)
    np.testing.assert_array_equal(theta, state.theta)
    assert meta["args"]["safe"] and std.shape == (70,)
    header = out["log.csv"].read_text().splitlines()[0]
    assert "lambda" in header and "reward_bus4_0.15s" in header
    # the commit the job ran at, in the policy and in params.json (safeshed.manifest)
    params = json.loads(out["params.json"].read_text())
    assert meta["git"] == params["git"] == git_state()
    assert set(params["git"]) == {"commit", "dirty", "unknown_because"}


def test_rollouts_are_deterministic_episodes(tiny_config):
    problem = LoadSheddingProblem.from_config(tiny_config, [Task(4, 0.15)])

    def policy(obs):
        return np.tanh(obs[-7:-4] - 1.0)

    first = problem.rollout(policy, Task(4, 0.15))
    second = problem.rollout(policy, Task(4, 0.15))
    assert (first.reward, first.safety, first.violated, first.obs_count) == (
        second.reward, second.safety, second.violated, second.obs_count)
    np.testing.assert_array_equal(first.obs_sum, second.obs_sum)
    assert first.obs_count > 1


def test_unknown_method_and_bad_policy_file(tmp_path, tiny_config):
    with pytest.raises(InputError, match="unknown method"):
        tiny_config.ars_args("ppo", 0)
    bad = tmp_path / "policy.npz"
    bad.write_bytes(b"junk")
    with pytest.raises(InputError, match=r"not a policy file \(\.npz\)"):
        load_policy(bad, 70, 3)


def test_policy_for_other_dimensions_is_refused(tmp_path, tiny_config):
    paths = [tmp_path / n for n in ("p.npz", "l.csv", "j.json", "c.npz")]
    train_policy(tiny_config, "ars", 0, [Task(4, 0.0)], *paths, n_jobs=1)
    with pytest.raises(InputError, match="made for 70 observations"):
        load_policy(paths[0], 7, 3)


def test_fault_sets(tmp_path, project_config):
    case = make_case(project_config)
    paths = [tmp_path / n for n in ("training.csv", "evaluation.csv", "grid.csv")]
    sets = write_fault_sets(project_config, case, *paths)
    assert read_tasks(paths[0]) == sets["training"] and len(sets["training"]) == 9
    assert read_tasks(paths[1]) == [Task(4, 0.15), Task(7, 0.15)]
    grid = read_tasks(paths[2])
    assert {t.bus for t in grid}.isdisjoint({30, 31, 32, 33, 34, 35, 36, 37, 38, 39})
    assert len(grid) == 33 * 3


def test_unknown_bus_in_a_fault_set_is_refused(tmp_path, project_config):
    mapping = project_config.as_dict()
    mapping["faults"]["training"]["buses"] = [4, 99]
    config = checked(mapping)
    with pytest.raises(InputError, match="value 99"):
        write_fault_sets(config, make_case(config), *(tmp_path / n for n in "abc"))
    assert not any(tmp_path.iterdir())


def test_backend_comes_from_the_configuration(tmp_path, tiny_config):
    paths = [tmp_path / n for n in ("p.npz", "l.csv", "j.json", "c.npz")]
    loky = train_policy(tiny_config, "ars", 0, [Task(4, 0.0)], *paths, n_jobs=1)
    threaded_config = checked(dict(tiny_config.as_dict(), parallel={"backend": "threading"}))
    assert threaded_config.parallel.backend == "threading"
    paths2 = [tmp_path / f"t{n}" for n in ("p.npz", "l.csv", "j.json", "c.npz")]
    threaded = train_policy(threaded_config, "ars", 0, [Task(4, 0.0)], *paths2, n_jobs=2)
    np.testing.assert_array_equal(loky.theta, threaded.theta)
    with pytest.raises(InputError, match="parallel.backend"):
        checked(dict(tiny_config.as_dict(), parallel={"backend": "mpi"}))


@pytest.mark.parametrize("scale", [0.05, 0.5])
def test_compiled_episode_gives_the_gymnasium_path_returns(tiny_config, scale):
    from safeshed.rl.policy import act, layer_shapes

    tasks = list(tiny_config.training_tasks)
    problem = LoadSheddingProblem.from_config(tiny_config, tasks)
    shapes = layer_shapes(70, 3, (32, 32))
    theta = scale * np.random.default_rng(1).standard_normal(sum(a * b for a, b in shapes))
    mean, std = np.full(70, 0.5), np.full(70, 0.3)
    for task in tasks:
        reference = problem.rollout(lambda o: act(theta, shapes, (o - mean) / std, True), task)
        fast = problem.fast_rollout(theta, shapes, mean, std, True, task)
        # the two paths round differently (measured: 2.4e-15 relative in the reward, 1.4e-13
        # in the safety, 2.7e-13 in the sums); 1e-12 relative leaves room for rounding only
        assert fast.reward == pytest.approx(reference.reward, rel=1e-12, abs=1e-12), task
        assert fast.safety == pytest.approx(reference.safety, rel=1e-12, abs=1e-12), task
        assert (fast.violated, fast.obs_count) == (reference.violated, reference.obs_count)
        np.testing.assert_allclose(fast.obs_sum, reference.obs_sum, rtol=1e-12, atol=1e-12)


def test_fault_free_tasks_of_every_bus_are_one_episode(tiny_config):
    from safeshed.rl.policy import layer_shapes

    tasks = [Task(4, 0.0), Task(15, 0.0), Task(4, 0.15), Task(15, 0.15)]
    problem = LoadSheddingProblem.from_config(tiny_config, tasks)
    keys = [problem.episode_key(t) for t in tasks]
    assert keys[0] == keys[1] and len(set(keys)) == 3
    shapes = layer_shapes(70, 3, ())
    theta = 0.3 * np.random.default_rng(2).standard_normal(sum(a * b for a, b in shapes))
    mean, std = np.full(70, 0.5), np.full(70, 0.3)
    first, second = (problem.fast_rollout(theta, shapes, mean, std, True, t) for t in tasks[:2])
    assert (first.reward, first.safety, first.violated, first.obs_count) == \
        (second.reward, second.safety, second.violated, second.obs_count)
    np.testing.assert_array_equal(first.obs_sum, second.obs_sum)
    np.testing.assert_array_equal(first.obs_sumsq, second.obs_sumsq)


def test_no_result_depends_on_how_the_candidates_are_cut_into_jobs(tiny_config, monkeypatch):
    """Candidates run together on a task, in one job or cut into chunks (as many as workers,
    here of 1 or 2 candidates): the same bits."""
    import joblib

    import safeshed.rl.ars as ars

    tasks = [Task(4, 0.0), Task(4, 0.15), Task(15, 0.0)]  # two tasks of one episode
    problem = LoadSheddingProblem.from_config(tiny_config, tasks)
    args = tiny_config.ars_args("sars", 0)
    whole = ars.train(args, problem, n_jobs=1)
    monkeypatch.setattr(ars, "MIN_CHUNK", 1)
    with joblib.parallel_config(backend="threading"):
        cut = ars.train(args, problem, n_jobs=3)
    np.testing.assert_array_equal(whole.theta, cut.theta)
    np.testing.assert_array_equal(whole.normaliser.total_sq, cut.normaliser.total_sq)
    assert [r["return_mean"] for r in whole.log] == [r["return_mean"] for r in cut.log]
