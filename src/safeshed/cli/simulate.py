"""``safeshed simulate``: one fault without control."""

from __future__ import annotations

import argparse

from safeshed.cli.arguments import (
    add_motor_logic,
    add_motor_modes,
    check_buses,
    check_outputs,
    command_case,
    command_config,
    compiling_notice,
    decimal,
    number,
    path_arg,
    whole,
)
from safeshed.errors import InputError


def add(commands, config_help: str) -> None:
    sim = commands.add_parser("simulate", help="simulate one fault without control")
    sim.add_argument("--config", type=path_arg, action="append", default=None, help=config_help)
    sim.add_argument("--fault-bus", type=whole, help="faulted bus (omit for no fault)")
    sim.add_argument("--duration", type=decimal,
                     help="fault duration, s, with --fault-bus (default 0)")
    sim.add_argument("--fault-start", type=decimal, help="fault start, s (default from config)")
    sim.add_argument("--fault-x", type=decimal, help="fault reactance, pu (default from config)")
    sim.add_argument("--fault-r", type=decimal, help="fault resistance, pu (default from config)")
    sim.add_argument("--step", type=decimal, help="integration step, s (default from config)")
    sim.add_argument("--horizon", type=decimal,
                     help="simulated time, s, at most 60 (default from config)")
    add_motor_modes(sim, both=False)
    add_motor_logic(sim)
    sim.add_argument("--out", type=path_arg, required=True, help="trajectory CSV")
    sim.add_argument("--summary", action="store_true", help="print recovery figures")
    sim.add_argument("--summary-json", type=path_arg, help="write recovery figures as JSON")
    sim.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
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
        number("--duration", args.duration)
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
        number("--duration", args.duration,
                high=settings.horizon_s - settings.fault_start_s)
        settings.steps(args.duration, "--duration")
        fault = Fault(args.fault_bus, args.duration, settings.fault_start_s)
    case = command_case(config)
    if fault is not None:
        check_buses(case, "--fault-bus", [fault.bus])
    compiling_notice()
    summary = simulate_to_files(case, settings, config.envelope, fault, args.out,
                                args.summary_json)
    if args.summary:
        print(format_summary(summary))
    print(f"wrote {args.out}: {summary['steps_taken']} steps, status {summary['status']}")
