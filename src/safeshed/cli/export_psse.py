"""``safeshed export-psse``: the case as PSS/E RAW v33 and DYR files."""

from __future__ import annotations

import argparse

from safeshed.cli.arguments import check_outputs, command_case, command_config, path_arg


def add(commands, config_help: str) -> None:
    export = commands.add_parser("export-psse", help="write the case as PSS/E RAW v33 and DYR")
    export.add_argument("--config", type=path_arg, action="append", default=None, help=config_help)
    export.add_argument("--raw", type=path_arg, required=True, help="RAW file to write")
    export.add_argument("--dyr", type=path_arg, required=True, help="DYR file to write")
    export.add_argument("--motors-as-static", action="store_true",
                        help="no ACMTBLU1 records: the motor loads stay constant-power loads")
    export.set_defaults(run=run)


def run(args: argparse.Namespace) -> None:
    from safeshed.export.psse import write_dyr, write_raw

    check_outputs(args, raw=args.raw, dyr=args.dyr)
    case = command_case(command_config(args))
    write_raw(case, args.raw, motors_as_static=args.motors_as_static)
    write_dyr(case, args.dyr, motors_as_static=args.motors_as_static)
    print(f"wrote {args.raw} (PSS/E RAW v33) and {args.dyr} (DYR)")
