"""One set of numerical kernels on every x86-64 processor with AVX2 and FMA.

OpenBLAS chooses its kernels for the processor when it is loaded, and NumPy chooses the SIMD
loops of some functions (complex multiplication and absolute value, tanh) the same way; two
processors' kernels can round differently in the last bit, and training amplifies that into
different policies (README, "Reproducing on another machine"). The workflow therefore sets
two environment variables for its jobs, which the libraries read when they load:
``OPENBLAS_CORETYPE=Haswell``, the kernels OpenBLAS itself picks on AVX2 processors, Intel
and AMD, and ``NPY_DISABLE_CPU_FEATURES`` with NumPy's AVX-512 targets, so an AVX-512
processor takes the loops an AVX2 processor takes. On an AVX2 processor the pin changes
nothing. A processor without AVX2 and FMA cannot run these kernels and is left as it is.
"""

from __future__ import annotations

import os
import platform
from collections.abc import MutableMapping
from pathlib import Path

REQUIRED_CPU_FLAGS = frozenset({"avx2", "fma"})
# NumPy's names of its AVX-512 dispatch targets (numpy.show_config(), 'SIMD Extensions').
NUMPY_AVX512 = ("AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL "
                "AVX512_ICL AVX512_SPR")
PINNED = {"OPENBLAS_CORETYPE": "Haswell", "NPY_DISABLE_CPU_FEATURES": NUMPY_AVX512}
CPUINFO = Path("/proc/cpuinfo")


def _cpuinfo_field(name: str, cpuinfo: Path) -> str | None:
    """The value of field ``name`` for the first processor in ``cpuinfo`` (Linux), if any."""
    try:
        text = cpuinfo.read_text()
    except OSError:
        return None
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == name:
            return value.strip()
    return None


def cpu_flags(cpuinfo: Path = CPUINFO) -> frozenset[str]:
    """The processor's feature flags; empty where they cannot be read."""
    return frozenset((_cpuinfo_field("flags", cpuinfo) or "").split())


def cpu_model(cpuinfo: Path = CPUINFO) -> str:
    """The processor's model name, or what ``platform`` knows of it."""
    return _cpuinfo_field("model name", cpuinfo) or platform.processor()


def pin_kernels(environ: MutableMapping[str, str] = os.environ,
                flags: frozenset[str] | None = None) -> dict[str, str]:
    """Set PINNED in ``environ`` for processes started after this call, where the processor
    can run the pinned kernels; a variable the user has set already is kept. Returns what
    was set."""
    flags = cpu_flags() if flags is None else flags
    if not REQUIRED_CPU_FLAGS <= flags:
        return {}
    added = {name: value for name, value in PINNED.items() if name not in environ}
    environ.update(added)
    return added
