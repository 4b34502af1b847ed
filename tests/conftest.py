"""Shared fixtures: the project's configuration, checked and typed as the command line and
the workflow's scripts check it, and a private copy of the case tables."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from safeshed.config import Config, config_from_sections, read_config

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args: str | Path, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    """``python -m safeshed.cli ARGS`` in ``cwd``, its output captured as text."""
    return subprocess.run([sys.executable, "-m", "safeshed.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd)


def one_line_error(result: subprocess.CompletedProcess, *needles: str,
                   nothing_in: Path | None = None) -> str:
    """Exit status 2, one line on stderr holding every needle, nothing on stdout; with
    ``nothing_in``, nothing written in that folder. The line."""
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("safeshed: error: "), result.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert result.stdout == ""
    if nothing_in is not None:
        assert list(nothing_in.iterdir()) == [], "a refused command wrote files"
    return lines[0]


def checked(mapping: dict, source: str = "test configuration") -> Config:
    """The Config of a mapping a test made (an edited ``project_config.as_dict()``)."""
    return config_from_sections(mapping, source)


@pytest.fixture(scope="session")
def project_config() -> Config:
    return read_config([ROOT / "config" / "config.yaml"])


@pytest.fixture
def case_config(project_config, tmp_path) -> dict:
    """The default configuration's mapping with its case tables copied to ``tmp_path/tables``
    (edit it, then ``checked``)."""
    tables = tmp_path / "tables"
    shutil.copytree(project_config.case.tables_dir, tables)
    config = project_config.as_dict()
    config["case"]["tables_dir"] = str(tables)
    return config
