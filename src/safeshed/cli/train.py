"""``safeshed train``: the workflow's training (safeshed.rl.training.train_policy) of one
method and seed on the configured training faults, with its checkpoint and a progress bar."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from safeshed.cli.arguments import (
    check_folder,
    command_case,
    command_config,
    compiling_notice,
    integer,
    path_arg,
)
from safeshed.errors import InputError


def add(commands, config_help: str) -> None:
    tr = commands.add_parser(
        "train", help="train one method and seed outside Snakemake",
        description="Train a method of the configuration (key of 'methods') with one seed on "
                    "the configured training faults; writes policy.npz, training_log.csv, "
                    "params.json and checkpoint.npz (a rerun resumes from it) into --out.")
    tr.add_argument("--config", type=path_arg, action="append", default=None, help=config_help)
    tr.add_argument("--method", required=True, help="a key of the configuration's methods")
    tr.add_argument("--seed", required=True, help="integer >= 0")
    tr.add_argument("--jobs", default="1", help="parallel rollout workers (default 1)")
    tr.add_argument("--out", required=True, help="output folder")
    tr.add_argument("--replace", action="store_true",
                    help="replace the training of another method, seed or configuration that "
                         "--out holds (without it, that is an error)")
    tr.add_argument("--feasibility", help="feasibility table (the workflow's "
                                          "results/feasibility/feasibility.csv), for a method "
                                          "with tasks: feasible")
    tr.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from safeshed.case.network import check_fault_buses
    from safeshed.rl.ars import checkpoint_key
    from safeshed.rl.env import env_from_config
    from safeshed.rl.training import method_tasks, problem_key, train_policy

    seed = integer(args.seed, "--seed", 0)
    n_jobs = integer(args.jobs, "--jobs", 1)
    check_folder(args.out, "--out")
    out = Path(args.out)
    config = command_config(args, configured_faults=True)
    with config.located():
        config.ars_args(args.method, seed)  # a method of the configuration
    # the training tasks as the workflow's faults rule makes them, checked on the case
    check_fault_buses(config)
    case = command_case(config)
    with config.located():
        tasks = method_tasks(config, args.method, config.training_tasks,
                             Path(args.feasibility) if args.feasibility else None)
        # the episode settings of the method's environment, before training
        env_from_config(config.for_method(args.method), case, tasks)
    key = checkpoint_key(config.ars_args(args.method, seed),
                         problem_key(config.for_method(args.method), tasks, None))
    check_run_folder(out, key, args.replace)
    compiling_notice()
    state = train_policy(config, args.method, seed, tasks, out / "policy.npz",
                         out / "training_log.csv", out / "params.json", out / "checkpoint.npz",
                         n_jobs=n_jobs, progress=True)
    last = state.log[-1] if state.log else {}
    print(f"{args.method} seed {seed}: {state.iteration} iterations, last return "
          f"{last.get('return_mean', math.nan):.1f}; wrote {out / 'policy.npz'}, "
          f"{out / 'training_log.csv'}, {out / 'params.json'}")


RUN_FILES = ("policy.npz", "training_log.csv", "params.json", "checkpoint.npz")


def check_run_folder(out: Path, key: str, replace: bool) -> None:
    """``out`` holds no files of another training (another method, seed or configuration:
    another key of train_policy's) unless ``replace``, when they are removed; the same
    training's checkpoint is resumed."""
    params, checkpoint = out / "params.json", out / "checkpoint.npz"
    found = [out / name for name in RUN_FILES if (out / name).exists()]
    if not found:
        return
    other = None
    if params.exists():
        try:
            recorded = json.loads(params.read_text(encoding="utf-8"))
            if recorded.get("training_key") != key:
                other = f"method {recorded.get('method')!r}, seed {recorded.get('seed')!r}"
        except (OSError, ValueError, AttributeError):
            other = "an unreadable params.json"
    if other is None and checkpoint.exists():
        from safeshed.rl.ars import load_checkpoint

        try:
            found_key, _ = load_checkpoint(checkpoint)
        except InputError:
            found_key = None
        if found_key != key:
            other = "the checkpoint of another training"
    if other is None and not params.exists() and not checkpoint.exists():
        other = f"files of another training ({', '.join(p.name for p in found)})"
    if other is None:
        return
    if not replace:
        raise InputError(f"holds another training ({other}, or another configuration); give "
                         f"another folder, or --replace to overwrite it", field="--out",
                         value=str(out))
    for path in found:
        path.unlink()
