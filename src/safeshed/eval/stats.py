"""Statistics over training seeds: a success fraction with its exact (Clopper-Pearson)
interval, and a mean with its Student-t interval. With five seeds both are wide, and the
tables say so rather than hide it."""

from __future__ import annotations

import numpy as np
from scipy import stats


def fraction_interval(successes: int, trials: int, confidence: float) -> tuple[float, float]:
    """Clopper-Pearson interval of a binomial proportion (exact, conservative)."""
    if trials == 0:
        return float("nan"), float("nan")
    tail = 0.5 * (1.0 - confidence)
    low = 0.0 if successes == 0 else stats.beta.ppf(tail, successes, trials - successes + 1)
    high = 1.0 if successes == trials else stats.beta.ppf(1.0 - tail, successes + 1,
                                                          trials - successes)
    return float(low), float(high)


def mean_interval(values: np.ndarray, confidence: float) -> tuple[float, float, float]:
    """(mean, low, high); the interval is NaN for fewer than two values."""
    values = np.asarray(values, dtype=float)
    mean = float(values.mean()) if values.size else float("nan")
    if values.size < 2:
        return mean, float("nan"), float("nan")
    half = stats.t.ppf(0.5 * (1.0 + confidence), values.size - 1) * values.std(ddof=1) / \
        np.sqrt(values.size)
    return mean, float(mean - half), float(mean + half)
