"""What the commands share: the configuration of a command, the parsing and checks of
arguments, and the checks of output paths. A bad value is an InputError, which the command
line reports on one line with exit status 2."""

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


def command_case(config: Config):
    """The case of ``config``; an error about a key names the file that set it."""
    from safeshed.case.build import make_case

    with config.located():
        return make_case(config)


def case_and_settings(args: argparse.Namespace):
    """The case and simulation settings of ``args.config`` (commands that run the simulator)."""
    config = command_config(args, [("--motor-logic", "simulation.motor_logic", args.motor_logic)])
    return command_case(config), config.simulation


def parse_float(text: str) -> float:
    """A decimal number as written in a shell (``0.15``, ``1e-3``, ``nan``); NaN for anything
    else: float() would also take ``1_0`` and padding."""
    if re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(nan|inf|infinity)", text,
                    flags=re.IGNORECASE):
        return float(text)
    return math.nan


def decimal(text: str) -> float:
    value = parse_float(text)
    if math.isnan(value) and text.strip().lower().lstrip("+-") != "nan":
        raise argparse.ArgumentTypeError(f"not a number: {text!r}")
    return value


def whole(text: str) -> int:
    if not re.fullmatch(r"[+-]?[0-9]+", text):
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}")
    return int(text)


# -- argument checks ---------------------------------------------------------------------------
def integer(text: str, option: str, low: int) -> int:
    # digits only: int() would also take '1_0', ' 1' and other scripts' digits
    value = int(text) if re.fullmatch(r"-?[0-9]+", text) else None
    if value is None or value < low:
        raise InputError(f"must be an integer >= {low}", field=option, value=text)
    return value


def path_arg(text: str) -> Path | str:
    """A path; an empty one is kept as '' for the checks to refuse (Path('') is '.')."""
    return Path(text) if text else ""


class Parser(argparse.ArgumentParser):
    """argparse's errors on one line, as every other error of the command line."""

    def error(self, message: str):
        self.exit(2, f"safeshed: error: {message} (see {self.prog} --help)\n")


def number(flag: str, value: float, *, low: float = 0.0, low_open: bool = False,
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


def check_buses(case, flag: str, buses: Sequence[int]) -> None:
    from safeshed.settings.case import check_bus

    for bus in buses:
        check_bus(case.network.bus, bus, field=flag)


def add_motor_logic(command: argparse.ArgumentParser) -> None:
    command.add_argument("--motor-logic", choices=["per_step", "convergent"],
                         help="when the A/C motors' discrete logic acts (default from config: "
                              "simulation.motor_logic)")


def add_motor_modes(command: argparse.ArgumentParser, both: bool = True) -> None:
    """``--no-motors`` and, with ``both``, ``--both``: their meaning is ``motor_modes``'s."""
    command.add_argument("--no-motors", action="store_true",
                         help="A/C motor records as static loads")
    if both:
        command.add_argument("--both", action="store_true", help="with and without motors")


def motor_modes(args: argparse.Namespace) -> tuple[bool, ...]:
    """Motors on, off, or both (``--no-motors``, ``--both``)."""
    return (True, False) if args.both else (not args.no_motors,)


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
