"""Stages ``evaluate`` and ``generalisation``: controllers on fault sets, to metrics files.

A controller is a trained method's policy file, or one of the baselines: ``no_control``,
``uvls`` (safeshed.eval.uvls) and ``max_shed`` (the most shedding the action space allows,
from the fault on: safeshed.eval.episodes.max_shed_controller). Every run of a set uses one
environment (one simulator built once); the generalisation grid is cut into one contiguous
chunk per worker, and the chunks' rows are joined in task order, so the table does not depend
on the number of workers.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from safeshed.atomic import atomic_path
from safeshed.case.artifact import load_case
from safeshed.errors import InputError
from safeshed.eval.episodes import (
    Run,
    max_shed_controller,
    no_controller,
    policy_controller,
    run_in_env,
    run_uvls,
)
from safeshed.eval.metrics import run_metrics
from safeshed.npzfile import save_npz
from safeshed.rl.env import LoadSheddingEnv, env_from_config
from safeshed.settings.environment import Task
from safeshed.sim import acmotor as am

if TYPE_CHECKING:
    from safeshed.config import Config

BASELINES = ("no_control", "uvls", "max_shed")
TRAJECTORY_FORMAT = "safeshed-evaluation-trajectories"


def controller_config(config: Config, controller: str) -> Config:
    """The configuration a controller runs in: a configured method's own (its environment,
    ``Config.for_method``); the run's for a baseline or a policy file of no method."""
    if controller in BASELINES or controller not in dict(config.methods or ()):
        return config
    return config.for_method(controller)


def run_controller(config: Config, env: LoadSheddingEnv, controller: str, policy: Path | None,
                   tasks: list[Task]) -> list[Run]:
    """Runs of ``controller`` (a baseline name, or any other name with its ``policy`` file)."""
    if controller == "uvls":
        return [run_uvls(env, config.uvls_stages, task) for task in tasks]
    if controller == "no_control":
        act = no_controller(env)
    elif controller == "max_shed":
        # a new controller per episode: it counts control steps
        return [run_in_env(env, max_shed_controller(env), task) for task in tasks]
    elif policy is None:
        raise InputError("a trained method needs its policy file", file=config.source,
                         field="controller", value=controller)
    else:
        act = policy_controller(Path(policy), env)
    return [run_in_env(env, act, task) for task in tasks]


def metrics_row(env: LoadSheddingEnv, run: Run) -> dict:
    """run_metrics of a run in ``env``: its envelope, safety function and observed buses."""
    net = env.sim.case.network
    return run_metrics(run, env.envelope, env.reward_spec.max_v_pu, net.bus[net.observed_buses],
                       env.sim.model.ctrl_p_mw, env.sim.settings.fault_start_s,
                       env.params.sample_s)


def metrics_table(env: LoadSheddingEnv, runs: list[Run]) -> pd.DataFrame:
    return pd.DataFrame([metrics_row(env, run) for run in runs])


def write_table(table: pd.DataFrame, path: Path) -> None:
    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=False, float_format="%.10g")


def evaluate_to_files(config: Config, case_path: Path, controller: str, policy: Path | None,
                      tasks: list[Task], metrics_csv: Path, trajectories: Path) -> pd.DataFrame:
    """Metrics (one row per task) and full trajectories of a controller on ``tasks``, in its
    environment (``controller_config``)."""
    config = controller_config(config, controller)
    env = env_from_config(config, load_case(case_path), tasks)
    runs = run_controller(config, env, controller, policy, tasks)
    table = metrics_table(env, runs)
    table.insert(0, "controller", controller)
    arrays: dict[str, np.ndarray] = {}
    for k, run in enumerate(runs):
        tr = run.trajectory
        arrays[f"t_s_{k}"] = tr.t_s
        arrays[f"v_pu_{k}"] = tr.v_pu
        arrays[f"remaining_fraction_{k}"] = tr.remaining_fraction
        arrays[f"motor_online_fraction_{k}"] = tr.motor_state[:, :, am.S_FON]
    first = runs[0].trajectory
    arrays.update(bus=first.bus, controlled_bus=first.controlled_bus, motor_bus=first.motor_bus,
                  controlled_p_mw=env.sim.model.ctrl_p_mw)
    meta = {"format": TRAJECTORY_FORMAT, "version": 1, "controller": controller,
            "tasks": [{"bus": t.bus, "duration_s": t.duration_s} for t in tasks],
            "fault_start_s": env.sim.settings.fault_start_s}
    save_npz(trajectories, arrays, meta)
    write_table(table, metrics_csv)
    return table


def _grid_chunk(config: Config, case_path: Path, controller: str, policy: Path | None,
                tasks: list[Task]) -> pd.DataFrame:
    config = controller_config(config, controller)
    env = env_from_config(config, load_case(case_path), tasks)
    return metrics_table(env, run_controller(config, env, controller, policy, tasks))


def generalisation_to_file(config: Config, case_path: Path, controller: str, policy: Path | None,
                           tasks: list[Task], out_csv: Path, n_jobs: int) -> pd.DataFrame:
    """Metrics of a controller on every task of the generalisation grid."""
    chunks = [list(c) for c in np.array_split(np.arange(len(tasks)), max(1, n_jobs)) if len(c)]
    parts = Parallel(n_jobs=n_jobs)(
        delayed(_grid_chunk)(config, case_path, controller, policy,
                             [tasks[i] for i in chunk]) for chunk in chunks)
    table = pd.concat(parts, ignore_index=True)
    table.insert(0, "controller", controller)
    write_table(table, out_csv)
    return table
