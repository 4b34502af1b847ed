"""Wall time and peak memory of the study: per workflow stage, from Snakemake's benchmark
tables, and per training method, from the published trainings' logs.

Run: python benchmarks/study_times.py --logs results/logs [--logs results/gridpack/logs]
                                      [--trainings paper/data/trainings]
                                      [--trainings paper/data/gridpack/trainings]

Prints three Markdown tables (docs/performance.md quotes them):
- per stage (Snakemake rule, over every --logs folder): jobs, summed wall time, the longest
  job, and the largest resident set of a job (Snakemake's max_rss, which sums the job's
  process tree: a training's rollout workers count);
- per case and method (over every --trainings folder): trainings, and the compute time of one
  (the sum of its iterations' times, from the rollouts per second in its log; a job adds the
  start of its workers and the compilation cache's load to it);
- the whole study: the trainings' compute time plus the stages' wall time without `train`
  (whose jobs, in a rebuild from published trainings, only copy them).
A job's wall time is that of the last run of the job under each --logs folder.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd

from safeshed.eval.summary import training_summary


def stage_table(logs_dirs: list[Path]) -> pd.DataFrame:
    """One row per job: stage (rule), wall seconds, max RSS in MB."""
    rows = []
    for logs in logs_dirs:
        for path in sorted(logs.rglob("*.benchmark.tsv")):
            last = pd.read_csv(path, sep="\t").iloc[-1]
            rows.append({"stage": path.relative_to(logs).parts[0].removesuffix(".benchmark.tsv"),
                         "wall_s": float(last["s"]),
                         "max_rss_mb": float(pd.to_numeric(last["max_rss"], errors="coerce"))})
    if not rows:
        raise SystemExit(f"no *.benchmark.tsv under {', '.join(map(str, logs_dirs))}")
    return pd.DataFrame(rows)


def training_table(trainings_dirs: list[Path]) -> pd.DataFrame:
    """One row per published training: case, method, seed, compute seconds."""
    rows = []
    for root in trainings_dirs:
        for params_path in sorted(root.glob("*/*/seed*/params.json")):
            params = json.loads(params_path.read_text(encoding="utf-8"))
            log = pd.read_csv(params_path.parent / "training_log.csv")
            summary, = training_summary({params["method"]: {params["seed"]: log}},
                                        params["args"]["directions"])
            rows.append({"case": params_path.parts[-4], "method": params["method"],
                         "seed": params["seed"], "compute_s": summary["compute_s"]})
    if not rows:
        raise SystemExit(f"no published training under {', '.join(map(str, trainings_dirs))}")
    return pd.DataFrame(rows)


def minutes(seconds: float) -> str:
    return f"{seconds / 60:.1f} min"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--logs", type=Path, action="append", required=True,
                        help="a workflow's logs folder (repeatable)")
    parser.add_argument("--trainings", type=Path, action="append",
                        help="a published trainings folder (repeatable; default "
                             "paper/data/trainings and paper/data/gridpack/trainings)")
    options = parser.parse_args()
    trainings_dirs = options.trainings or [Path("paper/data/trainings"),
                                           Path("paper/data/gridpack/trainings")]
    jobs = stage_table(options.logs)
    trainings = training_table([d for d in trainings_dirs if d.is_dir()])

    print("| stage | jobs | wall time | longest job | peak memory |\n|---|---|---|---|---|")
    for stage, group in jobs.groupby("stage"):
        print(f"| `{stage}` | {len(group)} | {minutes(group['wall_s'].sum())} | "
              f"{minutes(group['wall_s'].max())} | {group['max_rss_mb'].max() / 1000:.2f} GB |")

    print("\n| case | method | trainings | one training: median (min to max) | all |\n"
          "|---|---|---|---|---|")
    for (case, method), group in trainings.groupby(["case", "method"]):
        s = group["compute_s"]
        print(f"| {case} | `{method}` | {len(group)} | {minutes(s.median())} "
              f"({minutes(s.min())} to {minutes(s.max())}) | {minutes(s.sum())} |")

    rest = jobs.loc[jobs["stage"] != "train", "wall_s"].sum()
    total = trainings["compute_s"].sum()
    print(f"\nthe whole study: {len(trainings)} trainings {minutes(total)} + the other stages "
          f"{minutes(rest)} = {(total + rest) / 3600:.2f} h of jobs")


if __name__ == "__main__":
    main()
