"""A linear-quadratic regulator as an ARS problem: a check of ARS with a known optimum.

x[t+1] = A x[t] + B u[t], cost sum of x'Qx + u'Ru over a fixed horizon from fixed initial
states (the "tasks"). The optimal stationary gain comes from the discrete algebraic Riccati
equation; ARS with a linear policy should find a gain of about the same cost.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from safeshed.rl.ars import Rollout, rollout_stats


@dataclass(frozen=True)
class LQRProblem:
    a: np.ndarray
    b: np.ndarray
    q: np.ndarray
    r: np.ndarray
    initial_states: tuple[tuple[float, ...], ...]
    horizon: int
    squash: bool = False  # a linear policy u = K x

    @property
    def obs_dim(self) -> int:
        return self.a.shape[0]

    @property
    def act_dim(self) -> int:
        return self.b.shape[1]

    def tasks(self) -> list[int]:
        return list(range(len(self.initial_states)))

    def cost(self, policy: Callable[[np.ndarray], np.ndarray], task: int
             ) -> tuple[float, np.ndarray]:
        x = np.array(self.initial_states[task], dtype=float)
        total = 0.0
        seen = []
        for _ in range(self.horizon):
            seen.append(x)
            u = np.atleast_1d(policy(x))
            total += float(x @ self.q @ x + u @ self.r @ u)
            x = self.a @ x + self.b @ u
        return total, np.array(seen)

    def rollout(self, policy: Callable[[np.ndarray], np.ndarray], task: int) -> Rollout:
        total, seen = self.cost(policy, task)
        count, s, s2 = rollout_stats(seen)
        return Rollout(reward=-total, safety=0.0, violated=False, obs_count=count, obs_sum=s,
                       obs_sumsq=s2)

    def optimal_gain(self) -> np.ndarray:
        """K of u = K x minimising the infinite-horizon cost (scipy's DARE solution)."""
        p = scipy.linalg.solve_discrete_are(self.a, self.b, self.q, self.r)
        return -np.linalg.solve(self.r + self.b.T @ p @ self.b, self.b.T @ p @ self.a)

    def mean_cost(self, gain: np.ndarray) -> float:
        return float(np.mean([self.cost(lambda x: gain @ x, k)[0] for k in self.tasks()]))


def double_integrator() -> LQRProblem:
    """Position and speed of a unit mass pushed by a force, 0.1-s steps."""
    return LQRProblem(
        a=np.array([[1.0, 0.1], [0.0, 1.0]]),
        b=np.array([[0.005], [0.1]]),
        q=np.eye(2),
        r=np.array([[0.1]]),
        initial_states=((1.0, 0.0), (0.0, 1.0), (-1.0, 0.5)),
        horizon=60,
    )
