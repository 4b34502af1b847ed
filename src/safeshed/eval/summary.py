"""Stage ``summary``: statistics over seeds, the generalisation summary and the paper's claims.

Inputs are the metrics tables of the evaluate and generalisation stages; outputs are two CSV
tables for readers (each controller by its key and by its reader's name, safeshed.names) and
``summary.json``, from which the replication paper takes every number. Its ``methods`` holds,
per trained method, its lambda over the seeds (the last value, the share of iterations at the
upper bound), its MW shed on each evaluation fault against ``max_shed``'s (rows of the seed
statistics) and, for a safe method, claims C2 and C4 judged on its own runs (the variants of
issue 17: safe ARS on the feasible tasks only, and with 0.05-s control steps).

A claim of the paper is a set of statements about one method's run on one fault: that a
bus does or does not meet one window of the envelope (judged on its lowest |V| from the
window's start on), or that the whole envelope is or is not met. A seed agrees with the
claim when every statement holds for its run. Over the seeds, the fraction that agree has
a Clopper-Pearson interval at the configured confidence, and the verdict is
"reproduced" when its lower bound is above 0.5, "not reproduced" when its upper bound is
below 0.5, and "inconclusive" otherwise. The figure seed only chooses the run drawn.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from safeshed.atomic import atomic_path, write_text
from safeshed.errors import InputError
from safeshed.eval.stats import fraction_interval, mean_interval
from safeshed.names import controller_name

if TYPE_CHECKING:
    from safeshed.config import Config
    from safeshed.envelope import Envelope

# The paper's claims on its two test faults (its section IV, Test Results). A statement is
# (bus, (min_v_pu, after_clearing_s) of an envelope window, met?); bus None and window None
# stand for the whole envelope at every observed bus.
WHOLE = None


@dataclass(frozen=True)
class Claim:
    id: str
    role: str  # "standard" or "safe": which configured method
    bus: int  # the faulted bus
    statements: tuple[tuple[int | None, tuple[float, float] | None, bool], ...]
    inferred: bool  # read from a figure of the paper, not stated in its text
    text: str
    short: str  # the claim in a few words (the README's table)


CLAIMS = (
    Claim("C1", "standard", 4,
          ((7, (0.9, 0.5), False), (8, (0.9, 0.5), False), (18, (0.9, 0.5), False),
           (8, (0.95, 1.5), False), (18, (0.95, 1.5), False)), False,
          "Standard ARS on the trained bus-4 fault: the voltages at buses 7, 8 and 18 do not "
          "recover to 0.9 pu within 0.5 s after clearing, and those at buses 8 and 18 not to "
          "0.95 pu within 1.5 s (Fig. 3).",
          "standard ARS misses the envelope on the trained bus-4 fault"),
    Claim("C2", "safe", 4, ((WHOLE, WHOLE, True),), False,
          "Safe ARS on the trained bus-4 fault: the voltages at all buses 4, 7, 8 and 18 "
          "recover as required (Fig. 4).",
          "safe ARS meets it on the trained bus-4 fault"),
    Claim("C3", "standard", 7, ((WHOLE, WHOLE, False),), True,
          "Standard ARS on the unseen bus-7 fault does not meet the criterion (inferred from "
          "Fig. 5: the text says only that safe ARS does better).",
          "standard ARS misses it on the unseen bus-7 fault"),
    Claim("C4", "safe", 7, ((WHOLE, WHOLE, True),), False,
          "Safe ARS adapts to the unseen bus-7 fault and meets the criterion (Fig. 6).",
          "safe ARS meets it on the unseen bus-7 fault"),
)


# The fraction of agreeing seeds a verdict's interval must clear (the paper quotes it).
VERDICT_THRESHOLD = 0.5
VERDICT_RULE = (f"A claim is reproduced when the Clopper-Pearson interval of the fraction of "
                f"seeds that agree with it lies above {VERDICT_THRESHOLD}, not reproduced when "
                f"it lies below {VERDICT_THRESHOLD}, and inconclusive otherwise.")


def verdict(agree: int, seeds: int, confidence: float) -> tuple[str, float, float]:
    """(verdict, low, high) from the seeds agreeing with a claim, by the rule above."""
    low, high = fraction_interval(agree, seeds, confidence)
    if low > VERDICT_THRESHOLD:
        return "reproduced", low, high
    if high < VERDICT_THRESHOLD:
        return "not reproduced", low, high
    return "inconclusive", low, high


def _window_index(envelope: Envelope, window: tuple[float, float], claim_id: str) -> int:
    level, start = window
    for k, (t, v) in enumerate(zip(envelope.after_clearing_s, envelope.min_v_pu, strict=True)):
        if math.isclose(t, start) and math.isclose(v, level):
            return k
    raise InputError(f"claim {claim_id} is about the window {level} pu from +{start} s, which "
                     "the configured envelope does not have", field="envelope",
                     value=list(zip(envelope.after_clearing_s, envelope.min_v_pu,
                                    strict=True)))


def _finite(x: float) -> float | None:
    return None if x is None or (isinstance(x, float) and not math.isfinite(x)) else float(x)


def _records(table: pd.DataFrame) -> list[dict]:
    """Rows as JSON objects; NaN and infinities become null."""
    return [{k: (_finite(v) if isinstance(v, float) else v) for k, v in row.items()}
            for row in json.loads(table.to_json(orient="records"))]


def seed_statistics(tables: dict[str, list[pd.DataFrame]], confidence: float) -> pd.DataFrame:
    """One row per controller and evaluation fault, over the controller's seeds (a baseline
    has one deterministic run)."""
    rows = []
    for controller, per_seed in tables.items():
        stacked = pd.concat(per_seed, ignore_index=True)
        for (bus, duration), group in stacked.groupby(["bus", "duration_s"], sort=False):
            met = int(group["envelope_met"].astype(bool).sum())
            n = len(group)
            low, high = fraction_interval(met, n, confidence) if n > 1 else (np.nan, np.nan)
            shed, shed_low, shed_high = mean_interval(group["shed_mw"].to_numpy(), confidence)
            rows.append({"controller": controller, "controller_name": controller_name(controller),
                         "bus": int(bus), "duration_s": duration,
                         "runs": n, "envelope_met_runs": met, "envelope_met_fraction": met / n,
                         "fraction_low": low, "fraction_high": high, "shed_mw_mean": shed,
                         "shed_mw_low": shed_low, "shed_mw_high": shed_high,
                         "f_min_mean": float(group["f_min"].mean()),
                         "violating_samples_mean": float(group["violating_samples"].mean()),
                         "return_mean": float(group["return"].mean())})
    return pd.DataFrame(rows)


def generalisation_summary(tables: dict[str, list[pd.DataFrame]], confidence: float
                           ) -> pd.DataFrame:
    """Per controller: the fraction of grid faults meeting the envelope (mean over seeds, with
    the t interval across seeds) and the mean load shed, overall and per fault duration."""
    rows = []
    for controller, per_seed in tables.items():
        durations = sorted(per_seed[0]["duration_s"].unique())
        for duration in [None, *durations]:
            fractions, shed = [], []
            for table in per_seed:
                part = table if duration is None else table[table["duration_s"] == duration]
                fractions.append(float(part["envelope_met"].astype(bool).mean()))
                shed.append(float(part["shed_mw"].mean()))
            mean, low, high = mean_interval(np.array(fractions), confidence)
            rows.append({"controller": controller, "controller_name": controller_name(controller),
                         "duration_s": "all" if duration is None else duration,
                         "seeds": len(per_seed), "faults": len(per_seed[0]) if duration is None
                         else int((per_seed[0]["duration_s"] == duration).sum()),
                         "envelope_met_fraction": mean, "fraction_low": low,
                         "fraction_high": high, "shed_mw_mean": float(np.mean(shed))})
    return pd.DataFrame(rows)


def claims(evaluation: dict[str, dict[int, pd.DataFrame]], roles: dict[str, str],
           figure_seed: int, envelope: Envelope, confidence: float) -> list[dict]:
    """Each claim of CLAIMS against our runs; ``evaluation[method][seed]`` is a metrics table."""
    out = []
    for claim in CLAIMS:
        method = roles[claim.role]
        per_seed = evaluation[method]
        if figure_seed not in per_seed:
            raise InputError("is not one of the evaluated seeds", field="evaluation.figure_seed",
                             value=figure_seed)

        def run(table: pd.DataFrame, bus: int = claim.bus) -> pd.Series:
            row = table[table["bus"] == bus]
            if row.empty:
                raise InputError(f"no evaluation fault at bus {bus}", field="faults.evaluation")
            return row.iloc[0]

        runs = {seed: run(table) for seed, table in per_seed.items()}

        statements, holds = [], []
        for bus, window, expected in claim.statements:
            met_key, low_key = _statement_columns(envelope, claim.id, bus, window)
            met = {seed: bool(row[met_key]) for seed, row in runs.items()}
            holds.append({seed: m == expected for seed, m in met.items()})
            statements.append({"bus": bus, "paper_met": expected, "ours_met": met[figure_seed],
                               "window": "whole envelope" if window is WHOLE
                               else f"{window[0]:g} pu from +{window[1]:g} s",
                               "ours_min_v_pu": _finite(float(runs[figure_seed][low_key])),
                               "seeds_agreeing": sum(holds[-1].values())})
        agreeing = [seed for seed in per_seed if all(h[seed] for h in holds)]
        word, low, high = verdict(len(agreeing), len(per_seed), confidence)
        row = runs[figure_seed]
        out.append({"id": claim.id, "method": method, "bus": claim.bus, "paper": claim.text,
                    "short": claim.short,
                    "inferred": claim.inferred, "statements": statements,
                    "paper_envelope_met": all(e for _, _, e in claim.statements),
                    "ours_envelope_met": bool(row["envelope_met"]),
                    "figure_seed_agrees": figure_seed in agreeing,
                    "seeds_agreeing": len(agreeing), "seeds": len(per_seed),
                    "fraction": len(agreeing) / len(per_seed), "fraction_low": low,
                    "fraction_high": high, "verdict": word,
                    "figure_seed": {k: _finite(row[k]) if not isinstance(row[k], (bool, np.bool_))
                                    else bool(row[k]) for k in row.index
                                    if k.startswith(("envelope_met", "min_v", "f_min", "shed_mw",
                                                     "violating", "last_shed", "return"))}})
    return out


def _statement_columns(envelope: Envelope, claim_id: str, bus: int | None,
                       window: tuple[float, float] | None) -> tuple[str, str]:
    """The metrics columns (met?, lowest |V|) a statement reads (safeshed.eval.metrics)."""
    if window is WHOLE:
        return "envelope_met", "min_v_after_clearing_pu"
    k = _window_index(envelope, window, claim_id)
    return f"envelope_met_bus{bus}_window{k}", f"min_v_bus{bus}_from_window{k}_pu"


def log_tasks(log: pd.DataFrame) -> int:
    """The training tasks of a training log: one reward column each (safeshed.rl.training)."""
    return sum(1 for column in log.columns if column.startswith("reward_bus"))


def training_summary(logs: dict[str, dict[int, pd.DataFrame]], directions: int) -> list[dict]:
    """Per method and seed: iterations, compute time (the sum of the iterations' times, from
    their rollouts per second: 2 ``directions`` rollouts per task and iteration) and the last
    iteration's return, lambda and violations."""
    rows = []
    for method, per_seed in logs.items():
        for seed, log in sorted(per_seed.items()):
            last = log.iloc[-1]
            rollouts_per_iteration = 2 * directions * log_tasks(log)
            rows.append({"method": method, "seed": seed, "iterations": len(log),
                         "compute_s": float((rollouts_per_iteration / log["rollouts_per_s"]).sum()),
                         "final_return_mean": float(last["return_mean"]),
                         "final_lambda": float(last["lambda"]),
                         "final_violation_fraction": float(last["violation_fraction"]),
                         "rollouts_per_s_median": float(log["rollouts_per_s"].median())})
    return rows


def lambda_summary(per_seed: dict[int, pd.DataFrame], lambda_max: float, confidence: float
                   ) -> dict:
    """A safe method's lambda over its seeds: the last iteration's (as ``training_summary``),
    and the fraction of iterations that ran at the upper bound ``lambda_max``."""
    final = {seed: float(log["lambda"].iloc[-1]) for seed, log in sorted(per_seed.items())}
    at_max = {seed: float(np.isclose(log["lambda"], lambda_max, rtol=1e-12, atol=0).mean())
              for seed, log in sorted(per_seed.items())}
    mean, low, high = mean_interval(np.array(list(final.values())), confidence)
    at_mean, at_low, at_high = mean_interval(np.array(list(at_max.values())), confidence)
    return {"lambda_max": lambda_max, "final_mean": mean, "final_low": _finite(low),
            "final_high": _finite(high), "final_per_seed": final,
            "at_max_fraction_mean": at_mean, "at_max_fraction_low": _finite(at_low),
            "at_max_fraction_high": _finite(at_high), "at_max_fraction_per_seed": at_max}


def shed_against_max_shed(stats: pd.DataFrame, controller: str) -> list[dict]:
    """Per evaluation fault, a controller's rows of the seed statistics (MW shed, envelope met
    over seeds) beside the MW of ``max_shed``, the baseline that sheds all it may."""
    most = stats[stats["controller"] == "max_shed"].set_index(["bus", "duration_s"])
    out = []
    for row in _records(stats[stats["controller"] == controller]):
        key = (row["bus"], row["duration_s"])
        most_mw = float(most.loc[key, "shed_mw_mean"]) if key in most.index else None
        out.append({**{k: row[k] for k in ("bus", "duration_s", "runs", "envelope_met_runs",
                                            "fraction_low", "fraction_high", "shed_mw_mean",
                                            "shed_mw_low", "shed_mw_high")},
                    "max_shed_mw": most_mw,
                    "shed_of_max_shed": row["shed_mw_mean"] / most_mw if most_mw else None})
    return out


def method_summaries(config: Config, logs: dict[str, dict[int, pd.DataFrame]],
                     stats: pd.DataFrame, evaluation: dict[str, dict[int, pd.DataFrame]],
                     standard: str, confidence: float) -> dict[str, dict]:
    """Per trained method: what it is (its reader's name, settings, seeds, training tasks),
    its lambda over seeds, its MW shed on each evaluation fault against ``max_shed``'s, and,
    for a safe method, the safe role's claims (C2, C4) judged on its runs."""
    out = {}
    for method, per_seed in logs.items():
        settings = config.method(method)
        args = settings.args
        entry = {"name": controller_name(method), "safe": args.safe,
                 "lambda_rule": args.lambda_rule if args.safe else None,
                 "tasks": settings.tasks, "environment": dict(settings.environment),
                 "seeds": sorted(per_seed),
                 "training_tasks": log_tasks(next(iter(per_seed.values()))),
                 "lambda": lambda_summary(per_seed, args.lambda_max, confidence)
                 if args.safe else None,
                 "faults": shed_against_max_shed(stats, method), "safe_claims": None}
        if args.safe and method in evaluation:
            seeds = evaluation[method]
            figure_seed = config.evaluation.figure_seed
            rows = claims(evaluation, {"standard": standard, "safe": method},
                          figure_seed if figure_seed in seeds else min(seeds),
                          config.envelope, confidence)
            entry["safe_claims"] = [
                {k: c[k] for k in ("id", "bus", "verdict", "seeds_agreeing", "seeds",
                                   "fraction", "fraction_low", "fraction_high")}
                for c, claim in zip(rows, CLAIMS, strict=True) if claim.role == "safe"]
        out[method] = entry
    return out


def write_summary(seed_stats: pd.DataFrame, grid: pd.DataFrame, claim_rows: list[dict],
                  training: list[dict], extra: dict, seed_csv: Path, grid_csv: Path,
                  summary_json: Path) -> None:
    for table, path in ((seed_stats, seed_csv), (grid, grid_csv)):
        with atomic_path(path) as tmp:
            table.to_csv(tmp, index=False, float_format="%.10g")

    document = {"claims": claim_rows, "seed_statistics": _records(seed_stats),
                "generalisation": _records(grid), "training": training, **extra}
    write_text(summary_json, json.dumps(document, indent=2, sort_keys=True) + "\n")


def summarise_to_files(config: Config, evaluation: dict[str, dict[int, str]],
                       baselines: dict[str, str], grid: dict[str, dict[int, str]],
                       baseline_grid: dict[str, str], training_logs: dict[str, dict[int, str]],
                       seed_csv: Path, grid_csv: Path, summary_json: Path) -> dict:
    """Read every metrics table and training log (paths by method and seed), write the
    summary tables and summary.json."""
    section = config.evaluation
    confidence = section.confidence
    roles = {"standard": section.standard_method, "safe": section.safe_method}
    for role, method in roles.items():
        if method not in evaluation:
            raise InputError("is not a trained method of this run",
                             field=f"evaluation.{role}_method", value=method)

    def read(paths: dict) -> dict:
        return {key: pd.read_csv(path) for key, path in paths.items()}

    per_method = {m: read(seeds) for m, seeds in evaluation.items()}
    tables = {name: [pd.read_csv(path)] for name, path in baselines.items()}
    tables.update({m: [t for _, t in sorted(seeds.items())] for m, seeds in per_method.items()})
    grid_tables = {name: [pd.read_csv(path)] for name, path in baseline_grid.items()}
    grid_tables.update({m: [t for _, t in sorted(read(seeds).items())]
                        for m, seeds in grid.items()})
    logs = {m: read(seeds) for m, seeds in training_logs.items()}
    # the methods' settings cannot change the number of directions (the schema's 'methods')
    training = training_summary(logs, config.ars.directions)
    stats = seed_statistics(tables, confidence)
    general = generalisation_summary(grid_tables, confidence)
    claim_rows = claims(per_method, roles, section.figure_seed, config.envelope, confidence)
    extra = {"confidence": confidence, "figure_seed": section.figure_seed,
             "roles": roles, "seeds": sorted(config.seeds),
             "baselines": {name: _records(t[0]) for name, t in tables.items()
                           if name in baselines},
             "methods": method_summaries(config, logs, stats, per_method, roles["standard"],
                                         confidence)}
    write_summary(stats, general, claim_rows, training, extra, seed_csv, grid_csv, summary_json)
    return {"claims": claim_rows}
