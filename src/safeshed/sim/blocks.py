"""Building blocks shared by every dynamic model (docs/models.md section 1).

One implementation of each block, so that the machine, exciter and governor kernels cannot
drift apart: the scaled-quadratic saturation, the lag and lead-lag with the PSS/E convention
that a zero time constant makes the block algebraic, and the IEEE 421.5 Annex E non-windup
freeze. The parameter-table helpers give every model the same error messages.

A block with T = 0 keeps its state column (so every unit of a model has the same layout) but
the state is frozen at its initial value and ignored: the block output is its input, and its
derivative is 0.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence

import numpy as np
from numba import njit

# Kernels on the stepping path are compiled with _nrt=False (no reference counting; see
# safeshed.sim.model): they take arrays from their caller and do not allocate.

RULE_FINITE = "a finite number"
RULE_POSITIVE = "> 0"
RULE_NON_NEGATIVE = ">= 0"

_RULE_TESTS = {
    RULE_FINITE: lambda v: True,
    RULE_POSITIVE: lambda v: v > 0.0,
    RULE_NON_NEGATIVE: lambda v: v >= 0.0,
}


def fit_scaled_quadratic(e1: float, s1: float, e2: float, s2: float) -> tuple[float, float]:
    """(A, B) of the PSS/E scaled quadratic x*S(x) = B*(x - A)^2 through (E1, S1), (E2, S2).

    (0, 0) means no saturation (either S is 0). Raises ValueError for data that give no
    increasing fit: E1 >= E2, a negative S, or S1*E1 >= S2*E2 (r >= 1, the degenerate or
    wrong-branch parabola whose S would vanish at the data points).
    """
    if not 0.0 < e1 < e2:
        raise ValueError(f"saturation points need 0 < E1 < E2, got E1 = {e1}, E2 = {e2}")
    if s1 < 0.0 or s2 < 0.0:
        raise ValueError(f"saturation values must be >= 0, got S1 = {s1}, S2 = {s2}")
    if s1 == 0.0 or s2 == 0.0:
        return 0.0, 0.0
    if s1 * e1 >= s2 * e2:
        raise ValueError(f"saturation fit degenerate: S1*E1 = {s1 * e1} >= S2*E2 = {s2 * e2}")
    r = math.sqrt(s1 * e1 / (s2 * e2))
    a = (e1 - r * e2) / (1.0 - r)
    b = s1 * e1 / (e1 - a) ** 2
    return a, b


@njit(cache=True, _nrt=False)
def scaled_quadratic(x, a, b):
    """S(x) = B*(x - A)^2 / x above A, else 0; B = 0 switches saturation off."""
    # x <= 0 is guarded too because a fit with A < 0 would otherwise divide by zero there.
    if b == 0.0 or x <= a or x <= 0.0:
        return 0.0
    return b * (x - a) ** 2 / x


@njit(cache=True, _nrt=False)
def magnitude(z):
    """|z| of a complex number as sqrt(re^2 + im^2).

    abs() and math.hypot guard against overflow at a cost on the stepping path; the voltages
    and fluxes here are of order 1 pu, far from overflow.
    """
    return math.sqrt(z.real * z.real + z.imag * z.imag)


@njit(cache=True, _nrt=False)
def quotient_constants(re, im):
    """(real_major, ratio, denominator) of CPython's complex division by re + j im, the
    algorithm Numba compiles, for ``divide_by``."""
    if abs(re) >= abs(im):
        ratio = im / re
        return 1.0, ratio, re + im * ratio
    ratio = re / im
    return 0.0, ratio, re * ratio + im


@njit(cache=True, _nrt=False)
def divide_by(a, real_major, ratio, denominator):
    """a / (re + j im) from ``quotient_constants(re, im)``: the same bits as the division,
    with one real division fewer and no branch on the divisor's parts."""
    if real_major != 0.0:
        return complex((a.real + a.imag * ratio) / denominator,
                       (a.imag - a.real * ratio) / denominator)
    return complex((a.real * ratio + a.imag) / denominator,
                   (a.imag * ratio - a.real) / denominator)


@njit(cache=True, _nrt=False)
def clip(value, lower, upper):
    return min(max(value, lower), upper)


@njit(cache=True, _nrt=False)
def nonwindup_rate(state, rate, lower, upper):
    """Derivative of a state held at a limit: 0 while the rate pushes it further out."""
    if (state >= upper and rate > 0.0) or (state <= lower and rate < 0.0):
        return 0.0
    return rate


@njit(cache=True, _nrt=False)
def lag(state, target, t_s):
    """(output, derivative) of a lag target/(1 + sT); T = 0 passes the target through."""
    if t_s <= 0.0:
        return target, 0.0
    return state, (target - state) / t_s


@njit(cache=True, _nrt=False)
def nonwindup_lag(state, target, t_s, lower, upper):
    """(output, derivative) of a lag with non-windup limits; T = 0 is a static clamp."""
    if t_s <= 0.0:
        return clip(target, lower, upper), 0.0
    return state, nonwindup_rate(state, (target - state) / t_s, lower, upper)


@njit(cache=True, _nrt=False)
def lead_lag(state, u, t_lead_s, t_lag_s):
    """(output, derivative) of (1 + sTa)/(1 + sTb); Tb = 0 passes u through (Ta ignored)."""
    if t_lag_s <= 0.0:
        return u, 0.0
    return state + (t_lead_s / t_lag_s) * (u - state), (u - state) / t_lag_s


@njit(cache=True, _nrt=False)
def deadband(u, width):
    """Intentional deadband: 0 for |u| <= width, else u moved towards 0 by width (no step,
    no hysteresis)."""
    if u > width:
        return u - width
    if u < -width:
        return u + width
    return 0.0


@njit(cache=True, _nrt=False)
def piecewise_linear(u, row, x_col, y_col, n):
    """The curve through the n points (row[x_col + k], row[y_col + k]), x increasing, at u;
    beyond the ends the first and last segments go on.

    y0 + (u - x0) * slope: where a segment's x1 <= 2 x0 (or x0 = 0) and its slope is 1, it
    returns u itself, bit for bit (u - x0 is exact there).
    """
    k = 0
    while k < n - 2 and u > row[x_col + k + 1]:
        k += 1
    x0 = row[x_col + k]
    y0 = row[y_col + k]
    return y0 + (u - x0) * ((row[y_col + k + 1] - y0) / (row[x_col + k + 1] - x0))


def bad_value(model: str, unit: int, key: str, value: object, requirement: str) -> ValueError:
    return ValueError(f"{model} unit {unit}: key '{key}' = {value!r}: must be {requirement}")


def read_records(
    model: str,
    records: Sequence[Mapping[str, object]],
    spec: Sequence[tuple[str, int, str]],
    n_columns: int,
    require_model: bool = False,
) -> np.ndarray:
    """Parameter table (one row per record) from (key, column, rule) triples.

    Keys not in spec are ignored (records may carry bus numbers, ids, ...). A 'model' entry,
    required when require_model, must name this model.
    """
    table = np.zeros((len(records), n_columns))
    for unit, record in enumerate(records):
        named = record.get("model")
        if named is None and require_model:
            raise ValueError(f"{model} unit {unit}: missing key 'model'")
        if named is not None and str(named).strip().upper() != model:
            raise bad_value(model, unit, "model", named, f"'{model}'")
        for key, column, rule in spec:
            if key not in record:
                raise ValueError(f"{model} unit {unit}: missing key '{key}'")
            raw = record[key]
            if isinstance(raw, bool):  # float(True) would silently read as 1.0
                raise bad_value(model, unit, key, raw, RULE_FINITE)
            try:
                value = float(raw)
            except (TypeError, ValueError):
                raise bad_value(model, unit, key, raw, RULE_FINITE) from None
            if not math.isfinite(value):
                raise bad_value(model, unit, key, raw, RULE_FINITE)
            if not _RULE_TESTS[rule](value):
                raise bad_value(model, unit, key, raw, rule)
            table[unit, column] = value
    return table


def fit_unit_saturation(
    model: str, unit: int, key: str, e1: float, s1: float, e2: float, s2: float
) -> tuple[float, float]:
    """fit_scaled_quadratic with the error naming the model, the unit and the data key."""
    try:
        return fit_scaled_quadratic(e1, s1, e2, s2)
    except ValueError as err:
        raise ValueError(f"{model} unit {unit}: key '{key}': {err}") from None


def zero_small_lags(
    model: str, table: np.ndarray, lag_columns: Mapping[str, int], min_lag_s: float
) -> None:
    """Make lags with 0 < T < min_lag_s algebraic (T = 0), warning for each.

    docs/models.md section 1 recommends T < 2h -> algebraic for explicit integration with step h.
    """
    if min_lag_s <= 0.0:
        return
    for unit in range(table.shape[0]):
        for key, column in lag_columns.items():
            t_s = table[unit, column]
            if 0.0 < t_s < min_lag_s:
                warnings.warn(
                    f"{model} unit {unit}: {key} = {t_s} s is below {min_lag_s} s; "
                    "the block is treated as algebraic (T = 0)",
                    RuntimeWarning,
                    stacklevel=3,
                )
                table[unit, column] = 0.0


def warn_init_flags(model: str, flags: np.ndarray, messages: Mapping[int, str]) -> list[str]:
    """Turn the bit flags returned by an init kernel into warnings; returns the messages."""
    issued = []
    for unit, unit_flags in enumerate(np.asarray(flags)):
        for bit, text in messages.items():
            if int(unit_flags) & bit:
                message = f"{model} unit {unit}: {text}"
                warnings.warn(message, RuntimeWarning, stacklevel=2)
                issued.append(message)
    return issued
