"""Snakemake script of rule sensitivity: a thin call into the package."""

import logging
from pathlib import Path

from safeshed.config import config_from_sections
from safeshed.eval.sensitivity import describe, sensitivity_to_file

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, filemode="w")
table = sensitivity_to_file(config_from_sections(snakemake.params.config),
                            Path(snakemake.output.table), n_jobs=snakemake.threads)
logging.info("%s", describe(table))
