"""Snakemake script of rule figure_training: a thin call into the package."""

import pandas as pd

from safeshed.figures.style import save_figure
from safeshed.figures.training import training_figure

logs = {m: {int(s): pd.read_csv(path) for s, path in seeds.items()}
        for m, seeds in snakemake.params.logs.items()}
save_figure(training_figure(logs), snakemake.output.pdf, snakemake.output.png)
