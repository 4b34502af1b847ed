"""safeshed.config: the configuration read once, checked against the schema, typed; errors
name the file (or argument) the bad value came from."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from safeshed import config as cfg
from safeshed.errors import InputError

from conftest import ROOT

DEFAULT = ROOT / "config" / "config.yaml"


def _fails(tmp_path: Path, override: str, pattern: str) -> InputError:
    """read_config of config.yaml + an override file holding ``override`` must fail with an
    error naming the override file and matching ``pattern``."""
    path = tmp_path / "override.yaml"
    path.write_text(override)
    with pytest.raises(InputError) as caught:
        cfg.read_config([DEFAULT, path])
    message = str(caught.value)
    assert message.startswith(f"{path}, "), message
    assert "\n" not in message
    assert re.search(pattern, message), message
    return caught.value


def test_the_default_configuration_is_valid():
    config = cfg.read_config([DEFAULT])
    assert config.simulation.step_s == 0.005
    assert config.case.controlled_buses == (504, 507, 518)
    assert [t.bus for t in config.evaluation_tasks] == [4, 7]
    assert config.ars_args("sars", 3).seed == 3 and config.ars_args("sars", 3).safe


def test_typed_sections_hold_the_files_values():
    from safeshed.yamlfile import read_yaml

    raw = read_yaml(DEFAULT)
    config = cfg.read_config([DEFAULT])
    assert config.as_dict() == raw
    assert config.simulation.fault_start_s == raw["simulation"]["fault"]["start_s"]
    assert config.envelope.min_v_pu == tuple(raw["envelope"]["min_v_pu"])
    assert config.reward.c2 == raw["reward"]["c2"]
    assert config.environment.history == raw["environment"]["history"]
    assert config.uvls_stages[-1].delay_s == raw["baselines"]["uvls"]["stages"][-1]["delay_s"]
    assert config.grid_durations_s == tuple(raw["faults"]["grid"]["durations_s"])
    assert config.seeds == tuple(raw["seeds"])
    assert config.parallel.backend == raw["parallel"]["backend"]
    assert config.evaluation.figure_seed == raw["evaluation"]["figure_seed"]
    args = config.ars_args("ars", 2)
    assert (args.seed, args.safe, args.directions, args.hidden) == (
        2, raw["methods"]["ars"]["safe"], raw["ars"]["directions"], tuple(raw["ars"]["hidden"]))
    assert config.ars.directions == raw["ars"]["directions"]


@pytest.mark.parametrize("override, pattern", [
    ("environment: {history: 0}", r"field 'environment\.history', value 0: must be >= 1"),
    ("baselines: {uvls: {stages: [{below_v_pu: 0.8, delay_s: 0.1, shed_fraction: 1.5}]}}",
     r"field 'baselines\.uvls\.stages\[0\]\.shed_fraction', value 1\.5: must lie in \(0, 1\]"),
    ("baselines: {uvls: {stages: []}}", r"field 'baselines\.uvls\.stages'.*at least 1"),
    ("envelope: {after_clearing_s: [0.0, 0.5, 0.33, 1.5]}",
     r"field 'envelope\.after_clearing_s', value \[0\.0, 0\.5, 0\.33, 1\.5\]: must be increasing"),
    ("envelope: {min_v_pu: [0.7, 0.8]}",
     r"field 'envelope\.min_v_pu', value \[0\.7, 0\.8\]: needs one level for each of the 4"),
    ("parallel: {backend: mpi}", r"field 'parallel\.backend', value 'mpi': must be one of"),
    ("ars: {top_directions: 99}", r"field 'ars\.top_directions', value 99: must not exceed"),
])
def test_a_section_rule_names_the_file_and_key(tmp_path, override, pattern):
    """The rules the typed sections add to the schema's, checked once in read_config."""
    _fails(tmp_path, override + "\n", pattern)


def test_committed_key_table_is_the_generated_one():
    readme = (ROOT / cfg.README).read_text(encoding="utf-8")
    assert cfg.readme_with_table(readme, cfg.key_table()) == readme, (
        "config/README.md's table of keys is stale: run python -m safeshed.config")
    table = readme.split(cfg.TABLE_START)[1].split(cfg.TABLE_END)[0].strip().splitlines()
    assert all(line.startswith("|") for line in table), "a blank or stray line splits the table"


def test_every_key_of_the_schema_is_documented():
    undocumented = []

    def walk(node: dict, path: str) -> None:
        children = node.get("properties") or (node.get("items") or {}).get("properties")
        if isinstance(node.get("additionalProperties"), dict):
            children = node["additionalProperties"].get("properties")
        if children:
            for key, child in children.items():
                walk(child, f"{path}.{key}")
        elif "description" not in node:
            undocumented.append(path)

    walk(cfg.schema(), "")
    assert not undocumented
    rows = [key for key, _, _ in cfg.key_rows(cfg.schema(), {})]
    assert len(rows) == len(set(rows)), "a key documented twice"


def test_claim_buses_are_those_of_the_claims():
    from safeshed.eval.summary import CLAIMS

    assert set(cfg.CLAIM_BUSES) == {claim.bus for claim in CLAIMS}


@pytest.mark.parametrize("override, pattern", [
    ("simulaton:\n  step_s: 0.01\n", r"field 'simulaton': unknown key \(a typo\?\)"),
    ("simulation:\n  step: 0.01\n", r"field 'simulation\.step': unknown key .* step_s"),
    ("case:\n  load_centre:\n    buses:\n      - {bus: 4, load_bus: 504, move: true}\n",
     r"field 'case\.load_centre\.buses\[0\]\.move': unknown key"),
    ("methods:\n  ars: {safe: false, lamda_rule: heuristic}\n",
     r"field 'methods\.ars\.lamda_rule': unknown key"),
])
def test_unknown_keys_are_rejected_everywhere(tmp_path, override, pattern):
    _fails(tmp_path, override, pattern)


@pytest.mark.parametrize("override, field", [
    ("ars:\n  init_scale: .nan\n", "ars.init_scale"),
    ("ars:\n  step_size: .inf\n", "ars.step_size"),
    ("reward:\n  unstable_reward: -.inf\n", "reward.unstable_reward"),
    ("envelope:\n  min_v_pu: [0.7, .nan, 0.9, 0.95]\n", r"envelope.min_v_pu\[1\]"),
    ("case:\n  load_centre:\n    transformer: {x_pu: .inf}\n", "case.load_centre.transformer.x_pu"),
])
def test_non_finite_numbers_are_rejected(tmp_path, override, field):
    _fails(tmp_path, override, rf"field '{field}', value (nan|inf|-inf): must be a finite number")


def test_odd_depth_bias_free_network_from_zero_is_rejected_with_the_reason(tmp_path):
    error = _fails(tmp_path, "ars:\n  hidden: [8]\n", r"field 'ars\.hidden', value \[8\]")
    assert "same output for theta and -theta" in str(error)
    assert "ARS never moves" in str(error)
    _fails(tmp_path, "ars:\n  hidden: [8, 8, 8]\n", r"ars never moves|ARS never moves")


@pytest.mark.parametrize("ars", ["{hidden: []}", "{hidden: [8, 8]}",
                                 "{hidden: [8], init_scale: 0.1}"])
def test_networks_that_can_learn_are_accepted(tmp_path, ars):
    path = tmp_path / "override.yaml"
    path.write_text(f"ars: {ars}\n")
    cfg.read_config([DEFAULT, path])


@pytest.mark.parametrize("override, pattern", [
    ("trained_methods: [ars, bogus]\n", r"field 'trained_methods'.*not keys of 'methods'"),
    ("evaluation: {figure_seed: 10}\n",
     r"field 'evaluation\.figure_seed', value 10: is not one of"),
    ("simulation: {fault: {start_s: 10.0}}\n",
     r"field 'simulation\.fault\.start_s'.*before the end"),
    ("simulation: {fault: {r_pu: 0.0, x_pu: 0.0}}\n", r"simulation\.fault\.x_pu.*r_pu or x_pu > 0"),
    ("simulation: {horizon_s: 1.0e+7}\n",
     r"field 'simulation\.horizon_s', value 10000000\.0: must lie in \(0, 60\]"),
    ("ars: {directions: 4, top_directions: 8}\n", r"field 'ars\.top_directions'.*must not exceed"),
    ("faults:\n  evaluation:\n    - {bus: 4, duration_s: 0.15}\n",
     r"field 'faults\.evaluation'.*needs at least 2 entries"),
    ("faults:\n  evaluation:\n    - {bus: 4, duration_s: 0.15}\n    - {bus: 4, duration_s: 0.28}\n",
     r"field 'faults\.evaluation'.*lists a bus twice"),
    ("faults:\n  evaluation:\n    - {bus: 4, duration_s: 0.15}\n    - {bus: 15, duration_s: 0.1}\n",
     r"field 'faults\.evaluation'.*no fault at buses \[7\]"),
])
def test_rules_between_keys_name_the_override_file(tmp_path, override, pattern):
    _fails(tmp_path, override, pattern)


def test_a_rule_between_keys_of_two_files_names_both(tmp_path):
    """safe_method comes from config.yaml, the trained_methods that leave it out from the
    override: the error is about the first and names the second's file."""
    path = tmp_path / "override.yaml"
    path.write_text("trained_methods: [ars, sars_dual]\n")
    with pytest.raises(InputError) as caught:
        cfg.read_config([DEFAULT, path])
    assert str(caught.value) == (
        f"{DEFAULT}, field 'evaluation.safe_method', value 'sars': is not one of "
        f"'trained_methods' (['ars', 'sars_dual'], set in {path})")


def test_any_number_of_evaluation_faults_from_two_on(tmp_path):
    path = tmp_path / "override.yaml"
    path.write_text("faults:\n  evaluation:\n    - {bus: 4, duration_s: 0.15}\n"
                    "    - {bus: 7, duration_s: 0.15}\n    - {bus: 15, duration_s: 0.1}\n")
    assert [t.bus for t in cfg.read_config([DEFAULT, path]).evaluation_tasks] == [4, 7, 15]


def test_a_value_set_by_the_base_file_names_the_base_file(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text(DEFAULT.read_text().replace("motor_share: 0.40", "motor_share: 1.40"))
    other = tmp_path / "other.yaml"
    other.write_text("seeds: [0]\n")
    with pytest.raises(InputError, match=rf"^{re.escape(str(base))}, field 'case\.motor_share'"):
        cfg.read_config([base, other])


def test_a_later_file_replacing_a_list_takes_its_origin(tmp_path):
    """A list is replaced, not merged: its entries' errors name the file that set it."""
    _fails(tmp_path, "no_control_faults:\n  - {bus: 4, duration_s: -0.1}\n",
           r"field 'no_control_faults\[0\]\.duration_s', value -0\.1: must be >= 0")


def test_workflow_check_names_snakemake_config_for_a_command_line_value(project_config):
    with pytest.raises(InputError, match=r"^snakemake --config, field 'reward\.c1', value -5\.0"):
        cfg.check_workflow_config({}, [DEFAULT], {"reward": {"c1": -5.0}})
    cfg.check_workflow_config({}, [DEFAULT], {})


def test_sections_of_a_rule_are_checked_alone(project_config):
    mapping = project_config.as_dict()
    config = cfg.config_from_sections({"simulation": mapping["simulation"],
                                       "envelope": mapping["envelope"]})
    assert config.simulation.horizon_s == 10.0 and config.case is None
    with pytest.raises(InputError, match=rf"^{cfg.WORKFLOW}, field 'simulation\.stepp'"):
        cfg.config_from_sections({"simulation": {**mapping["simulation"], "stepp": 1}})


def test_the_project_is_found_from_another_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    config = cfg.read_config()
    assert config.case.tables_dir == ROOT / "config" / "case" / "ieee39"
    assert config.source == str(ROOT / "config" / "config.yaml")


def test_without_a_project_the_error_says_how_to_point_at_one(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cfg, "CHECKOUT", tmp_path)
    with pytest.raises(InputError, match="no safeshed project found .* run safeshed inside"):
        cfg.read_config()


def test_no_control_rule_rejects_an_unknown_bus(tmp_path):
    """A target asked for by hand names a bus that is not in the case: an InputError naming
    the target and the bus, no trajectory (not a KeyError deep in the simulator)."""
    import subprocess
    import sys

    override = tmp_path / "run.yaml"
    override.write_text(f"results_dir: {tmp_path}/results\nlogs_dir: {tmp_path}/logs\n")
    target = tmp_path / "results" / "no_control" / "bus999_0.15s.csv"
    result = subprocess.run([sys.executable, "-m", "snakemake", str(target), "--cores", "1",
                             "--configfile", str(override)], capture_output=True, text=True,
                            cwd=ROOT)
    assert result.returncode != 0
    assert (f"InputError: {target}, field 'bus', value 999: is not a bus of the case"
            in result.stdout + result.stderr)
    assert not target.exists()


@pytest.mark.parametrize("override, pattern", [
    ("methods:\n  sars: {safe: true, tasks: some}\n",
     r"field 'methods\.sars\.tasks', value 'some': must be one of \['all', 'feasible'\]"),
    ("methods:\n  sars: {safe: true, environment: {control_step: 0.05}}\n",
     r"field 'methods\.sars\.environment\.control_step': unknown key"),
    ("methods:\n  sars: {safe: true, environment: {sample_s: -0.01}}\n",
     r"field 'methods\.sars\.environment\.sample_s', value -0\.01: must be > 0"),
    # 0.05 s is 10 integration steps, the run's 0.02-s sample 4
    ("methods:\n  sars: {safe: true, environment: {control_step_s: 0.05}}\n",
     r"field 'methods\.sars\.environment\.control_step_s', value 0\.05: must be a whole "
     r"number of samples \(environment\.sample_s = 0\.02 s\)"),
    ("methods:\n  sars: {safe: true, environment: {sample_s: 0.0123}}\n",
     r"field 'methods\.sars\.environment\.sample_s', value 0\.0123: .*not a whole number of "
     r"0\.005 s steps"),
    # the override's sample does not divide the run's control step: the override is named
    ("methods:\n  sars: {safe: true, environment: {sample_s: 0.03}}\n",
     r"field 'methods\.sars\.environment', value \{'sample_s': 0\.03\}: must be a whole number "
     r"of samples .*\(environment\.control_step_s of the run, with the method's keys over it\)"),
    ("methods:\n  sars: {safe: true, tasks: feasible, environment: {history: 5}}\n",
     r"field 'methods\.sars\.tasks', value 'feasible': cannot be 'feasible' with an "
     r"environment override"),
    ("methods:\n  sars: {seeds: []}\n", r"field 'methods\.sars\.seeds'.*at least 1"),
    ("environment: {control_step_s: 0.05}\n",
     r"field 'environment\.control_step_s', value 0\.05: must be a whole number of samples"),
])
def test_a_methods_own_keys_are_checked_and_named(tmp_path, override, pattern):
    _fails(tmp_path, override, pattern)


def test_a_method_has_its_seeds_tasks_and_environment(tmp_path):
    path = tmp_path / "override.yaml"
    path.write_text("methods:\n  mine: {safe: true, environment: {history: 4}, seeds: [7]}\n")
    config = cfg.read_config([DEFAULT, path])
    assert config.method_seeds("ars") == config.seeds == tuple(range(10))
    assert config.method_seeds("sars_dual") == (0, 1, 2, 3, 4)
    assert config.method_seeds("mine") == (7,)
    assert config.method("sars_feasible").tasks == "feasible"
    assert config.method("sars").tasks == "all" and config.for_method("sars") is config
    mine = config.for_method("mine")
    assert mine.environment.history == 4 and config.environment.history == 10
    assert mine.for_method("mine") == mine  # applying it twice changes nothing
    step = config.for_method("sars_step005").environment
    assert (step.control_step_s, step.sample_s) == (0.05, 0.01)
    assert config.ars_args("sars_step005", 3).seed == 3
    with pytest.raises(InputError, match="unknown method"):
        config.for_method("ppo")


def test_the_control_step_method_is_the_sensitivity_variant():
    """sars_step005 trains under the sensitivity study's control_step_0.05 settings."""
    from safeshed.settings.sensitivity import VARIANTS

    variant = next(v for v in VARIANTS if v.name == "control_step_0.05")
    config = cfg.read_config([DEFAULT])
    assert set(variant.override) == {"environment"}
    assert dict(config.method("sars_step005").environment) == variant.override["environment"]


def test_the_figure_seed_must_be_a_seed_of_the_figures_methods(tmp_path):
    """The figure seed comes from config.yaml, the safe method's own seeds that leave it out
    from the override: the error is about the first and names the second's file."""
    path = tmp_path / "override.yaml"
    path.write_text("methods:\n  sars: {seeds: [1, 2]}\n")
    with pytest.raises(InputError) as caught:
        cfg.read_config([DEFAULT, path])
    assert str(caught.value) == (
        f"{DEFAULT}, field 'evaluation.figure_seed', value 0: is not one of "
        f"'methods.sars.seeds' ([1, 2], set in {path}), the seeds of evaluation.safe_method")
