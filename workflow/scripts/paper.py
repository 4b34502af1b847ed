"""Snakemake script of rule paper: a thin call into the package."""

from pathlib import Path

from safeshed.paper import build_paper

p = snakemake.params
build_paper(Path(snakemake.input.source), Path(snakemake.output.pdf),
            Path(snakemake.output.inputs), p.config, p.responses, p.files)
