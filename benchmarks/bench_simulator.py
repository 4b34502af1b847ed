"""Wall time and memory of one 10-s episode of the simulator (bus-4 fault, motors on, 5 ms).

Run: python benchmarks/bench_simulator.py [--runs 20]
Prints the median wall time of an episode driven as the environment drives it (100 control
steps of 20 integration steps, observations every 4 steps), the same with full trajectory
recording, and peak memory. Then the parts of one integration step at a state 0.15 s after
clearing, each repeated from that state: the two stages' derivatives, machine injections and
network solutions, and the rest of the step (motor logic, checks), which is what batching
episodes in lanes would have to speed up. ANDES, when installed, runs the same scenario for
comparison.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from safeshed.case.build import make_case
from safeshed.config import read_config
from safeshed.settings.simulation import SimulationSettings
from safeshed.sim import integrator as ig
from safeshed.sim import network as nw
from safeshed.sim.simulator import Fault, Simulator


def timed(fn, runs: int) -> tuple[float, float]:
    """(median, minimum) wall time of fn after a warm-up run (compilation, caches); the
    minimum is the figure least disturbed by other load on the machine."""
    fn()
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


@dataclass
class Scenario:
    """The benchmark's run: bus-4 fault of 0.15 s, motors on, the configured 5-ms step."""

    sim: Simulator
    settings: SimulationSettings
    fault: Fault
    per_control: int  # integration steps per 0.1-s control step
    per_sample: int  # integration steps per 0.02-s observation
    n_control: int  # control steps of the horizon

    @classmethod
    def from_project_config(cls) -> Scenario:
        config = read_config(["config/config.yaml"])
        settings = config.simulation
        return cls(Simulator(make_case(config), settings), settings,
                   Fault(4, 0.15, settings.fault_start_s),
                   int(round(0.1 / settings.step_s)), int(round(0.02 / settings.step_s)),
                   int(round(settings.horizon_s / 0.1)))

    def episode(self) -> None:
        """One episode driven as the environment drives it."""
        self.sim.reset(self.fault)
        for _ in range(self.n_control):
            self.sim.advance(self.per_control, self.per_sample)


@njit
def _repeat_derivatives(m, n):
    for _ in range(n):
        ig.derivatives(m)


@njit
def _repeat_injections(m, n):
    for _ in range(n):
        nw.machine_injections(m)


@njit
def _repeat_network(m, n, nl_v, nl_j):
    """The network solution from the previous step's (nl_v, nl_j), as a step starts it."""
    for _ in range(n):
        m.nl_v[:] = nl_v
        m.nl_j[:] = nl_j
        nw.solve_network(m)


@njit
def _repeat_step(m, n):
    for _ in range(n):
        ig.step(m)


def step_parts_us(scenario: Scenario, repeats: int = 2000, rounds: int = 5) -> dict[str, float]:
    """Shortest time (us) of each part of a step, repeated ``repeats`` times from the state
    0.15 s after the fault's clearing, the state restored before each round (a whole step
    advances from it ``repeats`` steps)."""
    sim = scenario.sim
    sim.reset(scenario.fault)
    sim.advance(int(round((scenario.fault.start_s + scenario.fault.duration_s + 0.15)
                          / scenario.settings.step_s)), scenario.per_sample)
    m = sim.model
    previous = m.nl_v.copy(), m.nl_j.copy()
    sim.advance(1, scenario.per_sample)
    saved = {name: getattr(m, name).copy() for name in m._fields
             if isinstance(getattr(m, name), np.ndarray)}
    parts = {}
    for name, repeat, args in [("derivatives", _repeat_derivatives, ()),
                               ("machine injections", _repeat_injections, ()),
                               ("network solution", _repeat_network, previous),
                               ("whole step", _repeat_step, ())]:
        repeat(m, 10, *args)
        best = np.inf
        for _ in range(rounds):
            for field, value in saved.items():
                getattr(m, field)[...] = value
            start = time.perf_counter()
            repeat(m, repeats, *args)
            best = min(best, time.perf_counter() - start)
        parts[name] = best / repeats * 1e6
    return parts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    args = parser.parse_args()
    scenario = Scenario.from_project_config()
    sim, settings, fault = scenario.sim, scenario.settings, scenario.fault
    episode = scenario.episode
    n_control, per_control = scenario.n_control, scenario.per_control

    def trajectory() -> None:
        sim.simulate(fault)

    t_episode, t_episode_min = timed(episode, args.runs)
    t_trajectory, _ = timed(trajectory, args.runs)
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"episode (environment path), median of {args.runs}: {t_episode * 1e3:.1f} ms "
          f"({t_episode / (n_control * per_control) * 1e6:.1f} us per 5-ms step); "
          f"minimum {t_episode_min * 1e3:.1f} ms")
    print(f"simulate() with full trajectories, median of {args.runs}: {t_trajectory * 1e3:.1f} ms")
    print(f"peak resident memory of this process: {peak_mib:.0f} MiB")
    parts = step_parts_us(scenario)
    stages = 2 * (parts["derivatives"] + parts["machine injections"] + parts["network solution"])
    print("one step, 0.15 s after clearing: " + ", ".join(
        f"{name} {value:.2f} us" for name, value in parts.items())
        + f"; two stages of the first three {stages:.2f} us, the rest "
          f"{parts['whole step'] - stages:.2f} us")
    try:
        import andes  # noqa: F401
    except ImportError:
        print("ANDES not installed: no side-by-side run (pip install -e '.[peer]')")
        return
    import tempfile
    from pathlib import Path

    from safeshed.export.andes_run import run_andes
    from safeshed.export.psse import write_dyr, write_raw

    with tempfile.TemporaryDirectory() as folder:
        raw, dyr = Path(folder) / "case.raw", Path(folder) / "case.dyr"
        write_raw(sim.case, raw, motors_as_static=True)
        write_dyr(sim.case, dyr, motors_as_static=True)
        start = time.perf_counter()
        run_andes(raw, dyr, fault_bus=fault.bus, fault_start_s=fault.start_s,
                  fault_duration_s=fault.duration_s, fault_x_pu=1e-4,
                  horizon_s=settings.horizon_s, step_s=settings.step_s)
        t_andes = time.perf_counter() - start
    sim_static = Simulator(sim.case, settings.with_(motors=False, fault_x_pu=1e-4))
    t_static, _ = timed(lambda: sim_static.simulate(fault), args.runs)
    print(f"ANDES, one run, motors as static loads, fault x = 1e-4 pu: {t_andes * 1e3:.0f} ms; "
          f"safeshed on the same scenario: {t_static * 1e3:.1f} ms "
          f"(ANDES / safeshed = {t_andes / t_static:.0f})")

if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
