"""The compiled policy of the training episodes against safeshed.rl.policy.act and its .py_func."""

import numpy as np
import pytest

from safeshed.rl.fast import _policy, transposed_layers
from safeshed.rl.policy import act, layer_shapes


@pytest.mark.parametrize("hidden", [(), (32, 32), (5,)])
@pytest.mark.parametrize("squash", [True, False])
def test_compiled_policy_matches_act_and_its_python_form(hidden, squash):
    rng = np.random.default_rng(3)
    shapes = layer_shapes(70, 3, hidden)
    theta = rng.standard_normal(sum(a * b for a, b in shapes)) * 0.3
    rows = np.array([r for r, _ in shapes], dtype=np.int64)
    cols = np.array([c for _, c in shapes], dtype=np.int64)
    x = rng.standard_normal(70)
    theta_t = transposed_layers(theta, rows, cols)
    np.testing.assert_array_equal(theta_t, transposed_layers.py_func(theta, rows, cols))
    y = _policy(theta_t, rows, cols, x, squash)
    np.testing.assert_array_equal(y, _policy.py_func(theta_t, rows, cols, x, squash))
    np.testing.assert_allclose(y, act(theta, shapes, x, squash), rtol=1e-12, atol=1e-14)


def test_transposed_layers_transposes_each_block():
    theta = np.arange(8.0)  # a (2, 3) block, then a (1, 2) one
    rows, cols = np.array([2, 1]), np.array([3, 2])
    expected = np.concatenate([np.arange(6.0).reshape(2, 3).T.ravel(), [6.0, 7.0]])
    np.testing.assert_array_equal(transposed_layers(theta, rows, cols), expected)
