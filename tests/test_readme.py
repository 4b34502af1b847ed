"""The README is a user document: short, with a committed figure, and every number it states
taken from the committed artifact (figures/MANIFEST.json, the paper), checked here.

A number in the README's prose that no check below accounts for fails the last test: add the
check with the number.
"""

from __future__ import annotations

import hashlib
import json
import re
import tomllib

import pytest
from pypdf import PdfReader

from conftest import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")
MANIFEST = json.loads((ROOT / "figures" / "MANIFEST.json").read_text(encoding="utf-8"))
CONFIG = MANIFEST["config"]
MAX_CHARS = 10_000
VERDICT = r"(reproduced|partly|not reproduced|inconclusive)"


def prose(text: str) -> str:
    """The README as read: without code blocks, inline code, link targets and HTML tags."""
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    text = re.sub(r"`[^`]*`", "", text)
    text = re.sub(r"\]\([^)]*\)", "]", text)
    return re.sub(r"<[^>]+>", "", text)


def paper_claims() -> dict[str, tuple[int, int, str]]:
    """The paper's claim table, id -> (seeds agreeing, seeds, verdict), from its text."""
    pages = PdfReader(ROOT / "paper" / "replication.pdf").pages
    text = "\n".join(page.extract_text() for page in pages).replace("\xa0", " ")
    # a row: the claim, its method and fault, "k of n" seeds, the interval (the committed
    # run's paper has none), the verdict: this case's; a compared case's columns may follow
    interval = r"(?:(?:\d+ % to \d+ %|\d+ %|--) )?"
    rows = re.findall(rf"^(C\d) .*?(\d+) of (\d+) {interval}{VERDICT}(?: |$)", text,
                      flags=re.M)
    return {c: (int(k), int(n), v) for c, k, n, v in rows}


def readme_claims(text: str) -> dict[str, tuple[int, int, str]]:
    rows = re.findall(rf"^\| (C\d) \|[^|\n]*\| (\d+) of (\d+) \| {VERDICT} \|$", text, flags=re.M)
    return {c: (int(k), int(n), v) for c, k, n, v in rows}


def hours_minutes(seconds: float) -> str:
    minutes = round(seconds / 60)
    return f"{minutes // 60} h {minutes % 60} min"


def python_minimum() -> str:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return project["requires-python"].removeprefix(">=")


def shown_figure() -> str:
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README)
    assert len(images) == 1, f"the README shows one figure, not {images}"
    return images[0]


# (pattern, what each of its matches must read, from the committed data). Each pattern must
# match at least once; one group per pattern, compared as text.
TRAINING_BUSES = {str(b) for b in CONFIG["faults"]["training"]["buses"]}
EVALUATION_BUSES = {str(f["bus"]) for f in CONFIG["faults"]["evaluation"]}
FIGURE_NUMBER = re.match(r"figures/fig(\d)_", shown_figure())
CHECKS = [
    (r"committed run \((\d+) methods", {str(len(CONFIG["trained_methods"]))}),
    (r"(\d+) seeds each", {str(len(CONFIG["seeds"]))}),
    (r"took (\d+ h \d+ min) on two cores", {hours_minutes(MANIFEST["jobs"]["jobs_wall_s"])}),
    (r"more than (\d+\.\d) GB", {f"{MANIFEST['jobs']['peak_rss_mb'] / 1000:.1f}"}),
    (r"Python (\d+\.\d+) or newer", {python_minimum()}),
    (r"[Ss]eed (\d+)", {str(CONFIG["evaluation"]["figure_seed"])}),
    (r"the trained bus-(\d+) fault", TRAINING_BUSES & EVALUATION_BUSES),
    (r"unseen (?:fault at bus |bus-)(\d+)", EVALUATION_BUSES - TRAINING_BUSES),
    (r"the paper's Fig\. (\d)", {FIGURE_NUMBER.group(1) if FIGURE_NUMBER else None}),
    (r"claim (C\d) below", set(readme_claims(README))),
]
# Names, not quantities: the test system, the processor and platform names.
NAMES = [r"IEEE 39-bus", r"x86-64", r"AVX2", r"aarch64"]


def test_the_readme_is_short():
    assert len(README) <= MAX_CHARS, f"README.md has {len(README)} characters, over {MAX_CHARS}"


def test_the_figure_shown_is_a_committed_png_of_the_manifest():
    path = shown_figure()
    assert path.startswith("figures/") and path.endswith(".png"), path
    data = (ROOT / path).read_bytes()
    recorded = {f["file"]: f["sha256"] for f in MANIFEST["figures"]}
    assert recorded.get(path.removeprefix("figures/")) == hashlib.sha256(data).hexdigest()


def test_the_claim_table_is_the_papers():
    paper = paper_claims()
    assert len(paper) == 4, paper
    assert readme_claims(README) == paper


@pytest.mark.parametrize("pattern, expected", CHECKS, ids=[c[0] for c in CHECKS])
def test_each_number_is_the_committed_one(pattern, expected):
    found = re.findall(pattern, prose(README))
    assert found, f"the README no longer says {pattern!r}: drop the check or restore the text"
    assert set(found) <= expected, f"{pattern!r}: the README says {found}, the data {expected}"


def unchecked(readme: str) -> list[str]:
    """The words with a digit that neither a check nor a name accounts for."""
    text = re.sub(rf"^\| C\d \|[^|\n]*\| \d+ of \d+ \| {VERDICT} \|$", "", prose(readme),
                  flags=re.M)
    for pattern in [p for p, _ in CHECKS] + NAMES:
        text = re.sub(pattern, "", text)
    return re.findall(r"\S*\d\S*", text)


def test_no_number_goes_unchecked():
    assert unchecked(README) == []


def test_the_checks_catch_a_changed_number_and_an_unchecked_one():
    claim, (agreeing, seeds, verdict) = next(iter(readme_claims(README).items()))
    row = re.search(rf"^\| {claim} \|.*$", README, flags=re.M).group(0)
    changed = README.replace(row, row.replace(f"| {agreeing} of {seeds} |",
                                              f"| {agreeing + 1} of {seeds} |"))
    assert readme_claims(changed) != paper_claims()
    assert unchecked(README + "\nTraining takes 7 minutes.\n") == ["7"]
