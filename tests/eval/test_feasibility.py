"""The search of the action space per fault: what it reports holds when the evaluation replays
it, it does at least as well as the most shedding allowed, and it is deterministic."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml

from safeshed.case.artifact import save_case
from safeshed.case.build import make_case
from safeshed.config import read_config
from safeshed.errors import InputError
from safeshed.eval import feasibility as fz
from safeshed.eval.episodes import run_in_env
from safeshed.eval.evaluate import metrics_table, run_controller
from safeshed.rl.env import Task, env_from_config

from conftest import ROOT, checked

BUS4, BUS7, NO_FAULT = Task(4, 0.15), Task(7, 0.15), Task(4, 0.0)
# a 3-s horizon: every window of the envelope, and episodes a third as long
HORIZON_S = 3.0
FULL = {"grid_steps": 5, "start_steps": 1, "refine_candidates": 2, "bisections": 4}
TINY = {"grid_steps": 1, "start_steps": 2, "refine_candidates": 1, "bisections": 2}


def short(project_config, search: dict):
    config = project_config.as_dict()
    config["simulation"]["horizon_s"] = HORIZON_S
    # judged within the run after the longest fault (0.28 s), as the configuration check asks
    config["reward"]["unstable_after_clearing_s"] = 1.5
    config["feasibility"] = dict(search)
    return checked(config)


@pytest.fixture(scope="module")
def config(project_config):
    return short(project_config, FULL)


@pytest.fixture(scope="module")
def env(config):
    return env_from_config(config, make_case(config), [BUS4, BUS7, NO_FAULT])


@pytest.fixture(scope="module")
def results(env, config):
    return {task: fz.search(env, task, config.feasibility) for task in (BUS4, BUS7, NO_FAULT)}


def scripted(env, schedule: fz.Schedule):
    """A controller that asks for ``schedule``'s fractions at its control steps."""
    calls = {"k": 0}

    def controller(obs):
        k, calls["k"] = calls["k"], calls["k"] + 1
        i = k - schedule.first_control
        return -np.array([f[i] if 0 <= i < len(f) else 0.0 for f in schedule.fractions])

    return controller


def test_a_schedule_found_feasible_meets_the_envelope_in_the_environment(env, results):
    result = results[BUS7]
    assert result.feasible, "the bus-7 fault is feasible with the most shedding allowed"
    # as actions of the gymnasium environment, replayed and judged as any evaluation run
    run = run_in_env(env, scripted(env, result.least.schedule), BUS7)
    row = metrics_table(env, [run]).iloc[0]
    assert bool(row["envelope_met"])
    assert row["shed_mw"] == pytest.approx(result.least.shed_mw, rel=1e-12)
    # within the action space: from the fault's start, at most 20 % a step
    assert result.least.schedule.first_control == fz.first_applied_control(env, BUS7)
    assert all(0 < f <= 0.2 for steps in result.least.schedule.fractions for f in steps)


@pytest.mark.parametrize("task", [BUS4, BUS7])
def test_the_search_does_at_least_as_well_as_the_most_shedding_allowed(env, config, results,
                                                                       task):
    max_shed = metrics_table(env, run_controller(config, env, "max_shed", None, [task])).iloc[0]
    result = results[task]
    assert result.best_f.f_min >= max_shed["f_min"]
    if max_shed["envelope_met"]:
        assert result.feasible and result.least.shed_mw <= max_shed["shed_mw"]
    # the grid's corner, whole steps everywhere from the fault's start, is max_shed itself
    first = fz.first_applied_control(env, task)
    corner = fz.try_schedule(env, task, fz.Schedule(first, ((0.2,) * 5,) * 3))
    assert (corner.f_min, corner.shed_mw, corner.envelope_met) == (
        max_shed["f_min"], max_shed["shed_mw"], bool(max_shed["envelope_met"]))


def test_the_refinement_sheds_less_than_the_grid(results):
    least = results[BUS7].least
    whole = [len(f) for f in least.schedule.fractions]
    assert least.shed_mw < 897.0
    assert any(f[-1] < 0.2 for f in least.schedule.fractions if f), whole


def test_without_a_fault_shedding_nothing_is_feasible(env, results):
    result = results[NO_FAULT]
    assert result.feasible and result.least.shed_mw == 0.0
    assert all(f == () for f in result.least.schedule.fractions)
    # nothing to refine: the grid's episodes only
    assert result.episodes == 6 ** 3
    row = fz.feasibility_row(env, result)
    assert (row["feasible"], row["least_shed_mw"], row["schedule_bus504"]) == ("yes", 0.0, "")
    assert np.isnan(row["first_shed_s"])


def test_the_budget_is_the_documented_one(env, config):
    settings = fz.FeasibilitySettings(grid_steps=2, start_steps=3, refine_candidates=2,
                                      bisections=3)
    schedules = fz.grid_schedules(10, 3, 0.2, settings)
    assert len(schedules) == 3 * 3 ** 3 - 2
    assert len(set(schedules)) == len(schedules)
    result = fz.search(env, BUS7, settings)
    refined = result.episodes - len(schedules)
    assert 0 <= refined <= 2 * 3 * 3


@pytest.fixture(scope="module")
def case_path(config, tmp_path_factory):
    path = tmp_path_factory.mktemp("case") / "case.npz"
    save_case(make_case(config), path)
    return path


def test_the_table_is_the_same_whatever_the_workers(project_config, case_path, tmp_path):
    config = short(project_config, TINY)
    sets = {"training": [NO_FAULT, BUS4], "evaluation": [BUS4, BUS7]}
    one = fz.feasibility_to_file(config, case_path, sets, tmp_path / "one.csv", n_jobs=1)
    two = fz.feasibility_to_file(config, case_path, sets, tmp_path / "two.csv", n_jobs=2)
    fz.feasibility_to_file(config, case_path, sets, tmp_path / "again.csv", n_jobs=1)
    assert (tmp_path / "one.csv").read_bytes() == (tmp_path / "two.csv").read_bytes() \
        == (tmp_path / "again.csv").read_bytes()
    pd.testing.assert_frame_equal(one, two)
    assert list(one["fault_set"]) == ["training", "training, evaluation", "evaluation"]
    assert set(one["feasible"]) <= {"yes", "no"}
    assert one["episodes"].iloc[0] == 2 * 2 ** 3 - 1 <= one["episodes"].min()
    read = pd.read_csv(tmp_path / "one.csv", keep_default_na=False)
    assert list(read.columns) == list(one.columns)


def override(tmp_path, text: str):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        read_config([ROOT / "config" / "config.yaml", path])
    return caught.value, path


@pytest.mark.parametrize("text, field, words", [
    ("feasibility: {grid_steps: 6}\n", "feasibility.grid_steps", "at most 5"),
    ("feasibility: {grid_steps: 0}\n", "feasibility.grid_steps", ">= 1"),
    ("feasibility: {bisections: 1.5}\n", "feasibility.bisections", "integer"),
    ("feasibility: {refine_candidates: -1}\n", "feasibility.refine_candidates", ">= 0"),
    ("feasibility: {start_step: 2}\n", "feasibility.start_step", "unknown key"),
])
def test_bad_search_settings_are_rejected_naming_file_and_field(tmp_path, text, field, words):
    error, path = override(tmp_path, text)
    assert error.field == field and words in error.message
    assert str(path) in str(error)


def test_a_smaller_step_allows_more_whole_steps(tmp_path):
    path = tmp_path / "ok.yaml"
    path.write_text(yaml.safe_dump({"environment": {"max_shed_per_step": 0.1},
                                    "feasibility": {"grid_steps": 10}}))
    assert read_config([ROOT / "config" / "config.yaml", path]).feasibility.grid_steps == 10


def test_schedules_past_the_horizon_are_rejected(env):
    settings = fz.FeasibilitySettings(grid_steps=5, start_steps=17, refine_candidates=0,
                                      bisections=1)
    with pytest.raises(InputError, match="lengthen simulation.horizon_s") as caught:
        fz.search(env, BUS4, settings)
    assert caught.value.field == "feasibility.start_steps"
