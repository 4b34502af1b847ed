"""``safeshed train`` and ``safeshed evaluate`` run as a user runs them, against the workflow's
own training and evaluation code."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
import yaml

from safeshed.case.build import build_case
from safeshed.config import config_from_sections, read_config
from safeshed.eval.evaluate import evaluate_to_files
from safeshed.npzfile import load_npz
from safeshed.rl.ars import initial_state
from safeshed.rl.env import Task
from safeshed.rl.faults import read_tasks, write_fault_sets
from safeshed.rl.problem import LoadSheddingProblem
from safeshed.rl.training import save_policy, train_policy

from conftest import ROOT, one_line_error
from conftest import run_cli as run

# a tiny training: two iterations of two directions on one fault, a small network
TINY = {"faults": {"training": {"buses": [4], "durations_s": [0.15]}},
        "ars": {"iterations": 2, "directions": 2, "top_directions": 1, "hidden": [8, 8],
                "checkpoint_every": 1}}
CONFIG = str(ROOT / "config" / "config.yaml")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny configuration file, its merged configuration and its case artifact."""
    folder = tmp_path_factory.mktemp("tiny")
    path = folder / "tiny.yaml"
    path.write_text(yaml.safe_dump(TINY))
    config = read_config([CONFIG, path])
    case = folder / "case.npz"
    build_case(config, case, folder / "bus.csv", folder / "gen.csv")
    return path, config, case


@pytest.fixture(scope="module")
def trained(tiny, tmp_path_factory):
    """A policy trained by ``safeshed train``, and the command's result."""
    path, _, _ = tiny
    out = tmp_path_factory.mktemp("train") / "sars0"
    result = run("train", "--config", CONFIG, "--config", str(path), "--method", "sars",
                 "--seed", "0", "--out", str(out))
    return out, result


def test_train_writes_the_workflows_outputs_with_progress_and_checkpoint(trained):
    out, result = trained
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["checkpoint.npz", "params.json",
                                                     "policy.npz", "training_log.csv"]
    assert "safe ARS" in result.stderr and "2/2" in result.stderr  # the progress bar
    assert len(pd.read_csv(out / "training_log.csv")) == 2
    params = json.loads((out / "params.json").read_text())
    assert (params["method"], params["seed"], params["tasks"]) == (
        "sars", 0, [{"bus": 4, "duration_s": 0.15}])
    _, meta = load_npz(out / "checkpoint.npz", "ARS checkpoint", "safeshed-ars-checkpoint")
    assert meta["iteration"] == 2


def test_train_is_the_workflows_training(trained, tiny, tmp_path):
    """The same bits as the workflow's path: tasks from the faults rule's CSV, then
    train_policy with the rule's narrowed configuration."""
    out, result = trained
    assert result.returncode == 0, result.stderr
    _, config, case_path = tiny
    from safeshed.case.artifact import load_case

    sets = tmp_path / "faults"
    write_fault_sets(config, load_case(case_path), sets / "training.csv",
                     sets / "evaluation.csv", sets / "grid.csv")
    mapping = config.as_dict()
    narrowed = {name: mapping[name] for name in ("case", "simulation", "envelope", "reward",
                                                 "environment", "ars", "parallel")}
    narrowed["methods"] = {"sars": mapping["methods"]["sars"]}
    train_policy(config_from_sections(narrowed), "sars", 0, read_tasks(sets / "training.csv"),
                 tmp_path / "p.npz", tmp_path / "log.csv", tmp_path / "params.json",
                 tmp_path / "ck.npz", n_jobs=1)
    ours, _ = load_npz(out / "policy.npz", "policy file", "safeshed-policy")
    theirs, _ = load_npz(tmp_path / "p.npz", "policy file", "safeshed-policy")
    for key in ("theta", "obs_mean", "obs_std"):
        assert np.array_equal(ours[key], theirs[key]), key


def test_train_resumes_from_its_checkpoint(trained, tiny):
    out, _ = trained
    before = (out / "policy.npz").read_bytes()
    result = run("train", "--config", CONFIG, "--config", str(tiny[0]), "--method", "sars",
                 "--seed", "0", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "2/2" in result.stderr and "1/2" not in result.stderr  # nothing left to run
    assert (out / "policy.npz").read_bytes() == before


def parse_report(stdout: str, n_windows: int) -> dict:
    """The table of ``safeshed evaluate``: per bus, each window's (min |V|, met) and the
    verdict; f_min; MW shed."""
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("bus "))
    buses, windows_met = {}, None
    for line in lines[start + 1:]:
        cells = line.split()
        if cells[0] == "all":
            windows_met = [c == "met" for c in cells[1:1 + n_windows]]
            overall = cells[-1] == "met"
            break
        values = [(float(cells[1 + 2 * k]), cells[2 + 2 * k] == "met")
                  for k in range(n_windows)]
        buses[int(cells[0])] = (values, cells[-1] == "met")
    f_min = float(next(line for line in lines if line.startswith("f_min")).split()[1])
    shed = float(next(line for line in lines if line.startswith("shed")).split()[1])
    return {"buses": buses, "windows": windows_met, "overall": overall, "f_min": f_min,
            "shed_mw": shed}


@pytest.mark.parametrize("controller", ["policy", "no_control", "uvls", "max_shed"])
def test_evaluate_agrees_with_the_workflows_evaluation(controller, trained, tiny, tmp_path):
    out, result = trained
    assert result.returncode == 0, result.stderr
    config_path, config, case_path = tiny
    task = Task(4, 0.15)
    chosen = (("--policy", str(out / "policy.npz")) if controller == "policy"
              else ("--controller", controller))
    plot, csv = tmp_path / "response.png", tmp_path / "trajectory.csv"
    result = run("evaluate", "--config", CONFIG, "--config", str(config_path), *chosen,
                 "--fault-bus", str(task.bus), "--duration", str(task.duration_s),
                 "--plot", str(plot), "--out", str(csv))
    assert result.returncode == 0, result.stderr

    # the workflow's evaluation stage on the same fault
    row = evaluate_to_files(config, case_path, "sars" if controller == "policy" else controller,
                            out / "policy.npz" if controller == "policy" else None, [task],
                            tmp_path / "metrics.csv", tmp_path / "traj.npz").iloc[0]
    envelope = config.envelope
    report = parse_report(result.stdout, len(envelope.min_v_pu))
    observed = list(config.case.observed_buses)
    assert sorted(report["buses"]) == sorted(observed)
    assert report["overall"] == bool(row["envelope_met"])
    for bus in observed:
        assert report["buses"][bus][1] == bool(row[f"envelope_met_bus{bus}"]), bus
    assert math.isclose(report["f_min"], row["f_min"], rel_tol=1e-5, abs_tol=1e-9)
    assert report["shed_mw"] == pytest.approx(row["shed_mw"], abs=0.05)

    # the trajectory CSV: the evaluation's voltages, and each window judged on the lowest
    # |V| from its start (after clearing) to the end of the run
    table = pd.read_csv(csv)
    arrays, _ = load_npz(tmp_path / "traj.npz", "evaluation trajectories",
                         "safeshed-evaluation-trajectories")
    assert np.allclose(table["t_s"], arrays["t_s_0"])
    column = list(arrays["bus"]).index(4)
    assert np.allclose(table["v_4_pu"], arrays["v_pu_0"][:, column], rtol=1e-7)
    remaining = arrays["remaining_fraction_0"]
    for k, bus in enumerate(arrays["controlled_bus"]):
        assert np.allclose(table[f"remaining_fraction_{bus}"], remaining[:, k])
    clearing_s = config.simulation.fault_start_s + task.duration_s
    for bus in observed:
        for k, (start, level) in enumerate(zip(envelope.after_clearing_s, envelope.min_v_pu,
                                                    strict=True)):
            later = table["t_s"] > clearing_s + start + 1e-9
            low = table.loc[later, f"v_{bus}_pu"].min()
            printed, met = report["buses"][bus][0][k]
            assert printed == pytest.approx(low, abs=6e-4), (bus, k)
            assert met == (low >= level), (bus, k)
    assert report["windows"] == [all(report["buses"][b][0][k][1] for b in observed)
                                 for k in range(len(envelope.min_v_pu))]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def other_policy(tiny, tmp_path_factory):
    """A policy file made for another observation size (a history of 5 samples, not 10)."""
    _, config, _ = tiny
    mapping = config.as_dict()
    other = config_from_sections(dict(mapping, environment=dict(mapping["environment"],
                                                                history=5)))
    problem = LoadSheddingProblem.from_config(other, [Task(4, 0.15)])
    args = other.ars_args("sars", 0)
    path = tmp_path_factory.mktemp("other") / "policy.npz"
    save_policy(path, args, initial_state(args, problem), problem, "test")
    return path, problem.obs_dim


EVALUATE_BAD = {
    "unknown bus": (["--controller", "uvls", "--fault-bus", "999", "--duration", "0.15"],
                    ["'999'", "is not a bus of the case; buses: [1, 2, 3"]),
    "bus not a number": (["--controller", "uvls", "--fault-bus", "four", "--duration", "0.1"],
                         ["'four'", "buses: [1, 2, 3"]),
    "negative duration": (["--controller", "uvls", "--fault-bus", "4", "--duration", "-0.1"],
                          ["'-0.1'", ">= 0 and < 9"]),
    "nan duration": (["--controller", "uvls", "--fault-bus", "4", "--duration", "nan"],
                     ["'nan'", ">= 0 and < 9"]),
    "duration beyond the horizon": (["--controller", "uvls", "--fault-bus", "4",
                                     "--duration", "9.5"], ["'9.5'", "< 9"]),
    "duration between steps": (["--controller", "uvls", "--fault-bus", "4",
                                "--duration", "0.1234"], ["'0.1234'", "0.005-s steps"]),
    "unknown controller": (["--controller", "lqr", "--fault-bus", "4", "--duration", "0.15"],
                           ["'lqr'", "allowed: no_control, uvls, max_shed"]),
    "missing policy file": (["--policy", "no/such/policy.npz", "--fault-bus", "4",
                             "--duration", "0.15"], ["no/such/policy.npz", "not found"]),
    "policy and controller": (["--policy", "p.npz", "--controller", "uvls", "--fault-bus", "4",
                               "--duration", "0.15"], ["exactly one of --policy"]),
    "neither": (["--fault-bus", "4", "--duration", "0.15"], ["exactly one of --policy"]),
    "plot format": (["--controller", "uvls", "--fault-bus", "4", "--duration", "0.15",
                     "--plot", "{tmp}/figure.gif"], ["figure.gif", ".png or .pdf"]),
    "missing config": (["--config", "no/such.yaml", "--controller", "uvls", "--fault-bus", "4",
                        "--duration", "0.15"], ["no/such.yaml", "file not found"]),
}


@pytest.mark.parametrize("case", EVALUATE_BAD)
def test_evaluate_bad_input_is_one_line_and_writes_nothing(case, tmp_path):
    argv, needles = EVALUATE_BAD[case]
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    if "--plot" not in argv:
        argv += ["--plot", str(tmp_path / "r.png")]
    result = run("evaluate", *argv, "--out", str(tmp_path / "t.csv"))
    one_line_error(result, *needles, nothing_in=tmp_path)


def test_evaluate_policy_of_another_observation_size(other_policy, tiny, tmp_path):
    path, obs_dim = other_policy
    expected = LoadSheddingProblem.from_config(tiny[1], [Task(4, 0.15)]).obs_dim
    result = run("evaluate", "--config", CONFIG, "--config", str(tiny[0]), "--policy", str(path),
                 "--fault-bus", "4", "--duration", "0.15", "--plot", str(tmp_path / "r.png"),
                 "--out", str(tmp_path / "t.csv"))
    message = f"made for {obs_dim} observations and 3 actions, not {expected}"
    one_line_error(result, str(path), f"value {obs_dim}", message, nothing_in=tmp_path)


TRAIN_BAD = {
    "unknown method": (["--method", "ppo", "--seed", "0"],
                       ["'ppo'", "configured: ['ars', 'sars', 'sars_dual', 'sars_feasible', "
                                 "'sars_step005']"]),
    "negative seed": (["--method", "sars", "--seed", "-1"], ["'-1'", "integer >= 0"]),
    "seed not a number": (["--method", "sars", "--seed", "x"], ["'x'", "integer >= 0"]),
    "no workers": (["--method", "sars", "--seed", "0", "--jobs", "0"], ["'0'", "integer >= 1"]),
    "missing config": (["--config", "no/such.yaml", "--method", "sars", "--seed", "0"],
                       ["no/such.yaml", "file not found"]),
    "feasible tasks without the table": (["--method", "sars_feasible", "--seed", "0"],
                                         ["field 'methods.sars_feasible.tasks'",
                                          "needs the feasibility table"]),
    "missing feasibility table": (["--method", "sars_feasible", "--seed", "0", "--feasibility",
                                   "no/such.csv"], ["no/such.csv", "table not found"]),
}


@pytest.mark.parametrize("case", TRAIN_BAD)
def test_train_bad_input_is_one_line_and_writes_nothing(case, tmp_path):
    argv, needles = TRAIN_BAD[case]
    result = run("train", *argv, "--out", str(tmp_path / "out"))
    one_line_error(result, *needles, nothing_in=tmp_path)


def test_train_out_must_be_a_folder(tmp_path):
    out = tmp_path / "a_file"
    out.write_text("keep")
    result = run("train", "--method", "sars", "--seed", "0", "--out", str(out))
    one_line_error(result, str(out), "is a file, not a folder")
    assert out.read_text() == "keep" and list(tmp_path.iterdir()) == [out]


BAD_CONFIG = {
    "a typo": ("simulaton: {step_s: 0.01}\n", ["field 'simulaton'", "unknown key (a typo?)"]),
    "a net that never learns": ("ars: {hidden: [8], init_scale: 0.0}\n",
                                ["field 'ars.hidden'", "never moves from 0"]),
}


@pytest.mark.parametrize("command", ["evaluate", "train"])
@pytest.mark.parametrize("case", BAD_CONFIG)
def test_both_commands_check_the_configuration_as_the_workflow_does(command, case, tmp_path,
                                                                    tmp_path_factory):
    """The schema and the rules between keys, with the error naming the file that set the
    key: the commands read the configuration through safeshed.config.read_config."""
    text, needles = BAD_CONFIG[case]
    bad = tmp_path_factory.mktemp("config") / "bad.yaml"
    bad.write_text(text)
    argv = (["--controller", "uvls", "--fault-bus", "4", "--duration", "0.15",
             "--out", str(tmp_path / "t.csv")] if command == "evaluate"
            else ["--method", "sars", "--seed", "0", "--out", str(tmp_path / "out")])
    result = run(command, "--config", CONFIG, "--config", str(bad), *argv)
    one_line_error(result, f"safeshed: error: {bad}, ", *needles, nothing_in=tmp_path)


def test_an_output_that_is_an_input_is_refused(tmp_path):
    """The commands share safeshed.cli's checks of the output paths."""
    config = tmp_path / "settings.csv"  # a YAML file, whatever its name
    config.write_text("seeds: [0]\n")
    result = run("evaluate", "--config", CONFIG, "--config", str(config), "--controller", "uvls",
                 "--fault-bus", "4", "--duration", "0.15", "--out", str(config))
    one_line_error(result, str(config), "is also the file of --config")
    assert config.read_text() == "seeds: [0]\n"


def test_train_into_the_folder_of_another_training_is_refused(trained, tiny, tmp_path):
    """Another method or seed would overwrite the policy, log and parameters there."""
    out, _ = trained
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    for argv in (["--method", "ars", "--seed", "0"], ["--method", "sars", "--seed", "1"]):
        result = run("train", "--config", CONFIG, "--config", str(tiny[0]), *argv,
                     "--out", str(out))
        one_line_error(result, str(out), "holds another training (method 'sars', seed 0",
                       "--replace")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    # asked to replace it, the folder then holds the new training only
    copy = tmp_path / "copy"
    copy.mkdir()
    for name, data in before.items():
        (copy / name).write_bytes(data)
    result = run("train", "--config", CONFIG, "--config", str(tiny[0]), "--method", "ars",
                 "--seed", "0", "--out", str(copy), "--replace")
    assert result.returncode == 0, result.stderr
    params = json.loads((copy / "params.json").read_text())
    assert (params["method"], params["seed"]) == ("ars", 0)
    assert "1/2" in result.stderr  # trained from the start, not resumed from the other's
