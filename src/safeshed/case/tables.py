"""Typed reading of the case's CSV tables and of the entries of its YAML files (which
safeshed.yamlfile reads), with errors that say where."""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from safeshed.errors import InputError

Check = Callable[[Any], str | None]


def positive(value: float) -> str | None:
    return None if value > 0 else "must be > 0"


def non_negative(value: float) -> str | None:
    return None if value >= 0 else "must be >= 0"


def one_of(*allowed: object) -> Check:
    def check(value: object) -> str | None:
        return None if value in allowed else f"must be one of {', '.join(map(str, allowed))}"

    return check


@dataclass(frozen=True)
class Column:
    """One column of a table: its name, type, whether it may be blank, a value check, and
    whether the header may leave it out (then every cell of it reads as blank)."""

    name: str
    kind: type = float
    required: bool = True
    check: Check | None = None
    may_be_absent: bool = False


@dataclass(frozen=True)
class Record:
    """One data row, with the file and line it came from (for error messages)."""

    values: dict[str, Any]
    file: Path
    line: int

    def __getitem__(self, key: str) -> Any:
        return self.values[key]

    def error(self, message: str, field: str | None = None, value: object = None) -> InputError:
        return InputError(message, file=self.file, line=self.line, field=field, value=value)


def _convert(text: str, kind: type) -> Any:
    if kind is str:
        return text
    if kind is int:
        number = float(text)
        if not number.is_integer():
            raise ValueError
        return int(number)
    number = float(text)
    if not math.isfinite(number):
        raise ValueError
    return number


def read_csv(path: Path, columns: Sequence[Column]) -> list[Record]:
    """Read ``path`` as a table with exactly the given columns (in any order; a column
    that ``may_be_absent`` may be left out).

    Line numbers in errors count the header as line 1. Blank optional cells become None.
    """
    if not path.is_file():
        raise InputError("table not found", file=path)
    # utf-8-sig: a table saved by a spreadsheet may start with a byte-order mark
    with path.open(newline="", encoding="utf-8-sig") as handle:
        reader = csv.reader(handle)
        try:
            header = [name.strip() for name in next(reader)]
        except StopIteration:
            raise InputError("table is empty (no header line)", file=path) from None
        except csv.Error as exc:
            raise InputError(f"not a readable CSV table: {exc}", file=path, line=1) from None
        expected = [column.name for column in columns]
        missing = [c.name for c in columns if c.name not in header and not c.may_be_absent]
        unknown = [name for name in header if name not in expected]
        if missing or unknown or len(set(header)) != len(header):
            raise InputError(
                f"header must hold the columns {expected}; missing {missing}, unknown {unknown}",
                file=path,
                line=1,
            )
        records = []
        try:
            for row in reader:
                line = reader.line_num
                if not any(cell.strip() for cell in row):
                    continue
                if len(row) != len(header):
                    raise InputError(
                        f"has {len(row)} cells, the header has {len(header)}", file=path, line=line
                    )
                cells = dict(zip(header, (cell.strip() for cell in row), strict=True))
                values = {}
                for column in columns:
                    text = cells.get(column.name, "")
                    if text == "":
                        if column.required:
                            raise InputError("is blank", file=path, line=line, field=column.name)
                        values[column.name] = None
                        continue
                    try:
                        value = _convert(text, column.kind)
                    except ValueError:
                        raise InputError(
                            f"is not a valid {column.kind.__name__}",
                            file=path,
                            line=line,
                            field=column.name,
                            value=text,
                        ) from None
                    problem = column.check(value) if column.check else None
                    if problem:
                        raise InputError(
                            problem, file=path, line=line, field=column.name, value=value
                        )
                    values[column.name] = value
                records.append(Record(values, path, line))
        except csv.Error as exc:
            raise InputError(
                f"not a readable CSV table: {exc}", file=path, line=reader.line_num
            ) from None
    if not records:
        raise InputError("table has no data rows", file=path)
    return records


def reject_duplicates(records: Sequence[Record], key: Callable[[Record], Any], what: str,
                      field: str) -> None:
    """An InputError at the second of two records with the same ``key``."""
    first: dict[Any, Record] = {}
    for record in records:
        k = key(record)
        if k in first:
            seen = first[k]
            raise record.error(f"duplicate {what} (first at {seen.file.name} line {seen.line})",
                               field, record[field])
        first[k] = record


def require_number(
    mapping: dict, key: str, *, file: Path, context: str, check: Check | None = None
) -> float:
    """A numeric entry of a YAML mapping, or an error naming the file, context and key."""
    if key not in mapping:
        raise InputError(f"{context}: missing", file=file, field=key)
    value = mapping[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{context}: is not a number", file=file, field=key, value=value)
    problem = check(value) if check else None
    if problem:
        raise InputError(f"{context}: {problem}", file=file, field=key, value=value)
    return float(value)
