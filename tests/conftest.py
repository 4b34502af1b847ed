"""Shared fixtures: the project's configuration and a private copy of the case tables."""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import pytest

from safeshed.config import load_config

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def project_config() -> dict:
    return load_config([ROOT / "config" / "config.yaml"])


@pytest.fixture
def case_config(project_config, tmp_path) -> dict:
    """The default configuration with its case tables copied to ``tmp_path/tables``."""
    tables = tmp_path / "tables"
    shutil.copytree(ROOT / project_config["case"]["tables_dir"], tables)
    config = copy.deepcopy(project_config)
    config["case"]["tables_dir"] = str(tables)
    return config
