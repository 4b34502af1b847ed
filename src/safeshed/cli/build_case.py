"""``safeshed build-case``: the case artifact and its power-flow reports."""

from __future__ import annotations

import argparse

from safeshed.cli.arguments import check_outputs, command_config, path_arg


def add(commands, config_help: str) -> None:
    build = commands.add_parser("build-case", help="build the case artifact and power-flow report")
    build.add_argument("--config", type=path_arg, action="append", default=None, help=config_help)
    build.add_argument("--out", type=path_arg, required=True, help="case artifact (.npz)")
    build.add_argument("--bus-report", type=path_arg, required=True, help="bus power-flow CSV")
    build.add_argument("--gen-report", type=path_arg, required=True, help="generator CSV")
    build.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from safeshed.case.build import build_case

    check_outputs(args, out=args.out, bus_report=args.bus_report, gen_report=args.gen_report)
    config = command_config(args)
    with config.located():
        case = build_case(config, args.out, args.bus_report, args.gen_report)
    pf = case.meta["power_flow"]
    print(f"{case.network.name}: {case.network.n_bus} buses, power flow converged in "
          f"{pf['iterations']} iterations (mismatch {pf['max_mismatch_pu']:.1e} pu); "
          f"wrote {args.out}")
