"""Property-based tests of the configuration loader and the argument parsing: whatever a
user gives is a Config (or a parsed value) or an InputError of one line, never a traceback;
good values come back as they were given."""

from __future__ import annotations

import argparse
import io
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ruamel.yaml import YAML

from safeshed.cli import arguments, evaluate
from safeshed.cli.main import main
from safeshed.config import read_config
from safeshed.errors import InputError

from conftest import ROOT

DEFAULT = ROOT / "config" / "config.yaml"
SOME = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])

scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=8))
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=6)


def key_paths(node, prefix=()):
    """Every key path of the default configuration (mappings only)."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield (*prefix, key)
            yield from key_paths(value, (*prefix, key))


DEFAULT_DATA = YAML(typ="safe", pure=True).load(DEFAULT.read_text())
PATHS = sorted(key_paths(DEFAULT_DATA))


def nested(path, value):
    mapping = value
    for key in reversed(path):
        mapping = {key: mapping}
    return mapping


def dump(data) -> str:
    out = io.StringIO()
    YAML(typ="safe", pure=True).dump(data, out)
    return out.getvalue()


def loads_or_one_line_error(tmp_path, text: str | bytes):
    path = tmp_path / "layer.yaml"
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    try:
        return read_config([DEFAULT, path])
    except InputError as exc:
        assert "\n" not in str(exc) and str(path) in str(exc), str(exc)
        return None


@SOME
@given(text=st.one_of(st.text(max_size=60), st.binary(max_size=60)))
def test_any_file_is_a_configuration_or_one_line(tmp_path, text):
    loads_or_one_line_error(tmp_path, text)


@SOME
@given(path=st.sampled_from(PATHS), value=values)
def test_any_value_at_any_key_is_a_configuration_or_one_line(tmp_path, path, value):
    loads_or_one_line_error(tmp_path, dump(nested(path, value)))


@SOME
@given(seeds=st.lists(st.integers(0, 2**31), min_size=1, max_size=4, unique=True),
       c1=st.floats(0, 1e300, allow_nan=False), tolerance=st.floats(1e-300, 1e-3))
def test_good_values_round_trip(tmp_path, seeds, c1, tolerance):
    config = loads_or_one_line_error(tmp_path, dump({
        "seeds": seeds, "reward": {"c1": c1}, "case": {"power_flow": {"tolerance_pu": tolerance}},
        "evaluation": {"figure_seed": seeds[0]},
        "methods": {name: {"seeds": seeds} for name in ("sars", "ars")
                    if "seeds" in DEFAULT_DATA["methods"][name]}}))
    assert config is not None
    data = config.as_dict()
    assert (data["seeds"], data["reward"]["c1"], data["case"]["power_flow"]["tolerance_pu"]) == (
        seeds, c1, tolerance)


@given(x=st.floats(allow_nan=False))
def test_a_number_as_written_round_trips(x):
    assert arguments.parse_float(repr(x)) == x
    assert arguments.parse_float(f"{x:e}") == float(f"{x:e}")


@given(text=st.text(max_size=12))
def test_any_argument_text_is_a_number_or_a_refusal(text):
    value = arguments.parse_float(text)
    assert isinstance(value, float)
    if not math.isnan(value):
        assert value == float(text) and "_" not in text
    try:
        assert arguments.whole(text) == int(text)
    except argparse.ArgumentTypeError:
        pass
    try:
        assert arguments.integer(text, "--seed", 0) == int(text) >= 0
    except InputError as exc:
        assert "\n" not in str(exc)


@given(n=st.integers(0, 10**30))
def test_an_integer_as_written_round_trips(n):
    assert arguments.integer(str(n), "--seed", 0) == n


def _refused(argv, capsys):
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse
        status = exc.code
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and err[0].startswith("safeshed: error: "), err


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.text(max_size=8), jobs=st.text(max_size=8))
def test_train_arguments_never_a_traceback(tmp_path, capsys, seed, jobs):
    """An unknown method: whatever the seed and workers, refused in one line."""
    _refused(["train", "--method", "no_such_method", f"--seed={seed}", f"--jobs={jobs}",
              "--out", str(tmp_path / "out")], capsys)
    assert not (tmp_path / "out").exists()


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(duration=st.text(max_size=8), start=st.text(max_size=8))
def test_simulate_arguments_never_a_traceback(tmp_path, capsys, duration, start):
    """A duration without a fault bus: whatever the values, refused in one line."""
    _refused(["simulate", f"--duration={duration}", f"--fault-start={start}", "--out",
              str(tmp_path / "r.csv")], capsys)


@pytest.fixture(scope="module")
def case_and_settings():
    from safeshed.case.build import make_case

    config = read_config([DEFAULT])
    return make_case(config), config.simulation


@settings(max_examples=60, deadline=None)
@given(bus=st.text(max_size=6), duration=st.text(max_size=8))
def test_evaluate_fault_arguments_are_a_task_or_one_line(case_and_settings, bus, duration):
    case, simulation = case_and_settings
    try:
        task = evaluate.fault_task(argparse.Namespace(fault_bus=bus, duration=duration), case,
                                  simulation)
    except InputError as exc:
        assert "\n" not in str(exc)
    else:
        assert (task.bus, task.duration_s) == (int(bus), float(duration))
