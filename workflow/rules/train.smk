# Stage 4: training. Standard ARS, safe ARS and its dual-gradient variant, one job per seed.


def train_targets():
    return [
        f"{RESULTS}/train/{method}/seed{seed}/policy.npz"
        for method in config["trained_methods"]
        for seed in config["seeds"]
    ]


rule train:
    input:
        case=f"{CASE}.npz",
        tasks=f"{RESULTS}/faults/training.csv",
    output:
        policy=f"{RESULTS}/train/{{method}}/seed{{seed}}/policy.npz",
        log_csv=f"{RESULTS}/train/{{method}}/seed{{seed}}/training_log.csv",
        params=f"{RESULTS}/train/{{method}}/seed{{seed}}/params.json",
    wildcard_constraints:
        method="|".join(config["methods"]),
        seed=r"\d+",
    params:
        config=lambda w: {**sections(*EPISODE, "ars", "parallel"),
                          "methods": {w.method: config["methods"][w.method]}},
        checkpoint=f"{RESULTS}/train/{{method}}/seed{{seed}}/checkpoint.npz",
    threads: workflow.cores
    log:
        f"{LOGS}/train/{{method}}/seed{{seed}}.log",
    benchmark:
        f"{LOGS}/train/{{method}}/seed{{seed}}.benchmark.tsv"
    script:
        "../scripts/train.py"
