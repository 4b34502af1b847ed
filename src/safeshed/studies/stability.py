"""Transient stability: the critical clearing time of a bus fault, by bisection."""

from __future__ import annotations

from safeshed.sim.simulator import Fault, Simulator


def keeps_synchronism(sim: Simulator, bus: int, duration_s: float) -> bool:
    """True when the whole run after a fault of ``duration_s`` stays in step: it reaches
    its end without losing synchronism. A run whose simulation failed (no network solution,
    divergence) never flags a loss of synchronism, but says nothing of stability either, so
    it does not count as keeping it."""
    start = sim.settings.fault_start_s
    run = sim.simulate(Fault(bus, duration_s, start))
    return run.status == "ok" and run.lost_synchronism_s is None


def critical_clearing_time(sim: Simulator, bus: int, max_s: float = 0.5) -> float | None:
    """Longest fault duration, in whole steps, after which the run keeps synchronism.

    Returns None when even a one-step fault loses synchronism, and ``max_s`` when a fault
    of ``max_s`` still keeps it. Bisection assumes that a longer fault is never more
    stable, which holds for these cases but is not checked beyond the end points.
    """
    h = sim.settings.step_s
    lo, hi = 1, sim.settings.steps(max_s, "max_s")  # a bound between steps is an error
    if keeps_synchronism(sim, bus, hi * h):
        return hi * h
    if not keeps_synchronism(sim, bus, lo * h):
        return None
    while hi - lo > 1:  # invariant: lo keeps synchronism, hi does not
        mid = (lo + hi) // 2
        if keeps_synchronism(sim, bus, mid * h):
            lo = mid
        else:
            hi = mid
    return lo * h


def critical_clearing_rows(case, settings, buses: list[int], max_s: float = 0.5) -> list[dict]:
    """Critical clearing time of each bus, with the A/C motor models and with their records
    as static loads: rows of bus, motors, cct_s (None: below one step)."""
    rows = []
    for motors in (True, False):
        sim = Simulator(case, settings.with_(motors=motors))
        for bus in buses:
            rows.append({"bus": int(bus), "motors": motors,
                         "cct_s": critical_clearing_time(sim, int(bus), max_s),
                         "max_s": max_s})
    return rows
