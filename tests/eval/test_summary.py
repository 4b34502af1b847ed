"""The summary: verdicts on the paper's claims, statistics over seeds, generalisation."""

from __future__ import annotations

import pandas as pd
import pytest

from safeshed.errors import InputError
from safeshed.eval.summary import claims, generalisation_summary, seed_statistics


def table(met4: bool, met7: bool, shed: float = 100.0) -> pd.DataFrame:
    return pd.DataFrame({"bus": [4, 7], "duration_s": [0.15, 0.15],
                         "envelope_met": [met4, met7], "shed_mw": [shed, shed],
                         "f_min": [-0.1, 0.0], "violating_samples": [3, 0],
                         "return": [-10.0, -5.0]})


ROLES = {"standard": "ars", "safe": "sars"}


def verdicts(ars: dict, sars: dict, seed: int = 0) -> dict:
    return {c["id"]: c["verdict"] for c in claims({"ars": ars, "sars": sars}, ROLES, seed)}


def test_the_papers_outcome_is_reproduced():
    ars = {s: table(False, False) for s in range(5)}
    sars = {s: table(True, True) for s in range(5)}
    assert verdicts(ars, sars) == {"C1": "reproduced", "C2": "reproduced",
                                   "C3": "reproduced", "C4": "reproduced"}


def test_figure_seed_and_majority_decide_partly_and_not():
    ars = {s: table(False, False) for s in range(5)}
    # safe ARS meets bus 4 only at seeds 0 and 1, bus 7 at seeds 1, 2, 3
    sars = {0: table(True, False), 1: table(True, True), 2: table(False, True),
            3: table(False, True), 4: table(False, False)}
    v = verdicts(ars, sars, seed=0)
    assert v["C2"] == "partly"  # the figure seed agrees, the majority does not
    assert v["C4"] == "partly"  # the majority agrees, the figure seed does not
    sars = {s: table(False, False) for s in range(5)}
    assert verdicts(ars, sars)["C2"] == "not reproduced"


def test_a_figure_seed_that_was_not_evaluated_is_an_error():
    runs = {s: table(False, False) for s in range(2)}
    with pytest.raises(InputError, match="figure_seed"):
        claims({"ars": runs, "sars": runs}, ROLES, 7)


def test_seed_statistics_count_and_bound():
    stats = seed_statistics({"sars": [table(True, True, 100.0), table(False, True, 300.0)],
                             "uvls": [table(False, False, 50.0)]}, 0.95)
    row = stats[(stats["controller"] == "sars") & (stats["bus"] == 4)].iloc[0]
    assert (row["runs"], row["envelope_met_runs"], row["envelope_met_fraction"]) == (2, 1, 0.5)
    assert 0 < row["fraction_low"] < 0.5 < row["fraction_high"] < 1
    assert row["shed_mw_mean"] == 200.0
    uvls = stats[stats["controller"] == "uvls"].iloc[0]
    assert uvls["runs"] == 1 and pd.isna(uvls["fraction_low"])


def test_generalisation_summary_per_duration():
    grid = pd.DataFrame({"bus": [1, 2, 1, 2], "duration_s": [0.1, 0.1, 0.2, 0.2],
                         "envelope_met": [True, True, True, False],
                         "shed_mw": [0.0, 10.0, 20.0, 30.0]})
    out = generalisation_summary({"a": [grid, grid.assign(envelope_met=False)]}, 0.95)
    overall = out[out["duration_s"] == "all"].iloc[0]
    assert overall["envelope_met_fraction"] == pytest.approx(0.375)
    short = out[out["duration_s"] == 0.1].iloc[0]
    assert short["envelope_met_fraction"] == pytest.approx(0.5) and short["faults"] == 2
