"""Stage ``paper``: the replication paper, compiled from its Typst source with typst (PyPI).

The paper reads only its data folder (config ``paper_data_dir``) and the figures. The rule
first copies every file the paper reads into that folder under the names of PAPER_DATA,
with the trained policies under ``policies/<method>/seed<seed>.npz``, and writes the one
input it builds itself, ``inputs.json`` (the run's configuration, the paper's response
figures, the reader's name of each controller, the ANDES peer check's bounds, the verdict
rule's threshold, the version, the commits the trainings ran at and the machine); then it
compiles from those copies, so that the committed folder is exactly what the paper read
(``compile_paper`` rebuilds the PDF from it alone). Typst writes no date
(``#set document(date: none)``), so the same inputs give the same PDF bytes.

With config ``paper_compare``, the paper also reads a second case's ``COMPARE_DATA`` from
that case's own data folder, which its own run writes and which lies inside this one's (so
nothing is copied: the committed data folder is still exactly what the paper read). The
pairs of modelling choices that change a verdict neither changes alone are found here, for
each case, by ``safeshed.eval.sensitivity.interacting_pairs`` and passed in ``inputs.json``
(``pairs``): the paper only prints them.
"""

from __future__ import annotations

import json
from pathlib import Path

import typst

from safeshed.atomic import atomic_path, write_text
from safeshed.errors import InputError
from safeshed.eval.summary import VERDICT_THRESHOLD
from safeshed.export.peer import PEER_CHECK
from safeshed.manifest import numerical_platform, training_commits
from safeshed.names import CONTROLLER_NAMES, controller_name
from safeshed.yamlfile import read_yaml

# Each file the paper reads (its sys.inputs key) and its name in the data folder. The seed
# statistics and generalisation tables are the summary's own, as CSV for a reader.
PAPER_DATA = {
    "summary": "summary.json",
    "seed_statistics": "seed_statistics.csv",
    "generalisation": "generalisation.csv",
    "stability": "critical_clearing.csv",
    "powerflow": "powerflow_buses.csv",
    "reach": "max_shed_training_faults.csv",
    "feasibility": "feasibility.csv",
    "sensitivity": "sensitivity.csv",
    "sensitivity_pairs": "sensitivity_pairs.csv",
    "inputs": "inputs.json",
}
POLICIES = "policies"
# The files of a compared case's data folder the paper reads (its sys.inputs key and name).
COMPARE_DATA = {f"compare_{key}": PAPER_DATA[key]
                for key in ("summary", "feasibility", "sensitivity", "sensitivity_pairs")}
# The yes/no verdicts of the sensitivity tables whose pair interactions the paper reports.
INTERACTION_COLUMNS = ("feasible", "max_shed_envelope_met")


def policy_name(run: str) -> str:
    """Where the policy of a training run (``<method>/seed<seed>``) goes in the data folder."""
    return f"{POLICIES}/{run}.npz"


def compare_files(config: dict, root: Path = Path(".")) -> dict[str, str]:
    """The compared case's files (``COMPARE_DATA``'s keys -> paths from the project folder
    ``root``) of config ``paper_compare``; none when it is null or absent. A folder outside
    ``paper_data_dir``, or one that lacks a file, is an InputError naming the key (and, for a
    missing file, the command that writes it)."""
    compare = config.get("paper_compare")
    if not compare:
        return {}
    data_dir = Path(compare["data_dir"])
    own = Path(config["paper_data_dir"])
    if (root / own).resolve() not in (root / data_dir).resolve().parents:
        raise InputError(f"must lie inside paper_data_dir ({own}), so that the committed data "
                         "are exactly what the paper read", field="paper_compare.data_dir",
                         value=str(data_dir))
    files = {key: (data_dir / name).as_posix() for key, name in COMPARE_DATA.items()}
    missing = [name for key, name in COMPARE_DATA.items() if not (root / files[key]).is_file()]
    if missing:
        raise InputError(
            f"holds no {', '.join(missing)}: the {compare['name']}'s own run writes "
            f"{'it' if len(missing) == 1 else 'them'} (snakemake --cores 2 --configfile "
            f"{compare['configfile']}); or set paper_compare to null (--config paper_compare=)",
            field="paper_compare.data_dir", value=str(data_dir))
    return files


def _cell(value):
    """A table cell as JSON: text as it is, a number as a number, missing as null."""
    if isinstance(value, str):
        return value
    if value is None or value != value:  # NaN: a run that failed
        return None
    return value.item() if hasattr(value, "item") else value


def pair_study(single_csv: Path, pairs_csv: Path) -> dict:
    """What the paper says of a case's pairs of modelling choices: how many pairs were run,
    and, per yes/no verdict of ``INTERACTION_COLUMNS``, the rows of ``interacting_pairs``
    (the pairs that change it on a fault though neither choice alone does) with the
    default's value beside the pair's; null for a verdict the tables do not hold (no
    search) and for every verdict when no pair was run (not known, rather than none)."""
    import pandas as pd

    from safeshed.eval.sensitivity import interacting_pairs

    single = pd.read_csv(single_csv)
    pairs = pd.read_csv(pairs_csv)
    run = pairs[["variant_a", "variant_b"]].drop_duplicates()
    defaults = {(r.bus, r.duration_s): r for _, r in single[single.variant == "default"].iterrows()}
    interactions: dict[str, list | None] = {}
    for column in INTERACTION_COLUMNS:
        if run.empty or column not in single or column not in pairs:
            interactions[column] = None
            continue
        found = interacting_pairs(pairs, single, column)
        interactions[column] = [
            {"variant_a": r.variant_a, "variant_b": r.variant_b, "bus": int(r.bus),
             "duration_s": float(r.duration_s), "value": _cell(r[column]),
             "default": _cell(defaults[(r.bus, r.duration_s)][column])}
            for _, r in found.iterrows()]
    return {"pairs_run": len(run), "interactions": interactions}


def _copy(source: Path, target: Path) -> None:
    with atomic_path(target) as tmp:
        tmp.write_bytes(Path(source).read_bytes())


def release(citation: Path) -> dict:
    """The authors, version and release date of CITATION.cff (the paper's)."""
    document = read_yaml(Path(citation))
    authors = [a.get("name") or f"{a['given-names']} {a['family-names']}"
               for a in document["authors"]]
    return {"authors": authors, "version": str(document["version"]),
            "date": str(document["date-released"])}


def write_paper_data(data_dir: Path, files: dict[str, str], policies: dict[str, str],
                     inputs: dict) -> None:
    """Copy ``files`` (PAPER_DATA's keys but ``inputs``) and ``policies`` (by training run)
    into ``data_dir``, each atomically, and write ``inputs`` as its ``inputs.json``."""
    expected = set(PAPER_DATA) - {"inputs"}
    if set(files) != expected:
        raise InputError(f"must name exactly the paper's files {sorted(expected)}",
                         field="files", value=sorted(files))
    for key, source in files.items():
        _copy(Path(source), data_dir / PAPER_DATA[key])
    for run, source in policies.items():
        _copy(Path(source), data_dir / policy_name(run))
    # a policy of a run this configuration no longer trains is not data of this paper
    wanted = {data_dir / policy_name(run) for run in policies}
    for stale in sorted((data_dir / POLICIES).rglob("*.npz")):
        if stale not in wanted:
            stale.unlink()
    write_text(data_dir / PAPER_DATA["inputs"],
               json.dumps(inputs, indent=2, sort_keys=True) + "\n")


def paper_inputs(config: dict, responses: dict, trainings: dict[str, str],
                 citation: Path, pairs: dict[str, tuple[Path, Path]] | None = None) -> dict:
    """``inputs.json``. ``responses``: figure name -> (role, fault bus, paper figure number,
    method); ``trainings``: the params.json of each training run (by run name); ``pairs``:
    per case (``this``, ``compare``) its sensitivity and pairs tables, read by
    ``pair_study``."""
    return {
        "pairs": {case: pair_study(*tables) for case, tables in (pairs or {}).items()},
        "config": config,
        "responses": [{"name": name, "role": role, "bus": bus, "number": number,
                       "method": method, "controller": controller_name(method)}
                      for name, (role, bus, number, method) in responses.items()],
        # the reader's name of every controller key the tables show (safeshed.names)
        "controller_names": {key: controller_name(key) for key in
                             [*CONTROLLER_NAMES, *config.get("trained_methods", [])]},
        "peer_check": PEER_CHECK,
        "verdict_threshold": VERDICT_THRESHOLD,
        "release": release(citation),
        "training_commits": training_commits({k: Path(v) for k, v in trainings.items()}),
        "platform": numerical_platform(),
    }


def compile_paper(source: Path, pdf: Path, data_dir: Path, figures_dir: Path,
                  root: Path = Path(".")) -> None:
    """Compile ``source`` from the data folder and the figures alone (paths from ``root``,
    the project folder, outside which typst reads nothing)."""
    root = root.resolve()
    paths = {key: Path(data_dir) / name for key, name in PAPER_DATA.items()}
    # the compared case's files, from the folder the data folder's configuration names
    inputs_json = root / paths["inputs"]
    written = json.loads(inputs_json.read_text(encoding="utf-8")) if inputs_json.is_file() else {}
    compare = written.get("config", {}).get("paper_compare")
    if compare:
        paths.update({key: Path(compare["data_dir"]) / name
                      for key, name in COMPARE_DATA.items()})
    sys_inputs = {}
    for key, path in {**paths, "figures": Path(figures_dir)}.items():
        resolved = (root / path).resolve()
        if root not in resolved.parents and resolved != root:
            raise InputError("must lie inside the project folder (typst reads only there)",
                             field=key, value=str(path))
        sys_inputs[key] = "/" + resolved.relative_to(root).as_posix()
    with atomic_path(pdf) as tmp:
        try:
            typst.compile(str(source), output=str(tmp), root=str(root), sys_inputs=sys_inputs)
        except typst.TypstError as exc:
            raise InputError(f"typst could not compile it:\n{exc.diagnostic}",
                             file=source) from None


def build_paper(source: Path, pdf: Path, data_dir: Path, figures_dir: Path, files: dict,
                policies: dict, inputs: dict, root: Path = Path(".")) -> None:
    """The rule: the data folder written (``write_paper_data``), then the paper compiled
    from it."""
    write_paper_data(root / data_dir, {k: str(root / v) for k, v in files.items()},
                     {k: str(root / v) for k, v in policies.items()}, inputs)
    compile_paper(source, pdf, data_dir, figures_dir, root)
