"""Published trainings: publish a tiny training, reuse it under its key only, refuse a stale
one, and the CI checks (every key; the figure seed retrained from scratch)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest
import yaml

from safeshed.config import read_config
from safeshed.errors import InputError
from safeshed.rl import publish, trainkey

from conftest import ROOT

CONFIG = str(ROOT / "config" / "config.yaml")
FILES = publish.FILES


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "safeshed.cli", *args], capture_output=True,
                          text=True, cwd=ROOT)


def tiny_mapping(data_dir) -> dict:
    """Two iterations on one fault, the figure seed of sars; published under ``data_dir``."""
    return {"paper_data_dir": str(data_dir),
            "faults": {"training": {"buses": [4], "durations_s": [0.15]}},
            "ars": {"iterations": 2, "directions": 2, "top_directions": 1, "hidden": [4, 4],
                    "checkpoint_every": 1}}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny configuration file, a training made with it (``safeshed train``) and that
    training published (``safeshed publish``)."""
    folder = tmp_path_factory.mktemp("publish")
    path = folder / "tiny.yaml"
    path.write_text(yaml.safe_dump(tiny_mapping(folder / "data")))
    configs = ("--config", CONFIG, "--config", str(path))
    trained = run("train", *configs, "--method", "sars", "--seed", "0", "--out",
                  str(folder / "run"))
    assert trained.returncode == 0, trained.stderr
    assert "no published training at" in trained.stderr
    published = run("publish", *configs, "--run", str(folder / "run"))
    assert published.returncode == 0, published.stderr
    config = read_config([CONFIG, path])
    return {"folder": folder, "path": path, "configs": configs, "config": config,
            "published": publish.published_dir(config, "sars", 0), "stdout": published.stdout}


def test_publishing_writes_the_run_and_its_record(tiny):
    target = tiny["published"]
    assert target == tiny["folder"] / "data" / "trainings" / "ieee39_fidvr" / "sars" / "seed0"
    assert sorted(p.name for p in target.iterdir()) == sorted([*FILES, publish.RECORD])
    for name in FILES:  # byte copies of the run's files
        assert (target / name).read_bytes() == (tiny["folder"] / "run" / name).read_bytes()
    record = publish.read_record(target)
    params = json.loads((target / "params.json").read_text())
    assert record["key"] == params["training_key"] == trainkey.digest(params["key_document"])
    assert record["short_key"] == record["key"][:12] and record["short_key"] in tiny["stdout"]
    assert record["commit"] == params["git"]["commit"]
    assert record["platform"] == trainkey.platform_class()
    assert record["config"] == ["config/config.yaml", str(tiny["path"].resolve())]
    assert not [p for p in target.parent.iterdir() if p.name.startswith(".")]  # no staging


def test_a_published_training_of_the_same_key_is_copied_not_trained(tiny):
    out = tiny["folder"] / "again"
    result = run("train", *tiny["configs"], "--method", "sars", "--seed", "0", "--out",
                 str(out))
    assert result.returncode == 0, result.stderr
    short = publish.read_record(tiny["published"])["short_key"]
    assert f"reused the published training {tiny['published']} (key {short})" in result.stderr
    assert "safe ARS" not in result.stderr  # no progress bar: nothing trained
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES)  # no checkpoint either
    for name in FILES:
        assert (out / name).read_bytes() == (tiny["published"] / name).read_bytes()


def test_retrain_trains_from_scratch_and_gives_the_published_bits(tiny):
    out = tiny["folder"] / "retrained"
    result = run("train", *tiny["configs"], "--method", "sars", "--seed", "0", "--out",
                 str(out), "--retrain")
    assert result.returncode == 0, result.stderr
    assert "training from scratch" in result.stderr and "2/2" in result.stderr
    assert publish.same_training(tiny["published"], out) == []


def test_the_switch_in_the_configuration_trains_too(tiny, tmp_path):
    off = tmp_path / "off.yaml"
    off.write_text(yaml.safe_dump({"training": {"reuse_published": False}}))
    out = tmp_path / "run"
    result = run("train", *tiny["configs"], "--config", str(off), "--method", "sars",
                 "--seed", "0", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "training from scratch" in result.stderr and (out / "checkpoint.npz").is_file()


def test_a_published_training_of_another_key_is_never_used(tiny, tmp_path):
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump({"reward": {"c1": 100.0}}))
    out = tmp_path / "run"
    result = run("train", *tiny["configs"], "--config", str(other), "--method", "sars",
                 "--seed", "0", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "not reused, training" in result.stderr and "config.reward.c1" in result.stderr
    assert publish.same_training(tiny["published"], out) != []
    # and publishing that run under the tiny configuration is refused, naming the field
    before = {p.name: p.read_bytes() for p in tiny["published"].iterdir()}
    refused = run("publish", *tiny["configs"], "--run", str(out))
    assert refused.returncode == 2
    assert "config.reward.c1" in refused.stderr and "safeshed train" in refused.stderr
    assert {p.name: p.read_bytes() for p in tiny["published"].iterdir()} == before


def test_publish_refuses_a_folder_that_is_no_finished_training(tiny, tmp_path):
    result = run("publish", *tiny["configs"], "--run", str(tmp_path))
    assert result.returncode == 2 and "--run" in result.stderr and "params.json" in result.stderr
    partial = tmp_path / "partial"
    partial.mkdir()
    shutil.copy(tiny["published"] / "params.json", partial / "params.json")
    result = run("publish", *tiny["configs"], "--run", str(partial))
    assert result.returncode == 2 and "lacks policy.npz" in result.stderr


def test_publishing_writes_all_files_or_none(tiny, tmp_path, monkeypatch):
    config = tiny["config"]
    target = publish.published_dir(config, "sars", 0)
    before = {p.name: p.read_bytes() for p in target.iterdir()}
    copied, copy = [], shutil.copyfile

    def failing_copy(source, destination):
        if len(copied) == 2:
            raise OSError("disk full")
        copied.append(destination)
        return copy(source, destination)

    monkeypatch.setattr(publish.shutil, "copyfile", failing_copy)
    with pytest.raises(OSError, match="disk full"):
        publish.publish(tiny["folder"] / "run", config, ["config/config.yaml", str(tiny["path"])])
    assert {p.name: p.read_bytes() for p in target.iterdir()} == before
    assert not [p for p in target.parent.iterdir() if p.name.startswith(".")]


def test_check_published_passes_and_retrains_the_figure_seed_bit_for_bit(tiny):
    result = run("check-published", *tiny["configs"], "--retrain")
    assert result.returncode == 0, result.stderr
    assert "1 under" in result.stdout and "1 under the present key" in result.stdout
    assert "sars/seed0 retrained from scratch: the published policy bit for bit" in \
        result.stdout


def test_a_stale_key_fails_the_check_with_its_name_and_the_fix(tiny, monkeypatch):
    publish.check_key(tiny["published"])  # the present key
    original = trainkey.module_hashes
    monkeypatch.setattr(trainkey, "module_hashes", lambda: {**original(), "sim/model.py": "x"})
    with pytest.raises(InputError) as caught:
        publish.check_key(tiny["published"])
    message = str(caught.value)
    assert str(tiny["published"]) in message and "modules_sha256" in message
    assert "safeshed train" in message and "safeshed publish" in message and \
        "--method sars --seed 0" in message


def test_an_edited_published_file_fails_the_check(tiny, tmp_path):
    copy = tmp_path / "trainings" / "ieee39_fidvr" / "sars" / "seed0"
    shutil.copytree(tiny["published"], copy)
    log = copy / "training_log.csv"
    log.write_text(log.read_text().replace(",", ";", 1))
    with pytest.raises(InputError, match="is not the file published"):
        publish.check_key(copy)


def test_the_retrain_check_names_a_differing_log_column(tiny, tmp_path):
    fresh = tmp_path / "fresh"
    shutil.copytree(tiny["published"], fresh)
    assert publish.same_training(tiny["published"], fresh) == []
    import pandas as pd

    log = pd.read_csv(fresh / "training_log.csv", dtype=str)
    log.loc[1, "return_mean"] = "1.5"
    log.loc[1, "rollouts_per_s"] = "123"  # a timing: not compared
    log.to_csv(fresh / "training_log.csv", index=False)
    problems = publish.same_training(tiny["published"], fresh)
    assert len(problems) == 1 and problems[0].startswith("log column return_mean: first "
                                                         "differs in row 2")


def test_nothing_published_passes_and_says_so(tmp_path):
    config = tmp_path / "empty.yaml"
    config.write_text(yaml.safe_dump({"paper_data_dir": str(tmp_path / "none")}))
    result = run("check-published", "--config", CONFIG, "--config", str(config), "--retrain")
    assert result.returncode == 0, result.stderr
    assert "published trainings: 0" in result.stdout
    assert "sars/seed0 is not published" in result.stdout and "nothing to retrain" in \
        result.stdout
