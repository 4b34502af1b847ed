"""Snakemake script of rule no_control: a thin call into the package."""

import logging
from pathlib import Path

from safeshed.case.artifact import load_case
from safeshed.sim.report import Envelope, format_summary
from safeshed.sim.run import simulate_to_files
from safeshed.sim.settings import parse_settings
from safeshed.sim.simulator import Fault

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, filemode="w")
config = snakemake.params.config
settings = parse_settings(config, "config/config.yaml")
fault = Fault(int(snakemake.wildcards.bus), float(snakemake.wildcards.duration),
              settings.fault_start_s)
summary = simulate_to_files(load_case(snakemake.input.case), settings,
                            Envelope.from_config(config), fault,
                            Path(snakemake.output.trajectory), Path(snakemake.output.summary))
logging.info("%s", format_summary(summary))
