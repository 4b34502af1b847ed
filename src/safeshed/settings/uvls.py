"""The stages of the under-voltage load-shedding relays (``baselines.uvls.stages``), which
safeshed.eval.uvls runs."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class UVLSStage:
    """One stage of a bus's relay; the schema's ranges: below_v_pu > 0, delay_s >= 0,
    shed_fraction in (0, 1]."""

    below_v_pu: float  # picks up when the bus's |V| falls below this
    delay_s: float  # trips when |V| has stayed below for this long
    shed_fraction: float  # of the bus's initial load, shed once when it trips
