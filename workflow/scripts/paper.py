"""Snakemake script of rule paper: a thin call into the package."""

from pathlib import Path

from safeshed.paper import build_paper, paper_inputs

p = snakemake.params
given = snakemake.input
# each case's one-at-a-time and pairs tables, for the pairs that change a verdict together
pairs = {"this": (Path(given.sensitivity), Path(given.sensitivity_pairs))}
if hasattr(given, "compare_sensitivity"):
    pairs["compare"] = (Path(given.compare_sensitivity), Path(given.compare_sensitivity_pairs))
inputs = paper_inputs(p.config, p.responses, p.trainings, Path(given.citation), pairs)
build_paper(Path(given.source), Path(snakemake.output.pdf), Path(p.data_dir),
            Path(p.figures_dir), p.files, p.policies, inputs)
