"""``safeshed publish``: a finished training kept under ``<paper_data_dir>/trainings/``
(safeshed.rl.publish; docs/publishing.md)."""

from __future__ import annotations

import argparse
from pathlib import Path

from safeshed.cli.arguments import command_config, path_arg


def add(commands, config_help: str) -> None:
    pub = commands.add_parser(
        "publish", help="keep a finished training under paper/data/trainings/",
        description="Publish the training in --run (policy, log, parameters and its key) "
                    "under <paper_data_dir>/trainings/<case>/<method>/seed<seed>/, if its key "
                    "is the one the present code and configuration give; all files or none.")
    pub.add_argument("--config", type=path_arg, action="append", default=None, help=config_help)
    pub.add_argument("--run", dest="run_dir", required=True, help="the training's folder, e.g. "
                                                  "results/train/sars/seed0")
    pub.add_argument("--feasibility", help="feasibility table, for a method with tasks: "
                                           "feasible (default: the run's own tasks)")
    pub.set_defaults(run=run)


def config_names(args: argparse.Namespace) -> list[str]:
    """The --config files as the record keeps them: relative to the project when inside."""
    from safeshed.config import find_project

    project = find_project()
    names = []
    for path in args.config:
        resolved = Path(path).resolve()
        inside = project is not None and project.resolve() in resolved.parents
        names.append(resolved.relative_to(project.resolve()).as_posix() if inside
                     else str(resolved))
    return names


def run(args: argparse.Namespace) -> None:
    from safeshed.rl.publish import publish, read_record

    config = command_config(args)
    feasibility = Path(args.feasibility) if args.feasibility else None
    target = publish(Path(args.run_dir), config, config_names(args), feasibility)
    record = read_record(target)
    print(f"published {args.run_dir} as {target} (key {record['short_key']}); commit it: "
          f"git add {target}")
