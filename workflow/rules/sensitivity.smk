# Issue 17 part 4: the evaluation faults under each modelling choice, one at a time
# (safeshed.settings.sensitivity.VARIANTS). Each variant builds its own case from the tables (the
# motor share and generator 31's records change it), so the rule reads the tables, not the
# case artifact.

SENSITIVITY = f"{RESULTS}/sensitivity/sensitivity.csv"


rule sensitivity:
    input:
        tables=CASE_TABLES + COMMENTED_OUT_TABLES,
    output:
        table=SENSITIVITY,
    params:
        config=sections(*EPISODE, "faults", "sensitivity", "feasibility"),
    log:
        f"{LOGS}/sensitivity.log",
    benchmark:
        f"{LOGS}/sensitivity.benchmark.tsv"
    script:
        "../scripts/sensitivity.py"
