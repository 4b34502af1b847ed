"""Every global name a function reads is defined in its module or is a builtin.

The benchmarks and the workflow scripts run outside the test suite, where a name left over
from a refactor (bench_simulator's ``settings`` once) fails only when that line is reached.
Python's own symbol tables find such names without running the code.
"""

from __future__ import annotations

import builtins
import symtable

import pytest

from conftest import ROOT

SCRIPTS = sorted([*ROOT.glob("benchmarks/*.py"), *ROOT.glob("workflow/scripts/*.py"),
                  *ROOT.glob("src/safeshed/**/*.py")])
# Snakemake defines ``snakemake`` in the namespace of the scripts it runs.
INJECTED = {"workflow": {"snakemake"}}


def undefined_globals(source: str, name: str, injected: set[str]) -> list[str]:
    """The global names read in functions or classes of ``source`` that its module never
    binds, as 'scope: name'."""
    top = symtable.symtable(source, name, "exec")
    bound = {s.get_name() for s in top.get_symbols() if s.is_assigned() or s.is_imported()}
    known = bound | set(dir(builtins)) | injected | {"__file__", "__name__", "__doc__"}
    missing = []

    def visit(table: symtable.SymbolTable) -> None:
        for symbol in table.get_symbols():
            if (symbol.is_referenced() and symbol.is_global()
                    and symbol.get_name() not in known):
                missing.append(f"{table.get_name()}: {symbol.get_name()}")
        for child in table.get_children():
            visit(child)

    for child in top.get_children():
        visit(child)
    return missing


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_functions_read_only_defined_globals(path):
    injected = INJECTED.get(path.relative_to(ROOT).parts[0], set())
    assert undefined_globals(path.read_text(), str(path), injected) == []


def test_the_check_finds_a_name_left_over_from_a_refactor():
    source = "import time\n\ndef main():\n    scenario = 1\n    return time.time(), settings\n"
    assert undefined_globals(source, "bench.py", set()) == ["main: settings"]
