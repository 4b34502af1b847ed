"""The training key covers what decides a training's bits, and nothing else."""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
import sys

import pytest
import yaml

from safeshed.case.build import build_case
from safeshed.config import read_config
from safeshed.jitcache import PACKAGE_DIR
from safeshed.rl import trainkey
from safeshed.rl.env import Task

from conftest import ROOT, checked

CONFIG = ROOT / "config" / "config.yaml"
TINY = {"faults": {"training": {"buses": [4], "durations_s": [0.15]}},
        "ars": {"iterations": 1, "directions": 2, "top_directions": 1, "hidden": [4, 4],
                "checkpoint_every": 1}}

# Runs a tiny `safeshed train` and prints the files of every safeshed module it imported.
IMPORTS = """
import json, sys
from pathlib import Path
from safeshed.cli.main import main
from safeshed.jitcache import PACKAGE_DIR
status = main(sys.argv[1:])
files = sorted(Path(m.__file__).resolve().relative_to(PACKAGE_DIR).as_posix()
               for name, m in list(sys.modules.items())
               if name.split(".")[0] == "safeshed" and getattr(m, "__file__", None))
print(json.dumps({"status": status, "files": files}))
"""


def test_every_module_a_training_imports_is_keyed_or_exempt(tmp_path):
    tiny = tmp_path / "tiny.yaml"
    tiny.write_text(yaml.safe_dump(TINY))
    result = subprocess.run([sys.executable, "-c", IMPORTS, "train", "--config", str(CONFIG),
                             "--config", str(tiny), "--method", "sars", "--seed", "0",
                             "--out", str(tmp_path / "run"), "--retrain"],
                            capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    found = json.loads(result.stdout.splitlines()[-1])
    assert found["status"] == 0, result.stderr
    imported = set(found["files"])
    assert (tmp_path / "run" / "policy.npz").is_file()
    packages = tuple(trainkey.EXEMPT_PACKAGES)
    unlisted = sorted(name for name in imported - set(trainkey.KEYED) - set(trainkey.EXEMPT)
                      if not name.startswith(packages))
    assert not unlisted, f"add each to trainkey.KEYED, or to EXEMPT with its reason: {unlisted}"
    # and nothing else: every entry of either list is a module the training imports
    assert not set(trainkey.KEYED) & set(trainkey.EXEMPT)
    assert sorted(set(trainkey.KEYED) - imported) == []
    assert sorted(set(trainkey.EXEMPT) - imported) == []
    assert [p for p in packages if not any(name.startswith(p) for name in imported)] == []


@pytest.fixture(scope="module")
def base(project_config):
    return project_config, [Task(4, 0.0), Task(4, 0.15)]


def _key(config, tasks, case="case", method="sars", seed=0):
    return trainkey.digest(trainkey.method_document(config, method, seed, tasks, case))


def _edited(config, path, value):
    mapping = config.as_dict()
    *parents, last = path.split(".")
    node = mapping
    for part in parents:
        node = node[part]
    node[last] = value
    return checked(mapping)


@pytest.mark.parametrize("path, value", [
    ("simulation.step_s", 0.0025), ("reward.c1", 100.0), ("environment.history", 5),
    ("envelope.min_v_pu", [0.7, 0.8, 0.9, 0.96]), ("case.motor_share", 0.3),
    ("ars.noise", 1.0), ("ars.iterations", 400),
    ("methods.sars", {"safe": True, "lambda_rule": "dual_gradient"}),
    ("methods.sars", {"safe": True, "environment": {"max_shed_per_step": 0.1}}),
])
def test_a_keyed_value_changes_the_key(base, path, value):
    config, tasks = base
    assert _key(_edited(config, path, value), tasks) != _key(config, tasks)


@pytest.mark.parametrize("section, changes", [
    ("simulation", {"step_s": 0.0025}), ("reward", {"c1": 100.0}),
    ("envelope", {"min_v_pu": (0.7, 0.8, 0.9, 0.96)}), ("environment", {"history": 5}),
    ("case", {"motor_share": 0.3}),
])
def test_a_typed_value_changes_the_key(base, section, changes):
    """The settings a training receives are in the key beside the mapping they are made of:
    a change of how a settings module builds them changes the key with the mapping alone."""
    config, tasks = base
    typed = dataclasses.replace(getattr(config, section), **changes)
    edited = dataclasses.replace(config, **{section: typed})
    assert edited.as_dict() == config.as_dict()
    assert _key(edited, tasks) != _key(config, tasks)


def test_the_typed_settings_hold_no_absolute_path(base):
    config, tasks = base
    document = trainkey.method_document(config, "sars", 0, tasks, "case")
    assert "tables_dir" not in document["settings"]["case"]
    assert str(ROOT) not in json.dumps(document)


@pytest.mark.parametrize("path, value", [
    ("figures_dir", "elsewhere"), ("paper_pdf", "other.pdf"), ("paper_data_dir", "x"),
    ("evaluation.figure_seed", 3), ("evaluation.confidence", 0.9),
    ("faults.evaluation", [{"bus": 4, "duration_s": 0.1}, {"bus": 7, "duration_s": 0.1}]),
    ("parallel.backend", "threading"), ("ars.checkpoint_every", 3),
    ("training.reuse_published", False), ("seeds", [0, 1]), ("feasibility.grid_steps", 2),
    ("methods.ars", {"safe": True}),  # another method's entry
])
def test_an_exempt_value_leaves_the_key(base, path, value):
    config, tasks = base
    assert _key(_edited(config, path, value), tasks) == _key(config, tasks)


def test_the_tasks_the_seed_the_method_and_the_case_change_the_key(base):
    config, tasks = base
    key = _key(config, tasks)
    assert _key(config, tasks[::-1]) != key  # the log's columns follow the tasks' order
    assert _key(config, [Task(4, 0.0), Task(4, 0.1)]) != key
    assert _key(config, tasks, seed=1) != key
    assert _key(config, tasks, method="ars") != key
    assert _key(config, tasks, case="another case") != key


def test_one_byte_of_the_case_artifact_changes_the_key(base, tmp_path):
    config, _ = base
    artifact = tmp_path / "case.npz"
    artifact.write_bytes(b"\x00" * 64)
    first = trainkey.case_sha256(config, artifact)
    artifact.write_bytes(b"\x00" * 63 + b"\x01")
    assert trainkey.case_sha256(config, artifact) != first


def test_the_command_lines_case_hash_is_the_workflows(tmp_path):
    """safeshed train hashes the artifact of its configuration's case: the bytes the
    workflow's build_case writes."""
    config = read_config([CONFIG])
    artifact = tmp_path / "case.npz"
    build_case(config, artifact, tmp_path / "bus.csv", tmp_path / "gen.csv")
    assert trainkey.case_sha256(config) == trainkey.case_sha256(config, artifact)


def test_the_key_is_the_same_from_any_working_directory(monkeypatch):
    """A relative case.tables_dir stays as configured in the key and the case artifact, so a
    run from a subfolder of the project reuses what a run from its root published."""
    tasks = [Task(4, 0.0), Task(4, 0.15)]
    monkeypatch.chdir(ROOT)
    config = read_config([CONFIG])
    key, case_hash = _key(config, tasks), trainkey.case_sha256(config)
    monkeypatch.chdir(ROOT / "docs")
    there = read_config([CONFIG])
    assert there.as_dict()["case"]["tables_dir"] == config.as_dict()["case"]["tables_dir"]
    assert there.case.tables_dir == config.case.tables_dir == ROOT / "config/case/ieee39"
    assert (_key(there, tasks), trainkey.case_sha256(there)) == (key, case_hash)


def test_a_keyed_modules_source_changes_the_key_an_exempt_ones_does_not(tmp_path):
    copy = tmp_path / "safeshed"
    shutil.copytree(PACKAGE_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = trainkey.module_hashes(copy)
    assert before == trainkey.module_hashes(PACKAGE_DIR)
    for exempt in ("cli/main.py", "config.py", "figures/style.py", "paper.py", "eval/evaluate.py"):
        path = copy / exempt
        path.write_text(path.read_text() + "\n# an edit\n")
    assert trainkey.module_hashes(copy) == before
    model = copy / "sim" / "model.py"
    model.write_text(model.read_text() + "\n# an edit\n")
    after = trainkey.module_hashes(copy)
    assert trainkey.differences(after, before) == ["sim/model.py"]


def test_the_modules_and_the_platform_are_in_the_document(base, monkeypatch):
    config, tasks = base
    key = _key(config, tasks)
    monkeypatch.setattr(trainkey, "module_hashes", lambda: {"sim/model.py": "edited"})
    assert _key(config, tasks) != key
    monkeypatch.undo()
    monkeypatch.setattr(trainkey, "platform_class", lambda: "Darwin-arm64-no libc-M2")
    assert _key(config, tasks) != key


@pytest.mark.parametrize("info, expected", [
    ({"machine": "x86_64", "avx2_fma": True, "libc": "glibc 2.36", "cpu": "A"},
     "x86_64-avx2-fma-glibc2.36"),
    ({"machine": "x86_64", "avx2_fma": True, "libc": "glibc 2.36", "cpu": "B"},
     "x86_64-avx2-fma-glibc2.36"),  # any processor of the class: the same bits
    ({"machine": "x86_64", "avx2_fma": True, "libc": "glibc 2.39", "cpu": "A"},
     "x86_64-avx2-fma-glibc2.39"),  # another C library: its exp, pow, sin, cos
    ({"machine": "x86_64", "avx2_fma": False, "libc": "glibc 2.36", "cpu": "C"}, "-C"),
    ({"machine": "aarch64", "avx2_fma": False, "libc": "glibc 2.36", "cpu": "D"}, "aarch64"),
])
def test_the_platform_class(info, expected):
    found = trainkey.platform_class(info)
    assert found == expected if expected.startswith("x86_64-") else expected in found
    if not expected.startswith("x86_64-"):
        assert not found.startswith("x86_64-avx2-fma-glibc")


def test_differences_name_the_fields():
    assert trainkey.differences({"a": {"b": 1, "c": 2}}, {"a": {"b": 1, "c": 3}}) == ["a.c"]
    assert trainkey.differences({"a": 1}, {"a": 1, "d": 2}) == ["d"]
