"""The summary: verdicts on the paper's claims, statistics over seeds, generalisation."""

from __future__ import annotations

import pandas as pd
import pytest

from safeshed.envelope import Envelope
from safeshed.errors import InputError
from safeshed.eval.summary import (
    claims,
    generalisation_summary,
    lambda_summary,
    seed_statistics,
    shed_against_max_shed,
    training_summary,
)

ENVELOPE = Envelope((0.33, 0.5, 1.5), (0.8, 0.9, 0.95))
OBSERVED = (4, 7, 8, 18)


def table(met4: bool, met7: bool, shed: float = 100.0, misses4=None) -> pd.DataFrame:
    """Metrics of the two evaluation faults. At bus 4, ``misses4`` lists the (bus, window)
    pairs that miss (default: all of C1's statements when the envelope is missed)."""
    if misses4 is None:
        misses4 = set() if met4 else {(7, 1), (8, 1), (18, 1), (8, 2), (18, 2)}
    columns = {"bus": [4, 7], "duration_s": [0.15, 0.15], "envelope_met": [met4, met7],
               "shed_mw": [shed, shed], "f_min": [-0.1, 0.0], "violating_samples": [3, 0],
               "return": [-10.0, -5.0], "min_v_after_clearing_pu": [0.5, 0.6]}
    for b in OBSERVED:
        for k, level in enumerate(ENVELOPE.min_v_pu):
            miss4, miss7 = (b, k) in misses4, not met7
            columns[f"envelope_met_bus{b}_window{k}"] = [not miss4, not miss7]
            columns[f"min_v_bus{b}_from_window{k}_pu"] = [level - 0.01 if miss4 else level,
                                                          level - 0.01 if miss7 else level]
    return pd.DataFrame(columns)


ROLES = {"standard": "ars", "safe": "sars"}


def claim_rows(ars: dict, sars: dict, seed: int = 0) -> dict:
    return {c["id"]: c for c in claims({"ars": ars, "sars": sars}, ROLES, seed, ENVELOPE, 0.95)}


def verdicts(ars: dict, sars: dict, seed: int = 0) -> dict:
    return {k: c["verdict"] for k, c in claim_rows(ars, sars, seed).items()}


def test_ten_agreeing_seeds_reproduce_the_papers_outcome_and_five_do_not_suffice():
    ten = verdicts({s: table(False, False) for s in range(10)},
                   {s: table(True, True) for s in range(10)})
    assert ten == dict.fromkeys(("C1", "C2", "C3", "C4"), "reproduced")
    # with 5 of 5 the 95 % Clopper-Pearson interval's lower bound is 0.478, below 0.5
    five = claim_rows({s: table(False, False) for s in range(5)},
                      {s: table(True, True) for s in range(5)})
    assert {c["verdict"] for c in five.values()} == {"inconclusive"}
    assert five["C2"]["fraction_low"] == pytest.approx(0.025 ** 0.2)


def test_the_verdict_rule_over_seeds_and_the_figure_seed_only_draws():
    ars = {s: table(False, False) for s in range(10)}
    # safe ARS meets bus 4 at seed 0 only, bus 7 at seeds 1 to 9
    sars = {s: table(s == 0, s > 0) for s in range(10)}
    rows = claim_rows(ars, sars, seed=0)
    assert rows["C2"]["verdict"] == "not reproduced" and rows["C2"]["figure_seed_agrees"]
    assert rows["C4"]["verdict"] == "reproduced" and not rows["C4"]["figure_seed_agrees"]
    assert (rows["C4"]["seeds_agreeing"], rows["C4"]["seeds"]) == (9, 10)
    half = {s: table(s % 2 == 0, True) for s in range(10)}
    assert verdicts(ars, half)["C2"] == "inconclusive"


def test_c1_is_judged_statement_by_statement():
    # standard ARS misses the envelope, but bus 18 meets 0.95 pu from +1.5 s on
    ars = {s: table(False, False, misses4={(7, 1), (8, 1), (18, 1), (8, 2)})
           for s in range(10)}
    sars = {s: table(True, True) for s in range(10)}
    c1 = claim_rows(ars, sars)["C1"]
    assert c1["verdict"] == "not reproduced" and not c1["ours_envelope_met"]
    by_statement = {(st["bus"], st["window"]): st for st in c1["statements"]}
    assert by_statement[(18, "0.95 pu from +1.5 s")]["seeds_agreeing"] == 0
    assert by_statement[(18, "0.95 pu from +1.5 s")]["ours_min_v_pu"] == pytest.approx(0.95)
    assert by_statement[(7, "0.9 pu from +0.5 s")]["seeds_agreeing"] == 10
    assert claim_rows(ars, sars)["C3"]["inferred"] and not c1["inferred"]


def test_a_claim_about_a_window_the_envelope_lacks_is_an_error():
    runs = {s: table(False, False) for s in range(2)}
    with pytest.raises(InputError, match="0.9 pu from \\+0.5 s"):
        claims({"ars": runs, "sars": runs}, ROLES, 0,
               Envelope((0.33, 1.5), (0.8, 0.95)), 0.95)


def test_a_figure_seed_that_was_not_evaluated_is_an_error():
    runs = {s: table(False, False) for s in range(2)}
    with pytest.raises(InputError, match="figure_seed"):
        claims({"ars": runs, "sars": runs}, ROLES, 7, ENVELOPE, 0.95)


def test_seed_statistics_count_and_bound():
    stats = seed_statistics({"sars": [table(True, True, 100.0), table(False, True, 300.0)],
                             "uvls": [table(False, False, 50.0)]}, 0.95)
    row = stats[(stats["controller"] == "sars") & (stats["bus"] == 4)].iloc[0]
    assert (row["runs"], row["envelope_met_runs"], row["envelope_met_fraction"]) == (2, 1, 0.5)
    assert 0 < row["fraction_low"] < 0.5 < row["fraction_high"] < 1
    assert row["shed_mw_mean"] == 200.0
    uvls = stats[stats["controller"] == "uvls"].iloc[0]
    assert uvls["runs"] == 1 and pd.isna(uvls["fraction_low"])
    assert (row["controller_name"], uvls["controller_name"]) == ("safe ARS", "UVLS")


def test_generalisation_summary_per_duration():
    grid = pd.DataFrame({"bus": [1, 2, 1, 2], "duration_s": [0.1, 0.1, 0.2, 0.2],
                         "envelope_met": [True, True, True, False],
                         "shed_mw": [0.0, 10.0, 20.0, 30.0]})
    out = generalisation_summary({"a": [grid, grid.assign(envelope_met=False)]}, 0.95)
    overall = out[out["duration_s"] == "all"].iloc[0]
    assert overall["envelope_met_fraction"] == pytest.approx(0.375)
    short = out[out["duration_s"] == 0.1].iloc[0]
    assert short["envelope_met_fraction"] == pytest.approx(0.5) and short["faults"] == 2


def log(lambdas: list[float], tasks: int = 2) -> pd.DataFrame:
    """A training log of these lambdas, with one reward column per task."""
    n = len(lambdas)
    frame = pd.DataFrame({"iteration": range(1, n + 1), "lambda": lambdas,
                          "return_mean": [-1.0] * n, "violation_fraction": [1.0] * n,
                          "rollouts_per_s": [10.0] * n})
    for k in range(tasks):
        frame[f"reward_bus{k}_0.15s"] = -1.0
    return frame


def test_lambda_at_its_bound_and_its_last_value_over_seeds():
    out = lambda_summary({0: log([1.0, 2.0, 1000.0, 1000.0]), 1: log([1.0, 0.5, 0.25, 0.125])},
                         1000.0, 0.95)
    assert out["final_per_seed"] == {0: 1000.0, 1: 0.125}
    assert out["at_max_fraction_per_seed"] == {0: 0.5, 1: 0.0}
    assert out["final_mean"] == pytest.approx(500.0625) and out["at_max_fraction_mean"] == 0.25
    assert out["final_low"] < out["final_mean"] < out["final_high"]
    one = lambda_summary({0: log([1000.0])}, 1000.0, 0.95)
    assert one["at_max_fraction_mean"] == 1.0 and one["final_low"] is None  # no interval of one


def test_compute_time_counts_each_logs_own_tasks():
    rows = training_summary({"all": {0: log([1.0] * 3, tasks=9)},
                             "feasible": {0: log([1.0] * 3, tasks=4)}}, directions=16)
    # 2 x 16 x tasks rollouts per iteration at 10 rollouts/s, three iterations
    assert [r["compute_s"] for r in rows] == [pytest.approx(3 * 2 * 16 * 9 / 10),
                                              pytest.approx(3 * 2 * 16 * 4 / 10)]


def test_shed_against_the_baseline_that_sheds_all():
    stats = seed_statistics({"sars": [table(True, True, 100.0), table(False, True, 300.0)],
                             "max_shed": [table(False, True, 800.0)]}, 0.95)
    rows = {r["bus"]: r for r in shed_against_max_shed(stats, "sars")}
    assert rows[4]["shed_mw_mean"] == 200.0 and rows[4]["max_shed_mw"] == 800.0
    assert rows[4]["shed_of_max_shed"] == 0.25
    assert (rows[4]["envelope_met_runs"], rows[4]["runs"]) == (1, 2)
    assert rows[7]["envelope_met_runs"] == 2
