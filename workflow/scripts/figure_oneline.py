"""Snakemake script of rule figure_oneline (Fig. 2): a thin call into the package."""

from safeshed.figures.oneline import oneline_figure
from safeshed.figures.style import save_figure

save_figure(oneline_figure(snakemake.params.config), snakemake.output.pdf, snakemake.output.png)
