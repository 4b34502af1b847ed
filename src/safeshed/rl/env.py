"""The load-shedding task as a gymnasium environment (id ``safeshed/LoadShedding-v0``).

An episode starts from the power-flow steady state, a task's fault is applied at the
configured time and self-cleared after its duration, and every control step (0.1 s) the
agent sheds a fraction of each controlled bus's initial load. It observes, at each 0.02-s
sample, the observed bus voltages and the remaining fractions, with a history of the last
samples. Reward and safety follow the paper (see safeshed.rl.reward).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import gymnasium
import numpy as np
from gymnasium import spaces

from safeshed.case.artifact import Case
from safeshed.envelope import Envelope, thresholds
from safeshed.errors import InputError
from safeshed.linalg import magnitude
from safeshed.rl.episode import EpisodeSpec, actions_applied, control_step_ref
from safeshed.settings.environment import EnvironmentSettings, Task, environment_steps
from safeshed.settings.reward import RewardSpec
from safeshed.settings.simulation import SimulationSettings
from safeshed.sim.simulator import Fault, Simulator

if TYPE_CHECKING:
    from safeshed.config import Config

ENV_ID = "safeshed/LoadShedding-v0"
_NO_PREFIX = np.zeros((0, 0))  # control_step simulates every step


class LoadSheddingEnv(gymnasium.Env):
    """Observation: ``history`` samples x (observed |V| ..., remaining fractions ...), oldest
    first. Action: the fraction of each controlled bus's initial load to shed now, in
    [-max_shed_per_step, 0] (negative numbers shed). ``info`` of a step holds the step's
    safety value (``safety``: sum of f over its samples after clearing), its smallest f,
    ``violation`` (any f < 0), the MW shed, the fractions it was asked to shed
    (``shed_fraction``: zero before the fault, when requests are not applied) and the
    simulator status."""

    metadata = {"render_modes": []}

    def __init__(self, case: Case, settings: SimulationSettings, envelope: Envelope,
                 reward: RewardSpec, params: EnvironmentSettings, tasks: list[Task]):
        if not tasks:
            raise InputError("the environment needs at least one task", field="faults")
        known = set(int(b) for b in case.network.bus)
        for task in tasks:
            if task.bus not in known:
                raise InputError("is not a bus of the case", field="faults.bus", value=task.bus)
        self.sim = Simulator(case, settings)
        self.envelope, self.reward_spec, self.params = envelope, reward, params
        self.tasks = list(tasks)
        net = case.network
        self._n_obs = len(net.observed_buses)
        self._n_ctrl = len(net.controlled_buses)
        self._steps_per_control, self._steps_per_sample = environment_steps(settings, params)
        self._samples_per_control = self._steps_per_control // self._steps_per_sample
        self._n_controls = settings.steps(settings.horizon_s, "simulation.horizon_s") // \
            self._steps_per_control
        self._base_mva = net.base_mva
        width = self._n_obs + self._n_ctrl
        self.observation_space = spaces.Box(0.0, np.inf, shape=(params.history * width,),
                                            dtype=np.float64)
        self.action_space = spaces.Box(-params.max_shed_per_step, 0.0, shape=(self._n_ctrl,),
                                       dtype=np.float64)
        self._history = np.zeros((params.history, width))
        self.task: Task | None = None
        self._control = 0

    def fault_of(self, task: Task) -> Fault | None:
        """The simulator's fault of a task (None: no fault)."""
        if task.duration_s == 0.0:
            return None
        return Fault(task.bus, task.duration_s, self.sim.settings.fault_start_s)

    # -- gymnasium API ------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        if "task" in options:
            task = options["task"]
            task = self.tasks[task] if isinstance(task, int) else task
        else:
            task = self.tasks[int(self.np_random.integers(len(self.tasks)))]
        self.task = task
        start = self.sim.settings.fault_start_s
        self.sim.reset(self.fault_of(task))
        clearing_s = start + task.duration_s
        # envelope levels of every sample and of every control step's end, for this task
        n_samples = self._n_controls * self._samples_per_control
        t_sample = self.params.sample_s * np.arange(1, n_samples + 1)
        t_end = self.params.control_step_s * np.arange(1, self._n_controls + 1)
        self._control = 0
        rs, params = self.reward_spec, self.params
        self.episode = EpisodeSpec(
            self._n_controls, self._steps_per_control, self._steps_per_sample,
            self._samples_per_control, params.control_step_s, params.max_shed_per_step,
            start, clearing_s, *self.sim._fault_steps, rs.c1, rs.c2,
            rs.c3, rs.pre_fault_penalty, rs.unstable_reward, rs.unstable_after_clearing_s,
            rs.unstable_v_pu, rs.action_tolerance, rs.max_v_pu, self._base_mva,
            self.sim._obs_bus, thresholds(self.envelope, t_sample - clearing_s),
            thresholds(self.envelope, t_end - clearing_s))
        first = np.concatenate([magnitude(self.sim.model.v[self.sim._obs_bus]),
                                self.sim.remaining_fraction])
        self._history[:] = first
        return self._history.ravel().copy(), {"task": task, "t_s": 0.0}

    def fault_free_controls(self) -> int:
        """How many control steps from the start of the present episode neither an action nor
        the fault touches: actions before the fault start are not applied (``step``)."""
        forced = sum(1 for k in range(self._n_controls) if not actions_applied(self.episode, k))
        fault_on = self.sim._fault_steps[0]
        return forced if fault_on < 0 else min(forced, fault_on // self._steps_per_control)

    def step(self, action):
        """One control step of ``safeshed.rl.episode.control_step``, the logic the compiled
        training episode runs too."""
        action = np.asarray(action, dtype=float).reshape(self._n_ctrl)
        samples = np.empty((self._samples_per_control, self._n_obs))
        fractions = np.empty(self._n_ctrl)
        shed_mw = np.empty(self._n_ctrl)
        f = np.empty(self._samples_per_control)
        reward, terminated = control_step_ref(self.sim._ref, self.episode, self._control, action,
                                              self._history, _NO_PREFIX, samples, fractions,
                                              shed_mw, f)
        self._control += 1
        truncated = not terminated and self._control >= self._n_controls
        counted = f[~np.isnan(f)]
        info = {
            "t_s": self._control * self.params.control_step_s,
            "safety": float(counted.sum()),
            "safety_min": float(counted.min()) if counted.size else math.inf,
            "violation": bool(np.any(counted < 0.0)),
            "shed_mw": shed_mw,
            "shed_fraction": fractions,
            "status": self.sim.status,
        }
        return self._history.ravel().copy(), float(reward), bool(terminated), truncated, info


def env_from_config(config: Config, case: Case, tasks: list[Task]) -> LoadSheddingEnv:
    """The environment of a checked configuration, on a built case, with these tasks."""
    return LoadSheddingEnv(case, config.simulation, config.envelope, config.reward,
                           config.environment, tasks)


def make_env(config_path: str | Path = "config/config.yaml", which: str = "training"
             ) -> LoadSheddingEnv:
    """The environment of a configuration file (the entry point of ENV_ID) on its training
    or its evaluation tasks."""
    from safeshed.case.build import make_case
    from safeshed.config import read_config

    config = read_config([config_path])
    tasks = {"training": config.training_tasks, "evaluation": config.evaluation_tasks}
    if which not in tasks:
        raise InputError(f"unknown task set; allowed: {', '.join(tasks)}", field="which",
                         value=which)
    return env_from_config(config, make_case(config), list(tasks[which]))


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="safeshed.rl.env:make_env")
