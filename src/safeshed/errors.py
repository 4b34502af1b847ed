"""Errors for bad input: each names the file, the row and the field it is about."""

from __future__ import annotations

from pathlib import Path


class InputError(ValueError):
    """Input data that cannot be used as it is.

    The message always starts with where the problem is (file, line, field, value) so a user
    can go straight to it.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | Path | None = None,
        line: int | None = None,
        field: str | None = None,
        value: object = None,
    ):
        self.file = None if file is None else str(file)
        self.line = line
        self.field = field
        self.value = value
        where = []
        if self.file is not None:
            where.append(self.file)
        if line is not None:
            where.append(f"line {line}")
        if field is not None:
            where.append(f"field '{field}'")
        if value is not None:
            where.append(f"value {value!r}")
        prefix = ", ".join(where)
        super().__init__(f"{prefix}: {message}" if prefix else message)
