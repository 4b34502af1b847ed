"""Reading a YAML file, with errors that say where: the configuration's files
(safeshed.config) and the case's data files (safeshed.case)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from safeshed.errors import InputError


def read_yaml(path: str | Path) -> Any:
    """The document of a YAML file, read as YAML 1.2 (``1e-5`` is a number, ``yes`` a
    string); a key given twice in a mapping is an error, as is anything but a UTF-8 text
    file. Every error is one line naming the file (and the line)."""
    from ruamel.yaml import YAML
    from ruamel.yaml.constructor import DuplicateKeyError
    from ruamel.yaml.error import MarkedYAMLError, YAMLError

    path = Path(path)
    if path.is_dir():
        raise InputError("is a folder; give a YAML file", file=path)
    if not path.is_file():
        raise InputError("file not found", file=path)
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"is not UTF-8 text (byte {exc.start}); give a YAML text file",
                         file=path) from None
    except OSError as exc:
        raise InputError(f"cannot be read: {exc.strerror}", file=path) from None
    try:
        # the pure-Python loader: the same document whether or not a C extension is installed
        return YAML(typ="safe", pure=True).load(text)
    except DuplicateKeyError as exc:
        key = re.match(r'found duplicate key "(.*)" with value', exc.problem or "")
        raise InputError(f"key {key[1] if key else '?'!r} is given twice in one mapping; keep "
                         f"one", file=path, line=exc.problem_mark.line + 1) from None
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        words = " ".join(str(exc.problem or exc.context or "").split())
        raise InputError(f"not valid YAML: {words}", file=path,
                         line=None if mark is None else mark.line + 1) from None
    except (YAMLError, ValueError, RecursionError) as exc:  # reader errors (control chars...)
        raise InputError(f"not valid YAML: {' '.join(str(exc).split())}", file=path) from None
