"""Snakemake script of rule figure_envelope (Fig. 1): a thin call into the package."""

from safeshed.figures.envelope import envelope_figure
from safeshed.figures.style import save_figure
from safeshed.sim.report import Envelope

config = snakemake.params.config
save_figure(envelope_figure(Envelope.from_config(config, "config/config.yaml"),
                            config["faults"]["evaluation"][0]["duration_s"]),
            snakemake.output.pdf, snakemake.output.png)
