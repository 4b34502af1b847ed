"""Figures: byte-identical output on rerun, data read back correctly, bad data named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from safeshed.case.artifact import save_case
from safeshed.case.build import make_case
from safeshed.envelope import Envelope
from safeshed.errors import InputError
from safeshed.eval.evaluate import evaluate_to_files
from safeshed.figures.envelope import envelope_figure, envelope_steps
from safeshed.figures.generalisation import (
    envelope_margin,
    generalisation_figure,
    mean_margins,
    met_fractions,
)
from safeshed.figures.response import (
    Response,
    below_envelope,
    comparison_figure,
    load_response,
    response_figure,
)
from safeshed.figures.seeds import seed_statistics_figure
from safeshed.figures.style import FRACTION_CMAP, MARGIN_CMAP, save_figure
from safeshed.figures.training import training_figure
from safeshed.names import CONTROLLER_NAMES, controller_name
from safeshed.rl.env import Task


@pytest.fixture(scope="module")
def evaluated(project_config, tmp_path_factory):
    folder = tmp_path_factory.mktemp("eval")
    case_path = folder / "case.npz"
    save_case(make_case(project_config), case_path)
    tasks = [Task(4, 0.15), Task(7, 0.15)]
    table = evaluate_to_files(project_config, case_path, "uvls", None, tasks,
                              folder / "metrics.csv", folder / "trajectories.npz")
    return folder, table


ENV = Envelope((0.0, 0.33, 0.5, 1.5), (0.7, 0.8, 0.9, 0.95))


def grid_table(durations, lowest, buses=None) -> pd.DataFrame:
    """A generalisation table: the lowest |V| of bus 4 from every window on is ``lowest``
    (bus 7 0.1 pu higher), so that its margin to ENV is lowest - 0.95."""
    lowest = np.asarray(lowest, dtype=float)
    columns = {"bus": buses or [1 + k % 2 for k in range(len(durations))],
               "duration_s": durations, "envelope_met": lowest >= 0.95}
    for k in range(len(ENV.min_v_pu)):
        columns[f"min_v_bus4_from_window{k}_pu"] = lowest
        columns[f"min_v_bus7_from_window{k}_pu"] = lowest + 0.1
    return pd.DataFrame(columns)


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
    env = project_config.envelope
    observed = list(project_config.case.observed_buses)
    r = load_response(folder / "trajectories.npz", 4)
    log = pd.DataFrame({"iteration": [1, 2, 3], "reward_mean": [-900.0, -500.0, -200.0],
                        "lambda": [1.0, 2.0, 1.0], "violation_fraction": [1.0, 0.5, 0.0]})
    grid = grid_table([0.1, 0.1, 0.2, 0.2], [0.95, 0.5, 0.6, 0.8])
    stats = pd.DataFrame({"controller": ["ars", "sars"], "bus": [4, 4],
                          "duration_s": [0.15, 0.15],
                          "envelope_met_fraction": [0.2, 1.0], "fraction_low": [0.01, 0.5],
                          "fraction_high": [0.7, 1.0], "shed_mw_mean": [100.0, 200.0],
                          "shed_mw_low": [50.0, np.nan], "shed_mw_high": [150.0, np.nan]})
    makers = [lambda: envelope_figure(env),
              lambda: response_figure(r, observed, env, "UVLS"),
              lambda: comparison_figure({"uvls": [r]}, observed, env),
              lambda: training_figure({"ars": {0: log, 1: log}}),
              lambda: generalisation_figure({"uvls": [grid], "ars": [grid, grid]}, env),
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


# Content, not only bytes: a figure that drew nothing would also be identical on rerun.

def _line(ax, label):
    lines = [line for line in ax.get_lines() if line.get_label() == label]
    assert len(lines) == 1, (label, [line.get_label() for line in ax.get_lines()])
    return lines[0]


def test_a_response_figure_draws_the_run_and_the_envelope(evaluated, project_config):
    folder, _ = evaluated
    env = project_config.envelope
    observed = list(project_config.case.observed_buses)
    r = load_response(folder / "trajectories.npz", 4)
    fig = response_figure(r, observed, env, "UVLS", end_s=6.0)
    top, bottom = fig.axes[:2]
    for bus in observed:
        line = _line(top, f"bus {bus}")
        np.testing.assert_array_equal(line.get_xdata(), r.t_s)
        np.testing.assert_array_equal(line.get_ydata(),
                                      r.v_pu[:, int(np.flatnonzero(r.buses == bus)[0])])
    t, v = envelope_steps(env, r.fault_start_s + r.duration_s, 6.0)
    envelope = _line(top, "envelope")
    np.testing.assert_array_equal(envelope.get_xdata(), t)
    np.testing.assert_array_equal(envelope.get_ydata(), v)
    assert envelope.get_drawstyle() == "steps-post"
    for k, bus in enumerate(r.controlled_bus):
        np.testing.assert_array_equal(_line(bottom, f"bus {bus}").get_ydata(), r.remaining[:, k])
    assert top.get_ylim() == (0.0, 1.2) and bottom.get_xlim() == (0.0, 6.0)
    assert bottom.get_ylim() == (-0.05, 1.05)
    # the run shed something and dipped below the envelope's first level: not a flat figure
    assert r.remaining[-1].min() < 1.0 and r.v_pu.min() < env.min_v_pu[0]


def test_a_comparison_figure_draws_each_controllers_lowest_voltage_and_shed(evaluated,
                                                                             project_config):
    folder, _ = evaluated
    env = project_config.envelope
    observed = list(project_config.case.observed_buses)
    r = load_response(folder / "trajectories.npz", 4)
    fig = comparison_figure({"uvls": [r]}, observed, env)
    top, bottom = fig.axes[:2]
    idx = [int(np.flatnonzero(r.buses == b)[0]) for b in observed]
    np.testing.assert_array_equal(_line(top, "UVLS").get_ydata(), r.v_pu[:, idx].min(axis=1))
    shed = ((1.0 - r.remaining) * r.controlled_p_mw).sum(axis=1)
    np.testing.assert_array_equal(_line(bottom, "UVLS").get_ydata(), shed)
    assert shed[-1] > 0
    assert top.get_ylim() == (0.0, 1.2) and bottom.get_xlim() == (0.0, 6.0)


def test_the_envelope_figure_draws_the_configured_criterion(project_config):
    env = project_config.envelope
    ax = envelope_figure(env, end_s=3.0).axes[0]
    line = _line(ax, "minimum voltage")
    np.testing.assert_array_equal(line.get_xdata(), list(env.after_clearing_s) + [3.0])
    np.testing.assert_array_equal(line.get_ydata(), list(env.min_v_pu) + [env.min_v_pu[-1]])
    assert ax.get_xlim() == (-0.5, 3.0) and ax.get_ylim() == (0.0, 1.25)
    labels = sorted(text.get_text() for text in ax.texts)
    assert labels == sorted(f"{level:g}" for level in env.min_v_pu)


def test_the_training_figure_draws_every_seeds_curves():
    logs = {"ars": {s: pd.DataFrame({"iteration": [1, 2, 3],
                                     "reward_mean": [-900.0 + s, -500.0, -200.0],
                                     "lambda": [1.0, 2.0, 1.0 + s],
                                     "violation_fraction": [1.0, 0.5, 0.0]}) for s in (0, 1)},
            "sars": {0: pd.DataFrame({"iteration": [1, 2], "reward_mean": [-5.0, -1.0],
                                      "lambda": [4.0, 8.0], "violation_fraction": [0.0, 0.25]})}}
    ret, lam, vio = training_figure(logs).axes[:3]
    for ax, column in ((ret, "reward_mean"), (lam, "lambda"), (vio, "violation_fraction")):
        drawn = sorted(tuple(line.get_ydata()) for line in ax.get_lines())
        expected = sorted(tuple(log[column]) for per_seed in logs.values()
                          for log in per_seed.values())
        assert drawn == expected, column
    assert lam.get_yscale() == "symlog" and vio.get_ylim() == (-0.02, 1.02)
    legend, = training_figure(logs).legends
    assert [t.get_text() for t in legend.get_texts()] == ["standard ARS", "safe ARS"]


# Figures a reader can read: violations marked, a line style per bus, legends outside the
# data, readable controller names, colour-blind-safe maps with a continuous margin.

def dip_response(v_dip: float) -> Response:
    """Buses 4, 7, 8 and 18 at 1 pu after a 0.15-s fault at 1 s, except bus 7 at ``v_dip``
    for 50 ms at 3 s (1.85 s after clearing: the envelope's last window, 0.95 pu)."""
    t = np.round(np.arange(0.0, 6.0, 0.005), 9)
    v = np.ones((len(t), 4))
    v[(t >= 1.0) & (t <= 1.15)] = 0.2
    dip = (t >= 3.0) & (t < 3.05)
    v[dip, 1] = v_dip
    return Response("sars", 4, 0.15, 1.0, t, v, np.array([4, 7, 8, 18]), np.ones((len(t), 3)),
                    np.array([504, 507, 518]), np.array([300.0, 300.0, 300.0]))


def _markers(ax) -> list:
    return [line for line in ax.get_lines() if line.get_label().startswith("below envelope")]


def test_a_miss_of_5_mpu_is_marked_and_a_pass_by_as_much_is_not():
    missed = response_figure(dip_response(0.95 - 0.005), [4, 7, 8, 18], ENV, "miss").axes[0]
    marker, = _markers(missed)
    assert marker.get_label() == "below envelope: bus 7" and marker.get_marker() == "v"
    assert list(marker.get_xdata()) == [3.0] and list(marker.get_ydata()) == [0.945]
    assert "below envelope" in [t.get_text() for t in missed.get_legend().get_texts()]
    passed = response_figure(dip_response(0.95 + 0.005), [4, 7, 8, 18], ENV, "pass").axes[0]
    assert _markers(passed) == []
    assert "below envelope" not in [t.get_text() for t in passed.get_legend().get_texts()]
    # the lowest observed voltage of the comparison: marked the same way
    top = comparison_figure({"sars": [dip_response(0.945)]}, [4, 7, 8, 18], ENV, 0).axes[0]
    marker, = _markers(top)
    assert marker.get_label() == "below envelope: safe ARS, seed 0"
    assert _markers(comparison_figure({"sars": [dip_response(0.955)]}, [4, 7, 8, 18],
                                      ENV).axes[0]) == []


def test_the_marks_are_the_metrics_verdict_on_an_evaluated_run(evaluated, project_config):
    folder, table = evaluated
    env = project_config.envelope
    for bus in (4, 7):
        r = load_response(folder / "trajectories.npz", bus)
        row = table[table["bus"] == bus].iloc[0]
        for observed in list(project_config.case.observed_buses):
            v = r.v_pu[:, int(np.flatnonzero(r.buses == observed)[0])]
            assert below_envelope(r, v, env).any() == (not row[f"envelope_met_bus{observed}"])


def test_each_bus_has_its_own_line_style(evaluated, project_config):
    folder, _ = evaluated
    observed = list(project_config.case.observed_buses)
    r = load_response(folder / "trajectories.npz", 4)
    top, bottom = response_figure(r, observed, project_config.envelope, "x").axes[:2]
    for ax, buses in ((top, observed), (bottom, r.controlled_bus)):
        styles = [_line(ax, f"bus {b}").get_linestyle() for b in buses]
        assert len(set(styles)) == len(buses), styles
    assert _line(top, "bus 7").get_linestyle() != _line(top, "bus 8").get_linestyle()


def _drawn(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    return fig


def test_no_legend_lies_on_the_data(evaluated, project_config):
    folder, _ = evaluated
    env = project_config.envelope
    observed = list(project_config.case.observed_buses)
    r = load_response(folder / "trajectories.npz", 4)
    log = pd.DataFrame({"iteration": [1, 2], "reward_mean": [-9.0, -5.0], "lambda": [1.0, 2.0],
                        "violation_fraction": [1.0, 0.5]})
    stats = pd.DataFrame({"controller": ["uvls", "sars"], "bus": [4, 4],
                          "duration_s": [0.15, 0.15], "envelope_met_fraction": [0.0, 1.0],
                          "fraction_low": [np.nan, 0.5], "fraction_high": [np.nan, 1.0],
                          "shed_mw_mean": [400.0, 897.0], "shed_mw_low": [np.nan, 890.0],
                          "shed_mw_high": [np.nan, 900.0]})
    figures = [envelope_figure(env), response_figure(r, observed, env, "x"),
               comparison_figure({"uvls": [r]}, observed, env), seed_statistics_figure(stats),
               training_figure({"ars": {0: log}, "sars": {0: log}})]
    for fig in figures:
        _drawn(fig)
        legends = fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
        assert legends, fig
        for legend in legends:
            box = legend.get_window_extent()
            for ax in fig.axes:
                assert not box.overlaps(ax.get_window_extent()), (fig, legend)


def _texts(fig) -> list[str]:
    from matplotlib.text import Text

    return [t.get_text() for t in _drawn(fig).findobj(Text) if t.get_text()]


def test_every_controller_is_shown_by_its_readable_name():
    keys = list(CONTROLLER_NAMES)
    stats = pd.DataFrame({"controller": keys, "bus": 4, "duration_s": 0.15,
                          "envelope_met_fraction": 0.0, "fraction_low": np.nan,
                          "fraction_high": np.nan, "shed_mw_mean": 1.0, "shed_mw_low": np.nan,
                          "shed_mw_high": np.nan})
    grid = grid_table([0.1, 0.1], [0.9, 0.96])
    log = pd.DataFrame({"iteration": [1], "reward_mean": [-9.0], "lambda": [1.0],
                        "violation_fraction": [1.0]})
    seeds = seed_statistics_figure(stats)
    assert [t.get_text() for t in seeds.axes[0].get_xticklabels()] == \
        [CONTROLLER_NAMES[k] for k in keys]
    heat = generalisation_figure({k: [grid] for k in keys}, ENV)
    assert [t.get_text() for t in heat.axes[0].get_yticklabels()] == \
        [CONTROLLER_NAMES[k] for k in keys]
    responses = {k: [dip_response(1.0)] for k in keys}
    legend = comparison_figure(responses, [4, 7, 8, 18], ENV, seed=3).axes[0].get_legend()
    assert [t.get_text() for t in legend.get_texts()] == [
        "envelope", "fault", "no control", "UVLS", "most shedding allowed",
        "standard ARS, seed 3", "safe ARS, seed 3", "safe ARS (dual rule), seed 3",
        "safe ARS (feasible tasks only), seed 3", "safe ARS (0.05-s control step), seed 3"]
    shown = set()
    for fig in (seeds, heat, comparison_figure(responses, [4, 7, 8, 18], ENV),
                training_figure({k: {0: log} for k in ("ars", "sars", "sars_dual")})):
        shown |= set(_texts(fig))
    raw = {k for k in keys if k != CONTROLLER_NAMES[k]}
    assert not shown & raw and set(CONTROLLER_NAMES.values()) <= shown
    assert controller_name("my_method") == "my_method"  # a configuration's own method


def test_the_heatmap_is_colour_blind_safe_and_shows_how_far_a_miss_is():
    # no control and UVLS both miss every fault, UVLS by much less: same fraction, and a
    # margin that tells them apart
    tables = {"no_control": [grid_table([0.1, 0.1], [0.50, 0.55])],
              "uvls": [grid_table([0.1, 0.1], [0.85, 0.945])],
              "sars": [grid_table([0.1, 0.1], [0.96, 0.97]), grid_table([0.1, 0.1], [0.90, 1.0])]}
    fig = generalisation_figure(tables, ENV)
    fractions, margins = (ax.get_images()[0] for ax in fig.axes[:2])
    assert fractions.get_cmap().name == FRACTION_CMAP == "cividis"
    assert margins.get_cmap().name == MARGIN_CMAP == "RdBu"
    np.testing.assert_array_equal(fractions.get_array(), [[0, 0], [0, 0], [0.5, 1]])
    np.testing.assert_allclose(margins.get_array(),
                               [[-0.45, -0.40], [-0.10, -0.005], [-0.02, 0.035]])
    assert margins.norm.vmin < 0 < margins.norm.vmax and margins.norm.vmin == -margins.norm.vmax


def test_the_margin_is_the_worst_window_of_the_worst_bus():
    table = grid_table([0.1, 0.1], [0.95, 0.9])
    table.loc[0, "min_v_bus7_from_window1_pu"] = 0.79  # bus 7 misses 0.8 pu from +0.33 s
    np.testing.assert_allclose(envelope_margin(table, ENV), [-0.01, -0.05])
    assert list(mean_margins({"a": [table, table]}, ENV)["a"]) == \
        pytest.approx([-0.01, -0.05])
    with pytest.raises(InputError, match="window 3"):
        envelope_margin(table.drop(columns=[c for c in table if c.endswith("window3_pu")]),
                        ENV)
