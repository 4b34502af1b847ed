"""Reward (paper, eq. 1) and safety function (paper, eq. 2) of the load-shedding task.

Both read the recovery envelope of the configuration (safeshed.envelope): window k runs from
after_clearing_s[k] (exclusive) to after_clearing_s[k + 1] (inclusive) after the fault is
cleared at T_pf, and asks for |V| >= min_v_pu[k]. The safety function is the envelope written
as one smooth inequality per window: f = r_k^2 - max_i (V_i - c_k)^2 with c_k and r_k the
centre and half-width of [min_v_pu[k], max_v_pu], so f >= 0 exactly when every observed
voltage lies in that band (0.4^2 - max (V - 1.1)^2 for the first window, as in the paper).
Their weights and limits are the ``reward`` section (safeshed.settings.reward.RewardSpec).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from safeshed.envelope import Envelope, thresholds
from safeshed.settings.reward import RewardSpec


def voltage_shortfall(envelope: Envelope, t_after_s: float, v_pu: np.ndarray) -> float:
    """Sum over buses of min(V - threshold, 0); 0 up to clearing (during the fault)."""
    return shortfall_at_level(thresholds(envelope, np.array([t_after_s]))[0],
                              np.asarray(v_pu, dtype=float))


@njit(cache=True)
def shortfall_at_level(threshold_pu, v_pu):
    """voltage_shortfall for a known envelope level (NaN: before clearing, 0)."""
    total = 0.0
    if not math.isnan(threshold_pu):
        for j in range(v_pu.shape[0]):
            total += min(v_pu[j] - threshold_pu, 0.0)
    return total


@njit(cache=True)
def sample_safety(low_pu, max_v_pu, v_pu):
    """f of one sample (v_pu: its observed voltages) at envelope level ``low_pu``; NaN when
    the level is (up to clearing) or a voltage is not finite."""
    centre = 0.5 * (low_pu + max_v_pu)
    half = 0.5 * (max_v_pu - low_pu)
    worst = -math.inf
    for j in range(v_pu.shape[0]):
        if math.isnan(v_pu[j]):
            return math.nan
        d = v_pu[j] - centre
        worst = max(worst, d * d)
    return half * half - worst


def safety(envelope: Envelope, spec: RewardSpec, t_after_s: np.ndarray, v_pu: np.ndarray
           ) -> np.ndarray:
    """f at each sample (rows of v_pu: samples, columns: observed buses); NaN up to clearing."""
    return safety_at_levels(thresholds(envelope, t_after_s), spec.max_v_pu, v_pu)


@njit(cache=True)
def _safety_rows(low_pu, max_v_pu, v_pu, out):
    for s in range(v_pu.shape[0]):
        out[s] = sample_safety(low_pu[s], max_v_pu, v_pu[s])


def safety_at_levels(low_pu: np.ndarray, max_v_pu: float, v_pu: np.ndarray) -> np.ndarray:
    """f of samples whose envelope levels are already known (NaN levels give NaN)."""
    low_pu = np.ascontiguousarray(low_pu, dtype=float)
    v_pu = np.ascontiguousarray(v_pu, dtype=float)
    out = np.empty(len(v_pu))
    _safety_rows(low_pu, float(max_v_pu), v_pu, out)
    return out
