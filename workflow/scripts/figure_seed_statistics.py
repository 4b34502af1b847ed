"""Snakemake script of rule figure_seed_statistics: a thin call into the package."""

import pandas as pd

from safeshed.figures.seeds import seed_statistics_figure
from safeshed.figures.style import save_figure

save_figure(seed_statistics_figure(pd.read_csv(snakemake.input.stats)), snakemake.output.pdf,
            snakemake.output.png)
