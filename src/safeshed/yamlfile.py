"""Reading a YAML file, with errors that say where: the configuration's files
(safeshed.config) and the case's data files (safeshed.case)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from safeshed.errors import InputError


def read_yaml(path: Path) -> Any:
    if not path.is_file():
        raise InputError("file not found", file=path)
    try:
        with path.open(encoding="utf-8-sig") as handle:
            return yaml.safe_load(handle)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = None if mark is None else mark.line + 1
        raise InputError(f"not valid YAML: {exc}", file=path, line=line) from None
