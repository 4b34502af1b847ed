"""The ``safeshed`` command line, run as a user runs it."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from conftest import ROOT


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "safeshed.cli", *args], capture_output=True,
                          text=True, cwd=ROOT)


def test_help_lists_commands():
    result = run("--help")
    assert result.returncode == 0
    assert "build-case" in result.stdout


def test_build_case(tmp_path):
    out = tmp_path / "case.npz"
    result = run("build-case", "--config", "config/config.yaml", "--out", str(out),
                 "--bus-report", str(tmp_path / "b.csv"), "--gen-report", str(tmp_path / "g.csv"))
    assert result.returncode == 0, result.stderr
    assert "43 buses" in result.stdout and out.is_file()
    header, *rows = (tmp_path / "b.csv").read_text().splitlines()
    assert header.startswith("bus,type,v_pu,angle_deg")
    assert len(rows) == 43


def test_bad_config_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("case:\n  motor_share: 2.0\n")
    result = run("build-case", "--config", "config/config.yaml", "--config", str(bad), "--out",
                 str(tmp_path / "c.npz"), "--bus-report", str(tmp_path / "b.csv"),
                 "--gen-report", str(tmp_path / "g.csv"))
    assert result.returncode == 2
    # the file the bad value came from, not config/config.yaml
    assert f"{bad}, field 'case.motor_share', value 2.0: must lie in [0, 1]" in result.stderr
    assert not (tmp_path / "c.npz").exists()


def test_export_psse_writes_raw_and_dyr(tmp_path):
    raw, dyr = tmp_path / "case.raw", tmp_path / "case.dyr"
    result = run("export-psse", "--raw", str(raw), "--dyr", str(dyr))
    assert result.returncode == 0, result.stderr
    assert raw.read_text().splitlines()[-1].strip() == "Q"
    assert dyr.read_text().count("'ACMTBLU1'") == 3
    result = run("export-psse", "--raw", str(raw), "--dyr", str(dyr), "--motors-as-static")
    assert result.returncode == 0 and "'ACMTBLU1'" not in dyr.read_text()


def test_step_convergence_prints_one_row_per_step():
    result = run("step-convergence", "--no-motors", "--horizon", "1.3", "--steps", "0.01",
                 "0.005", "--reference", "0.0025")
    assert result.returncode == 0, result.stderr
    rows = [line.split() for line in result.stdout.splitlines()[2:]]
    assert [(r[0], r[1]) for r in rows] == [("off", "10"), ("off", "5")]
    assert float(rows[0][2]) > float(rows[1][2]) > 0.0


def test_step_convergence_takes_the_motor_logic():
    """The convergent logic: 5 ms against 2.5 ms on the first 0.25 s after clearing."""
    errors = {}
    for logic in ("per_step", "convergent"):
        result = run("step-convergence", "--motor-logic", logic, "--horizon", "1.4", "--steps",
                     "0.005", "--reference", "0.0025")
        assert result.returncode == 0, result.stderr
        errors[logic] = float(result.stdout.splitlines()[2].split()[2])
    assert errors["convergent"] < errors["per_step"]


def test_step_convergence_bad_step_is_a_clear_error():
    result = run("step-convergence", "--no-motors", "--horizon", "1.1", "--duration", "0.05",
                 "--steps", "0.003", "--reference", "0.002")
    assert result.returncode == 2
    # the flag, not a key of the configuration; nothing printed before the error
    assert result.stderr == ("safeshed: error: argument --steps, value 0.003: must be a whole "
                             "multiple of the reference step 0.002 s\n")
    assert result.stdout == ""


def _rejects(tmp_path, args, pattern, cwd=ROOT):
    """``args`` (with {out} for a file under tmp_path/out) fail with exit status 2 and a
    one-line error matching ``pattern``, and nothing is written."""
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "safeshed.cli",
                             *(a.format(out=out, tmp=tmp_path) for a in args)],
                            capture_output=True, text=True, cwd=cwd)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("safeshed: error: "), result.stderr
    assert re.search(pattern, lines[0]), lines[0]
    assert not out.exists(), "a rejected command wrote files"
    return lines[0]


SIMULATE = ["simulate", "--out", "{out}/run.csv", "--summary-json", "{out}/run.json"]


@pytest.mark.parametrize("extra, pattern", [
    (["--fault-bus", "4", "--duration", "-0.15"],
     r"argument --duration, value -0\.15: must be a finite"),
    (["--fault-bus", "4", "--duration", "nan"], r"argument --duration, value nan"),
    (["--fault-bus", "4", "--duration", "inf"], r"argument --duration, value inf"),
    (["--fault-bus", "4", "--duration", "20"], r"argument --duration, value 20\.0: .*\[0, 9\]"),
    (["--fault-bus", "4", "--duration", "0.1234"], r"--duration = 0\.1234 s is not a whole number"),
    (["--fault-bus", "4", "--fault-start", "-1"],
     r"^safeshed: error: --fault-start, field 'simulation\.fault\.start_s', value -1\.0: "
     r"must be >= 0"),
    (["--fault-bus", "4", "--fault-start", "12"], r"--fault-start, .*before the end of the run"),
    (["--fault-bus", "4", "--fault-x", "-0.01"],
     r"--fault-x, field 'simulation\.fault\.x_pu', value -0\.01"),
    (["--fault-bus", "4", "--fault-x", "0", "--fault-r", "0"], r"r_pu or x_pu > 0"),
    (["--step", "0"], r"--step, field 'simulation\.step_s', value 0\.0: must lie in \(0, 0\.1\]"),
    (["--horizon", "0"],
     r"--horizon, field 'simulation\.horizon_s', value 0\.0: must lie in \(0, 60\]"),
    (["--horizon", "1e7"], r"--horizon, field 'simulation\.horizon_s', value 10000000\.0"),
    (["--fault-bus", "999", "--duration", "0.15"],
     r"argument --fault-bus, value 999: is not a bus of the case; its buses are \[1, 2, "),
])
def test_simulate_rejects_bad_arguments(tmp_path, extra, pattern):
    _rejects(tmp_path, [*SIMULATE, *extra], pattern)


def test_simulate_rejects_typos_in_an_override_file(tmp_path):
    for text, key in (("simulaton:\n  step_s: 0.01\n", "simulaton"),
                      ("simulation:\n  step: 0.01\n", "simulation.step")):
        bad = tmp_path / "typo.yaml"
        bad.write_text(text)
        _rejects(tmp_path, [*SIMULATE, "--config", "config/config.yaml", "--config", str(bad)],
                 rf"^safeshed: error: {re.escape(str(bad))}, field '{re.escape(key)}': unknown key")


@pytest.mark.parametrize("args, pattern", [
    (["export-psse", "--raw", "{out}/case.x", "--dyr", "{out}/case.x"],
     r"argument --dyr, value '.*case\.x': is also the file of --raw"),
    (["simulate", "--out", "{tmp}"], r"argument --out, value '.*': is a folder"),
    (["simulate", "--config", "{tmp}/c.yaml", "--out", "{tmp}/c.yaml"],
     r"argument --out, .* is also the file of --config"),
    (["build-case", "--out", "{out}/c.npz", "--bus-report", "{tmp}/file/b.csv", "--gen-report",
      "{out}/g.csv"], r"argument --bus-report, .*cannot be written: Not a directory \(.*file\)"),
    (["cct", "--max", "0"],
     r"argument --max, value 0\.0: must be a finite number in \[0\.005, 9\]"),
    (["cct", "--max", "nan"], r"argument --max, value nan"),
    (["cct", "--buses", "4", "999"], r"argument --buses, value 999: is not a bus of the case"),
    (["step-convergence", "--steps", "0"], r"argument --steps, value 0\.0"),
    (["step-convergence", "--reference", "-1"], r"argument --reference, value -1\.0"),
    (["step-convergence", "--fault-bus", "999"], r"argument --fault-bus, value 999"),
])
def test_other_commands_reject_bad_arguments(tmp_path, args, pattern):
    (tmp_path / "file").write_text("a file where a folder should be")
    (tmp_path / "c.yaml").write_text((ROOT / "config" / "config.yaml").read_text())
    _rejects(tmp_path, args, pattern)


def test_a_case_error_names_the_override_file(tmp_path):
    """Found while building the case, after the schema: still named by the file of the key."""
    bad = tmp_path / "centre.yaml"
    bad.write_text("case:\n  load_centre:\n    buses:\n"
                   "      - {bus: 400, load_bus: 504, move_load: true}\n")
    _rejects(tmp_path, ["export-psse", "--config", "config/config.yaml", "--config", str(bad),
                        "--raw", "{out}/c.raw", "--dyr", "{out}/c.dyr"],
             rf"^safeshed: error: {re.escape(str(bad))}, field 'case\.load_centre\.buses\[0\]"
             rf"\.bus', value 400: is not a bus of the case tables")


def test_runs_from_any_working_directory(tmp_path):
    """Without --config the project's configuration and case tables are found from /tmp."""
    out = tmp_path / "run.csv"
    result = subprocess.run([sys.executable, "-m", "safeshed.cli", "simulate", "--no-motors",
                             "--horizon", "1.05", "--out", str(out)], capture_output=True,
                            text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "status ok" in result.stdout and out.is_file()
