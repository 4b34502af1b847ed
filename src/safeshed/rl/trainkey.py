"""The training key: a SHA-256 of everything that decides a training's bits, and nothing else.

A published training (safeshed.rl.publish) is reused only under its key, so the key must
change with anything that can change the policy or the log, and should not change with
anything else (a figure, the paper, the command line, the evaluation, the docs). It holds:

- the configuration values the training reads, as parsed (the checked mapping's sections,
  canonical JSON; not the parser's source): case, simulation, envelope, reward, the
  environment as the method trains in it (``Config.for_method``), and the method's ARS
  settings with the seed (not ``checkpoint_every``: when a checkpoint is written changes
  nothing, tests/rl/test_checkpoint.py);
- the typed settings the training receives, made of those sections by the settings modules
  (``settings``: the case spec but its ``tables_dir``, the simulation settings, the
  envelope, the reward spec, the method's environment settings; the ARS settings above are
  typed already). The modules that make them are in ``KEYED``; safeshed.config only reads,
  merges and checks the files and calls them, so its source is not in the key. The case
  spec's ``tables_dir`` is where the tables are, an absolute path that differs with the
  working directory: the mapping holds it as configured and ``case_sha256`` what was read;
- the tasks, in their order (the log has a column per task);
- the SHA-256 of the case artifact's bytes (``case_sha256``);
- the SHA-256 of every module in ``KEYED`` (one entry per file, so that a stale key names the
  module that changed); every other module a training imports is in ``EXEMPT``, with its
  reason (tests/rl/test_trainkey.py runs a training and holds the two lists to what it
  imports);
- the platform class of docs/reproducibility.md and the versions of the numerical packages
  (``PACKAGES``): on a platform that does not give the same bits, a key differs.

Where the rollouts run (``parallel``, the number of workers) is not in it: the results do not
depend on it (tests/rl/test_training.py, tests/test_same_bits.py).

The checkpoint's key (safeshed.rl.ars.checkpoint_key) is made of the same document without
the number of iterations, so that a longer run resumes a shorter one.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import platform
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from safeshed.hashing import file_sha256
from safeshed.jitcache import PACKAGE_DIR

if TYPE_CHECKING:
    from safeshed.config import Config
    from safeshed.rl.ars import ARSArgs
    from safeshed.rl.env import Task

KEY_FORMAT = "safeshed-training-key"
KEY_VERSION = 2
SHORT = 12  # characters of a short key

# The configuration sections a training reads (the environment as the method's).
SECTIONS = ("case", "simulation", "envelope", "reward", "environment")
# ARS settings that do not decide the bits.
NOT_KEYED_ARGS = ("checkpoint_every",)

# The modules whose source decides a training's bits (paths under src/safeshed/).
KEYED = (
    "__init__.py",  # Numba's settings (SVML off) before anything compiles
    "linalg.py",
    "npzfile.py",  # the checkpoint a training resumes from
    "envelope.py",  # the voltage-recovery envelope of the reward and the safety function
    "yamlfile.py",  # how the case's YAML tables are read
    "case/__init__.py", "case/artifact.py", "case/build.py", "case/dynamics.py",
    "case/network.py", "case/powerflow.py", "case/tables.py", "case/ybus.py",
    "settings/__init__.py", "settings/ars.py", "settings/case.py", "settings/environment.py",
    "settings/reward.py", "settings/simulation.py",
    "sim/__init__.py", "sim/acmotor.py", "sim/assemble.py", "sim/blocks.py",
    "sim/exciters.py", "sim/exdc1.py", "sim/gensal.py", "sim/governors.py",
    "sim/integrator.py", "sim/machines.py", "sim/model.py", "sim/network.py",
    "sim/simulator.py", "sim/wsieg1.py",
    "rl/__init__.py", "rl/ars.py", "rl/env.py", "rl/episode.py", "rl/fast.py",
    "rl/policy.py", "rl/problem.py", "rl/reward.py", "rl/training.py",
)

# The modules a training imports whose source does not decide its bits, each with why.
EXEMPT = {
    "config.py": ("reads, merges and schema-checks the configuration and calls the KEYED "
                  "settings modules that build each setting a training receives; the "
                  "mapping and those settings are in the key"),
    "errors.py": "the messages of refused inputs; a training that runs raised none",
    "atomic.py": "writes files in one step; the bytes written are the callers'",
    "hashing.py": "hashes files for the keys; a change of it changes the keys it makes",
    "jitcache.py": "where Numba caches compiled code, keyed on the whole source",
    "manifest.py": "records the commit (git), which a policy holds beside its arrays",
    "rl/trainkey.py": "makes this key; what it covers is the key document itself",
    "rl/publish.py": "publishes and reuses trainings under the key; trains nothing",
    # the configuration's parser makes the settings of these sections; a training runs none
    # of their code
    "settings/feasibility.py": "the feasibility search's settings (parsed)",
    "settings/sensitivity.py": "the sensitivity study's settings (parsed)",
    "settings/uvls.py": "the UVLS baseline's stages (parsed)",
}
# Packages exempt as a whole (every module under them), each with why.
EXEMPT_PACKAGES = {
    "cli/": "the command line: its arguments, then safeshed.rl.training",
}

# The packages whose code computes the numbers (their versions are pinned in pyproject.toml).
PACKAGES = ("numpy", "scipy", "numba", "llvmlite")


def module_hashes(package_dir: Path = PACKAGE_DIR) -> dict[str, str]:
    """SHA-256 of each module of ``KEYED``, by its path under the package."""
    return {name: file_sha256(package_dir / name) for name in KEYED}


def platform_class(info: dict | None = None) -> str:
    """The platform class of docs/reproducibility.md: 'x86_64-avx2-fma-glibc<version>', on
    which every processor gives the same bits (the version, because the compiled code calls
    the C library's exp, pow, sin and cos, whose last bits a new release may change);
    elsewhere the machine, system, C library and processor, on which only that processor is
    known to (``info``: safeshed.manifest.numerical_platform)."""
    from safeshed.manifest import numerical_platform

    info = numerical_platform() if info is None else info
    if info["machine"] == "x86_64" and info["avx2_fma"] and info["libc"].startswith("glibc"):
        return "x86_64-avx2-fma-" + info["libc"].replace(" ", "")
    libc = info["libc"] or "no libc"
    return f"{platform.system()}-{info['machine']}-{libc}-{info['cpu']}"


def package_versions() -> dict[str, str | None]:
    from safeshed.manifest import package_versions as installed

    return installed(PACKAGES)


def case_sha256(config: Config, case_file: Path | None = None) -> str:
    """SHA-256 of the case artifact: of ``case_file`` (the workflow's build_case wrote it),
    else of the artifact ``config`` builds (the bytes build_case writes: the same function)."""
    if case_file is not None:
        return file_sha256(case_file)
    from safeshed.case.artifact import save_case
    from safeshed.case.build import make_case

    with tempfile.TemporaryDirectory(prefix="safeshed-case-") as folder:
        path = Path(folder) / "case.npz"
        with config.located():
            save_case(make_case(config), path)
        return file_sha256(path)


def typed_settings(config: Config) -> dict:
    """The typed settings of ``SECTIONS`` that a training receives, as JSON values: the case
    spec without its ``tables_dir`` (where the tables are: it differs with the working
    directory; the mapping holds the path as configured, ``case_sha256`` what was read)."""
    case = dataclasses.asdict(config.case)
    del case["tables_dir"]
    return {"case": case, **{name: dataclasses.asdict(getattr(config, name))
                             for name in SECTIONS if name != "case"}}


def problem_document(config: Config, tasks: list[Task], case_hash: str) -> dict:
    """Everything of the key but the ARS settings. ``config``: the method's
    (``Config.for_method``), holding at least ``SECTIONS``."""
    data = config.as_dict()
    return {"format": KEY_FORMAT, "version": KEY_VERSION,
            "config": {name: data[name] for name in SECTIONS},
            "settings": typed_settings(config),
            "tasks": [dataclasses.asdict(t) for t in tasks],
            "case_sha256": case_hash,
            "modules_sha256": module_hashes(),
            "platform": platform_class(),
            "packages": package_versions()}


def key_document(args: ARSArgs, problem: dict) -> dict:
    """The whole document the training key hashes: the ARS settings and ``problem``."""
    ars = {k: v for k, v in dataclasses.asdict(args).items() if k not in NOT_KEYED_ARGS}
    return {**problem, "ars": ars}


def digest(document: dict) -> str:
    """SHA-256 of a document's canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(document, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def method_document(config: Config, method: str, seed: int, tasks: list[Task],
                    case_hash: str) -> dict:
    """The key document of training ``method`` with ``seed`` on ``tasks`` under ``config``
    (the run's configuration; the method's environment is applied here)."""
    args = config.ars_args(method, seed)
    return key_document(args, problem_document(config.for_method(method), tasks, case_hash))


def differences(ours: dict, theirs: dict, prefix: str = "") -> list[str]:
    """The fields (dotted paths) where two key documents differ."""
    if isinstance(ours, dict) and isinstance(theirs, dict):
        out = []
        for key in sorted(set(ours) | set(theirs)):
            out += differences(ours.get(key), theirs.get(key), f"{prefix}{key}.")
        return out
    return [] if ours == theirs else [prefix.rstrip(".")]
