"""Snakemake script of rule no_control: a thin call into the package."""

import logging
from pathlib import Path

from safeshed.case.artifact import load_case
from safeshed.config import config_from_sections
from safeshed.settings.case import check_bus
from safeshed.sim.simulator import Fault
from safeshed.studies.report import format_summary
from safeshed.studies.run import simulate_to_files

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, filemode="w")
config = config_from_sections(snakemake.params.config)
settings = config.simulation
case = load_case(snakemake.input.case)
# the bus comes from the target's name (no_control_faults, or a target asked for by hand)
check_bus(case.network.bus, int(snakemake.wildcards.bus), field="bus",
          file=snakemake.output.trajectory)
fault = Fault(int(snakemake.wildcards.bus), float(snakemake.wildcards.duration),
              settings.fault_start_s)
summary = simulate_to_files(case, settings, config.envelope, fault,
                            Path(snakemake.output.trajectory), Path(snakemake.output.summary))
logging.info("%s", format_summary(summary))
