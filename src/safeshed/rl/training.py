"""Stage ``train``: one method and seed, from configuration to policy, log and parameters."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import logging
from collections.abc import Iterator
from pathlib import Path

import joblib

import numpy as np
import pandas as pd

from safeshed.atomic import atomic_path, write_text
from safeshed.npzfile import load_npz, save_npz
from safeshed.errors import InputError
from safeshed.rl.ars import ARSArgs, State, train
from safeshed.rl.env import Task
from safeshed.rl.policy import layer_shapes
from safeshed.rl.problem import LoadSheddingProblem

POLICY_FORMAT = "safeshed-policy"


def ars_args(config: dict, method: str, seed: int, source: str = "config") -> ARSArgs:
    """ARSArgs of ``method`` (a key of config['methods']) with ``seed``."""
    methods = config.get("methods", {})
    if method not in methods:
        raise InputError(f"unknown method; configured: {sorted(methods)}", file=source,
                         field="methods", value=method)
    values = dict(config["ars"], **methods[method], seed=seed)
    values["hidden"] = tuple(values["hidden"])
    names = {f.name for f in dataclasses.fields(ARSArgs)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise InputError(f"unknown ARS settings {unknown}", file=source, field="ars")
    args = ARSArgs(**values)
    args.check()
    return args


def save_policy(path: Path, args: ARSArgs, state: State, problem: LoadSheddingProblem) -> None:
    mean, std = state.normaliser.mean_std()
    meta = {"format": POLICY_FORMAT, "version": 1, "args": dataclasses.asdict(args),
            "obs_dim": problem.obs_dim, "act_dim": problem.act_dim,
            "iterations": state.iteration, "lambda": state.lam}
    save_npz(path, {"theta": state.theta, "obs_mean": mean, "obs_std": std}, meta)


def load_policy(path: Path, obs_dim: int, act_dim: int) -> tuple[np.ndarray, np.ndarray,
                                                                  np.ndarray, dict]:
    """(theta, obs_mean, obs_std, meta) of a policy file made for these dimensions."""
    arrays, meta = load_npz(path, "policy file", POLICY_FORMAT,
                            ("theta", "obs_mean", "obs_std"))
    theta, mean, std = arrays["theta"], arrays["obs_mean"], arrays["obs_std"]
    shapes = layer_shapes(obs_dim, act_dim, tuple(meta["args"]["hidden"]))
    if (meta["obs_dim"], meta["act_dim"]) != (obs_dim, act_dim) or \
            theta.size != sum(a * b for a, b in shapes) or mean.shape != (obs_dim,):
        raise InputError(f"was made for {meta['obs_dim']} observations and {meta['act_dim']} "
                         f"actions, not {obs_dim} and {act_dim}", file=path, field="obs_dim",
                         value=meta["obs_dim"])
    return theta, mean, std, meta


@contextlib.contextmanager
def parallel_backend(config: dict, source: str = "config") -> Iterator[None]:
    """The joblib backend of config['parallel'] for the rollouts: 'loky' (processes on this
    machine), 'threading', 'dask' (a distributed scheduler at dask_scheduler, or a local
    cluster when it is empty) or 'ray' (an existing Ray cluster, ray.init() defaults)."""
    section = config.get("parallel", {"backend": "loky"})
    backend = section.get("backend")
    if backend in ("loky", "threading"):
        with joblib.parallel_config(backend=backend):
            yield
    elif backend == "dask":
        from distributed import Client

        address = section.get("dask_scheduler") or None
        with Client(address) if address else Client(processes=True, dashboard_address=None):
            with joblib.parallel_config(backend="dask"):
                yield
    elif backend == "ray":
        import ray
        from ray.util.joblib import register_ray

        register_ray()
        ray.init(ignore_reinit_error=True)
        with joblib.parallel_config(backend="ray"):
            yield
    else:
        raise InputError("must be loky, threading, dask or ray", file=source,
                         field="parallel.backend", value=backend)


def train_policy(config: dict, method: str, seed: int, tasks: list[Task], policy_path: Path,
                 log_path: Path, params_path: Path, checkpoint: Path, n_jobs: int,
                 source: str = "config", progress: bool = False) -> State:
    args = ars_args(config, method, seed, source)
    problem = LoadSheddingProblem.from_config(config, tasks)
    logger = logging.getLogger("safeshed.train")

    def log_line(row: dict) -> None:
        logger.info("iteration %d: return %.1f (top %.1f), lambda %.3g, violations %.2f, "
                    "%.1f rollouts/s, per task %s", row["iteration"], row["return_mean"],
                    row["return_top"], row["lambda"], row["violation_fraction"],
                    row["rollouts_per_s"], [round(r, 1) for r in row["per_task_reward"]])

    with parallel_backend(config, source):
        state = train(args, problem, n_jobs=n_jobs, checkpoint=checkpoint, progress=progress,
                      on_iteration=log_line)
    save_policy(policy_path, args, state, problem)
    table = pd.DataFrame([{k: v for k, v in row.items() if k != "per_task_reward"}
                          for row in state.log])
    for k, task in enumerate(tasks):
        table[f"reward_bus{task.bus}_{task.duration_s}s"] = [r["per_task_reward"][k]
                                                             for r in state.log]
    with atomic_path(log_path) as tmp:
        table.to_csv(tmp, index=False, float_format="%.10g")
    write_text(params_path, json.dumps({"method": method, "seed": seed,
                                        "args": dataclasses.asdict(args),
                                        "tasks": [dataclasses.asdict(t) for t in tasks]},
                                       indent=2) + "\n")
    return state
