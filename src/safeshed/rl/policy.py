"""Policies of ARS: a linear map or a tanh MLP without biases, on normalised observations.

The parameters are one flat vector (ARS perturbs it as a whole); ``shapes`` gives the
weight matrices it is cut into, input first.
"""

from __future__ import annotations

import numpy as np

from safeshed.errors import InputError


def layer_shapes(obs_dim: int, act_dim: int, hidden: tuple[int, ...]) -> list[tuple[int, int]]:
    """Weight shapes (out, in) of a policy; ``hidden`` empty is the linear policy."""
    if any(h < 1 for h in hidden):
        raise InputError("hidden layer sizes must be >= 1", field="ars.hidden", value=hidden)
    sizes = [obs_dim, *hidden, act_dim]
    return [(sizes[i + 1], sizes[i]) for i in range(len(sizes) - 1)]


def n_parameters(shapes: list[tuple[int, int]]) -> int:
    return sum(a * b for a, b in shapes)


def act(theta: np.ndarray, shapes: list[tuple[int, int]], obs: np.ndarray, squash: bool
        ) -> np.ndarray:
    """Policy output for one normalised observation: tanh hidden layers; the output layer is
    tanh when ``squash`` (bounded actions), linear otherwise."""
    y = obs
    start = 0
    for k, (rows, cols) in enumerate(shapes):
        w = theta[start:start + rows * cols].reshape(rows, cols)
        start += rows * cols
        y = w @ y
        if k < len(shapes) - 1 or squash:
            y = np.tanh(y)
    return y
