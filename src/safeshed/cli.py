"""The ``safeshed`` command line.

Every input is checked before anything is computed or written: the configuration files and
the settings given as arguments (against the workflow's schema, so a typo such as
``simulaton:`` is an error), the range of every other argument, the buses (against the
case) and the output paths. A bad one is a one-line error and exit status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from safeshed.config import Config, Layer, default_config, read_config
from safeshed.errors import InputError


def command_config(args: argparse.Namespace,
                   settings: Sequence[tuple[str, str, object]] = (),
                   configured_faults: bool = False) -> Config:
    """The checked configuration of ``args.config`` with the command's settings on top:
    (flag, key path in the configuration, value), each checked as that key.
    ``configured_faults``: the command runs the configured faults (train), whose horizon
    rule is checked; a command of its own fault checks that (Config.check_fault)."""
    layers: list[Layer] = []
    for flag, key, value in settings:
        if value is None:
            continue
        mapping: dict = {}
        node = mapping
        *parents, last = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[last] = value
        layers.append((flag, mapping))
    return read_config(args.config, layers, configured_faults)


def parse_float(text: str) -> float:
    """A decimal number as written in a shell (``0.15``, ``1e-3``, ``nan``); NaN for anything
    else: float() would also take ``1_0`` and padding."""
    if re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(nan|inf|infinity)", text,
                    flags=re.IGNORECASE):
        return float(text)
    return math.nan


def _decimal(text: str) -> float:
    value = parse_float(text)
    if math.isnan(value) and text.strip().lower().lstrip("+-") != "nan":
        raise argparse.ArgumentTypeError(f"not a number: {text!r}")
    return value


def _int_arg(text: str) -> int:
    if not re.fullmatch(r"[+-]?[0-9]+", text):
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}")
    return int(text)


def _path_arg(text: str) -> Path | str:
    """A path; an empty one is kept as '' for the checks to refuse (Path('') is '.')."""
    return Path(text) if text else ""


class _Parser(argparse.ArgumentParser):
    """argparse's errors on one line, as every other error of the command line."""

    def error(self, message: str):
        self.exit(2, f"safeshed: error: {message} (see {self.prog} --help)\n")


def _number(flag: str, value: float, *, low: float = 0.0, low_open: bool = False,
            high: float = math.inf) -> float:
    """``value`` of argument ``flag``, finite and in its range."""
    if not math.isfinite(value) or value < low or (low_open and value == low) or value > high:
        bound = f"{'(' if low_open else '['}{low:g}, {high:g}]"
        raise InputError(f"must be a finite number in {bound}", field=flag, value=value)
    return value


def check_outputs(args: argparse.Namespace, suffixes: dict[str, tuple[str, ...]] | None = None,
                  **outputs: str | Path | None) -> None:
    """Each output path can be written (found by making a file beside it), is not a folder
    and is no other input or output; an output named in ``suffixes`` ends in one of its
    suffixes (without the dot)."""
    seen = {Path(p).resolve(): "--config" for p in args.config}
    for name, given in outputs.items():
        if given is None:
            continue
        flag = "--" + name.replace("_", "-")
        if str(given) == "":
            raise InputError("is empty; give the path of a file", field=flag, value="")
        path = Path(given)
        allowed = (suffixes or {}).get(name)
        if allowed and path.suffix.lstrip(".").lower() not in allowed:
            raise InputError(f"must end in {' or '.join('.' + s for s in allowed)}",
                             field=flag, value=str(path))
        if path.is_dir():
            raise InputError("is a folder; give the path of a file", field=flag, value=str(path))
        _probe(path.parent, flag, str(path))
        other = seen.get(path.resolve())
        if other is not None:
            raise InputError(f"is also the file of {other}; give each its own path", field=flag,
                             value=str(path))
        seen[path.resolve()] = flag


def check_folder(given: str | Path, flag: str) -> None:
    """An output folder: not empty, not a file, and files can be made in it."""
    if str(given) == "":
        raise InputError("is empty; give the path of a folder", field=flag, value="")
    path = Path(given)
    if path.exists() and not path.is_dir():
        raise InputError("is a file, not a folder", field=flag, value=str(given))
    _probe(path, flag, str(given))


def _probe(folder: Path, flag: str, given: str) -> None:
    """Files can be made in ``folder``, found by making its missing folders and a file in it
    (permissions, a read-only or virtual file system, a file on the way: only trying tells);
    what was made is removed, so that a command refused later has written nothing."""
    made, at = [], folder
    try:
        missing = [f for f in (folder.absolute(), *folder.absolute().parents) if not f.exists()]
        for at in reversed(missing):
            at.mkdir()
            made.append(at)
        at = folder
        fd, probe = tempfile.mkstemp(prefix=".safeshed-probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise InputError(f"cannot be written: {reason} ({at})", field=flag, value=given) from None
    finally:
        for part in reversed(made):
            with contextlib.suppress(OSError):
                part.rmdir()


def _check_buses(case, flag: str, buses: Sequence[int]) -> None:
    from safeshed.settings.case import check_bus

    for bus in buses:
        check_bus(case.network.bus, bus, field=flag)


def command_case(config: Config):
    """The case of ``config``; an error about a key names the file that set it."""
    from safeshed.case.build import make_case

    with config.located():
        return make_case(config)


def _build_case(args: argparse.Namespace) -> None:
    from safeshed.case.build import build_case

    check_outputs(args, out=args.out, bus_report=args.bus_report, gen_report=args.gen_report)
    config = command_config(args)
    with config.located():
        case = build_case(config, args.out, args.bus_report, args.gen_report)
    pf = case.meta["power_flow"]
    print(f"{case.network.name}: {case.network.n_bus} buses, power flow converged in "
          f"{pf['iterations']} iterations (mismatch {pf['max_mismatch_pu']:.1e} pu); "
          f"wrote {args.out}")


def _simulate(args: argparse.Namespace) -> None:
    from safeshed.sim.simulator import Fault
    from safeshed.studies.report import format_summary
    from safeshed.studies.run import simulate_to_files

    check_outputs(args, out=args.out, summary_json=args.summary_json)
    if args.fault_bus is None and args.duration is not None:
        raise InputError("is the duration of a fault: give --fault-bus too, or drop it for a "
                         "run without a fault", field="--duration", value=args.duration)
    if args.fault_bus is not None and args.duration is None:
        args.duration = 0.0
    if args.duration is not None:
        _number("--duration", args.duration)
    config = command_config(args, [
        ("--step", "simulation.step_s", args.step),
        ("--horizon", "simulation.horizon_s", args.horizon),
        ("--fault-x", "simulation.fault.x_pu", args.fault_x),
        ("--fault-r", "simulation.fault.r_pu", args.fault_r),
        ("--fault-start", "simulation.fault.start_s", args.fault_start),
        ("--motor-logic", "simulation.motor_logic", args.motor_logic),
        ("--no-motors", "simulation.motors", False if args.no_motors else None)])
    settings = config.simulation
    fault = None
    if args.fault_bus is not None:
        _number("--duration", args.duration,
                high=settings.horizon_s - settings.fault_start_s)
        settings.steps(args.duration, "--duration")
        fault = Fault(args.fault_bus, args.duration, settings.fault_start_s)
    case = command_case(config)
    if fault is not None:
        _check_buses(case, "--fault-bus", [fault.bus])
    compiling_notice()
    summary = simulate_to_files(case, settings, config.envelope, fault, args.out,
                                args.summary_json)
    if args.summary:
        print(format_summary(summary))
    print(f"wrote {args.out}: {summary['steps_taken']} steps, status {summary['status']}")


def _export_psse(args: argparse.Namespace) -> None:
    from safeshed.export.psse import write_dyr, write_raw

    check_outputs(args, raw=args.raw, dyr=args.dyr)
    case = command_case(command_config(args))
    write_raw(case, args.raw, motors_as_static=args.motors_as_static)
    write_dyr(case, args.dyr, motors_as_static=args.motors_as_static)
    print(f"wrote {args.raw} (PSS/E RAW v33) and {args.dyr} (DYR)")


def _case_and_settings(args: argparse.Namespace):
    """The case and simulation settings of ``args.config`` (commands that run the simulator)."""
    config = command_config(args, [("--motor-logic", "simulation.motor_logic", args.motor_logic)])
    return command_case(config), config.simulation


def _add_motor_logic(command: argparse.ArgumentParser) -> None:
    command.add_argument("--motor-logic", choices=["per_step", "convergent"],
                         help="when the A/C motors' discrete logic acts (default from config: "
                              "simulation.motor_logic)")


def _motor_modes(args: argparse.Namespace) -> tuple[bool, ...]:
    """Motors on, off, or both (``--no-motors``, ``--both``)."""
    return (True, False) if args.both else (not args.no_motors,)


def _cct(args: argparse.Namespace) -> None:
    from safeshed.sim.simulator import Simulator
    from safeshed.studies.stability import critical_clearing_time

    case, settings = _case_and_settings(args)
    _number("--max", args.max, low=settings.step_s,
            high=settings.horizon_s - settings.fault_start_s)
    # the durations tried are whole steps: a --max between two would be rounded unseen
    max_steps = settings.steps(args.max, "--max")
    _check_buses(case, "--buses", args.buses)
    compiling_notice()
    print("bus  motors  critical clearing time (s)")
    for motors in _motor_modes(args):
        sim = Simulator(case, settings.with_(motors=motors))
        for bus in args.buses:
            cct = critical_clearing_time(sim, bus, args.max)
            # a fault of --max keeps synchronism: the CCT lies beyond the searched range
            beyond = cct is not None and settings.steps(cct, "cct") >= max_steps
            text = "below one step" if cct is None else (
                f">= {cct:.3f}" if beyond else f"{cct:.3f}")
            print(f"{bus:>3}  {'on ' if motors else 'off'}     {text}")


def _step_convergence(args: argparse.Namespace) -> None:
    from safeshed.sim.simulator import Fault
    from safeshed.studies.convergence import check_steps, step_convergence

    case, settings = _case_and_settings(args)
    _check_buses(case, "--fault-bus", [args.fault_bus])
    limit = schema_maximum("simulation", "horizon_s")
    _number("--horizon", args.horizon, low=settings.fault_start_s, low_open=True, high=limit)
    # the fault ends within the compared time, else no step's clearing is compared
    _number("--duration", args.duration, high=args.horizon - settings.fault_start_s)
    for step in args.steps:
        _number("--steps", step, low_open=True, high=schema_maximum("simulation", "step_s"))
    _number("--reference", args.reference, low_open=True, high=min(args.steps))
    check_steps(args.steps, args.reference, "--steps")
    for step in (*args.steps, args.reference):  # the fault's events fall on every run's steps
        stepped = settings.with_(step_s=step)
        stepped.steps(settings.fault_start_s, "simulation.fault.start_s")
        stepped.steps(args.duration, "--duration")
    fault = Fault(args.fault_bus, args.duration, settings.fault_start_s)
    compiling_notice()
    print(f"bus-{args.fault_bus} fault of {args.duration} s, {args.horizon} s, against "
          f"{args.reference * 1e3:g} ms: largest |V| difference of any bus")
    print("motors  step (ms)  max |dV| (pu)  at t (s)  bus")
    for motors in _motor_modes(args):
        rows = step_convergence(case, settings.with_(motors=motors), fault, args.horizon,
                                args.steps, args.reference)
        for row in rows:
            print(f"{'on ' if motors else 'off'}     {row['step_s'] * 1e3:9.3g}  "
                  f"{row['max_dv_pu']:13.5f}  {row['t_s']:8.3f}  {row['bus']}")


CONFIG_HELP = ("a configuration YAML layered over the project's config/config.yaml, key by key, "
               "as `snakemake --configfile FILE` does; repeat it to layer several, the last "
               "on top")


def config_files(given: Sequence[Path] | None) -> list[Path]:
    """The configuration files of a command: the project's config/config.yaml, then those
    given with --config on top (Snakemake's --configfile semantics)."""
    base = default_config()
    if any(str(p) == "" for p in given or ()):
        raise InputError("is empty; give the path of a YAML file", field="--config", value="")
    given = [p for p in given or () if Path(p).resolve() != base.resolve()]
    return [base, *given]


def compiling_notice() -> None:
    """Say so before a simulation compiles the simulator (Numba's cache is empty): a silent
    wait of minutes looks like a hang."""
    from safeshed.jitcache import is_warm

    if not is_warm():
        print("safeshed: compiling the simulator, first run only, about 2 minutes",
              file=sys.stderr, flush=True)


def schema_maximum(section: str, key: str) -> float:
    """The schema's upper bound of ``section.key`` (one copy of each bound)."""
    from safeshed.config import schema

    return float(schema()["properties"][section]["properties"][key]["maximum"])


def main(argv: list[str] | None = None) -> int:
    parser = _Parser(
        prog="safeshed",
        description="Safe-ARS emergency load shedding on the IEEE 39-bus FIDVR case.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    config_help = CONFIG_HELP

    build = commands.add_parser("build-case", help="build the case artifact and power-flow report")
    build.add_argument("--config", type=_path_arg, action="append", default=None, help=config_help)
    build.add_argument("--out", type=_path_arg, required=True, help="case artifact (.npz)")
    build.add_argument("--bus-report", type=_path_arg, required=True, help="bus power-flow CSV")
    build.add_argument("--gen-report", type=_path_arg, required=True, help="generator CSV")
    build.set_defaults(run=_build_case)

    sim = commands.add_parser("simulate", help="simulate one fault without control")
    sim.add_argument("--config", type=_path_arg, action="append", default=None, help=config_help)
    sim.add_argument("--fault-bus", type=_int_arg, help="faulted bus (omit for no fault)")
    sim.add_argument("--duration", type=_decimal,
                     help="fault duration, s, with --fault-bus (default 0)")
    sim.add_argument("--fault-start", type=_decimal, help="fault start, s (default from config)")
    sim.add_argument("--fault-x", type=_decimal, help="fault reactance, pu (default from config)")
    sim.add_argument("--fault-r", type=_decimal, help="fault resistance, pu (default from config)")
    sim.add_argument("--step", type=_decimal, help="integration step, s (default from config)")
    sim.add_argument("--horizon", type=_decimal,
                     help="simulated time, s, at most 60 (default from config)")
    sim.add_argument("--no-motors", action="store_true", help="A/C motor records as static loads")
    _add_motor_logic(sim)
    sim.add_argument("--out", type=_path_arg, required=True, help="trajectory CSV")
    sim.add_argument("--summary", action="store_true", help="print recovery figures")
    sim.add_argument("--summary-json", type=_path_arg, help="write recovery figures as JSON")
    sim.set_defaults(run=_simulate)

    export = commands.add_parser("export-psse", help="write the case as PSS/E RAW v33 and DYR")
    export.add_argument("--config", type=_path_arg, action="append", default=None, help=config_help)
    export.add_argument("--raw", type=_path_arg, required=True, help="RAW file to write")
    export.add_argument("--dyr", type=_path_arg, required=True, help="DYR file to write")
    export.add_argument("--motors-as-static", action="store_true",
                        help="no ACMTBLU1 records: the motor loads stay constant-power loads")
    export.set_defaults(run=_export_psse)

    cct = commands.add_parser("cct", help="critical clearing times of bolted bus faults")
    cct.add_argument("--config", type=_path_arg, action="append", default=None, help=config_help)
    cct.add_argument("--buses", type=_int_arg, nargs="+", default=[4, 15, 21, 7])
    cct.add_argument("--max", type=_decimal, default=0.5,
                     help="longest duration tried, s: a whole number of integration steps; "
                          "a bus that keeps synchronism at it is printed as '>= MAX'")
    cct.add_argument("--no-motors", action="store_true", help="A/C motor records as static loads")
    cct.add_argument("--both", action="store_true", help="with and without motors")
    _add_motor_logic(cct)
    cct.set_defaults(run=_cct)

    conv = commands.add_parser("step-convergence",
                               help="bus voltages at several steps against a finer run")
    conv.add_argument("--config", type=_path_arg, action="append", default=None, help=config_help)
    conv.add_argument("--fault-bus", type=_int_arg, default=4)
    conv.add_argument("--duration", type=_decimal, default=0.15, help="fault duration, s")
    conv.add_argument("--horizon", type=_decimal, default=2.0,
                      help="compared time, s (default 2.0: with the motors the bus-4 fault "
                           "ends in a pole slip at about 2.3 s, after which runs at different "
                           "steps cannot be compared point by point)")
    conv.add_argument("--steps", type=_decimal, nargs="+",
                      default=[0.01, 0.005, 0.0025, 0.002, 0.001],
                      help="steps compared, s")
    conv.add_argument("--reference", type=_decimal, default=0.0005, help="reference step, s")
    conv.add_argument("--no-motors", action="store_true", help="A/C motor records as static loads")
    conv.add_argument("--both", action="store_true", help="with and without motors")
    _add_motor_logic(conv)
    conv.set_defaults(run=_step_convergence)

    from safeshed import tryout

    tryout.add_commands(commands, config_help)
    args = parser.parse_args(argv)
    try:
        args.config = config_files(getattr(args, "config", None))
        args.run(args)
    except InputError as exc:
        print(f"safeshed: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        resume = (f"; rerun the same command to resume from {Path(args.out) / 'checkpoint.npz'}"
                  if args.command == "train" else
                  "; every output is written whole or not at all, rerun it to make them")
        print(f"safeshed: {args.command} interrupted{resume}", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader has gone (| head): the rest of the output is for no one; Python would
        # fail again flushing stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
