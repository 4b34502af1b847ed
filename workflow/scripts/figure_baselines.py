"""Snakemake script of rule figure_baselines: a thin call into the package."""

from pathlib import Path

from safeshed.figures.response import comparison_figure, load_response
from safeshed.figures.style import save_figure
from safeshed.sim.report import Envelope

config = snakemake.params.config
buses = [f["bus"] for f in config["faults"]["evaluation"]]
seed = config["evaluation"]["figure_seed"]
names = {"no_control": "no control", "uvls": "UVLS relay", "max_shed": "most shedding allowed",
         "standard": f"{config['evaluation']['standard_method']} (seed {seed})",
         "safe": f"{config['evaluation']['safe_method']} (seed {seed})"}
responses = {label: [load_response(Path(snakemake.input[key]), bus) for bus in buses]
             for key, label in names.items()}
save_figure(comparison_figure(responses, config["case"]["observed_buses"],
                              Envelope.from_config(config)),
            snakemake.output.pdf, snakemake.output.png)
