# Issue 17 part 4: the evaluation faults under each modelling choice, one at a time
# (safeshed.settings.sensitivity.VARIANTS). Each variant builds its own case from the tables (the
# motor share and generator 31's records change it), so the rule reads the tables, not the
# case artifact.

from safeshed.settings.sensitivity import restores_commented_out

SENSITIVITY = f"{RESULTS}/sensitivity/sensitivity.csv"
# generator 31's commented-out records, when the case or a variant (gen31_restored) adds them
SENSITIVITY_RESTORES = (config["case"]["restore_commented_out"]
                        or restores_commented_out(CONFIG.sensitivity.variants))


rule sensitivity:
    input:
        tables=CASE_TABLES + (COMMENTED_OUT_TABLES if SENSITIVITY_RESTORES else []),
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
