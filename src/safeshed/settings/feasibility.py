"""The ``feasibility`` section: the size of the search of the action space that
safeshed.eval.feasibility runs (its docstring says what each key bounds)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from safeshed.errors import InputError


def whole_steps(max_shed_per_step: float) -> int:
    """Control steps of the full ``max_shed_per_step`` that shed all of a bus's load."""
    return math.ceil(1.0 / max_shed_per_step - 1e-9)


@dataclass(frozen=True)
class FeasibilitySettings:
    """The size of the search (safeshed.eval.feasibility's docstring gives its budget)."""

    grid_steps: int  # whole steps a bus sheds at most in the grid
    start_steps: int  # the grid's schedules start at each of the first this many control steps
    refine_candidates: int  # feasible grid schedules of least MW refined by bisection
    bisections: int  # halvings of the fraction of a bus's last step

    @classmethod
    def from_section(cls, section: dict, max_shed_per_step: float | None
                     ) -> FeasibilitySettings:
        """From the checked ``feasibility`` section; the grid may not go past the steps that
        shed all of a bus's load (``environment.max_shed_per_step``, when known)."""
        settings = cls(**{name: int(section[name]) for name in cls.__dataclass_fields__})
        if max_shed_per_step is not None:
            most = whole_steps(max_shed_per_step)
            if settings.grid_steps > most:
                raise InputError(f"must be at most {most}: that many whole steps of "
                                 f"environment.max_shed_per_step = {max_shed_per_step} shed "
                                 f"all of a bus's load", field="feasibility.grid_steps",
                                 value=settings.grid_steps)
        return settings
