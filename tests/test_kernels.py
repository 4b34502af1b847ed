"""The numerical kernels the workflow pins (safeshed.kernels) and why it pins them."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from safeshed.kernels import (NUMPY_AVX512, PINNED, REQUIRED_CPU_FLAGS, cpu_flags, cpu_model,
                              pin_kernels)

AVX2 = frozenset({"sse2", "avx", "avx2", "fma"})


def test_pins_both_libraries_on_an_avx2_processor():
    environ = {}
    assert pin_kernels(environ, AVX2) == PINNED
    assert environ == {"OPENBLAS_CORETYPE": "Haswell", "NPY_DISABLE_CPU_FEATURES": NUMPY_AVX512}


def test_keeps_a_variable_the_user_set():
    environ = {"OPENBLAS_CORETYPE": "Zen"}
    assert pin_kernels(environ, AVX2) == {"NPY_DISABLE_CPU_FEATURES": NUMPY_AVX512}
    assert environ["OPENBLAS_CORETYPE"] == "Zen"


@pytest.mark.parametrize("flags", [frozenset({"sse2", "avx"}), frozenset({"avx2"}), frozenset()])
def test_leaves_a_processor_without_avx2_and_fma_alone(flags):
    environ = {}
    assert pin_kernels(environ, flags) == {} and environ == {}


def test_reads_the_flags_of_proc_cpuinfo(tmp_path):
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nmodel name\t: X\nflags\t\t: fpu sse2 avx2 fma\n\n"
                    "processor\t: 1\nflags\t\t: fpu sse2 avx2 fma\n")
    assert cpu_flags(info) == {"fpu", "sse2", "avx2", "fma"}
    assert cpu_model(info) == "X"
    assert cpu_flags(tmp_path / "absent") == frozenset()


# Hashes of numbers that pass through OpenBLAS or NumPy's dispatched loops: the power flow's
# voltages, a faulted simulation (the inverse at clearing) and policy outputs (matmul, tanh).
PROBE = """
import hashlib, json, numpy as np
from safeshed.case.build import make_case
from safeshed.config import load_config
from safeshed.manifest import numerical_platform
from safeshed.rl.policy import act
from safeshed.sim.settings import parse_settings
from safeshed.sim.simulator import Fault, Simulator
h = lambda a: hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()
config = load_config(["config/config.yaml"])
case = make_case(config)
trajectory = Simulator(case, parse_settings(config)).simulate(Fault(4, 0.15, 1.0), horizon_s=2.0)
rng = np.random.default_rng(0)
theta, x = rng.normal(size=16 * 30 + 3 * 16), rng.normal(size=30)
outputs = [act(theta * k, [(16, 30), (3, 16)], x * k, True) for k in np.linspace(0.1, 3, 50)]
print(json.dumps({"v0": h(case.v0), "v": h(trajectory.v), "act": h(np.stack(outputs)),
                  "blas": sorted({b["kernels"] for b in numerical_platform()["blas"]})}))
"""


def probe(**variables: str) -> dict:
    environ = {k: v for k, v in os.environ.items() if k not in PINNED}
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                          cwd=ROOT, env={**environ, **variables})
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.skipif(not REQUIRED_CPU_FLAGS <= cpu_flags() or "avx512f" in cpu_flags(),
                    reason="needs an x86-64 processor with AVX2 and FMA and without AVX-512")
def test_on_an_avx2_processor_the_pin_changes_no_number_and_another_kernel_does():
    own = probe()
    pinned = probe(**PINNED)
    # OpenBLAS's kernels for pre-AVX processors: what another processor could have chosen
    other = probe(OPENBLAS_CORETYPE="Nehalem")
    assert own["blas"] == pinned["blas"] == ["Haswell"] and other["blas"] == ["Nehalem"]
    assert pinned == own
    assert other["v0"] != own["v0"] and other["v"] != own["v"] and other["act"] != own["act"]
