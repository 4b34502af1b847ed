"""Snakemake script of rule figure_response (Figs. 3 to 6): a thin call into the package."""

from pathlib import Path

from safeshed.figures.response import load_response, response_figure
from safeshed.figures.style import save_figure
from safeshed.sim.report import Envelope

config, p = snakemake.params.config, snakemake.params
response = load_response(Path(snakemake.input.trajectories), int(p.bus))
title = (f"{p.role} ARS ({p.method}, seed {config['evaluation']['figure_seed']}): "
         f"fault at bus {p.bus}, {response.duration_s:g} s")
save_figure(response_figure(response, config["case"]["observed_buses"],
                            Envelope.from_config(config), title),
            snakemake.output.pdf, snakemake.output.png)
