"""What the command line says is true, it loses nothing, and every bad input is one line
(issue 25): each test runs a command as a user would."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from safeshed.cli.main import main
from safeshed.npzfile import save_npz

from conftest import ROOT, one_line_error
from conftest import run_cli as run

SNAKEMAKE = [sys.executable, "-m", "snakemake", "--cores", "1", "--dry-run"]


def snakemake(*args: str) -> subprocess.CompletedProcess:
    """A dry run of the workflow; its messages (on stdout or stderr) in ``output``."""
    result = subprocess.run([*SNAKEMAKE, *args], capture_output=True, text=True, cwd=ROOT)
    result.output = result.stdout + result.stderr
    return result


def write(path: Path, text: str | bytes) -> Path:
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    return path


def export(tmp_path: Path, *config: Path) -> subprocess.CompletedProcess:
    """export-psse: reads and checks the whole configuration, builds the case, no simulation."""
    flags = [a for c in config for a in ("--config", c)]
    return run("export-psse", *flags, "--raw", tmp_path / "c.raw", "--dyr", tmp_path / "c.dyr")


# -- wrong answers ------------------------------------------------------------------------------

def test_cct_bound_between_steps_is_an_error():
    one_line_error(run("cct", "--buses", "4", "--max", "0.0123"),
                   "--max", "0.0123", "not a whole number of 0.005 s steps")


def test_cct_beyond_the_searched_range_is_a_lower_bound():
    result = run("cct", "--buses", "4", "--max", "0.01", "--no-motors")
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[1].split() == ["4", "off", ">=", "0.010"]


def test_a_horizon_that_ends_before_a_judged_window_is_refused(tmp_path):
    """The issue's run: a 2-s horizon judged the 0.95-pu window (1.5 s after clearing) met."""
    short = write(tmp_path / "short.yaml", "simulation: {horizon_s: 2.0}\n")
    one_line_error(run("evaluate", "--config", short, "--controller", "max_shed", "--fault-bus",
                       "26", "--duration", "0.12"),
                   f"{short}, field 'simulation.horizon_s', value 2.0", "(--duration)",
                   "reward.unstable_after_clearing_s")
    # the workflow and training: the longest configured fault, named with its file
    result = snakemake("--configfile", str(short))
    assert result.returncode != 0
    assert (f"{short}, field 'simulation.horizon_s', value 2.0: must exceed the fault start 1 s "
            f"+ the longest fault 0.28 s (faults.training.durations_s[2], set in "
            f"config/config.yaml)") in result.output
    one_line_error(run("train", "--config", short, "--method", "sars", "--seed", "0", "--out",
                       tmp_path / "out"), "field 'simulation.horizon_s'")
    assert not (tmp_path / "out").exists()


def test_evaluate_reports_loss_of_synchronism():
    result = run("evaluate", "--controller", "no_control", "--fault-bus", "4", "--duration",
                 "0.28")
    assert result.returncode == 0, result.stderr
    assert re.search(r"status ok; LOST SYNCHRONISM at 1\.\d{3} s", result.stdout.splitlines()[0])
    kept = run("evaluate", "--controller", "no_control", "--fault-bus", "4", "--duration", "0")
    assert "kept synchronism" in kept.stdout.splitlines()[0], kept.stderr


def test_the_response_figure_shows_the_whole_run(tmp_path, monkeypatch, capsys):
    from safeshed.figures import style

    drawn = []
    monkeypatch.setattr(style, "save_figure_file", lambda fig, path: drawn.append(fig))
    assert main(["evaluate", "--controller", "no_control", "--fault-bus", "4",
                     "--duration", "0.15", "--plot", str(tmp_path / "r.png")]) == 0
    figure, = drawn
    assert all(ax.get_xlim()[1] == 10.0 for ax in figure.axes)  # the 10-s horizon


# -- nothing lost -------------------------------------------------------------------------------

@pytest.mark.parametrize("out, words", [
    ("/sys/run.csv", "cannot be written"),
    ("{tmp}/a_file/run.csv", "cannot be written: Not a directory"),
    ("", "is empty"),
])
def test_an_output_that_cannot_be_written_is_refused_before_any_work(tmp_path, out, words):
    write(tmp_path / "a_file", "keep")
    out = out.format(tmp=tmp_path)
    for argv in (["simulate", "--fault-bus", "4", "--duration", "0.15", "--out", out],
                 ["evaluate", "--controller", "uvls", "--fault-bus", "4", "--duration", "0.15",
                  "--out", out or ""],
                 ["build-case", "--out", out, "--bus-report", tmp_path / "b.csv",
                  "--gen-report", tmp_path / "g.csv"]):
        one_line_error(run(*argv), "argument --out", words)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


def test_train_out_that_cannot_be_made_is_refused(tmp_path):
    write(tmp_path / "a_file", "keep")
    for out, words in (("/sys/train", "cannot be written"), ("", "is empty"),
                       (tmp_path / "a_file" / "x", "cannot be written")):
        one_line_error(run("train", "--method", "sars", "--seed", "0", "--out", out), words)


def test_evaluate_writes_the_csv_and_the_figure_together_or_neither(tmp_path, monkeypatch,
                                                                    capsys):
    from safeshed.figures import style

    def fail(fig, path):
        raise OSError("disk full")

    monkeypatch.setattr(style, "save_figure_file", fail)
    with pytest.raises(OSError, match="disk full"):
        main(["evaluate", "--controller", "no_control", "--fault-bus", "4", "--duration",
                  "0.15", "--out", str(tmp_path / "t.csv"), "--plot", str(tmp_path / "r.png")])
    assert list(tmp_path.iterdir()) == []


# -- inputs -------------------------------------------------------------------------------------

def test_a_key_given_twice_is_an_error_in_the_command_line_and_the_workflow(tmp_path):
    twice = write(tmp_path / "twice.yaml", "seeds: [0]\nsimulation:\n  step_s: 0.005\n"
                                          "  step_s: 0.01\n")
    message = f"{twice}, line 4: key 'step_s' is given twice in one mapping; keep one"
    one_line_error(export(tmp_path, twice), message)
    result = snakemake("--configfile", str(twice))
    assert result.returncode != 0 and message in result.output


def test_yaml_1_2_numbers_are_numbers(tmp_path):
    numbers = write(tmp_path / "numbers.yaml", "case:\n  power_flow: {tolerance_pu: 1e-5}\n"
                                               "reward: {unstable_reward: -1.0e300}\n")
    result = export(tmp_path, numbers)
    assert result.returncode == 0, result.stderr
    result = snakemake("--configfile", str(numbers))
    assert result.returncode == 0, result.output


@pytest.mark.parametrize("content, words", [
    (b"seeds: [0]\nname: caf\xe9\n", "is not UTF-8 text"),
    (b"\x89PNG\r\n\x1a\n\x00\x00", "is not UTF-8 text"),
    (None, "is a folder; give a YAML file"),
])
def test_a_configuration_that_is_not_text_is_one_line(tmp_path, content, words):
    path = tmp_path / "c.yaml"
    path.mkdir() if content is None else path.write_bytes(content)
    one_line_error(export(tmp_path, path), str(path), words)


@pytest.mark.parametrize("text, key", [
    ("case: {observed_buses: []}\n", "case.observed_buses"),
    ("case: {controlled_buses: []}\n", "case.controlled_buses"),
    ("faults: {training: {buses: [], durations_s: [0.15]}}\n", "faults.training.buses"),
])
def test_an_empty_list_of_buses_is_refused(tmp_path, text, key):
    path = write(tmp_path / "empty.yaml", text)
    one_line_error(export(tmp_path, path), f"{path}, field '{key}'", "needs at least 1")


def test_a_fault_at_a_bus_not_in_the_case_is_refused_with_the_configuration(tmp_path):
    bad = write(tmp_path / "bad.yaml", "faults:\n  training: {buses: [4, 999], "
                                       "durations_s: [0.15]}\n")
    result = snakemake("--configfile", str(bad))
    assert result.returncode != 0
    assert (f"{bad}, field 'faults.training.buses[1]', value 999: is not a bus of the case"
            in result.output)
    one_line_error(run("train", "--config", bad, "--method", "sars", "--seed", "0", "--out",
                       tmp_path / "out"), f"{bad}, field 'faults.training.buses[1]'")


def test_config_is_layered_over_the_projects_configuration(tmp_path):
    """As snakemake --configfile: a file of one key is a whole configuration."""
    partial = write(tmp_path / "partial.yaml", "case: {motor_share: 0.5}\n")
    result = export(tmp_path, partial)
    assert result.returncode == 0, result.stderr
    assert "'ACMTBLU1'" in (tmp_path / "c.dyr").read_text()
    bad = write(tmp_path / "bad.yaml", "case: {motor_share: 2.0}\n")
    one_line_error(export(tmp_path, bad), f"{bad}, field 'case.motor_share'")
    assert "layered over the project's config/config.yaml" in " ".join(
        run("simulate", "--help").stdout.split())


def test_snakemake_config_numbers_in_lists_and_mappings_are_numbers():
    result = snakemake("--configfile", "config/smoke.yaml", "--config", "seeds=[0,1]",
                       "reward={c1: 1e-5}")
    assert result.returncode == 0, result.output


@pytest.mark.parametrize("argv, words", [
    (["simulate", "--duration", "0.15", "--out", "{tmp}/r.csv"],
     ["argument --duration, value 0.15", "give --fault-bus too"]),
    (["step-convergence", "--duration", "3", "--horizon", "2"],
     ["argument --duration, value 3.0", "must be a finite number in [0, 1]"]),
    (["train", "--method", "sars", "--seed", "1_0", "--out", "{tmp}/out"],
     ["argument --seed, value '1_0'", "integer >= 0"]),
    (["cct", "--buses", "1_0"], ["argument --buses", "not an integer: '1_0'"]),
    (["simulate", "--fault-bus", "4", "--duration", "1_0", "--out", "{tmp}/r.csv"],
     ["argument --duration", "not a number: '1_0'"]),
    (["evaluate", "--controller", "uvls", "--fault-bus", "4", "--duration", "0_15"],
     ["argument --duration, value '0_15'"]),
    (["simulate", "--bogus", "--out", "{tmp}/r.csv"], ["unrecognized arguments: --bogus"]),
])
def test_meaningless_arguments_are_refused(tmp_path, argv, words):
    one_line_error(run(*[a.format(tmp=tmp_path) for a in argv]), *words, nothing_in=tmp_path)


def _policy(path: Path, theta=None, std=None, meta=None) -> Path:
    """A policy file of the default configuration's dimensions (70 observations, 3 actions,
    no hidden layer), with what a test breaks in it."""
    meta = {"format": "safeshed-policy", "version": 2, "obs_dim": 70, "act_dim": 3,
            "args": {"hidden": []},
            "environment": {"control_step_s": 0.1, "sample_s": 0.01, "history": 10,
                            "max_shed_per_step": 0.2}} if meta is None else meta
    save_npz(path, {"theta": np.zeros(210) if theta is None else theta,
                    "obs_mean": np.zeros(70), "obs_std": np.ones(70) if std is None else std},
             meta)
    return path


@pytest.mark.parametrize("make, words", [
    (lambda p: _policy(p, theta=np.full(210, np.nan)), ["field 'theta'", "not finite"]),
    (lambda p: _policy(p, std=np.zeros(70)), ["field 'obs_std'", "standard deviation <= 0"]),
    (lambda p: _policy(p, meta={"format": "safeshed-policy"}), ["lacks its metadata"]),
    (lambda p: write(p, "theta: [1, 2, 3]\n"), ["not a policy file (.npz)"]),
    (lambda p: write(p, _policy(p).read_bytes()[:200]), ["policy file", "a training wrote"]),
])
def test_a_bad_policy_file_is_one_true_line(tmp_path, make, words):
    path = make(tmp_path / "policy.npz")
    line = one_line_error(run("evaluate", "--policy", path, "--fault-bus", "4", "--duration",
                              "0.15"), str(path), *words)
    assert "delete it" not in line and "pickle" not in line


def test_interrupted_command_is_one_line_and_exit_130(monkeypatch, capsys, tmp_path):
    from safeshed.studies import run as study

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(study, "simulate_to_files", interrupt)
    assert main(["simulate", "--out", str(tmp_path / "r.csv")]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["safeshed: simulate interrupted; every output is written whole or not at "
                   "all, rerun it to make them"]


def test_a_closed_pipe_ends_quietly():
    """`safeshed ... | head -1`: the reader has gone before the rest is printed."""
    script = ("import sys; from safeshed.cli.main import main; from safeshed import studies\n"
              "import safeshed.studies.run as run\n"
              "def noisy(*a, **k):\n"
              "    for _ in range(100000): print('x' * 80)\n"
              "run.simulate_to_files = noisy\n"
              "sys.exit(main(['simulate', '--out', sys.argv[1]]))\n")
    result = subprocess.run(f"{sys.executable} -c \"{script}\" /tmp/never.csv | head -1",
                            shell=True, capture_output=True, text=True, cwd=ROOT)
    assert result.stdout == "x" * 80 + "\n"
    assert result.stderr == ""


def test_the_first_run_says_it_compiles(monkeypatch, capsys, tmp_path):
    from safeshed import jitcache

    monkeypatch.setattr(jitcache, "is_warm", lambda: False)
    assert main(["simulate", "--no-motors", "--horizon", "1.05", "--out",
                     str(tmp_path / "r.csv")]) == 0
    assert capsys.readouterr().err == ("safeshed: compiling the simulator, first run only, "
                                       "about 2 minutes\n")
