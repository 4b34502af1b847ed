# Issue 17 part 4: the evaluation faults under each modelling choice, one at a time
# (safeshed.settings.sensitivity.VARIANTS), and under every pair of them (issue 24 part 2,
# sensitivity.pairs; an empty table when off). Each variant builds its own case from the
# tables (the motor share and generator 31's records change it), so the rules read the
# tables, not the case artifact.

from safeshed.settings.sensitivity import restores_commented_out

SENSITIVITY = f"{RESULTS}/sensitivity/sensitivity.csv"
SENSITIVITY_PAIRS = f"{RESULTS}/sensitivity/sensitivity_pairs.csv"
# generator 31's commented-out records, when the case or a variant (gen31_restored) adds them
SENSITIVITY_RESTORES = (config["case"]["restore_commented_out"]
                        or restores_commented_out(CONFIG.sensitivity.variants))
SENSITIVITY_TABLES = CASE_TABLES + (COMMENTED_OUT_TABLES if SENSITIVITY_RESTORES else [])


rule sensitivity:
    input:
        tables=SENSITIVITY_TABLES,
    output:
        table=SENSITIVITY,
    params:
        config=sections(*EPISODE, "faults", "sensitivity", "feasibility"),
    threads: workflow.cores
    log:
        f"{LOGS}/sensitivity.log",
    benchmark:
        f"{LOGS}/sensitivity.benchmark.tsv"
    script:
        "../scripts/sensitivity.py"


rule sensitivity_pairs:
    input:
        tables=SENSITIVITY_TABLES,
    output:
        table=SENSITIVITY_PAIRS,
    params:
        config=sections(*EPISODE, "faults", "sensitivity", "feasibility"),
    threads: workflow.cores
    log:
        f"{LOGS}/sensitivity_pairs.log",
    benchmark:
        f"{LOGS}/sensitivity_pairs.benchmark.tsv"
    script:
        "../scripts/sensitivity_pairs.py"
