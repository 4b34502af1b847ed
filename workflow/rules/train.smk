# Stage 4: training. Each trained method (standard ARS, safe ARS and its variants), one job
# per seed of the method. A job whose training is published under its key
# (<paper_data_dir>/trainings/, safeshed.rl.publish) copies it instead of training, unless
# training.reuse_published is false; results/ is git-ignored, so on a fresh clone the
# workflow trains only what is not published.


def train_targets():
    return [
        f"{RESULTS}/train/{method}/seed{seed}/policy.npz"
        for method in config["trained_methods"]
        for seed in method_seeds(method)
    ]


def train_inputs(wildcards):
    """A method that trains on the feasible tasks reads the feasibility table: its policy
    depends on the table."""
    inputs = {"case": f"{CASE}.npz", "tasks": f"{RESULTS}/faults/training.csv"}
    if CONFIG.method(wildcards.method).tasks == "feasible":
        inputs["feasibility"] = FEASIBILITY
    return inputs


rule train:
    input:
        unpack(train_inputs),
    output:
        policy=f"{RESULTS}/train/{{method}}/seed{{seed}}/policy.npz",
        log_csv=f"{RESULTS}/train/{{method}}/seed{{seed}}/training_log.csv",
        params=f"{RESULTS}/train/{{method}}/seed{{seed}}/params.json",
    wildcard_constraints:
        method="|".join(config["methods"]),
        seed=r"\d+",
    params:
        config=lambda w: method_sections(w.method, *EPISODE, "ars", "parallel", "training",
                                         "paper_data_dir"),
        checkpoint=f"{RESULTS}/train/{{method}}/seed{{seed}}/checkpoint.npz",
    threads: workflow.cores
    log:
        f"{LOGS}/train/{{method}}/seed{{seed}}.log",
    benchmark:
        f"{LOGS}/train/{{method}}/seed{{seed}}.benchmark.tsv"
    script:
        "../scripts/train.py"
