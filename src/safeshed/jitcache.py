"""Numba's on-disk cache of compiled code, in a directory named by a hash of the package source.

Numba revalidates a cached function against its own file's time stamp and size only, but the
compiled code embeds the functions it calls from other files: after an edit of
``sim/integrator.py``, a cached training episode (``rl.fast``) went on running the old simulator.
Keyed by a hash of every module of the package, the cache is rebuilt after any change to the
code, and a cache is only ever used with the source that made it.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from pathlib import Path

import numba

PACKAGE_DIR = Path(__file__).resolve().parent
_PREFIX = "safeshed-"
_KEEP_VERSIONS = 3


def source_hash(package_dir: Path) -> str:
    """SHA-256 (hex) over the relative path and content of every ``.py`` file under
    package_dir, in sorted order."""
    digest = hashlib.sha256()
    for path in sorted(package_dir.rglob("*.py")):
        digest.update(path.relative_to(package_dir).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def configure(package_dir: Path = PACKAGE_DIR) -> Path:
    """Point Numba's cache at ``<root>/safeshed-<source hash>`` and return that directory.

    The root is ``$NUMBA_CACHE_DIR`` when set; else ``__pycache__/numba`` inside the package,
    or ``$XDG_CACHE_HOME/safeshed/numba`` (default ``~/.cache``) when the package's folder
    cannot be written (a read-only install). In the last two, only the caches of the few
    versions configured last are kept (a job still running the code from before an edit
    keeps its own); a root set by the user may serve other projects and is left alone. Must
    run before the first ``cache=True`` function is defined: the package's ``__init__`` does.
    """
    name = f"{_PREFIX}{source_hash(package_dir)[:16]}"
    user_root = os.environ.get("NUMBA_CACHE_DIR")
    xdg = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    roots = [Path(user_root)] if user_root else [package_dir / "__pycache__" / "numba",
                                                 Path(xdg) / "safeshed" / "numba"]
    for root in roots:
        current = root / name
        if _writable(current):
            break
    else:
        raise OSError(f"safeshed: no writable folder for Numba's cache (tried "
                      f"{', '.join(map(str, roots))}); set NUMBA_CACHE_DIR")
    if not user_root:
        try:
            os.utime(current)
            versions = sorted(root.glob(f"{_PREFIX}*"), key=lambda p: p.stat().st_mtime,
                              reverse=True)
        except OSError:  # another user's cache being pruned at the same time: prune later
            versions = []
        for stale in versions[_KEEP_VERSIONS:]:
            if stale != current:
                shutil.rmtree(stale, ignore_errors=True)
    numba.config.CACHE_DIR = str(current)
    return current


def is_warm() -> bool:
    """Whether Numba's cache of this source holds compiled code (an index file): if not, the
    first simulation compiles the simulator."""
    return any(Path(numba.config.CACHE_DIR).rglob("*.nbi"))


def _writable(folder: Path) -> bool:
    """Whether files can be made in ``folder`` (made if missing), found by making one: a
    folder that exists may belong to another user (a shared install built by its owner)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
        return True
    except OSError:
        return False
