"""One uncontrolled run from configuration to files: the trajectory CSV and its summary JSON."""

from __future__ import annotations

import json
from pathlib import Path

from safeshed.atomic import atomic_path, write_text
from safeshed.case.artifact import Case
from safeshed.envelope import Envelope
from safeshed.settings.simulation import SimulationSettings
from safeshed.sim.simulator import Fault, Simulator
from safeshed.studies.report import recovery_summary, trajectory_table


def simulate_to_files(case: Case, settings: SimulationSettings, envelope: Envelope,
                      fault: Fault | None, csv_path: Path, json_path: Path | None) -> dict:
    """Simulate ``fault`` without control; write the trajectory (and summary); return it."""
    trajectory = Simulator(case, settings).simulate(fault)
    summary = recovery_summary(trajectory, fault, case.network.bus[case.network.observed_buses],
                               envelope)
    summary["steps_taken"] = trajectory.steps_taken
    with atomic_path(csv_path) as tmp:
        trajectory_table(trajectory).to_csv(tmp, index=False, float_format="%.8g")
    if json_path is not None:
        write_text(json_path, json.dumps(summary, indent=2) + "\n")
    return summary
