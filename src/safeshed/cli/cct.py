"""``safeshed cct``: critical clearing times of bolted bus faults."""

from __future__ import annotations

import argparse

from safeshed.cli.arguments import (
    add_motor_logic,
    add_motor_modes,
    case_and_settings,
    check_buses,
    compiling_notice,
    decimal,
    motor_modes,
    number,
    path_arg,
    whole,
)


def add(commands, config_help: str) -> None:
    cct = commands.add_parser("cct", help="critical clearing times of bolted bus faults")
    cct.add_argument("--config", type=path_arg, action="append", default=None, help=config_help)
    cct.add_argument("--buses", type=whole, nargs="+", default=[4, 15, 21, 7])
    cct.add_argument("--max", type=decimal, default=0.5,
                     help="longest duration tried, s: a whole number of integration steps; "
                          "a bus that keeps synchronism at it is printed as '>= MAX'")
    add_motor_modes(cct)
    add_motor_logic(cct)
    cct.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from safeshed.sim.simulator import Simulator
    from safeshed.studies.stability import critical_clearing_time

    case, settings = case_and_settings(args)
    number("--max", args.max, low=settings.step_s,
            high=settings.horizon_s - settings.fault_start_s)
    # the durations tried are whole steps: a --max between two would be rounded unseen
    max_steps = settings.steps(args.max, "--max")
    check_buses(case, "--buses", args.buses)
    compiling_notice()
    print("bus  motors  critical clearing time (s)")
    for motors in motor_modes(args):
        sim = Simulator(case, settings.with_(motors=motors))
        for bus in args.buses:
            cct = critical_clearing_time(sim, bus, args.max)
            # a fault of --max keeps synchronism: the CCT lies beyond the searched range
            beyond = cct is not None and settings.steps(cct, "cct") >= max_steps
            text = "below one step" if cct is None else (
                f">= {cct:.3f}" if beyond else f"{cct:.3f}")
            print(f"{bus:>3}  {'on ' if motors else 'off'}     {text}")
