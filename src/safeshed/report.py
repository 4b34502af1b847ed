"""Two pages of the Snakemake report (`snakemake --report report.html`), as HTML the report
shows inline: the verdict on each of the paper's claims, from ``summary.json``, and how the
figures were made, from ``MANIFEST.json``. Both are views of those files, with no number of
their own. And the README's claim table (Markdown), from each case's committed
``summary.json``: ``python -m safeshed.report`` rewrites it, tests/test_readme.py checks it.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

from safeshed.atomic import write_text
from safeshed.errors import InputError
from safeshed.eval.summary import VERDICT_RULE
from safeshed.names import controller_name, yes_no

# The columns of the claim table: (field of a claim in summary.json, heading).
CLAIM_COLUMNS = (
    ("id", "claim"),
    ("paper", "what the paper says"),
    ("method", "method"),
    ("bus", "fault bus"),
    ("paper_envelope_met", "paper: envelope met"),
    ("ours_envelope_met", "ours: envelope met (figure seed)"),
    ("seeds_agreeing", "seeds agreeing with the paper"),
    ("seeds", "seeds"),
    ("verdict", "verdict"),
)
# Manifest sections folded away: long, and of interest to few.
FOLDED = ("config", "figures")

STYLE = ("<style>table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;"
         "padding:2px 6px;text-align:left;vertical-align:top}</style>")


def _read_json(path: Path) -> dict:
    try:
        document = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("file not found: build it with the workflow", file=path) from None
    except json.JSONDecodeError as error:
        raise InputError(f"not valid JSON ({error})", file=path) from None
    if not isinstance(document, dict):
        raise InputError("must hold a JSON object", file=path)
    return document


def _claims(summary: dict, source: str, keys: tuple[str, ...]) -> list[dict]:
    claims = summary.get("claims")
    if not isinstance(claims, list) or not claims:
        raise InputError("has no list of claims", file=source, field="claims")
    for k, claim in enumerate(claims):
        missing = [key for key in keys if key not in claim]
        if missing:
            raise InputError(f"lacks {missing}", file=source, field=f"claims[{k}]")
    return claims


def _cell(value: object) -> str:
    value = yes_no(value)
    return html.escape("" if value is None else str(value))


def _page(title: str, body: str) -> str:
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{html.escape(title)}"
            f"</title>{STYLE}</head>\n<body>\n<h1>{html.escape(title)}</h1>\n{body}</body>"
            "</html>\n")


def claims_html(summary: dict, source: str = "summary.json") -> str:
    """The claim table of ``summary`` (the document the rule ``summary`` writes)."""
    rows = []
    for claim in _claims(summary, source, tuple(key for key, _ in CLAIM_COLUMNS)):
        shown = {**claim, "method": controller_name(claim["method"])}
        rows.append("<tr>" + "".join(f"<td>{_cell(shown[key])}</td>"
                                     for key, _ in CLAIM_COLUMNS) + "</tr>")
    head = "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for _, h in CLAIM_COLUMNS) + "</tr>"
    note = f"<p>{html.escape(VERDICT_RULE)}</p>\n"
    return _page("The paper's claims", f"<table>\n{head}\n" + "\n".join(rows)
                 + "\n</table>\n" + note)


# The README's claim table: one column pair per case, from its paper's data folder.
README_CASES = (("default case", "paper/data/summary.json"),
                ("GridPACK case", "paper/data/gridpack/summary.json"))
README_START = ("<!-- the claim table is generated from paper/data: python -m safeshed.report "
                "writes it, tests/test_readme.py checks it -->")
README_END = "<!-- end of the claim table -->"


def claims_markdown(cases: list[tuple[str, dict, str]]) -> str:
    """The README's claim table: a row per claim, and per case (name, summary, its file) the
    seeds agreeing with the paper with their interval, and the verdict. The cases must hold
    the same claims, in the same order."""
    keys = ("id", "short", "seeds_agreeing", "seeds", "fraction_low", "fraction_high",
            "verdict")
    tables = [(name, _claims(summary, source, keys), source) for name, summary, source in cases]
    ids = [c["id"] for c in tables[0][1]]
    for _, claims, source in tables[1:]:
        if [c["id"] for c in claims] != ids:
            raise InputError(f"holds other claims than {tables[0][2]}", file=source,
                             field="claims", value=[c["id"] for c in claims])
    head = "| claim | the paper says | " + " | ".join(
        f"{name}: seeds agreeing (interval) | verdict" for name, _, _ in tables) + " |"
    rule = "|---|---|" + "---|---|" * len(tables)
    rows = []
    for k, claim_id in enumerate(ids):
        cells = [claim_id, tables[0][1][k]["short"]]
        for _, claims, _ in tables:
            c = claims[k]
            cells += [f"{c['seeds_agreeing']} of {c['seeds']} "
                      f"({c['fraction_low']:.2f} to {c['fraction_high']:.2f})", c["verdict"]]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join([head, rule, *rows]) + "\n"


def readme_with_claims(readme: str, table: str, source: str = "README.md") -> str:
    """``readme`` with the text between the claim table's markers replaced by ``table``."""
    start, end = readme.find(README_START), readme.find(README_END)
    if start < 0 or end < start:
        raise InputError(f"lacks the markers of the claim table ({README_START!r} ... "
                         f"{README_END!r})", file=source)
    return readme[:start + len(README_START)] + "\n\n" + table + "\n" + readme[end:]


def readme_claims(root: Path) -> str:
    """The claim table of the cases' summaries committed under ``root``."""
    return claims_markdown([(name, _read_json(root / path), path)
                            for name, path in README_CASES])


def _render(value: object) -> str:
    """A JSON value as nested HTML: objects as two-column tables, lists of objects as tables
    with a heading row."""
    if isinstance(value, dict):
        return ("<table>" + "".join(f"<tr><th>{html.escape(str(k))}</th><td>{_render(v)}</td>"
                                    "</tr>" for k, v in value.items()) + "</table>")
    if isinstance(value, list):
        if value and all(isinstance(v, dict) for v in value):
            keys = list(dict.fromkeys(k for v in value for k in v))
            head = "".join(f"<th>{html.escape(str(k))}</th>" for k in keys)
            body = "".join("<tr>" + "".join(f"<td>{_render(v.get(k))}</td>" for k in keys)
                           + "</tr>" for v in value)
            return f"<table><tr>{head}</tr>{body}</table>"
        return ", ".join(_render(v) for v in value)
    return _cell(value)


def provenance_html(manifest: dict, source: str = "MANIFEST.json") -> str:
    """Every field of the figures' manifest; the long sections folded."""
    if "commit" not in manifest:
        raise InputError("has no commit: not a manifest of this workflow", file=source,
                         field="commit")
    parts = []
    for key, value in manifest.items():
        inner = _render(value)
        if key in FOLDED:
            parts.append(f"<details><summary><b>{html.escape(key)}</b></summary>{inner}"
                         "</details>\n")
        else:
            parts.append(f"<h2>{html.escape(key)}</h2>\n{inner}\n")
    return _page("How the figures were made", "".join(parts))


def write_report_pages(summary_json: Path, manifest_json: Path, claims_out: Path,
                       provenance_out: Path) -> None:
    # both rendered before either is written: a bad input leaves no page behind
    claims = claims_html(_read_json(summary_json), str(summary_json))
    provenance = provenance_html(_read_json(manifest_json), str(manifest_json))
    write_text(claims_out, claims)
    write_text(provenance_out, provenance)


if __name__ == "__main__":  # python -m safeshed.report: rewrite the README's claim table
    from safeshed.config import CHECKOUT

    path = CHECKOUT / "README.md"
    write_text(path, readme_with_claims(path.read_text(encoding="utf-8"),
                                        readme_claims(CHECKOUT)))
    print(f"wrote the claim table of {path}")
