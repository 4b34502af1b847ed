"""A training's checkpoint is resumed only by the run it belongs to (issue: stale checkpoints).

Each case changes one thing a result depends on between two runs that share a checkpoint
file, and checks the second run's policy, log and parameters against a run from scratch.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from safeshed.errors import InputError
from safeshed.rl.env import Task
from safeshed.rl.training import load_policy, train_policy

from conftest import checked

TASKS = [Task(4, 0.0), Task(4, 0.15)]


@pytest.fixture(scope="module")
def config(project_config):
    config = project_config.as_dict()
    # a linear policy: it learns from a zero start, so runs of other settings differ
    # top_directions 2: with 1, a step's size is alpha whatever the returns, and changes of
    # the reward or the tasks would move the policy only by rounding
    config["ars"].update(iterations=2, directions=2, top_directions=2, hidden=[],
                         checkpoint_every=1)
    return checked(config)


def _run(folder, config, tasks=TASKS, **kwargs):
    folder.mkdir(exist_ok=True)
    paths = [folder / n for n in ("policy.npz", "log.csv", "params.json", "checkpoint.npz")]
    train_policy(config, "ars", 0, tasks, *paths, n_jobs=1, **kwargs)
    theta, _, _, meta = load_policy(paths[0], 70, 3)
    return theta, meta, pd.read_csv(paths[1]), json.loads(paths[2].read_text())


def _changed(config, section, **values):
    changed = config.as_dict()
    changed[section].update(values)
    return checked(changed)


@pytest.mark.parametrize("case", ["reward.c1", "environment", "simulation", "tasks",
                                  "more tasks", "ars.noise"])
def test_a_changed_run_never_resumes_the_old_checkpoint(tmp_path, config, case):
    other, tasks = config, TASKS
    if case == "reward.c1":
        other = _changed(config, "reward", c1=100.0)
    elif case == "environment":
        other = _changed(config, "environment", max_shed_per_step=0.1)
    elif case == "simulation":
        other = _changed(config, "simulation", motors=False)
    elif case == "tasks":  # the same number of tasks, another duration
        tasks = [Task(4, 0.0), Task(4, 0.1)]
    elif case == "more tasks":  # 2 -> 4 tasks
        tasks = TASKS + [Task(15, 0.15), Task(21, 0.15)]
    elif case == "ars.noise":
        other = _changed(config, "ars", noise=1.0)
    shared = tmp_path / "shared"
    first = _run(shared, config)
    second = _run(shared, other, tasks)
    fresh = _run(tmp_path / "fresh", other, tasks)
    assert np.abs(first[0] - fresh[0]).max() > 0.1  # the change matters
    np.testing.assert_array_equal(second[0], fresh[0])
    pd.testing.assert_frame_equal(second[2].drop(columns="rollouts_per_s"),
                                  fresh[2].drop(columns="rollouts_per_s"))
    assert second[3] == fresh[3] and second[1] == fresh[1]
    assert [f"reward_bus{t.bus}_{t.duration_s}s" for t in tasks] == \
        [c for c in second[2].columns if c.startswith("reward_bus")]
    assert len(list(shared.glob("checkpoint.stale-*.npz"))) == 1


def test_a_longer_run_resumes_and_says_so_everywhere(tmp_path, config):
    _run(tmp_path / "a", config)
    longer = _changed(config, "ars", iterations=3)
    resumed = _run(tmp_path / "a", longer)
    fresh = _run(tmp_path / "b", longer)
    np.testing.assert_array_equal(resumed[0], fresh[0])
    assert not list((tmp_path / "a").glob("*.stale-*"))
    assert resumed[1]["iterations"] == resumed[3]["args"]["iterations"] == 3
    assert len(resumed[2]) == 3


def test_a_checkpoint_ahead_of_the_iterations_is_refused(tmp_path, config):
    _run(tmp_path, _changed(config, "ars", iterations=3))
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    with pytest.raises(InputError, match=r"checkpoint\.npz.*holds 3 iterations.*"
                                         r"ars\.iterations = 2.*delete"):
        _run(tmp_path, config)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before  # nothing written


def test_the_source_and_the_case_artifact_are_part_of_the_key(tmp_path, config, monkeypatch):
    import safeshed.rl.trainkey as trainkey

    case = tmp_path / "case.npz"
    case.write_bytes(b"case 1")
    _run(tmp_path / "a", config, case_file=case)
    _run(tmp_path / "a", config, case_file=case)
    assert not list((tmp_path / "a").glob("*.stale-*"))  # same everything: resumed
    case.write_bytes(b"case 2")
    _run(tmp_path / "a", config, case_file=case)
    assert len(list((tmp_path / "a").glob("*.stale-*"))) == 1
    monkeypatch.setattr(trainkey, "module_hashes", lambda: {"sim/model.py": "an edited one"})
    _run(tmp_path / "a", config, case_file=case)
    assert len(list((tmp_path / "a").glob("*.stale-*"))) == 2
