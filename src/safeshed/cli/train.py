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
                    "params.json and checkpoint.npz (a rerun resumes from it) into --out. "
                    "A published training of the same key (safeshed publish) is copied "
                    "instead, unless --retrain or training.reuse_published is false.")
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
    tr.add_argument("--retrain", action="store_true",
                    help="train even if a published training of the same key exists")
    tr.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    import pandas as pd

    from safeshed.case.network import check_fault_buses
    from safeshed.rl.ars import checkpoint_key
    from safeshed.rl.env import env_from_config
    from safeshed.rl.publish import log_to_stderr, reuse_setting, train_or_reuse
    from safeshed.rl.training import method_tasks
    from safeshed.rl.trainkey import case_sha256, digest, method_document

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
    document = method_document(config, args.method, seed, tasks, case_sha256(config))
    problem = digest({k: v for k, v in document.items() if k != "ars"})
    check_run_folder(out, digest(document),
                     checkpoint_key(config.ars_args(args.method, seed), problem), args.replace)
    compiling_notice()
    log_to_stderr()
    outputs = {name: out / name for name in ("policy.npz", "training_log.csv", "params.json")}
    reused = train_or_reuse(config, args.method, seed, tasks, outputs, out / "checkpoint.npz",
                            n_jobs, reuse=reuse_setting(config) and not args.retrain,
                            progress=True)
    log = pd.read_csv(outputs["training_log.csv"])
    print(f"{args.method} seed {seed}: {len(log)} iterations "
          f"{'copied from its published training' if reused else 'trained'}, last return "
          f"{log['return_mean'].iloc[-1] if len(log) else math.nan:.1f}; wrote "
          f"{', '.join(map(str, outputs.values()))}")


RUN_FILES = ("policy.npz", "training_log.csv", "params.json", "checkpoint.npz")


def check_run_folder(out: Path, key: str, checkpoint_key: str, replace: bool) -> None:
    """``out`` holds no files of another training (another method, seed or configuration:
    another training ``key`` in its params.json, another ``checkpoint_key`` in its
    checkpoint) unless ``replace``, when they are removed; the same training's checkpoint is
    resumed."""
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
        if found_key != checkpoint_key:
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
