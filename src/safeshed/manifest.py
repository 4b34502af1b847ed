"""The manifest of a run's figures: how they were made (the commit of the checkout and
whether its code differed from it, for the figures and for every training job, the whole
configuration and its hash, versions, the processor and C library, the script of each
figure, the jobs' wall time and memory), written next to them."""

from __future__ import annotations

import datetime
import hashlib
import json
import platform
import subprocess
from importlib import metadata
from pathlib import Path

import pandas as pd

from safeshed.atomic import write_text
from safeshed.hashing import file_sha256

CODE = ("src", "workflow", "Snakefile", "config", "paper/replication.typ", "pyproject.toml",
        "requirements")
PACKAGES = ("safeshed", "numpy", "scipy", "numba", "joblib", "matplotlib", "pandas",
            "snakemake", "gymnasium", "typst")


def git_state(root: Path = Path(".")) -> dict:
    """The commit the checkout at ``root`` (the project folder, where the workflow runs) is
    at, and whether its code or configuration (CODE) differ from that commit. The run's own
    outputs (figures, paper) are tracked and rewritten by it, so they do not count. Where git
    cannot tell, as in an unpacked tarball, commit and dirty are null and ``unknown_because``
    says why."""
    root = Path(root).resolve()

    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                              check=True, timeout=30).stdout.strip()

    try:
        top = Path(git("rev-parse", "--show-toplevel")).resolve()
        if top != root:
            return _unknown(f"{root} is not the top of a git checkout (git finds {top})")
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--", *CODE))
    except FileNotFoundError:
        return _unknown("git is not installed")
    except subprocess.TimeoutExpired:
        return _unknown("git did not answer within 30 s")
    except subprocess.CalledProcessError as error:
        message = (error.stderr or "").strip().splitlines()
        return _unknown(f"not a git checkout ({message[0] if message else 'git failed'})")
    return {"commit": commit, "dirty": dirty, "unknown_because": None}


def _unknown(reason: str) -> dict:
    return {"commit": None, "dirty": None, "unknown_because": reason}


def _cpuinfo_fields(cpuinfo: Path) -> dict[str, str]:
    """The fields of the first processor in ``cpuinfo`` (Linux); none when it is unreadable."""
    try:
        text = cpuinfo.read_text()
    except OSError:
        return {}
    fields: dict[str, str] = {}
    for line in text.splitlines():
        if not line.strip():  # the first processor's block ends
            break
        key, _, value = line.partition(":")
        fields.setdefault(key.strip(), value.strip())
    return fields


def numerical_platform(cpuinfo: Path = Path("/proc/cpuinfo")) -> dict:
    """What besides the code and the package versions decides the last bits of the numbers
    (docs/reproducibility.md): the processor, whether it has AVX2 and FMA, and the C
    library, whose maths functions the compiled code calls. On x86-64 with AVX2, FMA and
    glibc, runs give the same bits whatever the processor."""
    fields = _cpuinfo_fields(cpuinfo)
    flags = set(fields.get("flags", "").split())
    libc, libc_version = platform.libc_ver()
    return {"cpu": fields.get("model name") or platform.processor(),
            "machine": platform.machine(),
            "avx2_fma": {"avx2", "fma"} <= flags,
            "libc": f"{libc} {libc_version}".strip()}


def job_times(logs_dir: Path) -> dict:
    """Totals over every job's Snakemake benchmark table under ``logs_dir`` (the last run of
    each job that ran there): wall seconds (summed, so two jobs side by side count twice),
    CPU seconds and the largest RSS of a job's main process, in MB."""
    per_rule: dict[str, float] = {}
    wall = cpu = 0.0
    peak_mb = 0.0
    for path in sorted(Path(logs_dir).rglob("*.benchmark.tsv")):
        table = pd.read_csv(path, sep="\t")
        rule = path.relative_to(logs_dir).parts[0].removesuffix(".benchmark.tsv")
        seconds = float(table["s"].iloc[-1])
        per_rule[rule] = per_rule.get(rule, 0.0) + seconds
        wall += seconds
        cpu += float(pd.to_numeric(table["cpu_time"], errors="coerce").fillna(0).iloc[-1])
        peak_mb = max(peak_mb, float(pd.to_numeric(table["max_rss"], errors="coerce")
                                     .fillna(0).iloc[-1]))
    return {"jobs_wall_s": wall, "jobs_cpu_s": cpu, "peak_rss_mb": peak_mb,
            "wall_s_by_stage": dict(sorted(per_rule.items()))}


def training_commits(params_files: dict[str, Path]) -> dict:
    """The checkout's state each training job ran at, from its params.json (by run name)."""
    out = {}
    for name, path in params_files.items():
        git = json.loads(Path(path).read_text(encoding="utf-8")).get("git")
        out[name] = git or _unknown(f"{path} records no commit (written before it was)")
    return out


def write_manifest(path: Path, config: dict, figures: list[Path], scripts: dict[str, str],
                   paper: Path, logs_dir: Path, trainings: dict[str, Path] | None = None
                   ) -> dict:
    """``trainings``: the params.json of each training run (e.g. ``ars/seed0``), whose jobs
    may have run at other commits than the figures'."""
    versions = package_versions(PACKAGES)
    git = git_state()
    document = {
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "commit": git["commit"],
        "uncommitted_code_changes": git["dirty"],
        "commit_unknown_because": git["unknown_because"],
        "training_commits": training_commits(trainings or {}),
        "config_sha256": hashlib.sha256(json.dumps(config, sort_keys=True).encode()
                                        ).hexdigest(),
        "python": platform.python_version(),
        "machine": platform.machine(),
        "numerical_platform": numerical_platform(),
        "packages": versions,
        "figures": [{"file": Path(f).name, "sha256": file_sha256(f),
                     "script": scripts[Path(f).stem]} for f in figures],
        "paper": {"file": str(paper), "sha256": file_sha256(paper)},
        "jobs": job_times(logs_dir),
        "config": config,
    }
    write_text(path, json.dumps(document, indent=2) + "\n")
    return document


def package_versions(names) -> dict[str, str | None]:
    """The installed version of each distribution in ``names`` (None where not installed)."""
    versions = {}
    for name in names:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions
