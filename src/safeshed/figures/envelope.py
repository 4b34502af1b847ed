"""Fig. 1: the transient voltage recovery criterion (config ``envelope``) on a time axis."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from safeshed.envelope import Envelope
from safeshed.figures.style import ENVELOPE_COLOUR, styled


def envelope_steps(envelope: Envelope, clearing_s: float, end_s: float
                   ) -> tuple[np.ndarray, np.ndarray]:
    """The criterion as a step curve: (times, minimum voltage) from clearing to ``end_s``."""
    starts = np.asarray(envelope.after_clearing_s) + clearing_s
    times = np.append(starts, end_s)
    levels = np.append(envelope.min_v_pu, envelope.min_v_pu[-1])
    return times, levels


@styled
def envelope_figure(envelope: Envelope, duration_s: float = 0.15, end_s: float = 3.0) -> Figure:
    """The criterion against time after fault clearing, with a fault of ``duration_s``."""
    fig = Figure(figsize=(3.5, 2.4), layout="constrained")
    ax = fig.subplots()
    t, v = envelope_steps(envelope, 0.0, end_s)
    ax.fill_between(t, 0.0, v, step="post", color=ENVELOPE_COLOUR, alpha=0.25, lw=0,
                    label="not allowed")
    ax.step(t, v, where="post", color="k", label="minimum voltage")
    ax.axvspan(-duration_s, 0.0, color="#D55E00", alpha=0.25, lw=0, label="fault")
    ends = list(envelope.after_clearing_s[1:]) + [end_s]
    for start, stop, level in zip(envelope.after_clearing_s, ends, envelope.min_v_pu,
                                 strict=True):
        ax.text(0.5 * (start + stop), level - 0.03, f"{level:g}", ha="center", va="top",
                fontsize=6)
    ax.set(xlim=(-0.5, end_s), ylim=(0.0, 1.25), xlabel="time after fault clearing (s)",
           ylabel="bus voltage (pu)")
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.02), ncols=3, borderaxespad=0.0)
    return fig
