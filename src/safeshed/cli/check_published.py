"""``safeshed check-published``: every published training under its present key, and the
figure seed of the safe method retrained from scratch (CI; docs/publishing.md)."""

from __future__ import annotations

import argparse

from safeshed.cli.arguments import command_config, integer, path_arg
from safeshed.errors import InputError


def add(commands, config_help: str) -> None:
    check = commands.add_parser(
        "check-published", help="verify every published training's key (CI)",
        description="Every published training's files and key against the present code; "
                    "with --retrain, also the figure seed of the safe method trained again "
                    "from scratch: its policy bit for bit, its log in every column but "
                    "the timings.")
    check.add_argument("--config", type=path_arg, action="append", default=None,
                       help="the configuration of --retrain (default config/config.yaml)")
    check.add_argument("--retrain", action="store_true",
                       help="retrain evaluation.safe_method at evaluation.figure_seed")
    check.add_argument("--jobs", default="1", help="parallel rollout workers (default 1)")
    check.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from safeshed.rl.publish import (
        TIMING_COLUMNS,
        check_key,
        published_dir,
        published_folders,
        published_root,
        read_record,
        retrain_check,
        run_name,
    )

    n_jobs = integer(args.jobs, "--jobs", 1)
    config = command_config(args)
    root = published_root(config)
    folders = published_folders(root)
    stale = []
    for folder in folders:
        try:
            check_key(folder)
        except InputError as exc:
            stale.append(str(exc))
    for message in stale:
        print(f"stale: {message}")
    print(f"published trainings: {len(folders)} under {root}, {len(folders) - len(stale)} "
          f"under the present key")
    if stale:
        raise InputError(f"{len(stale)} published trainings are stale (above): retrain and "
                         f"republish each with the command it names", field="key")
    if not args.retrain:
        return
    method, seed = config.evaluation.safe_method, config.evaluation.figure_seed
    folder = published_dir(config, method, seed)
    if read_record(folder) is None:
        print(f"{run_name(method, seed)} is not published ({folder}): nothing to retrain")
        return
    problems = retrain_check(config, method, seed, n_jobs)
    if problems:
        raise InputError(f"retrained from scratch, {run_name(method, seed)} is not its "
                         f"published training: {'; '.join(problems)}", file=folder)
    print(f"{run_name(method, seed)} retrained from scratch: the published policy bit for "
          f"bit, and its log in every column but {', '.join(TIMING_COLUMNS)}")
