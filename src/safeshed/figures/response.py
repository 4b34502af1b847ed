"""Figs. 3 to 6 and the baseline comparison: a controller's response to a fault.

Top: |V| at the observed buses against the recovery envelope, a marker at the lowest point of
each stretch below it (judged as the metrics judge it: safeshed.eval.metrics); bottom: the
remaining fractions of the controlled buses' loads (1: nothing shed), as in the paper's
figures. Each bus has a colour and a dash pattern of its own; legends lie outside the data.
Data: the ``trajectories.npz`` of an evaluation (safeshed.eval.evaluate).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from safeshed.envelope import Envelope, thresholds
from safeshed.errors import InputError
from safeshed.eval.evaluate import TRAJECTORY_FORMAT
from safeshed.figures.envelope import envelope_steps
from safeshed.figures.style import (
    ENVELOPE_COLOUR,
    VIOLATION_MARKER,
    legend_outside,
    line_styles,
    styled,
)
from safeshed.names import BASELINES, controller_name
from safeshed.npzfile import load_npz


@dataclass(frozen=True)
class Response:
    controller: str
    bus: int
    duration_s: float
    fault_start_s: float
    t_s: np.ndarray
    v_pu: np.ndarray  # [step, bus of ``buses``]
    buses: np.ndarray
    remaining: np.ndarray  # [step, controlled bus]
    controlled_bus: np.ndarray
    controlled_p_mw: np.ndarray  # initial load of each controlled bus


def load_response(path: Path, fault_bus: int) -> Response:
    arrays, meta = load_npz(path, "evaluation trajectories", TRAJECTORY_FORMAT)
    tasks = meta["tasks"]
    matches = [k for k, t in enumerate(tasks) if t["bus"] == fault_bus]
    if not matches:
        raise InputError(f"has no run of a fault at bus {fault_bus}", file=path, field="tasks",
                         value=[t["bus"] for t in tasks])
    k = matches[0]
    return Response(meta["controller"], fault_bus, tasks[k]["duration_s"], meta["fault_start_s"],
                    arrays[f"t_s_{k}"], arrays[f"v_pu_{k}"], arrays["bus"],
                    arrays[f"remaining_fraction_{k}"], arrays["controlled_bus"],
                    arrays["controlled_p_mw"])


def below_envelope(r: Response, v_pu: np.ndarray, envelope: Envelope) -> np.ndarray:
    """Which samples of ``v_pu`` (one per step of ``r``) lie below the envelope: the test of
    safeshed.eval.metrics (|V| against the level of its window, from clearing on)."""
    level = thresholds(envelope, r.t_s - (r.fault_start_s + r.duration_s))
    return np.asarray(v_pu) < level  # NaN level (up to clearing): never below


def lowest_of_each_stretch(below: np.ndarray, v_pu: np.ndarray) -> np.ndarray:
    """Index of the lowest sample of every run of consecutive True in ``below``."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], below.astype(np.int8), [0]))))
    return np.array([s + int(np.argmin(v_pu[s:e])) for s, e in zip(edges[::2], edges[1::2],
                                                                     strict=True)], dtype=int)


def _mark_violations(ax, r: Response, v_pu: np.ndarray, envelope: Envelope, colour: str,
                     name: str) -> bool:
    """Markers at the lowest point of each stretch of ``v_pu`` below the envelope; whether
    there was any."""
    k = lowest_of_each_stretch(below_envelope(r, v_pu, envelope), v_pu)
    if k.size:
        ax.plot(r.t_s[k], v_pu[k], color=colour, label=f"below envelope: {name}",
                **VIOLATION_MARKER)
    return bool(k.size)


def _violation_handle() -> Line2D:
    return Line2D([], [], color="w", label="below envelope", **VIOLATION_MARKER)


def _draw_envelope(ax, envelope: Envelope, r: Response, end_s: float) -> list:
    """The envelope (a step curve over the grey area not allowed) and the fault; their
    legend handles."""
    clearing_s = r.fault_start_s + r.duration_s
    t, v = envelope_steps(envelope, clearing_s, end_s)
    ax.fill_between(t, 0.0, v, step="post", color=ENVELOPE_COLOUR, alpha=0.2, lw=0)
    line, = ax.step(t, v, where="post", color="k", lw=0.9, label="envelope")
    fault = ax.axvspan(r.fault_start_s, clearing_s, color="#D55E00", alpha=0.15, lw=0,
                       label="fault")
    return [line, fault]


@styled
def response_figure(r: Response, observed: list[int], envelope: Envelope, title: str,
                    end_s: float = 6.0) -> Figure:
    fig = Figure(figsize=(4.6, 3.6), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    handles = _draw_envelope(top, envelope, r, end_s)
    any_below = False
    for (colour, style), bus in zip(line_styles(len(observed)), observed, strict=True):
        v = r.v_pu[:, int(np.flatnonzero(r.buses == bus)[0])]
        handles.append(top.plot(r.t_s, v, color=colour, ls=style, label=f"bus {bus}")[0])
        any_below |= _mark_violations(top, r, v, envelope, colour, f"bus {bus}")
    if any_below:
        handles.append(_violation_handle())
    top.set(ylabel="voltage (pu)", ylim=(0.0, 1.2), title=title)
    legend_outside(top, handles=handles)
    for k, ((colour, style), bus) in enumerate(zip(line_styles(len(r.controlled_bus)),
                                                   r.controlled_bus, strict=True)):
        bottom.plot(r.t_s, r.remaining[:, k], color=colour, ls=style, drawstyle="steps-post",
                    label=f"bus {bus}")
    bottom.set(xlabel="time (s)", ylabel="load remaining", ylim=(-0.05, 1.05),
               xlim=(0.0, end_s))
    legend_outside(bottom)
    return fig


# Controllers of the comparison, in order (the baselines, then the two policies): each its
# colour and dash pattern (dotted, dash-dot, dashed, long dashes, solid).
COMPARISON_STYLES = (("#7f7f7f", ":"), ("#D55E00", "-."), ("#009E73", "--"),
                     ("#0072B2", (0, (6.0, 2.0))), ("#CC79A7", "-"), ("#000000", ":"))


def comparison_label(controller: str, seed: int | None) -> str:
    """A controller's name in the comparison: a trained policy's with its seed."""
    name = controller_name(controller)
    return name if controller in BASELINES or seed is None else f"{name}, seed {seed}"


@styled
def comparison_figure(responses: dict[str, list[Response]], observed: list[int],
                      envelope: Envelope, seed: int | None = None, end_s: float = 6.0
                      ) -> Figure:
    """Each controller's lowest observed voltage (top) and total load shed (bottom) on each
    fault (columns): the baselines next to the trained policies of ``seed``. ``responses``
    is keyed by controller (a baseline or a trained method)."""
    faults = sorted({r.bus for rs in responses.values() for r in rs})
    fig = Figure(figsize=(7.0, 3.8), layout="constrained")
    axes = fig.subplots(2, len(faults), sharex=True, squeeze=False, height_ratios=(2, 1))
    handles, any_below = [], False
    for col, bus in enumerate(faults):
        top, bottom = axes[0, col], axes[1, col]
        for k, ((colour, style), (controller, rs)) in enumerate(
                zip(itertools.cycle(COMPARISON_STYLES), responses.items())):
            r = next(x for x in rs if x.bus == bus)
            label = comparison_label(controller, seed)
            if k == 0:
                envelope_handles = _draw_envelope(top, envelope, r, end_s)
            idx = [int(np.flatnonzero(r.buses == b)[0]) for b in observed]
            lowest = r.v_pu[:, idx].min(axis=1)
            # a broken line over a solid one: both stay visible where they coincide
            z = 2.0 if style == "-" else 2.1
            line, = top.plot(r.t_s, lowest, color=colour, ls=style, label=label, zorder=z)
            any_below |= _mark_violations(top, r, lowest, envelope, colour, label)
            shed = ((1.0 - r.remaining) * r.controlled_p_mw).sum(axis=1)
            bottom.plot(r.t_s, shed, color=colour, ls=style, drawstyle="steps-post", label=label,
                        zorder=z)
            if col == 0:
                handles.append(line)
        top.set(title=f"fault at bus {bus}, {r.duration_s:g} s", ylim=(0.0, 1.2))
        bottom.set(xlabel="time (s)", xlim=(0.0, end_s))
    axes[0, 0].set_ylabel("lowest observed voltage (pu)")
    axes[1, 0].set_ylabel("load shed (MW)")
    handles = envelope_handles + handles + ([_violation_handle()] if any_below else [])
    legend_outside(axes[0, -1], handles=handles)
    return fig
