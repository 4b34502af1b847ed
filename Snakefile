# safeshed: the whole replication, from case data to the paper. `snakemake --cores 2`.
from safeshed.case.network import check_fault_buses
from safeshed.config import check_workflow_config


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


# The schema (no unknown keys), finite numbers and the rules between keys, in one place for
# the workflow and the command line; an error names the file (or --config) of the bad value.
# The files are read again (YAML 1.2, a key given twice is an error) and `config` replaced by
# what was checked.
CONFIG = check_workflow_config(config, ["config/config.yaml", *workflow.overwrite_configfiles],
                               dict(workflow.config_settings.config))
check_fault_buses(CONFIG)

RESULTS = config["results_dir"]
LOGS = config["logs_dir"]
CASE = f"{RESULTS}/case/{config['case']['name']}"


def sections(*names):
    """The configuration sections a rule reads, as its params: a change elsewhere in the
    configuration does not make Snakemake rerun it."""
    return {name: config[name] for name in names}


def method_seeds(method):
    """The seeds a method is trained with: its own, else the top-level seeds."""
    return list(CONFIG.method_seeds(method))


def method_sections(method, *names):
    """``sections`` of a rule that runs a trained method's policy, with the method's entry:
    the script runs it in the method's environment (Config.for_method), and a change of the
    entry reruns the rule."""
    return {**sections(*names), "methods": {method: config["methods"][method]}}


# What the simulation of the case depends on.
SIMULATION = ("case", "simulation", "envelope")
# ... and an episode of the load-shedding task.
EPISODE = (*SIMULATION, "reward", "environment")


include: "workflow/rules/case.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/faults.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/feasibility.smk"
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/paper.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        f"{CASE}.npz",
        f"{CASE}_powerflow_buses.csv",
        f"{CASE}_powerflow_generators.csv",
        no_control_targets(),
        train_targets(),
        SUMMARY.values(),
        figure_targets(),
        # the paper needs the feasibility and sensitivity tables too (its data folder)
        config["paper_pdf"],
        f"{FIG}/MANIFEST.json",
        REPORT_PAGES.values(),
