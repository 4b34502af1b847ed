"""The voltage-recovery envelope: the paper's criterion of a recovered run.

After the fault is cleared, window k runs from ``after_clearing_s[k]`` (exclusive) to
``after_clearing_s[k + 1]`` (inclusive; the last to the end of the run) and asks every
observed bus for |V| >= ``min_v_pu[k]``. The reward and safety function (safeshed.rl.reward),
the evaluation's metrics (safeshed.eval.metrics) and the figures all judge a run by it; it
comes from the configuration's ``envelope`` section (safeshed.config).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from safeshed.errors import InputError


@dataclass(frozen=True)
class Envelope:
    """Transient voltage recovery criterion: |V| >= min_v_pu[k] from after_clearing_s[k] on."""

    after_clearing_s: tuple[float, ...]
    min_v_pu: tuple[float, ...]

    @classmethod
    def from_section(cls, section: dict) -> Envelope:
        """The ``envelope`` section, which the schema checked key by key (safeshed.config,
        the one caller); here the rule between its keys."""
        starts = tuple(float(t) for t in section["after_clearing_s"])
        levels = tuple(float(v) for v in section["min_v_pu"])
        if list(starts) != sorted(starts):
            raise InputError("must be increasing", field="envelope.after_clearing_s",
                             value=list(starts))
        if len(levels) != len(starts):
            raise InputError(f"needs one level for each of the {len(starts)} times of "
                             f"after_clearing_s", field="envelope.min_v_pu", value=list(levels))
        return cls(starts, levels)

    def window_of(self, t_after_s: np.ndarray) -> np.ndarray:
        """Index of the window (t_k, t_k+1] each time after clearing falls in; -1 up to
        clearing itself, whose sample is the faulted (t-) state. Times within 1e-9 s of a
        boundary count as on it: they come from whole numbers of steps."""
        shifted = np.asarray(t_after_s) - 1e-9
        index = np.searchsorted(np.asarray(self.after_clearing_s), shifted, side="left") - 1
        return np.where(shifted > 0.0, np.maximum(index, 0), -1)

    def lowest_from_window(self, t_after_s: np.ndarray, v_pu: np.ndarray) -> np.ndarray:
        """The lowest |V| from the start of each window to the end of the run, per window
        (rows) and column of ``v_pu`` (samples in rows): the criterion asks |V| to reach
        min_v_pu[k] by after_clearing_s[k] and to stay there, so a later dip counts against
        the window, not only the samples of its own interval. NaN where no sample lies."""
        window = self.window_of(t_after_s)
        v_pu = np.asarray(v_pu, dtype=float)
        out = np.full((len(self.min_v_pu),) + v_pu.shape[1:], np.nan)
        for k in range(len(self.min_v_pu)):
            later = window >= k
            if later.any():
                out[k] = v_pu[later].min(axis=0)
        return out


def thresholds(envelope: Envelope, t_after_s: np.ndarray) -> np.ndarray:
    """Envelope voltage of each time after clearing; NaN up to clearing itself."""
    window = envelope.window_of(np.asarray(t_after_s, dtype=float))
    levels = np.asarray(envelope.min_v_pu)
    return np.where(window >= 0, levels[np.maximum(window, 0)], np.nan)
