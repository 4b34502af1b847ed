# Stage 7: the replication paper (Typst, compiled with the typst package) and the manifest
# of the figures (how they were made). The paper reads copies of its files in
# config paper_data_dir (safeshed.paper.PAPER_DATA), committed with the default run's paper.
# With config paper_compare it also reads a second case's files (safeshed.paper.COMPARE_DATA)
# where that case's own run wrote them, inside paper_data_dir (committed with it).

from safeshed.paper import PAPER_DATA, compare_files, policy_name

PAPER_DATA_DIR = config["paper_data_dir"]
PAPER_FILES = {
    "summary": SUMMARY["summary"],
    "seed_statistics": SUMMARY["seed_statistics"],
    "generalisation": SUMMARY["generalisation"],
    "stability": f"{RESULTS}/stability/critical_clearing.csv",
    "powerflow": f"{CASE}_powerflow_buses.csv",
    "reach": f"{RESULTS}/evaluate/max_shed/training_faults.csv",
    "feasibility": FEASIBILITY,
    "sensitivity": SENSITIVITY,
    "sensitivity_pairs": SENSITIVITY_PAIRS,
}


def paper_compare(wildcards):
    """The compared case's files (config paper_compare), by key; none without one. A missing
    file is an error naming the key and the command that writes it, raised only when the
    paper is wanted (a training or a figure does not need them)."""
    return compare_files(config)


def training_runs(name):
    """``name`` (params.json, policy.npz) of every training run, by run (method/seed)."""
    return {f"{m}/seed{s}": f"{RESULTS}/train/{m}/seed{s}/{name}"
            for m in config["trained_methods"] for s in method_seeds(m)}


rule paper:
    input:
        unpack(paper_compare),
        source="paper/replication.typ",
        bibliography="paper/references.yml",
        citation="CITATION.cff",
        figures=[f"{FIG}/{name}.pdf" for name in FIGURES],
        policies=list(training_runs("policy.npz").values()),
        trainings=list(training_runs("params.json").values()),
        **PAPER_FILES,
    output:
        pdf=config["paper_pdf"],
        data=[f"{PAPER_DATA_DIR}/{name}" for name in PAPER_DATA.values()],
        policies=[f"{PAPER_DATA_DIR}/{policy_name(run)}" for run in training_runs("policy.npz")],
    params:
        config=config,
        responses={name: (role, bus, int(name[3]), ROLES[role])
                   for name, (role, bus) in RESPONSES.items()},
        files=PAPER_FILES,
        policies=training_runs("policy.npz"),
        trainings=training_runs("params.json"),
        data_dir=PAPER_DATA_DIR,
        figures_dir=FIG,
    log:
        f"{LOGS}/paper.log",
    benchmark:
        f"{LOGS}/paper.benchmark.tsv"
    script:
        "../scripts/paper.py"


rule manifest:
    input:
        figures=figure_targets(),
        paper=config["paper_pdf"],
        trainings=list(training_runs("params.json").values()),
    output:
        manifest=f"{FIG}/MANIFEST.json",
    params:
        config=config,
        scripts=FIGURE_SCRIPTS,
        logs_dir=LOGS,
        trainings=training_runs("params.json"),
    log:
        f"{LOGS}/manifest.log",
    script:
        "../scripts/manifest.py"
