"""paper/replication.typ itself, compiled from small made-up data of the shape the workflow
writes: with and without a compared case (config paper_compare), and its per-claim text
branching on the feasibility search and the pairs of modelling choices."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from safeshed.config import load_config
from safeshed.paper import PAPER_DATA, compile_paper, paper_inputs

from conftest import ROOT

pypdf = pytest.importorskip("pypdf")

FIGURES = ("fig1_envelope", "fig2_oneline", "baselines_comparison", "seed_statistics",
           "generalisation", "training_curves", "sensitivity")
CLAIMS = (("C1", "standard", 4, False), ("C2", "safe", 4, True), ("C3", "standard", 7, False),
          ("C4", "safe", 7, True))


def config_methods() -> list[str]:
    """The trained methods of the project's configuration (the paper's variants table)."""
    return load_config([ROOT / "config" / "config.yaml"])["trained_methods"]


def summary(agree: dict[str, int], met: dict[int, int], seeds: int = 5) -> dict:
    """A summary.json: each claim's agreeing seeds of ``seeds``, each method's runs meeting
    the envelope on each evaluation fault (by bus; the configuration's faults, 0.15 s), the
    rest of each field made up."""
    def claim(cid, role, bus, meets):
        n = agree[cid]
        verdict = ("reproduced" if n > seeds / 2 + 1 else "not reproduced" if n < seeds / 2 - 1
                   else "inconclusive")
        return {"id": cid, "method": {"standard": "ars", "safe": "sars"}[role], "bus": bus,
                "paper": f"the paper's {cid}", "short": f"short {cid}", "inferred": cid == "C3",
                "statements": [{"bus": None, "paper_met": meets, "ours_met": False,
                                "window": "whole envelope", "ours_min_v_pu": 0.7,
                                "seeds_agreeing": n}],
                "paper_envelope_met": meets, "ours_envelope_met": False,
                "figure_seed_agrees": False, "seeds_agreeing": n, "seeds": seeds,
                "fraction": n / seeds, "fraction_low": max(0.0, n / seeds - 0.3),
                "fraction_high": min(1.0, n / seeds + 0.3), "verdict": verdict,
                "figure_seed": {"min_v_after_clearing_pu": 0.7, "f_min": -1.0,
                                "shed_mw": 100.0}}

    def baseline(met):
        return [{"bus": bus, "duration_s": 0.15, "envelope_met": met,
                 "min_v_after_clearing_pu": 0.7, "f_min": -1.0, "shed_mw": 400.0}
                for bus in (4, 7)]

    stats = [{"controller": c, "bus": bus, "duration_s": 0.15, "envelope_met_runs": met[bus],
              "runs": seeds, "fraction_low": 0.0, "fraction_high": 0.6,
              "shed_mw_mean": 200.0, "shed_mw_low": 150.0, "shed_mw_high": 250.0}
             for c in ("ars", "sars") for bus in (4, 7)]
    return {"roles": {"standard": "ars", "safe": "sars"}, "confidence": 0.95, "figure_seed": 0,
            "claims": [claim(*c) for c in CLAIMS],
            "baselines": {"no_control": baseline(False), "uvls": baseline(False),
                          "max_shed": baseline(False)},
            "seed_statistics": stats,
            "generalisation": [{"controller": c, "duration_s": d, "faults": 3,
                                "envelope_met_fraction": 0.5, "shed_mw_mean": 100.0}
                               for c in ("no_control", "ars", "sars") for d in (0.1, "all")],
            "methods": {m: {"safe_claims": None} for m in config_methods()},
            "training": [{"method": m, "seed": s, "iterations": 2, "compute_s": 60.0,
                          "final_lambda": 1.0, "final_violation_fraction": 0.5}
                         for m in ("ars", "sars") for s in range(seeds)]}


def feasibility(bus4: str, bus7: str) -> str:
    return ("bus,duration_s,fault_set,feasible,least_shed_mw,best_min_f\n"
            f"4,0.15,\"training, evaluation\",{bus4},{'300' if bus4 == 'yes' else ''},-0.5\n"
            f"7,0.15,evaluation,{bus7},{'250' if bus7 == 'yes' else ''},-0.2\n")


def sensitivity(bus4: str = "no", bus4_under_share: str = "no") -> str:
    """The one-at-a-time table: bus 4 feasible or not by default and under each choice but
    the motor share, and under that one; bus 7 feasible under all."""
    rows = ["variant,description,bus,duration_s,no_control_margin_pu,cct_s,cct_at_least,"
            "max_shed_margin_pu,max_shed_envelope_met,feasible,least_shed_mw"]
    for variant, feasible4 in (("default", bus4), ("swing_torque", bus4), ("static_zp", bus4),
                               ("motor_share_0.172", bus4_under_share)):
        rows += [f"{variant},what {variant} changes,4,0.15,-0.2,0.3,no,-0.1,no,{feasible4},",
                 f"{variant},what {variant} changes,7,0.15,-0.1,0.3,no,-0.05,no,yes,250"]
    return "\n".join(rows) + "\n"


PAIRS = ("variant_a,variant_b,variant,bus,duration_s,max_shed_envelope_met,feasible\n"
         "swing_torque,static_zp,swing_torque+static_zp,4,0.15,no,yes\n"
         "swing_torque,static_zp,swing_torque+static_zp,7,0.15,yes,yes\n")


def write_case(folder: Path, agree: dict, met: dict, feas: str, sens: str, pairs: str) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / PAPER_DATA["summary"]).write_text(json.dumps(summary(agree, met)))
    (folder / PAPER_DATA["feasibility"]).write_text(feas)
    (folder / PAPER_DATA["sensitivity"]).write_text(sens)
    (folder / PAPER_DATA["sensitivity_pairs"]).write_text(pairs)


def paper_text(tmp_path: Path, compare: bool) -> str:
    """The real paper compiled in a copy of the project from made-up data; its text."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    (tmp_path / "paper").mkdir()
    for name in ("replication.typ", "references.yml"):
        shutil.copy(ROOT / "paper" / name, tmp_path / "paper" / name)
    figures = tmp_path / "figures"
    figures.mkdir()
    figure = plt.figure(figsize=(1, 1))
    for name in FIGURES:
        figure.savefig(figures / f"{name}.pdf")
    plt.close(figure)
    data = tmp_path / "paper" / "data"
    # this case: bus 4 out of reach, by the search and by every run, but under a pair
    write_case(data, {"C1": 5, "C2": 0, "C3": 5, "C4": 3}, {4: 0, 7: 1},
               feasibility("no", "yes"), sensitivity(), PAIRS)
    (data / PAPER_DATA["stability"]).write_text(
        # bus 4 without motors: the search's bound, which is no clearing time
        "bus,motors,cct_s,max_s\n4,yes,0.3,0.5\n4,no,0.5,0.5\n7,yes,0.3,0.5\n7,no,0.4,0.5\n")
    (data / PAPER_DATA["powerflow"]).write_text("bus,v_pu\n4,0.98\n7,0.99\n")
    (data / PAPER_DATA["reach"]).write_text("bus,duration_s,envelope_met,shed_mw\n4,0.1,no,400\n")
    config = load_config([ROOT / "config" / "config.yaml"])
    config["paper_data_dir"] = "paper/data"
    pairs = {"this": (data / "sensitivity.csv", data / "sensitivity_pairs.csv")}
    if compare:
        other = data / "gridpack"
        # the other: bus 4 reachable, C2 not learned; bus 7 met by runs the search misses
        write_case(other, {"C1": 1, "C2": 0, "C3": 5, "C4": 5}, {4: 1, 7: 1},
                   feasibility("yes", "no"), sensitivity("yes", "no"), PAIRS)
        config["paper_compare"] = {"name": "GridPACK case", "data_dir": "paper/data/gridpack",
                                   "configfile": "config/gridpack.yaml"}
        pairs["compare"] = (other / "sensitivity.csv", other / "sensitivity_pairs.csv")
    else:
        config["paper_compare"] = None
    inputs = paper_inputs(config, {}, {}, ROOT / "CITATION.cff", pairs)
    (data / PAPER_DATA["inputs"]).write_text(json.dumps(inputs))
    pdf = tmp_path / "paper.pdf"
    compile_paper(tmp_path / "paper" / "replication.typ", pdf, Path("paper/data"), Path("figures"),
                  root=tmp_path)
    text = " ".join(page.extract_text() for page in pypdf.PdfReader(pdf).pages)
    return re.sub(r"\s+", " ", text).replace("\u2019", "'")


def test_the_paper_of_one_case(tmp_path):
    text = paper_text(tmp_path, compare=False)
    assert "Pairs of modelling choices" in text and "GridPACK case" not in text
    assert "4 0.3 0.5 or more 7 0.3 0.4 " in text  # the clearing times, the bound marked
    assert "On this case, 1 pair of choices was run" in text
    # bus 4 out of reach alone and under every single choice, reachable under the pair
    assert "swing_torque + static_zp makes it reachable though neither choice alone does" in text
    assert "95 % Clopper-Pearson interval of the agreeing fraction: 70 % to 100 %" in text
    # C2: the search and every run miss bus 4
    assert "it is likely out of reach of the paper's actions, and the claim with it" in text
    assert "this claim is decided by the model rather than by the learning" in text
    # C1, reproduced: a miss where nothing tried meets the envelope
    assert "so a miss says little about the method's learning" in text
    assert "no schedule tried meets the envelope, so this claim hardly tests the method." in text
    assert ("By default it is not, and no other variant of the 3 tried makes it reachable, one "
            "at a time") in text
    assert ("On this case, the search finds no schedule that meets the bus-4 envelope, no "
            "choice alone changes that, swing_torque + static_zp changes it together though "
            "neither alone does; C2 is not reproduced there (0 of 5).") in text


def test_the_paper_of_two_cases(tmp_path):
    text = paper_text(tmp_path, compare=True)
    assert "this one and the GridPACK case" in text
    assert ("C4: inconclusive; on the GridPACK case, C1: not reproduced, C2: not reproduced, "
            "C3: reproduced, C4: reproduced") in text
    assert "On the GridPACK case, 1 pair of choices was run" in text
    assert ("The variants of the GridPACK case (its own configuration's list, docs/cases.md), "
            "on its own run: variant fault bus") in text
    assert ("On the GridPACK case, some allowed shedding (the least found: 300 MW) meets the "
            "bus-4 envelope, so C2 tests the learning") in text
    assert "so the policy failed to learn what is reachable" in text
    # C3 and C4 there: the search finds nothing on bus 7, yet a run meets it
    assert ("yet 1 of the method's runs meets it: the search misses schedules a policy finds"
            in text)
    assert "on the GridPACK case the claim fails on the learning" in text
    # the GridPACK case's C1: standard ARS does not miss what the search can meet
    assert "the method's runs do not miss the envelope as the paper says they do" in text
    assert ("on the GridPACK case the method meets, in most seeds, some of what the paper says "
            "it misses") in text
    assert ("The statement that fails in most seeds: the whole envelope (the paper: missed; "
            "agreeing in 1 of 5 seeds)") in text
    # there the motor share alone takes the bus-4 fault's feasibility away; the pair keeps
    # it, which is no interaction
    assert "motor_share_0.172 (no) changes its feasibility alone" in text
    assert ("the GridPACK case 4 search: feasible yes none the GridPACK case 4 most shedding "
            "allowed: meets the envelope no none") in text
    assert "No pair of choices takes that away that its choices alone do not" in text
    assert ("On the GridPACK case, the search finds a schedule that meets the bus-4 envelope, "
            "motor_share_0.172 alone changes that, no pair changes it that its choices alone "
            "do not; C2 is not reproduced there (0 of 5).") in text
