"""Fault sets: training tasks, evaluation faults and the generalisation grid, as CSV files."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import TYPE_CHECKING

from safeshed.atomic import write_text
from safeshed.case.artifact import Case
from safeshed.errors import InputError
from safeshed.settings.environment import Task

if TYPE_CHECKING:
    from safeshed.config import Config


def grid_tasks(config: Config, case: Case) -> list[Task]:
    """Every bus without a generator x every configured grid duration."""
    net = case.network
    generator_buses = {int(net.bus[b]) for b in net.gen_bus}
    return [Task(int(b), d) for b in net.bus if int(b) not in generator_buses
            for d in config.grid_durations_s]


def check_tasks(tasks: list[Task], case: Case, source: str) -> None:
    known = {int(b) for b in case.network.bus}
    for task in tasks:
        if task.bus not in known:
            raise InputError("is not a bus of the case", file=source, field="faults.bus",
                             value=task.bus)
        if task.duration_s < 0:
            raise InputError("must be >= 0", file=source, field="faults.duration_s",
                             value=task.duration_s)


def write_tasks(tasks: list[Task], path: Path) -> None:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["bus", "duration_s"])
    for task in tasks:
        writer.writerow([task.bus, repr(task.duration_s)])
    write_text(path, out.getvalue())


def read_tasks(path: Path) -> list[Task]:
    from safeshed.case.tables import Column, read_csv

    rows = read_csv(Path(path), (Column("bus", int), Column("duration_s")))
    return [Task(r["bus"], r["duration_s"]) for r in rows]


def write_fault_sets(config: Config, case: Case, training: Path, evaluation: Path, grid: Path
                     ) -> dict[str, list[Task]]:
    sets = {"training": list(config.training_tasks),
            "evaluation": list(config.evaluation_tasks),
            "grid": grid_tasks(config, case)}
    for tasks in sets.values():
        check_tasks(tasks, case, config.source)
    for name, path in (("training", training), ("evaluation", evaluation), ("grid", grid)):
        write_tasks(sets[name], path)
    return sets


def feasible_tasks(tasks: list[Task], table_csv: Path) -> list[Task]:
    """The ``tasks`` (in their order) whose row of the feasibility table
    (safeshed.eval.feasibility: columns ``bus``, ``duration_s``, ``feasible`` yes/no) says
    some schedule meets the envelope. The table must hold every task, and one must be
    feasible: a training needs a task."""
    import pandas as pd

    table_csv = Path(table_csv)
    if not table_csv.is_file():
        raise InputError("feasibility table not found: build it with snakemake's rule "
                         "feasibility", file=table_csv)
    try:
        table = pd.read_csv(table_csv)
    except (OSError, ValueError) as exc:
        raise InputError(f"not a readable feasibility table ({exc}); rebuild it with "
                         "snakemake's rule feasibility", file=table_csv) from None
    missing = [c for c in ("bus", "duration_s", "feasible") if c not in table.columns]
    if missing:
        raise InputError(f"lacks the columns {missing} of a feasibility table", file=table_csv)
    bad = sorted(set(table["feasible"].astype(str)) - {"yes", "no"})
    if bad:
        raise InputError("must be yes or no", file=table_csv, field="feasible", value=bad[0])
    feasible = []
    for task in tasks:
        rows = table[(table["bus"] == task.bus)
                     & ((table["duration_s"] - task.duration_s).abs() < 1e-9)]
        if rows.empty:
            raise InputError(f"has no row of the training task bus {task.bus}, "
                             f"{task.duration_s} s: it was searched on other faults; rebuild "
                             "it with snakemake's rule feasibility on this configuration",
                             file=table_csv, field="bus", value=task.bus)
        if (rows["feasible"] == "yes").any():
            feasible.append(task)
    if not feasible:
        raise InputError(f"finds none of the {len(tasks)} training tasks feasible: a method "
                         "with tasks: feasible has nothing to train on; use tasks: all",
                         file=table_csv, field="feasible")
    return feasible
