# Snakemake profile for a SLURM cluster:
#   pip install snakemake-executor-plugin-slurm
#   snakemake --workflow-profile profiles/slurm
# Every rule becomes a SLURM job; training jobs get a whole node's cores, which their
# joblib rollouts use. Set your account and partition (or pass them with
# --default-resources slurm_account=... slurm_partition=...).
executor: slurm
jobs: 50
latency-wait: 60
rerun-incomplete: true
default-resources:
  slurm_account: "your_account"
  slurm_partition: "your_partition"
  runtime: 60
  mem_mb: 4000
  cpus_per_task: 1
set-threads:
  train: 32
set-resources:
  train:
    cpus_per_task: 32
    mem_mb: 16000
    runtime: 240
