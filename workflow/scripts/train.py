"""Snakemake script of rule train: a thin call into the package."""

import logging
from pathlib import Path

from safeshed.config import config_from_sections
from safeshed.rl.faults import read_tasks
from safeshed.rl.publish import reuse_setting, train_or_reuse
from safeshed.rl.training import method_tasks

# appended: a rerun that resumes the checkpoint keeps the log of the iterations before it
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, filemode="a")
config = config_from_sections(snakemake.params.config)
method = snakemake.wildcards.method
feasibility = snakemake.input.get("feasibility")
tasks = method_tasks(config, method, read_tasks(Path(snakemake.input.tasks)),
                     Path(feasibility) if feasibility else None)
outputs = {"policy.npz": Path(snakemake.output.policy),
           "training_log.csv": Path(snakemake.output.log_csv),
           "params.json": Path(snakemake.output.params)}
train_or_reuse(config, method, int(snakemake.wildcards.seed), tasks, outputs,
               Path(snakemake.params.checkpoint), snakemake.threads,
               reuse=reuse_setting(config), case_file=Path(snakemake.input.case))
