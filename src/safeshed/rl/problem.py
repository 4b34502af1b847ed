"""The load-shedding task as an ARS problem: one rollout = one episode of the environment.

Each worker process (or thread) builds its environment once and keeps it: the simulator's
set-up costs far more than an episode.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from safeshed.rl.ars import Rollout, rollout_stats
from safeshed.rl.env import LoadSheddingEnv, env_from_config
from safeshed.rl.policy import layer_arrays
from safeshed.settings.environment import Task
from safeshed.sim.simulator import Fault

if TYPE_CHECKING:
    from safeshed.config import Config

_ENVS: dict[tuple[str, int], LoadSheddingEnv] = {}


@dataclass(frozen=True)
class LoadSheddingProblem:
    config: Config  # checked, with the case, simulation, envelope, reward and environment
    task_list: tuple[Task, ...]
    squash: bool = True  # tanh output in [-1, 1], mapped onto [-max_shed, 0]

    @classmethod
    def from_config(cls, config: Config, tasks: list[Task]) -> LoadSheddingProblem:
        return cls(config, tuple(tasks))

    @property
    def obs_dim(self) -> int:
        case = self.config.case
        width = len(case.observed_buses) + len(case.controlled_buses)
        return self.config.environment.history * width

    @property
    def act_dim(self) -> int:
        return len(self.config.case.controlled_buses)

    def tasks(self) -> list[Task]:
        return list(self.task_list)

    def env(self) -> LoadSheddingEnv:
        key = (self.config.data_json, threading.get_ident())
        if key not in _ENVS:
            from safeshed.case.build import make_case

            _ENVS[key] = env_from_config(self.config, make_case(self.config),
                                         list(self.task_list))
        return _ENVS[key]

    def episode_key(self, task: Task) -> Fault | None:
        """Equal for tasks whose episodes are the same for every policy: the simulator's fault
        of the task, None for the fault-free tasks of every bus (the paper's training set
        has three), whose episode never sees the bus.

        Without a fault nothing in the episode depends on the bus: the simulator gets no
        fault, and the envelope is timed from the fault start, the same for all tasks. A
        test holds their rollouts bitwise equal.
        """
        return self.env().fault_of(task)

    def fast_rollouts(self, thetas: np.ndarray, shapes: list[tuple[int, int]],
                      mean: np.ndarray, std: np.ndarray, normalize: bool, task: Task
                      ) -> list[Rollout]:
        """``rollout`` of each policy (thetas[c], shapes) on ``task``, through the compiled
        episodes (``safeshed.rl.fast.run_candidates``: their common steps are simulated
        once; each result is that of its policy run alone)."""
        from safeshed.rl.fast import run_candidates
        from safeshed.sim.model import state_bank

        thetas = np.ascontiguousarray(np.atleast_2d(thetas), dtype=np.float64)
        n = thetas.shape[0]
        env = self.env()
        obs, _ = env.reset(options={"task": task})
        history = obs.reshape(env.params.history, -1).copy()
        episode = env.episode
        prefix = env.sim.advance_fault_free(
            env.fault_free_controls() * episode.steps_per_control, episode.steps_per_sample)
        reward, safety = np.zeros(n), np.zeros(n)
        violated, count = np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.int64)
        obs_sum, obs_sumsq = np.zeros((n, obs.size)), np.zeros((n, obs.size))
        slots = max(n - 1, 1)
        run_candidates(env.sim.model, episode, prefix, thetas, *layer_arrays(shapes), mean,
                       std, normalize, self.squash, history, state_bank(env.sim.model, slots),
                       np.empty((slots, *history.shape)), reward, safety, violated, count,
                       obs_sum, obs_sumsq)
        return [Rollout(reward=float(reward[c]), safety=float(safety[c]),
                        violated=bool(violated[c]), obs_count=int(count[c]),
                        obs_sum=obs_sum[c], obs_sumsq=obs_sumsq[c]) for c in range(n)]

    def fast_rollout(self, theta: np.ndarray, shapes: list[tuple[int, int]], mean: np.ndarray,
                     std: np.ndarray, normalize: bool, task: Task) -> Rollout:
        """``fast_rollouts`` of one policy."""
        return self.fast_rollouts(np.asarray(theta)[None, :], shapes, mean, std, normalize,
                                  task)[0]

    def rollout(self, policy: Callable[[np.ndarray], np.ndarray], task: Task) -> Rollout:
        env = self.env()
        max_shed = env.params.max_shed_per_step
        obs, _ = env.reset(options={"task": task})
        seen = [obs]
        reward = safety = 0.0
        violated = False
        done = False
        while not done:
            action = 0.5 * max_shed * (np.asarray(policy(obs)) - 1.0)
            obs, r, terminated, truncated, info = env.step(action)
            seen.append(obs)
            reward += r
            safety += info["safety"]
            violated |= info["violation"]
            done = terminated or truncated
        count, s, s2 = rollout_stats(np.array(seen))
        return Rollout(reward=reward, safety=safety, violated=violated, obs_count=count,
                       obs_sum=s, obs_sumsq=s2)
