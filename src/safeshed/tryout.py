"""Commands ``safeshed evaluate`` and ``safeshed train``: what a user does after reading the paper.

``evaluate`` runs a trained policy or a baseline on any fault, through the workflow's own
evaluation (safeshed.eval.evaluate.run_controller, metrics_table), prints the envelope verdict,
f_min and the load shed, and draws the response figure of the paper (safeshed.figures.response).
``train`` calls the workflow's training (safeshed.rl.training.train_policy) on the configured
training tasks, with its checkpoint and a progress bar.

Every argument is checked before anything runs or is written, the configuration as every
command of safeshed.cli checks it (safeshed.cli.command_config): a bad one is an InputError,
which the command line reports on one line with exit status 2.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from safeshed.errors import InputError

PLOT_FORMATS = ("png", "pdf")


def add_commands(commands: argparse._SubParsersAction) -> None:
    """Register ``evaluate`` and ``train`` on the subcommands of the ``safeshed`` parser."""
    config_help = "configuration YAML (default config/config.yaml; repeat to override)"
    ev = commands.add_parser(
        "evaluate", help="run a trained policy or a baseline on one fault",
        description="Run a trained policy (--policy) or a baseline (--controller) on a fault; "
                    "print the envelope verdict per bus and window, f_min and the MW shed.")
    ev.add_argument("--config", type=Path, action="append", default=None, help=config_help)
    # plain strings: every check is ours, so that each bad value is one line and exit 2
    ev.add_argument("--policy", help="policy file (policy.npz of a training)")
    ev.add_argument("--controller", help="a baseline instead of a policy: no_control, uvls "
                                         "or max_shed")
    ev.add_argument("--fault-bus", required=True, help="faulted bus")
    ev.add_argument("--duration", required=True,
                    help="fault duration, s (0: no fault), a whole number of steps")
    ev.add_argument("--plot", help="the response figure to write (.png or .pdf)")
    ev.add_argument("--out", help="trajectory CSV to write")
    ev.set_defaults(run=evaluate_command)

    tr = commands.add_parser(
        "train", help="train one method and seed outside Snakemake",
        description="Train a method of the configuration (key of 'methods') with one seed on "
                    "the configured training faults; writes policy.npz, training_log.csv, "
                    "params.json and checkpoint.npz (a rerun resumes from it) into --out. "
                    "A published training of the same key (safeshed publish) is copied "
                    "instead, unless --retrain or training.reuse_published is false.")
    tr.add_argument("--config", type=Path, action="append", default=None, help=config_help)
    tr.add_argument("--method", required=True, help="a key of the configuration's methods")
    tr.add_argument("--seed", required=True, help="integer >= 0")
    tr.add_argument("--jobs", default="1", help="parallel rollout workers (default 1)")
    tr.add_argument("--out", required=True, help="output folder")
    tr.add_argument("--feasibility", help="feasibility table (the workflow's "
                                          "results/feasibility/feasibility.csv), for a method "
                                          "with tasks: feasible")
    tr.add_argument("--retrain", action="store_true",
                    help="train even if a published training of the same key exists")
    tr.set_defaults(run=train_command)


# -- argument checks ---------------------------------------------------------------------------
def _integer(text: str, option: str, low: int) -> int:
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or value < low:
        raise InputError(f"must be an integer >= {low}", field=option, value=text)
    return value


# -- evaluate ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class WindowVerdict:
    """One envelope window at one bus: the lowest |V| from the window's start to the end of
    the run, and whether it is at or above the window's level (None: no sample there)."""

    min_v_pu: float
    met: bool | None


def window_verdicts(t_s: np.ndarray, v_pu: np.ndarray, clearing_s: float, envelope,
                    failed: bool) -> list[WindowVerdict]:
    """Each window judged on the lowest |V| from its start to the end of the run
    (Envelope.lowest_from_window, as the evaluation's metrics). A failed simulation
    (safeshed.eval.metrics.FAILED) meets no window."""
    lowest = envelope.lowest_from_window(t_s - clearing_s, v_pu)
    return [WindowVerdict(math.nan, None) if math.isnan(low)
            else WindowVerdict(float(low), bool(low >= level) and not failed)
            for low, level in zip(lowest, envelope.min_v_pu, strict=True)]


def _check_evaluate_args(args: argparse.Namespace) -> None:
    """Checks that need no case: exactly one controller, and the output paths."""
    from safeshed.eval.evaluate import BASELINES

    if (args.policy is None) == (args.controller is None):
        raise InputError("give exactly one of --policy PATH or --controller "
                         f"({', '.join(BASELINES)})", field="--policy/--controller",
                         value=[args.policy, args.controller])
    if args.controller is not None and args.controller not in BASELINES:
        raise InputError(f"unknown controller; allowed: {', '.join(BASELINES)}",
                         field="--controller", value=args.controller)
    if args.policy is not None and not Path(args.policy).is_file():
        raise InputError("policy file not found", field="--policy", value=args.policy)
    from safeshed.cli import check_outputs

    args.plot = None if args.plot is None else Path(args.plot)
    args.out = None if args.out is None else Path(args.out)
    check_outputs(args, {"plot": PLOT_FORMATS, "out": ("csv",)}, plot=args.plot, out=args.out)


def _fault_task(args: argparse.Namespace, case, settings):
    """The Task of --fault-bus and --duration, checked against the case and the settings."""
    from safeshed.rl.env import Task

    buses = sorted(int(b) for b in case.network.bus)
    try:
        bus = int(args.fault_bus)
    except ValueError:
        bus = None
    if bus not in buses:
        raise InputError(f"is not a bus of the case; buses: {buses}", field="--fault-bus",
                         value=args.fault_bus)
    latest_s = settings.horizon_s - settings.fault_start_s
    allowed = (f"must be a number of seconds >= 0 and < {latest_s:g} (the horizon after the "
               f"fault start), a whole number of {settings.step_s:g}-s steps")
    try:
        duration_s = float(args.duration)
    except ValueError:
        duration_s = math.nan
    if not (math.isfinite(duration_s) and 0.0 <= duration_s < latest_s):
        raise InputError(allowed, field="--duration", value=args.duration)
    try:
        settings.steps(duration_s, "--duration")
    except InputError:
        raise InputError(allowed, field="--duration", value=args.duration) from None
    return Task(bus, duration_s)


def trajectory_frame(trajectory, ctrl_p_mw: np.ndarray) -> pd.DataFrame:
    """The simulator's trajectory table (safeshed.studies.report) with the shedding: the remaining
    fraction and the MW shed of each controlled bus."""
    from safeshed.studies.report import trajectory_table

    table = trajectory_table(trajectory)
    for k, bus in enumerate(trajectory.controlled_bus):
        remaining = trajectory.remaining_fraction[:, k]
        table[f"remaining_fraction_{int(bus)}"] = remaining
        table[f"shed_{int(bus)}_mw"] = (1.0 - remaining) * ctrl_p_mw[k]
    return table


def format_report(label: str, row: dict, observed: list[int], envelope,
                  verdicts: dict[int, list[WindowVerdict]], controlled: list[int]) -> str:
    lines = [(f"{label}: fault at bus {row['bus']} for {row['duration_s']:g} s; "
              f"simulation status {row['status']}")]
    lines.append("envelope: lowest |V| (pu) from each window's start after clearing to the "
                 "end of the run, against its level")
    heads = [f"{lv:g}pu@{t:g}s" for t, lv in zip(envelope.after_clearing_s, envelope.min_v_pu,
                                                           strict=True)]
    lines.append("bus   " + "".join(f"{h:>16}" for h in heads) + "  verdict")

    def cell(w: WindowVerdict) -> str:
        return "n/a" if w.met is None else f"{w.min_v_pu:.3f} {'met' if w.met else 'FAIL'}"

    def word(met: bool) -> str:
        return "met" if met else "FAIL"

    for bus in observed:
        row_v = verdicts[bus]
        lines.append(f"{bus:<6}" + "".join(f"{cell(w):>16}" for w in row_v) + "  "
                     + word(all(w.met is not False for w in row_v)))
    per_window = [all(verdicts[b][k].met is not False for b in observed)
                  for k in range(len(heads))]
    lines.append(f"{'all':<6}" + "".join(f"{word(m):>16}" for m in per_window) + "  "
                 + word(all(per_window)))
    lines.append(f"f_min {row['f_min']:.6g} (safety function's minimum over {row['samples']} "
                 f"samples after clearing; {row['violating_samples']} below 0)")
    parts = ", ".join(f"bus {b} {row[f'shed_mw_bus{b}']:.1f}" for b in controlled)
    lines.append(f"shed {row['shed_mw']:.1f} MW ({parts})")
    return "\n".join(lines)


def evaluate_command(args: argparse.Namespace) -> None:
    from safeshed.cli import command_case, command_config
    from safeshed.eval.evaluate import metrics_table, run_controller
    from safeshed.eval.metrics import FAILED
    from safeshed.figures.response import Response, response_figure
    from safeshed.figures.style import save_figure_file
    from safeshed.names import controller_name
    from safeshed.rl.env import env_from_config

    _check_evaluate_args(args)
    config = command_config(args)
    settings = config.simulation
    case = command_case(config)
    task = _fault_task(args, case, settings)
    with config.located():
        env = env_from_config(config, case, [task])
    # a policy file of other dimensions is an InputError of run_controller, before any output
    name, label = (("policy", f"policy {args.policy}") if args.policy is not None
                   else (args.controller, controller_name(args.controller)))
    run, = run_controller(config, env, name, Path(args.policy) if args.policy else None,
                          [task])
    row = metrics_table(env, [run]).iloc[0].to_dict()

    tr = run.trajectory
    observed = list(config.case.observed_buses)
    clearing_s = settings.fault_start_s + task.duration_s
    verdicts = {b: window_verdicts(tr.t_s, tr.v_of(b), clearing_s, env.envelope,
                                   tr.status in FAILED) for b in observed}
    controlled = [int(b) for b in tr.controlled_bus]
    print(format_report(label, row, observed, env.envelope, verdicts, controlled))

    ctrl_p_mw = env.sim.model.ctrl_p_mw
    if args.out is not None:
        from safeshed.atomic import atomic_path

        with atomic_path(args.out) as tmp:
            trajectory_frame(tr, ctrl_p_mw).to_csv(tmp, index=False, float_format="%.8g")
        print(f"wrote {args.out}")
    if args.plot is not None:
        response = Response(name, task.bus, task.duration_s, settings.fault_start_s, tr.t_s,
                            tr.v_pu, tr.bus, tr.remaining_fraction, tr.controlled_bus, ctrl_p_mw)
        title = f"{label}: fault at bus {task.bus}, {task.duration_s:g} s"
        save_figure_file(response_figure(response, observed, env.envelope, title,
                                  end_s=min(6.0, float(tr.t_s[-1]))), args.plot)
        print(f"wrote {args.plot}")


# -- train -------------------------------------------------------------------------------------
def train_command(args: argparse.Namespace) -> None:
    from safeshed.cli import command_case, command_config
    from safeshed.rl.env import env_from_config
    from safeshed.rl.faults import check_tasks
    from safeshed.rl.publish import log_to_stderr, reuse_setting, train_or_reuse
    from safeshed.rl.training import method_tasks

    seed = _integer(args.seed, "--seed", 0)
    n_jobs = _integer(args.jobs, "--jobs", 1)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError("is a file, not a folder", field="--out", value=args.out)
    config = command_config(args)
    with config.located():
        config.ars_args(args.method, seed)  # a method of the configuration
    # the training tasks as the workflow's faults rule makes them, checked on the case
    case = command_case(config)
    with config.located():
        check_tasks(list(config.training_tasks), case, config.source)
        tasks = method_tasks(config, args.method, config.training_tasks,
                             Path(args.feasibility) if args.feasibility else None)
        # the episode settings of the method's environment, before training
        env_from_config(config.for_method(args.method), case, tasks)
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
