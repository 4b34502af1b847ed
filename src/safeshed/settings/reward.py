"""The ``reward`` section: the weights and limits of the reward (paper, eq. 1) and of the
safety function (paper, eq. 2), which safeshed.rl.reward computes."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class RewardSpec:
    c1: float  # weight of the voltage shortfall
    c2: float  # weight of the load shed, per pu on the system base
    c3: float  # weight of an invalid action
    pre_fault_penalty: float  # per nonzero action requested before the fault
    unstable_reward: float  # reward of the step that ends an unrecovered episode
    unstable_after_clearing_s: float  # from T_pf + this on, any |V| below ...
    unstable_v_pu: float  # ... ends the episode with unstable_reward
    action_tolerance: float  # |a| above this counts as a request to shed
    max_v_pu: float  # upper edge of the safe band in the safety function

    @classmethod
    def from_section(cls, section: Mapping) -> RewardSpec:
        """The ``reward`` section, which the schema checked key by key (safeshed.config, the
        one caller)."""
        return cls(**{k: float(v) for k, v in section.items()})
