"""Published trainings: a training's outputs kept in the repository under its key, and reused.

A published training is the folder ``<paper_data_dir>/trainings/<case>/<method>/seed<seed>/``
(``published_dir``) holding the training's ``policy.npz``, ``training_log.csv`` and
``params.json`` as the training wrote them, and ``PUBLISHED.json``: the training key
(safeshed.rl.trainkey), its short form, the commit the training ran at, the platform class,
the configuration files it was checked against and the SHA-256 of each file.

- ``safeshed publish --run FOLDER`` publishes the training in FOLDER (a train rule's or
  ``safeshed train``'s output folder) if its key is the one the present code and configuration
  give, all of its files or none; otherwise it exits 2 naming the differing fields.
- The train rule and ``safeshed train`` reuse a published training whose key equals theirs
  (a byte copy, logged with the path and the short key), and train otherwise; a published
  training of another key is never used. ``training.reuse_published: false`` or
  ``safeshed train --retrain`` trains from scratch.
- ``safeshed check-published`` (CI) recomputes every published training's key; with
  ``--retrain`` it also trains the figure seed of the safe method again from scratch and
  requires its policy bit for bit, and its log in every column but the timings.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from safeshed.atomic import atomic_path, write_text
from safeshed.errors import InputError
from safeshed.hashing import file_sha256
from safeshed.rl.trainkey import SHORT, case_sha256, differences, digest, method_document

if TYPE_CHECKING:
    from safeshed.config import Config
    from safeshed.rl.env import Task

FILES = ("policy.npz", "training_log.csv", "params.json")
RECORD = "PUBLISHED.json"
RECORD_FORMAT = "safeshed-published-training"
TRAININGS = "trainings"
TIMING_COLUMNS = ("rollouts_per_s",)  # of the log: wall-clock, not results
POLICY_ARRAYS = ("theta", "obs_mean", "obs_std")
NOT_RESULTS = ("git",)  # of the policy's metadata and params.json: where it ran, not what

logger = logging.getLogger("safeshed.publish")


# -- where ---------------------------------------------------------------------------------

def _from_project(path: str) -> Path:
    """``path`` of the configuration: a relative one is taken from the project folder."""
    from safeshed.config import find_project

    path, project = Path(path), find_project()
    return path if path.is_absolute() or project is None else project / path


def published_root(config: Config) -> Path:
    return _from_project(config.as_dict()["paper_data_dir"]) / TRAININGS


def published_dir(config: Config, method: str, seed: int) -> Path:
    return published_root(config) / config.case.name / method / f"seed{seed}"


def reuse_setting(config: Config) -> bool:
    """``training.reuse_published`` (true when the mapping has no training section)."""
    return bool(config.as_dict().get("training", {}).get("reuse_published", True))


def log_to_stderr() -> None:
    """Show this module's log (reused or not, and why) on stderr: the command line's."""
    if not logger.handlers:
        logger.addHandler(logging.StreamHandler())
    logger.setLevel(logging.INFO)


def run_name(method: str, seed: int) -> str:
    return f"{method}/seed{seed}"


# -- reuse ---------------------------------------------------------------------------------

def read_record(folder: Path) -> dict | None:
    """The PUBLISHED.json of ``folder``; None when there is none."""
    path = Path(folder) / RECORD
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"not readable ({exc}); restore it with git checkout", file=path) \
            from None
    if not isinstance(record, dict) or record.get("format") != RECORD_FORMAT:
        raise InputError(f"not a {RECORD_FORMAT} record; restore it with git checkout",
                         file=path, field="format")
    return record


def check_files(folder: Path, record: dict) -> None:
    """Each file of a published training has the SHA-256 its record gives."""
    for name in FILES:
        path = Path(folder) / name
        found = file_sha256(path) if path.is_file() else None
        if found != record["sha256"].get(name):
            raise InputError(f"is not the file published ({RECORD} gives SHA-256 "
                             f"{record['sha256'].get(name)}); restore it with git checkout, "
                             f"or publish the training again", file=path, field="sha256",
                             value=found)


def copy_files(sources: dict[str, Path], targets: dict[str, Path]) -> None:
    """Byte copies of ``sources`` onto ``targets`` (by name): all staged beside their
    targets first, then each renamed into place, so that a failure leaves none."""
    with contextlib.ExitStack() as stack:
        for name, target in targets.items():
            tmp = stack.enter_context(atomic_path(target))
            shutil.copyfile(sources[name], tmp)


def reuse_published(folder: Path, document: dict, outputs: dict[str, Path]) -> bool:
    """Copy the training published in ``folder`` onto ``outputs`` (by file name) if its key
    is the key of ``document``; False (and nothing written) otherwise."""
    record = read_record(folder)
    key = digest(document)
    if record is None:
        logger.info("no published training at %s (key %s): training", folder, key[:SHORT])
        return False
    if record["key"] != key:
        try:
            params = json.loads((Path(folder) / "params.json").read_text(encoding="utf-8"))
            fields = differences(document, params.get("key_document") or {})
        except (OSError, ValueError, AttributeError):  # a damaged folder: never reused either
            fields = []
        logger.warning("published training %s has key %s, this run %s (they differ in %s): "
                       "not reused, training", folder, record["key"][:SHORT], key[:SHORT],
                       ", ".join(fields) or "their documents' format")
        return False
    check_files(folder, record)
    copy_files({name: Path(folder) / name for name in FILES}, outputs)
    logger.info("reused the published training %s (key %s): a byte copy, not trained",
                folder, key[:SHORT])
    return True


def train_or_reuse(config: Config, method: str, seed: int, tasks: list[Task],
                   outputs: dict[str, Path], checkpoint: Path, n_jobs: int, *,
                   reuse: bool, case_file: Path | None = None, progress: bool = False
                   ) -> bool:
    """The stage ``train``: the published training of this key if ``reuse`` and there is
    one, else a training (safeshed.rl.training.train_policy). True when reused."""
    from safeshed.rl.training import train_policy

    document = method_document(config, method, seed, tasks, case_sha256(config, case_file))
    if reuse:
        if reuse_published(published_dir(config, method, seed), document, outputs):
            return True
    else:
        logger.info("training from scratch (training.reuse_published false, or --retrain)")
    train_policy(config, method, seed, tasks, outputs["policy.npz"],
                 outputs["training_log.csv"], outputs["params.json"], checkpoint, n_jobs,
                 progress=progress, document=document)
    return False


# -- publishing ----------------------------------------------------------------------------

def present_tasks(config: Config, method: str, recorded: list[Task],
                  feasibility_csv: Path | None) -> list[Task]:
    """The tasks the present configuration trains ``method`` on. For a method of the
    feasible tasks without the feasibility table, the run's own, which must be training
    tasks of the configuration (the search itself is not run again)."""
    from safeshed.rl.training import method_tasks

    if config.method(method).tasks == "all" or feasibility_csv is not None:
        return method_tasks(config, method, list(config.training_tasks), feasibility_csv)
    outside = [t for t in recorded if t not in config.training_tasks]
    if outside:
        raise InputError(f"trained on {outside}, which are not training tasks of the "
                         f"configuration (faults.training)", field="tasks", value=outside)
    return list(recorded)


def _run_params(run: Path) -> dict:
    path = Path(run) / "params.json"
    if not path.is_file():
        raise InputError("is not a training's folder (no params.json): give the folder the "
                         "train rule or safeshed train wrote, e.g. results/train/sars/seed0",
                         field="--run", value=str(run))
    params = json.loads(path.read_text(encoding="utf-8"))
    if "key_document" not in params:
        raise InputError("records no training key (written before trainings had one): train "
                         "it again", file=path, field="key_document")
    return params


def retrain_command(config_paths: list[str], method: str, seed: int, feasible: bool) -> str:
    """The commands that retrain a training and publish it (in a folder of its own: one of
    the workflow's may hold a checkpoint of another key)."""
    configs = "".join(f" --config {p}" for p in config_paths)
    out = f"runs/{method}/seed{seed}"
    table = " --feasibility results/feasibility/feasibility.csv" if feasible else ""
    return (f"safeshed train{configs} --method {method} --seed {seed} --out {out}{table} "
            f"--jobs 2 && safeshed publish{configs} --run {out}")


def present_document(config: Config, params: dict, feasibility_csv: Path | None) -> dict:
    """The key document the present code and ``config`` give the training of ``params``."""
    from safeshed.rl.env import Task

    method, seed = params["method"], int(params["seed"])
    recorded = [Task(t["bus"], float(t["duration_s"])) for t in params["tasks"]]
    with config.located():
        config.ars_args(method, seed)  # a method of the configuration
        tasks = present_tasks(config, method, recorded, feasibility_csv)
        return method_document(config, method, seed, tasks, case_sha256(config))


def key_mismatch(found: dict, present: dict, what: str, fix: str) -> InputError | None:
    """The error of a key document ``found`` that is not ``present``, naming the fields."""
    if digest(found) == digest(present):
        return None
    fields = differences(present, found)
    return InputError(f"{what} has key {digest(found)[:SHORT]}, the present code and "
                      f"configuration give {digest(present)[:SHORT]} (they differ in "
                      f"{', '.join(fields)}); retrain and publish it: {fix}",
                      field=fields[0] if fields else "key_document")


def publish(run: Path, config: Config, config_paths: list[str],
            feasibility_csv: Path | None = None) -> Path:
    """Publish the training in ``run`` under ``published_dir``: all of its files and the
    record, or nothing. Refused (InputError) when its key is not the present one."""
    from safeshed.rl.trainkey import platform_class

    run = Path(run)
    params = _run_params(run)
    for name in FILES:
        if not (run / name).is_file():
            raise InputError(f"lacks {name}: the training did not finish", field="--run",
                             value=str(run))
    method, seed = params["method"], int(params["seed"])
    present = present_document(config, params, feasibility_csv)
    fix = retrain_command(config_paths, method, seed, config.method(method).tasks == "feasible")
    error = key_mismatch(params["key_document"], present, f"the training in {run}", fix)
    if error is not None:
        raise error
    key = digest(present)
    from safeshed.npzfile import load_npz

    _, meta = load_npz(run / "policy.npz", "policy file", "safeshed-policy")
    if meta.get("training_key") != key or params.get("training_key") != key:
        raise InputError(f"its policy or params.json records another key than its key "
                         f"document ({key[:SHORT]}): the files are of different trainings; "
                         f"retrain it: {fix}", field="training_key", value=str(run))
    target = published_dir(config, method, seed)
    record = {"format": RECORD_FORMAT, "version": 1, "key": key, "short_key": key[:SHORT],
              "run": run_name(method, seed), "commit": (params.get("git") or {}).get("commit"),
              "platform": platform_class(), "config": list(config_paths),
              "sha256": {name: file_sha256(run / name) for name in FILES}}
    _replace_folder(target, {name: run / name for name in FILES}, record)
    return target


def _replace_folder(target: Path, files: dict[str, Path], record: dict) -> None:
    """``target`` made of ``files`` and the record, staged in a sibling folder and renamed
    into place; an existing ``target`` is renamed aside first and removed after."""
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.staging-", dir=target.parent))
    old = None
    try:
        for name, source in files.items():
            shutil.copyfile(source, staging / name)
        write_text(staging / RECORD, json.dumps(record, indent=2, sort_keys=True) + "\n")
        os.chmod(staging, 0o777 & ~_umask())  # mkdtemp's own is 0700
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
            os.replace(target, old / target.name)
        try:
            os.replace(staging, target)
        except OSError:
            if old is not None:  # the previous publication goes back, whole
                os.replace(old / target.name, target)
            raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# -- checking (CI) -------------------------------------------------------------------------

def published_folders(root: Path) -> list[Path]:
    return sorted(p.parent for p in Path(root).glob(f"*/*/seed*/{RECORD}"))


def check_key(folder: Path) -> None:
    """A published training's files are those published, and its key is the present one
    (under the configuration files its record names); an InputError says which to redo."""
    from safeshed.config import read_config

    record = read_record(folder)
    check_files(folder, record)
    paths = [str(_from_project(p)) for p in record["config"]]
    config = read_config(paths)
    params = json.loads((Path(folder) / "params.json").read_text(encoding="utf-8"))
    method, seed = params["method"], int(params["seed"])
    if method not in dict(config.methods):
        raise InputError(f"is a training of {method!r}, which the configuration no longer has; "
                         f"remove it (git rm -r {folder})", file=folder, field="methods",
                         value=method)
    feasible = config.method(method).tasks == "feasible"
    fix = retrain_command(record["config"], method, seed, feasible)
    present = present_document(config, params, None)
    error = key_mismatch(params["key_document"], present, f"the published training {folder}",
                         fix)
    if error is not None or record["key"] != digest(present):
        raise error or InputError(f"records key {record['key'][:SHORT]}, its params.json "
                                  f"another; republish it: {fix}", file=folder / RECORD)


def same_training(published: Path, fresh: Path) -> list[str]:
    """How a fresh training's files differ from a published one's: the policy's arrays bit
    for bit and its metadata, the log in every column but ``TIMING_COLUMNS`` (as written),
    params.json; where each ran (``NOT_RESULTS``) aside. Empty when they agree."""
    import pandas as pd

    from safeshed.npzfile import load_npz

    problems = []
    ours, our_meta = load_npz(published / "policy.npz", "policy file", "safeshed-policy")
    theirs, their_meta = load_npz(fresh / "policy.npz", "policy file", "safeshed-policy")
    for name in POLICY_ARRAYS:
        a, b = ours[name], theirs[name]
        if a.dtype != b.dtype or a.shape != b.shape or a.tobytes() != b.tobytes():
            changed = int(np.sum(a != b)) if a.shape == b.shape else a.size
            problems.append(f"policy {name}: {changed} of {a.size} values differ")

    def results(meta: dict) -> dict:
        return {k: v for k, v in meta.items() if k not in NOT_RESULTS}

    for field in differences(results(our_meta), results(their_meta)):
        problems.append(f"policy metadata {field}")
    old = pd.read_csv(published / "training_log.csv", dtype=str, keep_default_na=False)
    new = pd.read_csv(fresh / "training_log.csv", dtype=str, keep_default_na=False)
    if list(old.columns) != list(new.columns) or len(old) != len(new):
        problems.append(f"log: columns {list(new.columns)} and {len(new)} rows, published "
                        f"{list(old.columns)} and {len(old)}")
    else:
        for column in old.columns:
            if column not in TIMING_COLUMNS and not old[column].equals(new[column]):
                first = int((old[column] != new[column]).to_numpy().argmax())
                problems.append(f"log column {column}: first differs in row {first + 1} "
                                f"({old[column].iloc[first]} published, "
                                f"{new[column].iloc[first]} now)")
    params = [json.loads((f / "params.json").read_text(encoding="utf-8"))
              for f in (published, fresh)]
    for field in differences(results(params[0]), results(params[1])):
        problems.append(f"params.json {field}")
    return problems


def retrain_check(config: Config, method: str, seed: int, n_jobs: int) -> list[str]:
    """Train ``method`` with ``seed`` from scratch (nothing reused, no checkpoint) and
    compare it with its published training (``same_training``)."""
    folder = published_dir(config, method, seed)
    with tempfile.TemporaryDirectory(prefix="safeshed-retrain-") as scratch:
        fresh = Path(scratch)
        tasks = present_tasks(config, method, _published_tasks(folder), None)
        train_or_reuse(config, method, seed, tasks,
                       {name: fresh / name for name in FILES}, fresh / "checkpoint.npz",
                       n_jobs, reuse=False)
        return same_training(folder, fresh)


def _published_tasks(folder: Path) -> list[Task]:
    from safeshed.rl.env import Task

    params = json.loads((Path(folder) / "params.json").read_text(encoding="utf-8"))
    return [Task(t["bus"], float(t["duration_s"])) for t in params["tasks"]]
