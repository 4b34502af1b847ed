"""Rule-based under-voltage load shedding (UVLS): the industry practice the paper argues against.

Each controlled bus has its own relay with the configured stages (config
``baselines.uvls.stages``). A stage picks up when the bus's own voltage magnitude falls below
``below_v_pu``; when it has stayed below for ``delay_s`` the stage trips once and sheds
``shed_fraction`` of the bus's initial load (motor and static parts alike, as the agent's
shedding does). A voltage back at or above the setting resets the stage's timer (no
hysteresis, no intentional breaker time: the shed acts at the step the delay expires). The
relay is evaluated at every integration step, so it acts between the agent's control steps.
"""

from __future__ import annotations

import numpy as np

from safeshed.linalg import magnitude
from safeshed.settings.uvls import UVLSStage
from safeshed.sim.simulator import Fault, Simulator


def uvls_schedule(sim: Simulator, fault: Fault | None, stages: tuple[UVLSStage, ...],
                  horizon_steps: int) -> dict[int, np.ndarray]:
    """Run the relays closed loop on ``sim`` and return what they did as a shed schedule
    (step number -> fractions of the controlled buses), for ``Simulator.simulate`` to replay."""
    sim.reset(fault)
    step_s = sim.settings.step_s
    ctrl = sim.model.ctrl_bus
    delay_steps = np.array([round(s.delay_s / step_s) for s in stages])
    below = np.array([s.below_v_pu for s in stages])
    fraction = np.array([s.shed_fraction for s in stages])
    timer = np.zeros((len(ctrl), len(stages)), dtype=np.int64)
    tripped = np.zeros((len(ctrl), len(stages)), dtype=bool)
    schedule: dict[int, np.ndarray] = {}
    for step in range(horizon_steps):
        v = magnitude(sim.model.v[ctrl])
        low = (v[:, None] < below[None, :]) & ~tripped
        timer = np.where(low, timer + 1, 0)
        trip = low & (timer > delay_steps[None, :])
        if trip.any():
            shed = (trip * fraction[None, :]).sum(axis=1)
            tripped |= trip
            schedule[step] = shed
            sim.shed(shed)
        sim.advance(1, 1)
        if sim.status not in ("ok", "lost synchronism"):
            break
    return schedule
