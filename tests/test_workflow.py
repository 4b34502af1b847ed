"""The Snakemake workflow resolves: config valid against the schema, the DAG complete."""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import ROOT

SNAKEMAKE = [sys.executable, "-m", "snakemake"]


# The GridPACK case's dynamic tables (GENSAL, EXDC1, WSIEG1) come from the models' branch.
GRIDPACK_DYNAMICS = all((ROOT / "config" / "case" / "gridpack39" / name).is_file()
                        for name in ("machines.csv", "exciters.csv", "governors.yaml"))


@pytest.mark.parametrize("extra", [
    [], ["--configfile", "config/smoke.yaml"],
    pytest.param(["--configfile", "config/gridpack.yaml"], marks=pytest.mark.skipif(
        not GRIDPACK_DYNAMICS, reason="config/case/gridpack39 lacks its dynamic tables")),
])
def test_dry_run(extra):
    result = subprocess.run([*SNAKEMAKE, "--cores", "2", "-n", "--quiet", *extra],
                            capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stderr


def test_a_missing_compare_case_names_the_key_and_the_command(tmp_path):
    """A paper that reads a second case's data folder (paper_compare) stops, while that
    folder lacks the files, with the key and the command that builds them; a target that
    does not need the paper still resolves."""
    compare = tmp_path / "compare.yaml"
    compare.write_text("paper_compare: {name: GridPACK case, data_dir: paper/data/no_such_case,"
                       " configfile: config/gridpack.yaml}\n")
    result = subprocess.run([*SNAKEMAKE, "--cores", "1", "-n", "--quiet", "--configfile",
                             str(compare)], capture_output=True, text=True, cwd=ROOT)
    output = result.stdout + result.stderr
    assert result.returncode != 0
    assert ("InputError: field 'paper_compare.data_dir', value 'paper/data/no_such_case': "
            "holds no summary.json") in output
    assert "(snakemake --cores 2 --configfile config/gridpack.yaml)" in output
    result = subprocess.run([*SNAKEMAKE, "figures/fig1_envelope.pdf", "--cores", "1", "-n",
                             "--quiet", "--configfile", str(compare)],
                            capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stderr


def test_schema_rejects_an_unknown_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("case:\n  motor_shares: 0.4\n")
    result = subprocess.run([*SNAKEMAKE, "--cores", "1", "-n", "--configfile",
                             str(bad)], capture_output=True, text=True, cwd=ROOT)
    assert result.returncode != 0
    assert "motor_shares" in result.stdout + result.stderr


@pytest.mark.parametrize("override, field", [
    ("trained_methods: [ars, bogus]\n", "trained_methods"),
    ("evaluation: {figure_seed: 10}\n", "evaluation.figure_seed"),
    ("trained_methods: [ars, sars_dual]\n", "evaluation.safe_method"),
])
def test_inconsistent_method_and_seed_choices_are_named(tmp_path, override, field):
    bad = tmp_path / "bad.yaml"
    bad.write_text(override)
    result = subprocess.run([*SNAKEMAKE, "--cores", "1", "-n", "--configfile", str(bad)],
                            capture_output=True, text=True, cwd=ROOT)
    assert result.returncode != 0
    assert f"field '{field}'" in result.stdout + result.stderr


def test_documented_rule_graph_is_current():
    result = subprocess.run([*SNAKEMAKE, "--rulegraph", "mermaid-js"], capture_output=True,
                            text=True, cwd=ROOT, check=True)
    doc = (ROOT / "docs" / "outputs.md").read_text()
    block = doc.split("```mermaid\n", 1)[1].split("```", 1)[0]

    def graph(text):  # nodes and edges (in no fixed order); style lines carry only colours
        return [line.strip() for line in text.splitlines() if "[" in line or "-->" in line]

    assert sorted(graph(block)) == sorted(graph(result.stdout)), (
        "docs/outputs.md's rule graph is stale: paste `snakemake --rulegraph mermaid-js` "
        "into it")


def test_readme_quickstart_is_the_documented_one():
    readme = (ROOT / "README.md").read_text()
    quickstart = readme.split("## Quickstart", 1)[1].split("```bash\n", 1)[1].split("```")[0]
    assert quickstart.splitlines() == ['pip install -e ".[test]" && snakemake --cores 2',
                                       "pytest"]


def test_each_method_is_trained_and_evaluated_with_its_own_seeds(tmp_path):
    """Per-method seeds reach every per-seed rule; the feasible-task method's trainings read
    the feasibility table."""
    override = tmp_path / "seeds.yaml"
    override.write_text(f"results_dir: {tmp_path}/results\nlogs_dir: {tmp_path}/logs\n"
                        "seeds: [0, 1]\nmethods:\n  sars_dual: {seeds: [0]}\n"
                        "  sars_feasible: {seeds: [0, 3]}\n  sars_step005: {seeds: [2, 0]}\n")
    result = subprocess.run([*SNAKEMAKE, "--cores", "2", "-n", "--configfile", str(override)],
                            capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    jobs: dict[str, set] = {}
    feasibility_inputs = set()
    for block in result.stdout.split("\nrule ")[1:]:
        rule = block.split(":", 1)[0]
        wildcards = dict(part.split("=") for line in block.splitlines()
                         if line.strip().startswith("wildcards:")
                         for part in line.split(":", 1)[1].replace(" ", "").split(","))
        if "method" in wildcards:
            jobs.setdefault(rule, set()).add((wildcards["method"], int(wildcards["seed"])))
            if rule == "train" and "feasibility/feasibility.csv" in block:
                feasibility_inputs.add(wildcards["method"])
    expected = {("ars", 0), ("ars", 1), ("sars", 0), ("sars", 1), ("sars_dual", 0),
                ("sars_feasible", 0), ("sars_feasible", 3), ("sars_step005", 0),
                ("sars_step005", 2)}
    assert jobs["train"] == jobs["evaluate"] == jobs["generalisation"] == expected
    assert feasibility_inputs == {"sars_feasible"}
