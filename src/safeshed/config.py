"""Reading the YAML configuration: later files override earlier ones, key by key."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from safeshed.case.tables import read_yaml
from safeshed.errors import InputError


def merge(base: dict, override: dict) -> dict:
    """Deep merge as Snakemake merges ``--configfile``: mappings merge, other values replace."""
    merged = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def load_config(paths: Sequence[str | Path]) -> dict[str, Any]:
    config: dict[str, Any] = {}
    for path in paths:
        data = read_yaml(Path(path))
        if not isinstance(data, dict):
            raise InputError("a configuration file must be a mapping", file=path)
        config = merge(config, data)
    return config
