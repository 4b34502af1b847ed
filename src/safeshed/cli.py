"""The ``safeshed`` command line."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from safeshed.config import load_config
from safeshed.errors import InputError


def _build_case(args: argparse.Namespace) -> None:
    from safeshed.case.build import build_case

    config = load_config(args.config)
    case = build_case(config, args.out, args.bus_report, args.gen_report,
                      source=" + ".join(map(str, args.config)))
    pf = case.meta["power_flow"]
    print(f"{case.network.name}: {case.network.n_bus} buses, power flow converged in "
          f"{pf['iterations']} iterations (mismatch {pf['max_mismatch_pu']:.1e} pu); "
          f"wrote {args.out}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="safeshed",
        description="Safe-ARS emergency load shedding on the IEEE 39-bus FIDVR case.",
    )
    commands = parser.add_subparsers(dest="command", required=True)

    build = commands.add_parser("build-case", help="build the case artifact and power-flow report")
    build.add_argument("--config", type=Path, action="append", required=True,
                       help="configuration YAML (repeat to override: later files win)")
    build.add_argument("--out", type=Path, required=True, help="case artifact (.npz)")
    build.add_argument("--bus-report", type=Path, required=True, help="bus power-flow CSV")
    build.add_argument("--gen-report", type=Path, required=True, help="generator CSV")
    build.set_defaults(run=_build_case)

    args = parser.parse_args(argv)
    try:
        args.run(args)
    except InputError as exc:
        print(f"safeshed: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
