"""What any policy could do: a search of the action space itself, fault by fault (issue 17,
part 3). It separates "ARS did not learn it" from "nothing the actions allow does it".

The action space is the environment's: from the fault's start on (the environment applies no
action before it), at every control step (``environment.control_step_s``), each controlled bus
sheds at most ``environment.max_shed_per_step`` of its initial load. A ``Schedule`` here gives,
for each controlled bus, the fractions it sheds at consecutive control steps from one first
step common to all buses.

Each schedule is run and judged the evaluation's way, by the evaluation's code: replayed by
``Simulator.simulate`` from reset over the whole horizon (safeshed.eval.episodes.replay, as the
baselines are) and scored by safeshed.eval.metrics.run_metrics: ``envelope_met`` (every 5-ms
step of every observed bus after clearing, window by window) and ``f_min`` (the least safety
function f of the paper on the environment's samples). A failed simulation (diverged, network
solution failed) meets no envelope, and counts here with f = -inf.

The search, for each fault:

1. Grid. Shedding early is what helps recovery, so each bus sheds whole steps (the full
   ``max_shed_per_step``) at n_b consecutive control steps, n_b = 0 .. ``grid_steps`` (5 at
   20 %: all the bus's load), every combination over the buses, starting at each of the first
   ``start_steps`` control steps from the fault's start. With n_b = 5 everywhere and the first
   start, the schedule is the ``max_shed`` baseline's.
2. Refinement of the least MW. From each of the ``refine_candidates`` feasible grid schedules
   of least MW, bus by bus (largest load first), the fraction of the bus's last step is bisected
   between 0 and its value, ``bisections`` halvings, keeping the least fraction found feasible.

Reported: ``feasible``, whether any schedule searched meets the envelope; ``least_shed_mw``,
the least MW of a feasible schedule searched, and that schedule; ``best_min_f``, the largest
f_min of any schedule searched, and, when none is feasible, that schedule.

Budget per fault: ``start_steps`` x (``grid_steps`` + 1)^buses grid episodes, less the empty
schedule's repeats at later starts, plus at most ``refine_candidates`` x buses x
``bisections``; at the defaults (3 starts, 5 steps, 3 buses, 3 candidates, 7 halvings)
646 + 63 = 709 episodes of about 11 ms of CPU each (the default configuration's 10
faults: about 6500 episodes, 70 s of CPU).

Limits. This is a search, not a proof. "None found" means no schedule of the searched family
meets the envelope: whole steps from a common start among the first ``start_steps``, and the
refinement's partial last steps. Schedules with gaps, a start per bus, partial steps
elsewhere or later starts are not tried, though the action space holds them. So
``least_shed_mw`` is an upper bound of the least MW any policy needs, and ``best_min_f`` a
lower bound of the largest least f any policy reaches. The bisection assumes that shedding
more at one bus does not break a feasible schedule; where that fails, it may miss a smaller
amount but never reports an infeasible one (each reported schedule was run and judged).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from safeshed.atomic import atomic_path
from safeshed.case.artifact import load_case
from safeshed.errors import InputError
from safeshed.eval.episodes import Run, replay
from safeshed.eval.evaluate import metrics_row
from safeshed.eval.metrics import FAILED
from safeshed.names import yes_no
from safeshed.rl.env import LoadSheddingEnv, env_from_config
from safeshed.rl.episode import actions_applied
from safeshed.settings.environment import Task
from safeshed.settings.feasibility import FeasibilitySettings

if TYPE_CHECKING:
    from safeshed.config import Config


@dataclass(frozen=True)
class Schedule:
    """Fractions of each controlled bus's initial load shed at consecutive control steps from
    control step ``first_control``: one tuple per bus, as long as that bus sheds."""

    first_control: int
    fractions: tuple[tuple[float, ...], ...]

    def shed_schedule(self, steps_per_control: int) -> dict[int, np.ndarray]:
        """As ``Simulator.simulate`` takes it: integration step -> fractions of every bus."""
        n_steps = max((len(f) for f in self.fractions), default=0)
        return {(self.first_control + i) * steps_per_control:
                np.array([f[i] if i < len(f) else 0.0 for f in self.fractions])
                for i in range(n_steps)}

    def with_last(self, bus: int, fraction: float) -> Schedule:
        """This schedule with the last step of controlled bus index ``bus`` set to ``fraction``."""
        fractions = list(self.fractions)
        fractions[bus] = (*fractions[bus][:-1], fraction)
        return replace(self, fractions=tuple(fractions))


@dataclass(frozen=True)
class Outcome:
    """A schedule run and judged by the evaluation's metrics."""

    schedule: Schedule
    envelope_met: bool
    f_min: float  # -inf for a failed simulation
    shed_mw: float
    shed_mw_by_bus: tuple[float, ...]
    status: str
    lost_synchronism_s: float  # NaN: never


@dataclass(frozen=True)
class Feasibility:
    """The search's answer for one fault."""

    task: Task
    least: Outcome | None  # the feasible schedule of least MW found; None: none found
    best_f: Outcome  # the schedule of largest f_min found
    episodes: int

    @property
    def feasible(self) -> bool:
        return self.least is not None


def first_applied_control(env: LoadSheddingEnv, task: Task) -> int:
    """The first control step of ``task`` whose actions the environment applies (from the
    fault's start on), by the environment's own rule."""
    env.reset(options={"task": task})
    return next(k for k in range(env.episode.n_controls)
                if actions_applied(env.episode, k))


def try_schedule(env: LoadSheddingEnv, task: Task, schedule: Schedule) -> Outcome:
    """Run ``schedule`` on ``task`` as the evaluation replays a baseline, and judge it."""
    shed = schedule.shed_schedule(env.episode.steps_per_control)
    row = metrics_row(env, Run(task, replay(env, task, shed), shed, math.nan))
    failed = row["status"] in FAILED
    buses = env.sim.layout.controlled_bus
    return Outcome(schedule, bool(row["envelope_met"]),
                   -math.inf if failed or math.isnan(row["f_min"]) else float(row["f_min"]),
                   float(row["shed_mw"]),
                   tuple(float(row[f"shed_mw_bus{int(b)}"]) for b in buses), row["status"],
                   float(row["lost_synchronism_s"]))


def grid_schedules(first: int, n_buses: int, max_shed_per_step: float,
                   settings: FeasibilitySettings) -> list[Schedule]:
    """Whole steps at consecutive control steps, every count per bus, every start."""
    out = []
    for start in range(first, first + settings.start_steps):
        for counts in itertools.product(range(settings.grid_steps + 1), repeat=n_buses):
            if start > first and not any(counts):
                continue  # the empty schedule once
            out.append(Schedule(start, tuple((max_shed_per_step,) * n for n in counts)))
    return out


def refine(env: LoadSheddingEnv, task: Task, feasible: Outcome, bisections: int
           ) -> list[Outcome]:
    """Every schedule tried while bisecting, bus by bus (largest load first), the fraction of
    the bus's last step down from a feasible schedule's, keeping the least found feasible."""
    tried = []
    best = feasible
    ctrl_p_mw = env.sim.model.ctrl_p_mw
    for k in np.argsort(-ctrl_p_mw, kind="stable"):
        steps = best.schedule.fractions[k]
        if not steps:
            continue
        low, high = 0.0, min(steps[-1], 1.0 - sum(steps[:-1]))  # what the step can shed
        for _ in range(bisections):
            middle = 0.5 * (low + high)
            trial = try_schedule(env, task, best.schedule.with_last(int(k), middle))
            tried.append(trial)
            if trial.envelope_met:
                high, best = middle, trial
            else:
                low = middle
    return tried


def check_search(env: LoadSheddingEnv, first: int, settings: FeasibilitySettings) -> None:
    """The searched schedules must end within the horizon."""
    last = first + settings.start_steps - 1 + settings.grid_steps
    n_controls = env.episode.n_controls
    if last > n_controls:
        raise InputError(f"with feasibility.grid_steps = {settings.grid_steps}, the latest "
                         f"schedule ends at control step {last}, after the horizon's "
                         f"{n_controls}: lower start_steps or grid_steps, or lengthen "
                         f"simulation.horizon_s", field="feasibility.start_steps",
                         value=settings.start_steps)


def search(env: LoadSheddingEnv, task: Task, settings: FeasibilitySettings) -> Feasibility:
    """The grid, then the refinement of its least-MW feasible schedules, on one fault."""
    first = first_applied_control(env, task)
    check_search(env, first, settings)
    n_buses = len(env.sim.model.ctrl_p_mw)
    outcomes = [try_schedule(env, task, s) for s in grid_schedules(
        first, n_buses, env.params.max_shed_per_step, settings)]
    feasible = sorted((o for o in outcomes if o.envelope_met), key=lambda o: o.shed_mw)
    if feasible and feasible[0].shed_mw == 0.0:
        feasible = []  # shedding nothing meets the envelope: there is nothing to refine
    for candidate in feasible[:settings.refine_candidates]:
        outcomes += refine(env, task, candidate, settings.bisections)
    feasible = [o for o in outcomes if o.envelope_met]
    least = min(feasible, key=lambda o: o.shed_mw) if feasible else None
    return Feasibility(task, least, max(outcomes, key=lambda o: o.f_min), len(outcomes))


def feasibility_row(env: LoadSheddingEnv, result: Feasibility) -> dict:
    """One row of the table: the answer, and the schedule it rests on (the least-MW feasible
    one, else the one of largest f_min) as fractions of each bus's initial load per control
    step from ``first_shed_s``."""
    shown = result.least if result.feasible else result.best_f
    schedule = shown.schedule
    row = {"bus": result.task.bus, "duration_s": result.task.duration_s,
           "feasible": yes_no(result.feasible),
           "least_shed_mw": shown.shed_mw if result.feasible else math.nan,
           "best_min_f": result.best_f.f_min,
           "schedule_shown": "least MW" if result.feasible else "largest f_min",
           "schedule_shed_mw": shown.shed_mw,
           "first_shed_s": schedule.first_control * env.params.control_step_s
           if any(schedule.fractions) else math.nan}
    buses = env.sim.layout.controlled_bus
    for bus, mw, fractions in zip(buses, shown.shed_mw_by_bus, schedule.fractions, strict=True):
        row[f"shed_mw_bus{int(bus)}"] = mw
        row[f"schedule_bus{int(bus)}"] = " ".join(f"{f:.6g}" for f in fractions)
    row["status"] = shown.status
    row["lost_synchronism_s"] = shown.lost_synchronism_s
    row["episodes"] = result.episodes
    return row


def _chunk(config: Config, case_path: Path, tasks: list[Task]) -> list[dict]:
    env = env_from_config(config, load_case(case_path), tasks)
    with config.located():
        return [feasibility_row(env, search(env, task, config.feasibility)) for task in tasks]


def feasibility_table(config: Config, case_path: Path, fault_sets: dict[str, list[Task]],
                      n_jobs: int = 1) -> pd.DataFrame:
    """One row per fault of the sets (each fault once, in order, with the sets it is in). The
    faults are cut into one contiguous chunk per worker: the table does not depend on the
    number of workers."""
    sets_of: dict[Task, list[str]] = {}
    for name, tasks in fault_sets.items():
        for task in tasks:
            sets_of.setdefault(task, []).append(name)
    unique = list(sets_of)
    chunks = [c for c in np.array_split(np.arange(len(unique)), max(1, n_jobs)) if len(c)]
    parts = Parallel(n_jobs=n_jobs)(
        delayed(_chunk)(config, case_path, [unique[i] for i in chunk])
        for chunk in chunks)
    rows = [row for part in parts for row in part]
    table = pd.DataFrame(rows)
    table.insert(2, "fault_set", [", ".join(dict.fromkeys(sets_of[t])) for t in unique])
    return table


def feasibility_to_file(config: Config, case_path: Path, fault_sets: dict[str, list[Task]],
                        out_csv: Path, n_jobs: int = 1) -> pd.DataFrame:
    table = feasibility_table(config, case_path, fault_sets, n_jobs)
    with atomic_path(out_csv) as tmp:
        table.to_csv(tmp, index=False, float_format="%.10g")
    return table
