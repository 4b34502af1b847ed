"""The paper build (typst) and the figures' manifest."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from safeshed.errors import InputError
from safeshed.export.peer import PEER_CHECK
from safeshed.manifest import git_state, job_times, write_manifest
from safeshed.paper import (
    COMPARE_DATA,
    PAPER_DATA,
    build_paper,
    compare_files,
    compile_paper,
    paper_inputs,
    policy_name,
)

from conftest import ROOT

SOURCE = """#set document(date: none)
#let S = json(sys.inputs.at("summary"))
#let P = json(sys.inputs.at("inputs"))
#let F = csv(sys.inputs.at("feasibility"), row-type: dictionary)
Claims: #S.claims.len(); seeds #P.config.seeds.len(); feasible #F.at(0).feasible.
#let CP = P.config.at("paper_compare", default: none)
#if CP != none [
  #let O = json(sys.inputs.at("compare_summary"))
  #let OF = csv(sys.inputs.at("compare_feasibility"), row-type: dictionary)
  #let OS = csv(sys.inputs.at("compare_sensitivity"), row-type: dictionary)
  #let OP = csv(sys.inputs.at("compare_sensitivity_pairs"), row-type: dictionary)
  #CP.name: claims #O.claims.len(); feasible #OF.at(0).feasible; rows #OS.len(), #OP.len().
]
"""
# A one-at-a-time table and a pairs table of one fault: a and b leave its verdicts the
# default's, c changes feasibility alone; a+b changes it together, a+c does not count.
SINGLE = ("variant,bus,duration_s,feasible,max_shed_envelope_met\n"
          "default,4,0.15,no,no\na,4,0.15,no,no\nb,4,0.15,no,no\nc,4,0.15,yes,no\n")
PAIRS = ("variant_a,variant_b,variant,bus,duration_s,feasible,max_shed_envelope_met\n"
         "a,b,a+b,4,0.15,yes,yes\na,c,a+c,4,0.15,yes,no\nb,c,b+c,4,0.15,yes,no\n")
TABLES = {"sensitivity": SINGLE, "sensitivity_pairs": PAIRS}
CITATION = "authors:\n  - name: Us\nversion: 1.2.3\ndate-released: '2026-01-02'\n"


def project(tmp_path: Path, claims: int = 2) -> dict[str, str]:
    """A project folder with the paper's source and one small file per input the paper
    reads (paths from the folder), as the workflow's rules would have written them."""
    (tmp_path / "p.typ").write_text(SOURCE)
    (tmp_path / "CITATION.cff").write_text(CITATION)
    files = {}
    for key, name in PAPER_DATA.items():
        if key == "inputs":
            continue
        path = tmp_path / "results" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"claims": list(range(claims))}) if key == "summary"
                        else TABLES.get(key, "bus,feasible\n4,no\n"))
        files[key] = f"results/{name}"
    policy = tmp_path / "results" / "train" / "sars" / "seed0" / "policy.npz"
    policy.parent.mkdir(parents=True)
    policy.write_bytes(b"a policy")
    (tmp_path / "figs").mkdir()
    return files


def inputs(tmp_path: Path, config: dict, responses: dict | None = None) -> dict:
    """inputs.json as the rule writes it: each case's pairs read from its two tables."""
    pairs = {"this": (tmp_path / "results" / PAPER_DATA["sensitivity"],
                      tmp_path / "results" / PAPER_DATA["sensitivity_pairs"])}
    if config.get("paper_compare"):
        folder = tmp_path / config["paper_compare"]["data_dir"]
        pairs["compare"] = (folder / PAPER_DATA["sensitivity"],
                            folder / PAPER_DATA["sensitivity_pairs"])
    return paper_inputs(config, responses or {}, {}, tmp_path / "CITATION.cff",
                        pairs if pairs["this"][0].is_file() else None)


COMPARED = {"seeds": [0, 1], "paper_data_dir": "data",
            "paper_compare": {"name": "other case", "data_dir": "data/other",
                              "configfile": "config/other.yaml"}}


def compared_case(tmp_path: Path, claims: int = 3) -> Path:
    """The compared case's data folder, inside the data folder, as its own run writes it."""
    folder = tmp_path / "data" / "other"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "summary.json").write_text(json.dumps({"claims": list(range(claims))}))
    (folder / "feasibility.csv").write_text("bus,feasible\n4,yes\n")
    (folder / "sensitivity.csv").write_text(SINGLE)
    (folder / "sensitivity_pairs.csv").write_text(PAIRS.replace("a,b,a+b,4,0.15,yes,yes",
                                                                "a,b,a+b,4,0.15,no,yes"))
    return folder


POLICIES = {"sars/seed0": "results/train/sars/seed0/policy.npz"}


def build(tmp_path: Path, files: dict, pdf: str = "paper.pdf", config: dict | None = None,
          responses: dict | None = None) -> Path:
    build_paper(Path("p.typ"), tmp_path / pdf, Path("data"), Path("figs"), files, POLICIES,
                inputs(tmp_path, config or {"seeds": [0, 1]}, responses), root=tmp_path)
    return tmp_path / pdf


def test_the_paper_compiles_from_its_inputs_and_is_byte_identical(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    files = project(tmp_path)
    pdfs = [build(tmp_path, files, f"{name}.pdf").read_bytes() for name in ("a", "b")]
    assert pdfs[0].startswith(b"%PDF") and pdfs[0] == pdfs[1]
    written = json.loads((tmp_path / "data" / "inputs.json").read_text())
    assert written["config"] == {"seeds": [0, 1]}
    assert written["release"] == {"authors": ["Us"], "version": "1.2.3", "date": "2026-01-02"}
    assert written["peer_check"] == PEER_CHECK  # the test's bounds, which the paper quotes


def test_the_data_folder_holds_exactly_what_the_paper_read(tmp_path, monkeypatch):
    """What part 8 of issue 17 asks of the committed paper/data: the paper rebuilt from the
    data folder alone (and the figures) is the PDF the rule wrote; here on a small project,
    so that the property is checked on every run, committed artifact or not."""
    monkeypatch.chdir(tmp_path)
    files = project(tmp_path)
    pdf = build(tmp_path, files)
    for key, path in files.items():
        assert (tmp_path / "data" / PAPER_DATA[key]).read_bytes() == \
            (tmp_path / path).read_bytes()
    assert (tmp_path / "data" / policy_name("sars/seed0")).read_bytes() == b"a policy"
    # the sources change after the paper: the data folder, not them, rebuilds it
    (tmp_path / files["summary"]).write_text(json.dumps({"claims": [1, 2, 3, 4, 5]}))
    compile_paper(Path("p.typ"), tmp_path / "again.pdf", Path("data"), Path("figs"),
                  root=tmp_path)
    assert (tmp_path / "again.pdf").read_bytes() == pdf.read_bytes()
    # and a data folder with other numbers gives another paper
    build(tmp_path, files, "other.pdf")
    assert (tmp_path / "other.pdf").read_bytes() != pdf.read_bytes()


def test_the_paper_reads_the_compared_case_from_its_own_folder(tmp_path, monkeypatch):
    """With paper_compare, the paper reads the other case's files where its own run wrote
    them, inside the data folder: nothing is copied, the data folder alone rebuilds the
    paper, and another compared summary gives another paper."""
    monkeypatch.chdir(tmp_path)
    files = project(tmp_path)
    alone = build(tmp_path, files, "alone.pdf")
    folder = compared_case(tmp_path)
    assert compare_files(COMPARED, tmp_path) == {
        key: f"data/other/{name}" for key, name in COMPARE_DATA.items()}
    both = build(tmp_path, files, "both.pdf", COMPARED)
    assert both.read_bytes() != alone.read_bytes()
    compile_paper(Path("p.typ"), tmp_path / "again.pdf", Path("data"), Path("figs"),
                  root=tmp_path)
    assert (tmp_path / "again.pdf").read_bytes() == both.read_bytes()
    written = json.loads((tmp_path / "data" / "inputs.json").read_text())
    assert written["config"]["paper_compare"] == COMPARED["paper_compare"]
    assert set(written["pairs"]) == {"this", "compare"}
    (folder / "summary.json").write_text(json.dumps({"claims": [1]}))
    compile_paper(Path("p.typ"), tmp_path / "other.pdf", Path("data"), Path("figs"),
                  root=tmp_path)
    assert (tmp_path / "other.pdf").read_bytes() != both.read_bytes()
    # without a compared case (null, as config/smoke.yaml and config/gridpack.yaml set) the
    # paper is the single case's again
    build(tmp_path, files, "none.pdf", {**COMPARED, "paper_compare": None})
    assert (tmp_path / "none.pdf").read_bytes() == alone.read_bytes()
    assert compare_files({**COMPARED, "paper_compare": None}) == {}
    assert compare_files({"paper_data_dir": "data"}) == {}


def test_a_missing_compared_case_is_one_line_naming_the_key_and_the_command(tmp_path):
    with pytest.raises(InputError) as missing:
        compare_files(COMPARED, tmp_path)
    line = str(missing.value)
    assert "\n" not in line
    assert line.startswith("field 'paper_compare.data_dir', value 'data/other': holds no "
                           "summary.json, feasibility.csv, sensitivity.csv, sensitivity_pairs.csv")
    assert "(snakemake --cores 2 --configfile config/other.yaml)" in line
    folder = compared_case(tmp_path)
    (folder / "sensitivity_pairs.csv").unlink()
    with pytest.raises(InputError, match="holds no sensitivity_pairs.csv: the other case's "
                                         "own run writes it"):
        compare_files(COMPARED, tmp_path)
    outside = {**COMPARED, "paper_compare": {**COMPARED["paper_compare"], "data_dir": "other"}}
    with pytest.raises(InputError, match=r"'paper_compare.data_dir', value 'other': must lie "
                                         r"inside paper_data_dir \(data\)"):
        compare_files(outside, tmp_path)


def test_the_interactions_passed_to_the_paper_are_interacting_pairs_rows(tmp_path):
    import pandas as pd

    from safeshed.eval.sensitivity import interacting_pairs

    project(tmp_path)
    compared_case(tmp_path)
    pairs = inputs(tmp_path, COMPARED)["pairs"]
    for case, folder in (("this", tmp_path / "results"), ("compare", tmp_path / "data" / "other")):
        single = pd.read_csv(folder / "sensitivity.csv")
        table = pd.read_csv(folder / "sensitivity_pairs.csv")
        assert pairs[case]["pairs_run"] == 3
        for column in ("feasible", "max_shed_envelope_met"):
            found = interacting_pairs(table, single, column)
            assert [(r["variant_a"], r["variant_b"], r["bus"], r["duration_s"], r["value"])
                    for r in pairs[case]["interactions"][column]] == \
                list(zip(found.variant_a, found.variant_b, found.bus, found.duration_s,
                         found[column], strict=True))
            assert all(r["default"] == "no" for r in pairs[case]["interactions"][column])
    # this case: a+b makes the fault feasible together; c alone does, so a+c and b+c do not count
    assert [(r["variant_a"], r["variant_b"]) for r in pairs["this"]["interactions"]["feasible"]] \
        == [("a", "b")]
    assert pairs["compare"]["interactions"]["feasible"] == []
    assert len(pairs["compare"]["interactions"]["max_shed_envelope_met"]) == 1


def test_a_study_without_pairs_or_search_passes_what_it_has(tmp_path):
    single = tmp_path / "single.csv"
    single.write_text("variant,bus,duration_s,max_shed_envelope_met\ndefault,4,0.15,no\n")
    empty = tmp_path / "pairs.csv"
    empty.write_text("variant_a,variant_b,variant\n")
    doc = paper_inputs({}, {}, {}, _citation(tmp_path), {"this": (single, empty)})
    # no pair run: not known, which the paper must not print as "no pair changes it"
    assert doc["pairs"]["this"] == {"pairs_run": 0, "interactions": {
        "feasible": None, "max_shed_envelope_met": None}}
    ran = tmp_path / "ran.csv"
    ran.write_text("variant_a,variant_b,variant,bus,duration_s,max_shed_envelope_met\n"
                   "a,b,a+b,4,0.15,no\n")
    doc = paper_inputs({}, {}, {}, _citation(tmp_path), {"this": (single, ran)})
    assert doc["pairs"]["this"] == {"pairs_run": 1, "interactions": {
        "feasible": None, "max_shed_envelope_met": []}}


def _citation(tmp_path: Path) -> Path:
    (tmp_path / "CITATION.cff").write_text(CITATION)
    return tmp_path / "CITATION.cff"


def test_a_policy_no_longer_trained_leaves_the_data_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    files = project(tmp_path)
    stale = tmp_path / "data" / policy_name("ars/seed9")
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"old")
    build(tmp_path, files)
    assert not stale.exists() and (tmp_path / "data" / policy_name("sars/seed0")).exists()


def test_the_paper_must_be_given_every_file_it_reads(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    files = project(tmp_path)
    del files["sensitivity"]
    with pytest.raises(InputError, match="sensitivity"):
        build(tmp_path, files)


@pytest.mark.skipif(not (ROOT / "paper" / "data" / "summary.json").exists(), reason=(
    "paper/data/ is not committed yet: the default run's artifact has not been regenerated "
    "since the paper reads its data from there (snakemake --cores 2 writes it)"))
def test_the_committed_paper_is_the_committed_datas(tmp_path):
    compile_paper(ROOT / "paper" / "replication.typ", tmp_path / "replication.pdf",
                  ROOT / "paper" / "data", ROOT / "figures", root=ROOT)
    assert (tmp_path / "replication.pdf").read_bytes() == \
        (ROOT / "paper" / "replication.pdf").read_bytes(), (
        "paper/replication.pdf is not what paper/replication.typ gives from the committed "
        "paper/data/ and figures/: rerun the workflow and commit all three together")


def test_the_paper_is_given_every_controllers_readable_name(tmp_path):
    (tmp_path / "CITATION.cff").write_text(CITATION)
    doc = inputs(tmp_path, {"seeds": [0], "trained_methods": ["sars_dual", "mine"]},
                 {"fig6_safe_ars_bus7": ("safe", 7, 6, "sars_dual")})
    assert doc["responses"][0]["controller"] == "safe ARS (dual rule)"
    names = doc["controller_names"]
    assert names["uvls"] == "UVLS" and names["max_shed"] == "most shedding allowed"
    assert names["ars"] == "standard ARS" and names["mine"] == "mine"


def test_an_input_outside_the_project_is_named(tmp_path):
    (tmp_path / "p.typ").write_text(SOURCE)
    with pytest.raises(InputError, match="summary"):
        compile_paper(tmp_path / "p.typ", tmp_path / "a.pdf", Path("../elsewhere"),
                      Path("figs"), root=tmp_path)


def test_a_typst_error_names_the_source_and_writes_no_pdf(tmp_path):
    (tmp_path / "p.typ").write_text("#let x = 1 +\n")
    with pytest.raises(InputError, match="p.typ"):
        compile_paper(tmp_path / "p.typ", tmp_path / "a.pdf", Path("data"), Path("figs"),
                      root=tmp_path)
    assert not (tmp_path / "a.pdf").exists()


def benchmark(path: Path, seconds: float, rss: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\t"
                    f"cpu_time\n{seconds}\t0:00:01\t{rss}\t1\t1\t1\t0\t0\t50\t{seconds / 2}\n")


def test_manifest_sums_the_jobs_and_hashes_the_figures(tmp_path):
    logs = tmp_path / "logs"
    benchmark(logs / "train" / "ars" / "seed0.benchmark.tsv", 100.0, 800.0)
    benchmark(logs / "train" / "ars" / "seed1.benchmark.tsv", 50.0, 900.0)
    benchmark(logs / "faults.benchmark.tsv", 2.0, 100.0)
    times = job_times(logs)
    assert times["jobs_wall_s"] == 152.0 and times["jobs_cpu_s"] == 76.0
    assert times["peak_rss_mb"] == 900.0
    assert times["wall_s_by_stage"] == {"faults": 2.0, "train": 150.0}
    figure = tmp_path / "fig1_envelope.png"
    figure.write_bytes(b"png")
    paper = tmp_path / "paper.pdf"
    paper.write_bytes(b"pdf")
    doc = write_manifest(tmp_path / "MANIFEST.json", {"a": 1}, [figure],
                         {"fig1_envelope": "workflow/scripts/figure_envelope.py"}, paper, logs)
    assert doc["figures"][0]["script"] == "workflow/scripts/figure_envelope.py"
    assert doc["figures"][0]["sha256"] == hashlib.sha256(b"png").hexdigest()
    assert json.loads((tmp_path / "MANIFEST.json").read_text())["jobs"] == times
    assert {"cpu", "machine", "avx2_fma", "libc"} <= set(doc["numerical_platform"])


def test_manifest_names_the_processor_and_its_scope_of_bit_identity(tmp_path):
    from safeshed.manifest import numerical_platform

    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nmodel name\t: X\nflags\t\t: fpu sse2 avx2 fma\n\n"
                    "processor\t: 1\nflags\t\t: fpu sse2\n")
    record = numerical_platform(info)
    assert record["cpu"] == "X" and record["avx2_fma"] is True
    info.write_text("model name\t: Y\nflags\t\t: fpu sse2 avx2\n")
    assert numerical_platform(info)["avx2_fma"] is False
    assert numerical_platform(tmp_path / "absent")["avx2_fma"] is False


def git(folder: Path, *args: str) -> None:
    import subprocess

    subprocess.run(["git", "-C", str(folder), "-c", "user.name=t", "-c", "user.email=t@t",
                    *args], check=True, capture_output=True)


def test_the_commit_is_recorded_and_a_missing_one_says_why(tmp_path, monkeypatch):
    tarball = tmp_path / "unpacked"
    (tarball / "src").mkdir(parents=True)
    state = git_state(tarball)
    assert state["commit"] is None and state["dirty"] is None
    assert "not a git checkout" in state["unknown_because"]

    checkout = tmp_path / "checkout"
    (checkout / "src").mkdir(parents=True)
    (checkout / "src" / "a.py").write_text("x = 1\n")
    git(checkout, "init", "-q")
    git(checkout, "add", ".")
    git(checkout, "commit", "-q", "-m", "one")
    state = git_state(checkout)
    assert len(state["commit"]) == 40 and state["dirty"] is False
    assert state["unknown_because"] is None
    (checkout / "figures").mkdir()
    (checkout / "figures" / "f.png").write_bytes(b"a run's output")  # not code: still clean
    assert git_state(checkout)["dirty"] is False
    (checkout / "src" / "a.py").write_text("x = 2\n")
    assert git_state(checkout) == {**state, "dirty": True}
    # a folder inside a checkout, not its top (a tarball unpacked in one): no commit of its own
    assert git_state(checkout / "src")["commit"] is None
    monkeypatch.setenv("PATH", str(tmp_path))  # no git on it
    assert git_state(checkout)["unknown_because"] == "git is not installed"


def test_the_manifest_records_the_commit_of_the_figures_and_of_each_training(tmp_path):
    figure, paper = tmp_path / "fig1_envelope.png", tmp_path / "paper.pdf"
    figure.write_bytes(b"png")
    paper.write_bytes(b"pdf")
    trained = {"git": {"commit": "a" * 40, "dirty": False, "unknown_because": None}}
    (tmp_path / "new.json").write_text(json.dumps(trained))
    (tmp_path / "old.json").write_text(json.dumps({"method": "ars"}))
    doc = write_manifest(tmp_path / "MANIFEST.json", {}, [figure],
                         {"fig1_envelope": "s.py"}, paper, tmp_path / "logs",
                         {"sars/seed0": tmp_path / "new.json", "ars/seed0": tmp_path / "old.json"})
    here = git_state()
    assert (doc["commit"], doc["uncommitted_code_changes"], doc["commit_unknown_because"]) == \
        (here["commit"], here["dirty"], here["unknown_because"])
    assert doc["training_commits"]["sars/seed0"] == trained["git"]
    old = doc["training_commits"]["ars/seed0"]
    assert old["commit"] is None and "records no commit" in old["unknown_because"]
