"""CITATION.cff is valid Citation File Format 1.2.0 and agrees with pyproject.toml.

The schema in tests/data is the official CFF 1.2.0 JSON schema, as shipped inside the
cffconvert 2.0.0 wheel (cffconvert/schemas/1.2.0/schema.json); it is kept here so the test
needs no network.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import jsonschema
import yaml

ROOT = Path(__file__).resolve().parents[1]


def test_citation_file_is_valid_cff_1_2_0():
    schema = json.loads((ROOT / "tests/data/citation-file-format-1.2.0.schema.json").read_text())
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    jsonschema.validate(citation, schema)


def test_citation_version_and_licence_match_the_package():
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert citation["version"] == project["version"]
    assert citation["license"] == project["license"]
    assert (ROOT / "LICENSE").read_text().startswith(f"{project['license']} License")
