# Stage 3: fault sets. Training tasks, evaluation faults and the generalisation grid.


rule faults:
    input:
        case=f"{CASE}.npz",
    output:
        training=f"{RESULTS}/faults/training.csv",
        evaluation=f"{RESULTS}/faults/evaluation.csv",
        grid=f"{RESULTS}/faults/grid.csv",
    params:
        config=sections("case", "faults"),
    log:
        f"{LOGS}/faults.log",
    benchmark:
        f"{LOGS}/faults.benchmark.tsv"
    script:
        "../scripts/faults.py"
