"""``safeshed``: the parser of every command (safeshed.cli), and how an error, an interrupt
or a closed pipe ends it."""


from __future__ import annotations

import contextlib
import io
import os
import sys
from pathlib import Path

from safeshed.cli import (
    build_case,
    cct,
    check_published,
    evaluate,
    export_psse,
    publish,
    simulate,
    step_convergence,
    train,
)
from safeshed.cli.arguments import CONFIG_HELP, Parser, config_files
from safeshed.errors import InputError

COMMANDS = (build_case, simulate, export_psse, cct, step_convergence, evaluate, train, publish,
            check_published)


def main(argv: list[str] | None = None) -> int:
    parser = Parser(
        prog="safeshed",
        description="Safe-ARS emergency load shedding on the IEEE 39-bus FIDVR case.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add(commands, CONFIG_HELP)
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
        with contextlib.suppress(OSError, ValueError, io.UnsupportedOperation):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    return 0
