"""The report's pages: the claim table and the provenance, rendered from the workflow's files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from safeshed.errors import InputError
from safeshed.report import claims_html, provenance_html, write_report_pages

CLAIM = {"id": "C4", "paper": "Safe ARS meets <the> criterion", "method": "sars", "bus": 7,
         "paper_envelope_met": True, "ours_envelope_met": False, "seeds_agreeing": 3,
         "seeds": 5, "verdict": "partly", "figure_seed": {"f_min": -0.005}}


def test_the_claim_table_shows_each_claim_and_escapes_its_text():
    page = claims_html({"claims": [CLAIM]})
    row = page.split("<tr>")[2]
    assert "<td>C4</td>" in row and "<td>partly</td>" in row and "<td>3</td>" in row
    assert "<td>yes</td><td>no</td>" in row  # the paper's verdict, then ours
    assert "<td>safe ARS</td>" in row and "<td>sars</td>" not in row  # the reader's name
    assert "&lt;the&gt;" in row and "<the>" not in page


def test_a_claim_without_its_verdict_is_named():
    claim = {k: v for k, v in CLAIM.items() if k != "verdict"}
    with pytest.raises(InputError, match=r"s.json, field 'claims\[0\]': lacks \['verdict'\]"):
        claims_html({"claims": [claim]}, "s.json")
    with pytest.raises(InputError, match="field 'claims'"):
        claims_html({"claims": []}, "s.json")


def test_the_provenance_shows_every_field_and_folds_the_configuration():
    manifest = {"commit": "abc123", "packages": {"numpy": "2.3.5"},
                "figures": [{"file": "fig1.png", "sha256": "ff"}], "config": {"seeds": [0]}}
    page = provenance_html(manifest)
    assert "<h2>commit</h2>\nabc123" in page
    assert "<th>numpy</th><td>2.3.5</td>" in page
    flags = provenance_html({"commit": None, "dirty": np.bool_(True), "clean": False})
    assert "<h2>dirty</h2>\nyes" in flags and "<h2>clean</h2>\nno" in flags
    assert "True" not in flags and "False" not in flags
    assert "<tr><th>file</th><th>sha256</th></tr><tr><td>fig1.png</td><td>ff</td></tr>" in page
    assert "<details><summary><b>config</b></summary>" in page
    with pytest.raises(InputError, match="field 'commit'"):
        provenance_html({"packages": {}})


def test_a_missing_input_is_named_and_nothing_is_written(tmp_path):
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"claims": [CLAIM]}))
    claims, provenance = tmp_path / "claims.html", tmp_path / "provenance.html"
    with pytest.raises(InputError, match="MANIFEST.json: file not found"):
        write_report_pages(summary, tmp_path / "MANIFEST.json", claims, provenance)
    assert not claims.exists() and not provenance.exists()
    (tmp_path / "bad.json").write_text("[1, 2]")
    with pytest.raises(InputError, match="bad.json: must hold a JSON object"):
        write_report_pages(tmp_path / "bad.json", summary, claims, provenance)


def _summary(*verdicts: str) -> dict:
    return {"claims": [{"id": f"C{k + 1}", "short": f"claim {k + 1}", "seeds_agreeing": 7,
                        "seeds": 10, "fraction_low": 0.348, "fraction_high": 0.933,
                        "verdict": word} for k, word in enumerate(verdicts)]}


def test_the_readme_claim_table_is_the_summaries():
    from safeshed.report import README_END, README_START, claims_markdown, readme_with_claims

    table = claims_markdown([("a", _summary("reproduced", "inconclusive"), "a.json"),
                             ("b", _summary("not reproduced", "reproduced"), "b.json")])
    lines = table.splitlines()
    assert lines[0] == ("| claim | the paper says | a: seeds agreeing (interval) | verdict | "
                        "b: seeds agreeing (interval) | verdict |")
    assert lines[2] == "| C1 | claim 1 | 7 of 10 (0.35 to 0.93) | reproduced | 7 of 10 (0.35 " \
                       "to 0.93) | not reproduced |"
    assert len(lines) == 4
    readme = f"# x\n{README_START}\nold\n{README_END}\nrest\n"
    expected = f"# x\n{README_START}\n\n{table}\n{README_END}\nrest\n"
    assert readme_with_claims(readme, table) == expected
    with pytest.raises(InputError, match="markers of the claim table"):
        readme_with_claims("# x\n", table)


def test_cases_with_other_claims_are_refused():
    from safeshed.report import claims_markdown

    with pytest.raises(InputError, match="b.json, field 'claims'.*other claims"):
        claims_markdown([("a", _summary("reproduced", "reproduced"), "a.json"),
                         ("b", _summary("reproduced"), "b.json")])
    with pytest.raises(InputError, match=r"b.json, field 'claims\[0\]': lacks \['short'\]"):
        bad = _summary("reproduced")
        del bad["claims"][0]["short"]
        claims_markdown([("b", bad, "b.json")])
