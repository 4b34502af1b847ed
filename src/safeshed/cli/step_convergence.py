"""``safeshed step-convergence``: bus voltages at several steps against a finer run."""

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
    schema_maximum,
    whole,
)


def add(commands, config_help: str) -> None:
    conv = commands.add_parser("step-convergence",
                               help="bus voltages at several steps against a finer run")
    conv.add_argument("--config", type=path_arg, action="append", default=None, help=config_help)
    conv.add_argument("--fault-bus", type=whole, default=4)
    conv.add_argument("--duration", type=decimal, default=0.15, help="fault duration, s")
    conv.add_argument("--horizon", type=decimal, default=2.0,
                      help="compared time, s (default 2.0: with the motors the bus-4 fault "
                           "ends in a pole slip at about 2.3 s, after which runs at different "
                           "steps cannot be compared point by point)")
    conv.add_argument("--steps", type=decimal, nargs="+",
                      default=[0.01, 0.005, 0.0025, 0.002, 0.001],
                      help="steps compared, s")
    conv.add_argument("--reference", type=decimal, default=0.0005, help="reference step, s")
    add_motor_modes(conv)
    add_motor_logic(conv)
    conv.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from safeshed.sim.simulator import Fault
    from safeshed.studies.convergence import check_steps, step_convergence

    case, settings = case_and_settings(args)
    check_buses(case, "--fault-bus", [args.fault_bus])
    limit = schema_maximum("simulation", "horizon_s")
    number("--horizon", args.horizon, low=settings.fault_start_s, low_open=True, high=limit)
    # the fault ends within the compared time, else no step's clearing is compared
    number("--duration", args.duration, high=args.horizon - settings.fault_start_s)
    for step in args.steps:
        number("--steps", step, low_open=True, high=schema_maximum("simulation", "step_s"))
    number("--reference", args.reference, low_open=True, high=min(args.steps))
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
    for motors in motor_modes(args):
        rows = step_convergence(case, settings.with_(motors=motors), fault, args.horizon,
                                args.steps, args.reference)
        for row in rows:
            print(f"{'on ' if motors else 'off'}     {row['step_s'] * 1e3:9.3g}  "
                  f"{row['max_dv_pu']:13.5f}  {row['t_s']:8.3f}  {row['bus']}")
