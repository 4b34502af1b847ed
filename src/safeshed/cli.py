"""The ``safeshed`` command line.

Every input is checked before anything is computed or written: the configuration files and
the settings given as arguments (against the workflow's schema, so a typo such as
``simulaton:`` is an error), the range of every other argument, the buses (against the
case) and the output paths. A bad one is a one-line error and exit status 2.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from safeshed.config import Config, Layer, default_config, read_config
from safeshed.errors import InputError


def command_config(args: argparse.Namespace,
                   settings: Sequence[tuple[str, str, object]] = ()) -> Config:
    """The checked configuration of ``args.config`` with the command's settings on top:
    (flag, key path in the configuration, value), each checked as that key."""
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
    return read_config(args.config, layers)


def _number(flag: str, value: float, *, low: float = 0.0, low_open: bool = False,
            high: float = math.inf) -> float:
    """``value`` of argument ``flag``, finite and in its range."""
    if not math.isfinite(value) or value < low or (low_open and value == low) or value > high:
        bound = f"{'(' if low_open else '['}{low:g}, {high:g}]"
        raise InputError(f"must be a finite number in {bound}", field=flag, value=value)
    return value


def check_outputs(args: argparse.Namespace, suffixes: dict[str, tuple[str, ...]] | None = None,
                  **outputs: Path | None) -> None:
    """Each output path can be written, is not a folder and is no other input or output;
    an output named in ``suffixes`` ends in one of its suffixes (without the dot)."""
    seen = {Path(p).resolve(): "--config" for p in args.config}
    for name, path in outputs.items():
        if path is None:
            continue
        flag = "--" + name.replace("_", "-")
        allowed = (suffixes or {}).get(name)
        if allowed and path.suffix.lstrip(".").lower() not in allowed:
            raise InputError(f"must end in {' or '.join('.' + s for s in allowed)}",
                             field=flag, value=str(path))
        if path.is_dir():
            raise InputError("is a folder; give the path of a file", field=flag, value=str(path))
        folder = path.resolve().parent
        while not folder.exists():
            folder = folder.parent
        if not folder.is_dir() or not os.access(folder, os.W_OK | os.X_OK):
            raise InputError(f"cannot be written: {folder} is not a writable folder",
                             field=flag, value=str(path))
        other = seen.get(path.resolve())
        if other is not None:
            raise InputError(f"is also the file of {other}; give each its own path", field=flag,
                             value=str(path))
        seen[path.resolve()] = flag


def _check_buses(case, flag: str, buses: Sequence[int]) -> None:
    from safeshed.case.spec import check_bus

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
    _check_buses(case, "--buses", args.buses)
    print("bus  motors  critical clearing time (s)")
    for motors in _motor_modes(args):
        sim = Simulator(case, settings.with_(motors=motors))
        for bus in args.buses:
            cct = critical_clearing_time(sim, bus, args.max)
            text = "below one step" if cct is None else (
                f">= {cct:.3f}" if cct >= args.max - 1e-12 else f"{cct:.3f}")
            print(f"{bus:>3}  {'on ' if motors else 'off'}     {text}")


def _step_convergence(args: argparse.Namespace) -> None:
    from safeshed.sim.simulator import Fault
    from safeshed.studies.convergence import step_convergence

    case, settings = _case_and_settings(args)
    _check_buses(case, "--fault-bus", [args.fault_bus])
    limit = schema_maximum("simulation", "horizon_s")
    _number("--horizon", args.horizon, low=settings.fault_start_s, low_open=True, high=limit)
    _number("--duration", args.duration)
    for step in args.steps:
        _number("--steps", step, low_open=True, high=schema_maximum("simulation", "step_s"))
    _number("--reference", args.reference, low_open=True, high=min(args.steps))
    fault = Fault(args.fault_bus, args.duration, settings.fault_start_s)
    print(f"bus-{args.fault_bus} fault of {args.duration} s, {args.horizon} s, against "
          f"{args.reference * 1e3:g} ms: largest |V| difference of any bus")
    print("motors  step (ms)  max |dV| (pu)  at t (s)  bus")
    for motors in _motor_modes(args):
        rows = step_convergence(case, settings.with_(motors=motors), fault, args.horizon,
                                args.steps, args.reference)
        for row in rows:
            print(f"{'on ' if motors else 'off'}     {row['step_s'] * 1e3:9.3g}  "
                  f"{row['max_dv_pu']:13.5f}  {row['t_s']:8.3f}  {row['bus']}")


def schema_maximum(section: str, key: str) -> float:
    """The schema's upper bound of ``section.key`` (one copy of each bound)."""
    from safeshed.config import schema

    return float(schema()["properties"][section]["properties"][key]["maximum"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="safeshed",
        description="Safe-ARS emergency load shedding on the IEEE 39-bus FIDVR case.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    config_help = ("configuration YAML (default: the project's config/config.yaml; repeat to "
                   "override key by key)")

    build = commands.add_parser("build-case", help="build the case artifact and power-flow report")
    build.add_argument("--config", type=Path, action="append", default=None, help=config_help)
    build.add_argument("--out", type=Path, required=True, help="case artifact (.npz)")
    build.add_argument("--bus-report", type=Path, required=True, help="bus power-flow CSV")
    build.add_argument("--gen-report", type=Path, required=True, help="generator CSV")
    build.set_defaults(run=_build_case)

    sim = commands.add_parser("simulate", help="simulate one fault without control")
    sim.add_argument("--config", type=Path, action="append", default=None, help=config_help)
    sim.add_argument("--fault-bus", type=int, help="faulted bus (omit for no fault)")
    sim.add_argument("--duration", type=float, default=0.0, help="fault duration, s")
    sim.add_argument("--fault-start", type=float, help="fault start, s (default from config)")
    sim.add_argument("--fault-x", type=float, help="fault reactance, pu (default from config)")
    sim.add_argument("--fault-r", type=float, help="fault resistance, pu (default from config)")
    sim.add_argument("--step", type=float, help="integration step, s (default from config)")
    sim.add_argument("--horizon", type=float,
                     help="simulated time, s, at most 60 (default from config)")
    sim.add_argument("--no-motors", action="store_true", help="A/C motor records as static loads")
    _add_motor_logic(sim)
    sim.add_argument("--out", type=Path, required=True, help="trajectory CSV")
    sim.add_argument("--summary", action="store_true", help="print recovery figures")
    sim.add_argument("--summary-json", type=Path, help="write recovery figures as JSON")
    sim.set_defaults(run=_simulate)

    export = commands.add_parser("export-psse", help="write the case as PSS/E RAW v33 and DYR")
    export.add_argument("--config", type=Path, action="append", default=None, help=config_help)
    export.add_argument("--raw", type=Path, required=True, help="RAW file to write")
    export.add_argument("--dyr", type=Path, required=True, help="DYR file to write")
    export.add_argument("--motors-as-static", action="store_true",
                        help="no ACMTBLU1 records: the motor loads stay constant-power loads")
    export.set_defaults(run=_export_psse)

    cct = commands.add_parser("cct", help="critical clearing times of bolted bus faults")
    cct.add_argument("--config", type=Path, action="append", default=None, help=config_help)
    cct.add_argument("--buses", type=int, nargs="+", default=[4, 15, 21, 7])
    cct.add_argument("--max", type=float, default=0.5,
                     help="longest duration tried, s (at least one step)")
    cct.add_argument("--no-motors", action="store_true", help="A/C motor records as static loads")
    cct.add_argument("--both", action="store_true", help="with and without motors")
    _add_motor_logic(cct)
    cct.set_defaults(run=_cct)

    conv = commands.add_parser("step-convergence",
                               help="bus voltages at several steps against a finer run")
    conv.add_argument("--config", type=Path, action="append", default=None, help=config_help)
    conv.add_argument("--fault-bus", type=int, default=4)
    conv.add_argument("--duration", type=float, default=0.15, help="fault duration, s")
    conv.add_argument("--horizon", type=float, default=2.0,
                      help="compared time, s (default 2.0: with the motors the bus-4 fault "
                           "ends in a pole slip at about 2.3 s, after which runs at different "
                           "steps cannot be compared point by point)")
    conv.add_argument("--steps", type=float, nargs="+", default=[0.01, 0.005, 0.0025, 0.002, 0.001],
                      help="steps compared, s")
    conv.add_argument("--reference", type=float, default=0.0005, help="reference step, s")
    conv.add_argument("--no-motors", action="store_true", help="A/C motor records as static loads")
    conv.add_argument("--both", action="store_true", help="with and without motors")
    _add_motor_logic(conv)
    conv.set_defaults(run=_step_convergence)

    from safeshed import tryout
    from safeshed.rl import publish

    tryout.add_commands(commands)
    publish.add_commands(commands)
    args = parser.parse_args(argv)
    try:
        if getattr(args, "config", None) is None:
            args.config = [default_config()]
        args.run(args)
    except InputError as exc:
        print(f"safeshed: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
