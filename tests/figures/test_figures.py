"""Figures: byte-identical output on rerun, data read back correctly, bad data named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from safeshed.case.artifact import save_case
from safeshed.case.build import make_case
from safeshed.errors import InputError
from safeshed.eval.evaluate import evaluate_to_files
from safeshed.figures.envelope import envelope_figure, envelope_steps
from safeshed.figures.generalisation import generalisation_figure, met_fractions
from safeshed.figures.response import comparison_figure, load_response, response_figure
from safeshed.figures.seeds import seed_statistics_figure
from safeshed.figures.style import save_figure
from safeshed.figures.training import training_figure
from safeshed.rl.env import Task
from safeshed.sim.report import Envelope


@pytest.fixture(scope="module")
def evaluated(project_config, tmp_path_factory):
    folder = tmp_path_factory.mktemp("eval")
    case_path = folder / "case.npz"
    save_case(make_case(project_config), case_path)
    tasks = [Task(4, 0.15), Task(7, 0.15)]
    table = evaluate_to_files(project_config, case_path, "uvls", None, tasks,
                              folder / "metrics.csv", folder / "trajectories.npz")
    return folder, table


def test_envelope_steps_follow_the_configuration():
    env = Envelope((0.0, 0.33, 0.5, 1.5), (0.7, 0.8, 0.9, 0.95))
    t, v = envelope_steps(env, 1.15, 10.0)
    assert np.allclose(t, [1.15, 1.48, 1.65, 2.65, 10.0])
    assert np.allclose(v, [0.7, 0.8, 0.9, 0.95, 0.95])


def test_a_response_reads_back_the_evaluated_run(evaluated):
    folder, table = evaluated
    r = load_response(folder / "trajectories.npz", 7)
    assert r.bus == 7 and r.duration_s == 0.15 and r.controller == "uvls"
    shed = ((1.0 - r.remaining[-1]) * r.controlled_p_mw).sum()
    assert shed == pytest.approx(table.loc[table["bus"] == 7, "shed_mw"].iloc[0])
    with pytest.raises(InputError, match="bus 15"):
        load_response(folder / "trajectories.npz", 15)


def same_bytes_twice(make, tmp_path: Path) -> None:
    for name in ("a", "b"):
        save_figure(make(), tmp_path / f"{name}.pdf", tmp_path / f"{name}.png")
    for ext in ("pdf", "png"):
        assert (tmp_path / f"a.{ext}").read_bytes() == (tmp_path / f"b.{ext}").read_bytes()


def test_every_figure_kind_is_byte_identical_on_rerun(evaluated, project_config, tmp_path):
    folder, table = evaluated
    env = Envelope.from_config(project_config)
    observed = project_config["case"]["observed_buses"]
    r = load_response(folder / "trajectories.npz", 4)
    log = pd.DataFrame({"iteration": [1, 2, 3], "reward_mean": [-900.0, -500.0, -200.0],
                        "lambda": [1.0, 2.0, 1.0], "violation_fraction": [1.0, 0.5, 0.0]})
    grid = pd.DataFrame({"bus": [1, 2, 1, 2], "duration_s": [0.1, 0.1, 0.2, 0.2],
                         "envelope_met": [True, False, False, False]})
    stats = pd.DataFrame({"controller": ["a", "b"], "bus": [4, 4], "duration_s": [0.15, 0.15],
                          "envelope_met_fraction": [0.2, 1.0], "fraction_low": [0.01, 0.5],
                          "fraction_high": [0.7, 1.0], "shed_mw_mean": [100.0, 200.0],
                          "shed_mw_low": [50.0, np.nan], "shed_mw_high": [150.0, np.nan]})
    makers = [lambda: envelope_figure(env),
              lambda: response_figure(r, observed, env, "UVLS"),
              lambda: comparison_figure({"UVLS": [r]}, observed, env),
              lambda: training_figure({"ars": {0: log, 1: log}}),
              lambda: generalisation_figure({"x": [grid], "y": [grid, grid]}),
              lambda: seed_statistics_figure(stats)]
    for k, make in enumerate(makers):
        sub = tmp_path / str(k)
        sub.mkdir()
        same_bytes_twice(make, sub)


def test_generalisation_fractions_are_over_seeds_and_grids_must_match():
    grid = pd.DataFrame({"bus": [1, 2], "duration_s": [0.1, 0.1],
                         "envelope_met": [True, False]})
    other = grid.assign(envelope_met=[True, True])
    out = met_fractions({"a": [grid, other]})
    assert list(out["a"]) == [1.0, 0.5]
    with pytest.raises(InputError, match="another fault grid"):
        met_fractions({"a": [grid], "b": [grid.assign(bus=[1, 3])]})
