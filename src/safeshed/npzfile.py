"""Files of named arrays plus a JSON document (numpy .npz, no pickling), written atomically.

The project's binary artifacts (the case, ARS checkpoints, policies) are all of this form;
each names its own ``format`` in the JSON document so that one kind is never read as another.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from safeshed.atomic import atomic_path
from safeshed.errors import InputError


def save_npz(path: str | Path, arrays: dict[str, np.ndarray], meta: dict) -> None:
    with atomic_path(path) as tmp:
        with tmp.open("wb") as handle:
            np.savez(handle, **arrays, meta_json=np.array(json.dumps(meta, sort_keys=True)))


def load_npz(path: str | Path, what: str, fmt: str, keys: tuple[str, ...] = (),
             fix: str | None = None) -> tuple[dict[str, np.ndarray], dict]:
    """Arrays and JSON document of ``path``, which must be a ``fmt`` file holding ``keys``;
    anything else (missing, damaged, of another kind) is an InputError naming ``what``.
    ``fix`` is what to do about a file that is there but unusable (by default only a damaged
    file's error says: delete it and rerun)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{what} not found", file=path)
    hint = f"; {fix}" if fix else ""
    with path.open("rb") as handle:
        zipped = handle.read(2) == b"PK"
    if not zipped:  # a text file, or another binary (numpy's word would be pickle)
        raise InputError(f"not a {what} (.npz){hint}", file=path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
        meta = json.loads(str(arrays.pop("meta_json")))
    except Exception as exc:  # a damaged zip or entry: any of numpy's, zipfile's or json's
        hint = hint or "; delete it (or move it aside) and rerun to make it again from the start"
        raise InputError(f"not a readable {what} ({exc}){hint}", file=path) from None
    if not isinstance(meta, dict) or meta.get("format") != fmt:
        found = meta.get("format") if isinstance(meta, dict) else None
        raise InputError(f"not a {what}{hint}", file=path, field="format", value=found)
    missing = [key for key in keys if key not in arrays]
    if missing:
        raise InputError(f"{what} lacks the arrays {missing}{hint}", file=path)
    return arrays, meta
