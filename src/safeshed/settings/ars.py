"""The ``ars`` section: every setting of a training run of ARS or safe ARS (safeshed.rl.ars);
a ``methods`` entry changes some of them for its method (safeshed.config.MethodSettings)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

from safeshed.errors import InputError

# Keys of a methods entry that are not ARS settings (safeshed.config.MethodSettings).
METHOD_KEYS = ("tasks", "environment", "seeds")


@dataclass(frozen=True)
class ARSArgs:
    """Every setting of a training run (config section ``ars``)."""

    seed: int = 0
    iterations: int = 500
    directions: int = 16  # N
    top_directions: int = 8  # b
    step_size: float = 1.0  # alpha
    noise: float = 2.0  # nu
    decay: float = 0.995  # of alpha and nu, per iteration
    hidden: tuple[int, ...] = (32, 32)  # () is the linear policy
    normalize_observations: bool = True
    init_scale: float = 0.0  # initial weights: normal with this standard deviation
    safe: bool = False
    lambda_rule: str = "heuristic"  # or "dual_gradient"
    lambda_init: float = 1.0
    lambda_min: float = 1e-3
    lambda_max: float = 1e3
    lambda_step: float = 1.0  # eta of the dual gradient rule
    checkpoint_every: int = 10

    @classmethod
    def from_section(cls, section: Mapping) -> ARSArgs:
        """The checked ``ars`` section (seed 0), its rules checked (safeshed.config, the one
        caller)."""
        args = cls(**{**section, "hidden": tuple(section["hidden"])})
        args.check()
        return args

    def for_method(self, entry: Mapping) -> ARSArgs:
        """These settings with the ARS keys of a ``methods`` entry over them (its other keys,
        ``METHOD_KEYS``, are not ARS settings), checked."""
        args = replace(self, **{k: v for k, v in entry.items() if k not in METHOD_KEYS})
        args.check()
        return args

    def check(self) -> None:
        def bad(name: str, why: str) -> InputError:
            return InputError(why, field=f"ars.{name}", value=getattr(self, name))

        for name in ("iterations", "directions", "top_directions", "checkpoint_every"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise bad(name, "must be an integer >= 1")
        if self.top_directions > self.directions:
            raise bad("top_directions", f"must not exceed directions ({self.directions})")
        for name in ("step_size", "noise", "decay", "lambda_init", "lambda_max"):
            if not getattr(self, name) > 0:
                raise bad(name, "must be > 0")
        if any(h < 1 for h in self.hidden):
            raise bad("hidden", "layer sizes must be >= 1")
        if self.lambda_rule not in ("heuristic", "dual_gradient"):
            raise bad("lambda_rule", "must be 'heuristic' or 'dual_gradient'")
        if not 0 <= self.lambda_min <= self.lambda_init <= self.lambda_max:
            raise bad("lambda_init", "must lie in [lambda_min, lambda_max]")
