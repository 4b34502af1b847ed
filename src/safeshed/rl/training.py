"""Stage ``train``: one method and seed, from configuration to policy, log and parameters."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import logging
import os
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import joblib
import numpy as np
import pandas as pd

from safeshed.atomic import atomic_path, write_text
from safeshed.errors import InputError
from safeshed.manifest import git_state
from safeshed.npzfile import load_npz, save_npz
from safeshed.rl.ars import State, train
from safeshed.rl.policy import layer_shapes
from safeshed.rl.problem import LoadSheddingProblem
from safeshed.rl.trainkey import case_sha256, digest, key_document, method_document
from safeshed.settings.ars import ARSArgs
from safeshed.settings.environment import Task

if TYPE_CHECKING:
    from safeshed.config import Config, ParallelSettings
    from safeshed.settings.environment import EnvironmentSettings

POLICY_FORMAT = "safeshed-policy"


def save_policy(path: Path, args: ARSArgs, state: State, problem: LoadSheddingProblem,
                key: str, git: dict | None = None) -> None:
    """``git``: the checkout's state the training ran at (safeshed.manifest.git_state)."""
    mean, std = state.normaliser.mean_std()
    meta = {"format": POLICY_FORMAT, "version": 2, "args": dataclasses.asdict(args),
            "obs_dim": problem.obs_dim, "act_dim": problem.act_dim,
            "environment": dataclasses.asdict(problem.config.environment),
            "iterations": state.iteration, "lambda": state.lam,
            "tasks": [dataclasses.asdict(t) for t in problem.task_list], "training_key": key,
            "git": git}
    save_npz(path, {"theta": state.theta, "obs_mean": mean, "obs_std": std}, meta)


def load_policy(path: Path, obs_dim: int, act_dim: int,
                environment: EnvironmentSettings | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """(theta, obs_mean, obs_std, meta) of a policy file made for these dimensions and, when
    given, trained in this ``environment`` (an observation of another sample spacing has the
    same size but another meaning)."""
    # an input, not a cache: a damaged one is not ours to make again
    fix = "give a policy.npz that a training wrote (safeshed train, or the workflow)"
    arrays, meta = load_npz(path, "policy file", POLICY_FORMAT,
                            ("theta", "obs_mean", "obs_std"), fix=fix)
    theta, mean, std = arrays["theta"], arrays["obs_mean"], arrays["obs_std"]
    try:
        hidden = tuple(int(h) for h in meta["args"]["hidden"])
        int(meta["obs_dim"]), int(meta["act_dim"])
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"lacks its metadata ({exc!r} of args.hidden, obs_dim, act_dim); "
                         f"{fix}", file=path) from None
    for name, array in (("theta", theta), ("obs_mean", mean), ("obs_std", std)):
        if not np.issubdtype(array.dtype, np.floating) or not np.isfinite(array).all():
            raise InputError(f"holds values that are not finite numbers; {fix}", file=path,
                             field=name)
    if not (std > 0).all():
        raise InputError(f"holds a standard deviation <= 0 (the normaliser divides by it); "
                         f"{fix}", file=path, field="obs_std", value=float(std.min()))
    shapes = layer_shapes(obs_dim, act_dim, hidden)
    if (meta["obs_dim"], meta["act_dim"]) != (obs_dim, act_dim) or \
            theta.size != sum(a * b for a, b in shapes) or mean.shape != (obs_dim,):
        raise InputError(f"was made for {meta['obs_dim']} observations and {meta['act_dim']} "
                         f"actions, not {obs_dim} and {act_dim}", file=path, field="obs_dim",
                         value=meta["obs_dim"])
    if environment is not None:
        trained_in = meta.get("environment")
        if trained_in is None:
            raise InputError("records no environment (a policy file of version 1): train it "
                             "again", file=path, field="environment")
        if trained_in != dataclasses.asdict(environment):
            raise InputError(f"was trained in another environment than this one "
                             f"({dataclasses.asdict(environment)}): evaluate it in its own (the "
                             f"workflow runs a method in its methods.<name>.environment, "
                             f"safeshed evaluate in the configuration's environment section)",
                             file=path, field="environment", value=trained_in)
    return theta, mean, std, meta


def method_tasks(config: Config, method: str, tasks: list[Task],
                 feasibility_csv: Path | None) -> list[Task]:
    """The training tasks ``method`` trains on: ``tasks`` (the run's training fault set), or
    with ``tasks: feasible`` those the feasibility table ``feasibility_csv`` marks feasible."""
    if config.method(method).tasks == "all":
        return list(tasks)
    if feasibility_csv is None:
        raise InputError("trains on the feasible training tasks: it needs the feasibility "
                         "table (snakemake's rule feasibility)", file=config.source,
                         field=f"methods.{method}.tasks", value="feasible")
    from safeshed.rl.faults import feasible_tasks

    return feasible_tasks(list(tasks), feasibility_csv)


def exit_with_parent() -> None:
    """Initializer of a loky worker: exit as soon as the process that started it is gone.
    Otherwise the workers of a killed training idle for loky's timeout (300 s) first."""
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.2)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


@contextlib.contextmanager
def parallel_backend(settings: ParallelSettings | None) -> Iterator[None]:
    """The joblib backend of the ``parallel`` section (None: loky) for the rollouts: 'loky'
    (processes on this machine), 'threading', 'dask' (a distributed scheduler at
    dask_scheduler, or a local cluster when it is empty) or 'ray' (an existing Ray cluster,
    ray.init() defaults)."""
    backend = "loky" if settings is None else settings.backend
    if backend == "loky":
        with joblib.parallel_config(backend="loky", initializer=exit_with_parent):
            yield
    elif backend == "threading":
        with joblib.parallel_config(backend="threading"):
            yield
    elif backend == "dask":
        from distributed import Client

        address = settings.dask_scheduler or None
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
    else:  # the schema allows no other
        raise ValueError(f"unknown parallel backend {backend!r}")


def train_policy(config: Config, method: str, seed: int, tasks: list[Task], policy_path: Path,
                 log_path: Path, params_path: Path, checkpoint: Path, n_jobs: int,
                 progress: bool = False, case_file: Path | None = None,
                 document: dict | None = None) -> State:
    """Train ``method`` with ``seed`` on ``tasks``; write the policy, the log (one column per
    task) and the parameters, with the training key (safeshed.rl.trainkey) and its document.
    ``case_file``: the case artifact the workflow built for this configuration (without it,
    the artifact of the configuration's case); ``document``: the key document when the
    caller made it already (``trainkey.method_document``). The method trains in its own
    environment (``Config.for_method``); ``tasks`` are already its tasks (``method_tasks``)."""
    args = config.ars_args(method, seed)
    if document is None:
        document = method_document(config, method, seed, tasks, case_sha256(config, case_file))
    problem_doc = {k: v for k, v in document.items() if k != "ars"}
    assert document == key_document(args, problem_doc), "a key document of another training"
    config = config.for_method(method)
    problem = LoadSheddingProblem.from_config(config, tasks)
    problem_id = digest(problem_doc)
    key = digest(document)  # the training key, recorded in the outputs
    logger = logging.getLogger("safeshed.train")

    def log_line(row: dict) -> None:
        logger.info("iteration %d: return %.1f (top %.1f), lambda %.3g, violations %.2f, "
                    "%.1f rollouts/s, per task %s", row["iteration"], row["return_mean"],
                    row["return_top"], row["lambda"], row["violation_fraction"],
                    row["rollouts_per_s"], [round(r, 1) for r in row["per_task_reward"]])

    with parallel_backend(config.parallel):
        state = train(args, problem, n_jobs=n_jobs, checkpoint=checkpoint,
                      problem_key=problem_id, progress=progress,
                      on_iteration=log_line)
    # what is written below describes this run: a checkpoint of another is never resumed
    assert state.iteration == args.iterations == len(state.log)
    assert all(len(row["per_task_reward"]) == len(tasks) for row in state.log)
    git = git_state()  # of the checkout the job runs in: the commit that wrote the outputs
    save_policy(policy_path, args, state, problem, key, git)
    table = pd.DataFrame([{k: v for k, v in row.items() if k != "per_task_reward"}
                          for row in state.log])
    for k, task in enumerate(tasks):
        table[f"reward_bus{task.bus}_{task.duration_s}s"] = [r["per_task_reward"][k]
                                                             for r in state.log]
    with atomic_path(log_path) as tmp:
        table.to_csv(tmp, index=False, float_format="%.10g")
    write_text(params_path, json.dumps({"method": method, "seed": seed,
                                        "args": dataclasses.asdict(args),
                                        "tasks": [dataclasses.asdict(t) for t in tasks],
                                        "environment": dataclasses.asdict(config.environment),
                                        "training_key": key, "key_document": document,
                                        "git": git},
                                       indent=2) + "\n")
    return state
