"""One evaluation run of a controller on a fault: what it did, then its full trajectory.

A trained policy and "no control" act through the gymnasium environment, the same path as
training, which gives their return and the fractions they shed at each control step; the
UVLS relay acts at every integration step (safeshed.eval.uvls). Either way the actions become
a shed schedule that ``Simulator.simulate`` replays from reset, recording every 5-ms step of
every bus, machine and motor: the simulation is deterministic, so the replay is the run
itself (a test checks it against the environment's samples).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from safeshed.eval.uvls import uvls_schedule
from safeshed.rl.env import LoadSheddingEnv
from safeshed.rl.policy import layer_shapes, policy_function
from safeshed.rl.training import load_policy
from safeshed.settings.environment import Task
from safeshed.settings.uvls import UVLSStage
from safeshed.sim.simulator import Trajectory

Controller = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Run:
    task: Task
    trajectory: Trajectory
    schedule: dict[int, np.ndarray]  # integration step -> fractions asked to shed
    episode_return: float  # NaN for a controller outside the environment (UVLS)


def policy_controller(path: Path, env: LoadSheddingEnv) -> Controller:
    """The trained policy in ``path`` as a map from observation to action, exactly as in
    training: normalised input, tanh output mapped onto [-max_shed_per_step, 0]."""
    obs_dim = env.observation_space.shape[0]
    act_dim = env.action_space.shape[0]
    theta, mean, std, meta = load_policy(path, obs_dim, act_dim, env.params)
    shapes = layer_shapes(obs_dim, act_dim, tuple(meta["args"]["hidden"]))
    normalize = bool(meta["args"]["normalize_observations"])
    max_shed = env.params.max_shed_per_step
    policy = policy_function(theta, shapes, True)

    def controller(obs: np.ndarray) -> np.ndarray:
        x = (obs - mean) / std if normalize else obs
        return 0.5 * max_shed * (policy(x) - 1.0)

    return controller


def no_controller(env: LoadSheddingEnv) -> Controller:
    zeros = np.zeros(env.action_space.shape)
    return lambda obs: zeros


def max_shed_controller(env: LoadSheddingEnv) -> Controller:
    """Sheds the most the action space allows, at every controlled bus with load left and
    every control step from the fault on (earlier requests, or requests at an empty bus,
    would only be penalised): the most voltage support a policy can buy, against which the
    learned ones can be read. Make a new one for each episode (it counts control steps)."""
    n_ctrl = env.action_space.shape[0]
    first = round(env.sim.settings.fault_start_s / env.params.control_step_s)
    step = {"k": 0}

    def controller(obs: np.ndarray) -> np.ndarray:
        k = step["k"]
        step["k"] += 1
        remaining = obs.reshape(env.params.history, -1)[-1, -n_ctrl:]
        if k < first:
            return np.zeros(n_ctrl)
        return np.where(remaining > 0.0, -env.params.max_shed_per_step, 0.0)

    return controller


def run_in_env(env: LoadSheddingEnv, controller: Controller, task: Task) -> Run:
    obs, _ = env.reset(options={"task": task})
    steps_per_control = env._steps_per_control
    schedule: dict[int, np.ndarray] = {}
    total = 0.0
    control = 0
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(controller(obs))
        if np.any(info["shed_fraction"] > 0.0):
            schedule[control * steps_per_control] = np.array(info["shed_fraction"], dtype=float)
        total += reward
        control += 1
        done = terminated or truncated
    return Run(task, replay(env, task, schedule), schedule, total)


def run_uvls(env: LoadSheddingEnv, stages: tuple[UVLSStage, ...], task: Task) -> Run:
    horizon = env.sim.settings.steps(env.sim.settings.horizon_s, "simulation.horizon_s")
    schedule = uvls_schedule(env.sim, env.fault_of(task), stages, horizon)
    return Run(task, replay(env, task, schedule), schedule, math.nan)


def replay(env: LoadSheddingEnv, task: Task, schedule: dict[int, np.ndarray]) -> Trajectory:
    return env.sim.simulate(env.fault_of(task), shed_schedule=schedule)
