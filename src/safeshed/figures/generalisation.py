"""Generalisation heatmap: for every fault of the grid (bus x duration) and every controller,
the fraction of its seeds whose run meets the envelope (a baseline has one run: 0 or 1), and
beside it how far the run stays above the envelope or falls below it: the worst margin, in
pu, mean over seeds. Data: the generalisation tables, all of the same grid in the same order.

The margin of a run is min over windows k and observed buses of its lowest |V| from window
k on (the metrics' ``min_v_bus<b>_from_window<k>_pu``, safeshed.eval.metrics) less the
window's level: negative exactly when the run misses the envelope, so a controller that sheds
without meeting it (UVLS) stands apart from one that does nothing.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from safeshed.envelope import Envelope
from safeshed.errors import InputError
from safeshed.figures.style import FRACTION_CMAP, MARGIN_CMAP, styled
from safeshed.names import controller_name


def _grid(tables: dict[str, list[pd.DataFrame]]) -> pd.DataFrame:
    """The fault grid (bus, duration_s) every table must share, row by row."""
    first = next(iter(tables.values()))[0]
    grid = first[["bus", "duration_s"]].reset_index(drop=True)
    for name, per_seed in tables.items():
        for table in per_seed:
            if not table[["bus", "duration_s"]].reset_index(drop=True).equals(grid):
                raise InputError("was made on another fault grid", field="generalisation",
                                 value=name)
    return grid


def met_fractions(tables: dict[str, list[pd.DataFrame]]) -> pd.DataFrame:
    """Columns bus, duration_s, then one per controller: the fraction of seeds meeting it."""
    out = _grid(tables).copy()
    for name, per_seed in tables.items():
        out[name] = np.mean([t["envelope_met"].astype(bool).to_numpy() for t in per_seed],
                            axis=0)
    return out


def envelope_margin(table: pd.DataFrame, envelope: Envelope) -> np.ndarray:
    """Per run (row of a metrics table): the worst margin to the envelope in pu."""
    per_window = []
    for k, level in enumerate(envelope.min_v_pu):
        columns = [c for c in table.columns
                   if re.fullmatch(rf"min_v_bus\d+_from_window{k}_pu", c)]
        if not columns:
            raise InputError(f"has no lowest voltage of window {k} per bus "
                             f"(min_v_bus<bus>_from_window{k}_pu): rerun the generalisation",
                             field="generalisation")
        per_window.append(table[columns].min(axis=1).to_numpy() - level)
    return np.fmin.reduce(per_window)  # a window no sample reached does not count


def mean_margins(tables: dict[str, list[pd.DataFrame]], envelope: Envelope) -> pd.DataFrame:
    """Columns bus, duration_s, then one per controller: the margin, mean over seeds."""
    out = _grid(tables).copy()
    for name, per_seed in tables.items():
        out[name] = np.mean([envelope_margin(t, envelope) for t in per_seed], axis=0)
    return out


@styled
def generalisation_figure(tables: dict[str, list[pd.DataFrame]], envelope: Envelope,
                          margin_range_pu: float = 0.15) -> Figure:
    """One row of two heatmaps per fault duration: controllers (rows of each map) by fault
    bus (columns); margins beyond +-``margin_range_pu`` take the colour of its ends."""
    maps = ((met_fractions(tables), FRACTION_CMAP, Normalize(0.0, 1.0),
             "fraction of seeds meeting the envelope\na baseline: one run, 0 or 1"),
            (mean_margins(tables, envelope), MARGIN_CMAP,
             Normalize(-margin_range_pu, margin_range_pu),
             "worst margin to the envelope (pu)\nmean over seeds; below 0: missed"))
    controllers = list(tables)
    grid = maps[0][0]
    durations = sorted(grid["duration_s"].unique())
    fig = Figure(figsize=(7.0, 1.3 + 0.95 * len(durations)), layout="constrained")
    axes = fig.subplots(len(durations), 2, sharex=True, sharey=True, squeeze=False)
    for col, (values, cmap, norm, label) in enumerate(maps):
        image = None
        for row, duration in enumerate(durations):
            ax = axes[row, col]
            part = values[values["duration_s"] == duration]
            image = ax.imshow(part[controllers].to_numpy().T, aspect="auto", cmap=cmap,
                              norm=norm, interpolation="nearest")
            ax.set_yticks(range(len(controllers)), [controller_name(c) for c in controllers])
            ax.set_xticks(range(len(part)), [str(b) for b in part["bus"]], rotation=90,
                          fontsize=5)
            ax.set_title(f"fault duration {duration:g} s")
            ax.grid(False)
        axes[-1, col].set_xlabel("fault bus")
        fig.colorbar(image, ax=list(axes[:, col]), location="bottom", label=label, shrink=0.9,
                     aspect=30, extend="neither" if col == 0 else "both")
    return fig
