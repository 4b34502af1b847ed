"""Simulation settings: the ``simulation`` section of the configuration, checked."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from safeshed.errors import InputError


@dataclass(frozen=True)
class SimulationSettings:
    """Every value comes from the configuration (config/README.md); none has a default here."""

    step_s: float
    horizon_s: float
    motors: bool
    q0_rule: str
    b_restall: bool
    motor_logic: str
    contactor_rule: str
    motor_thermal: str
    machine_base_rule: str
    machine_saturation: str
    static_p_current: float
    static_p_power: float
    static_q_current: float
    static_q_power: float
    impedance_below_pu: float
    fault_start_s: float
    fault_r_pu: float
    fault_x_pu: float
    network_tolerance_pu: float
    network_max_iterations: int
    sync_angle_spread_deg: float
    stop_on_loss_of_sync: bool
    swing_equation: str

    def with_(self, **changes: Any) -> SimulationSettings:
        return replace(self, **changes)

    @property
    def fault_admittance_pu(self) -> complex:
        return 1.0 / complex(self.fault_r_pu, self.fault_x_pu)

    def steps(self, duration_s: float, what: str) -> int:
        """A duration as a whole number of steps; events must fall on step boundaries."""
        n = round(duration_s / self.step_s)
        if abs(n * self.step_s - duration_s) > 1e-9 * max(1.0, duration_s):
            raise InputError(f"{what} = {duration_s} s is not a whole number of "
                             f"{self.step_s} s steps", field=what, value=duration_s)
        return int(n)


def parse_settings(sim: dict) -> SimulationSettings:
    """SimulationSettings of the ``simulation`` section, which the schema checked key by key
    (safeshed.config, the one caller); here the rules between the section's keys."""
    load, fault = sim["static_load"], sim["fault"]
    net, sync = sim["network"], sim["loss_of_synchronism"]
    for part in ("p", "q"):
        if load[f"{part}_current"] + load[f"{part}_power"] > 1.0:
            raise InputError("constant-current and constant-power shares add up to more than 1",
                             field=f"simulation.static_load.{part}_power",
                             value=load[f"{part}_power"])
    settings = SimulationSettings(
        step_s=float(sim["step_s"]),
        horizon_s=float(sim["horizon_s"]),
        motors=sim["motors"],
        q0_rule=sim["q0_rule"],
        b_restall=sim["b_restall"],
        motor_logic=sim["motor_logic"],
        contactor_rule=sim["contactor_rule"],
        motor_thermal=sim["motor_thermal"],
        machine_base_rule=sim["machine_base_rule"],
        machine_saturation=sim["machine_saturation"],
        static_p_current=float(load["p_current"]),
        static_p_power=float(load["p_power"]),
        static_q_current=float(load["q_current"]),
        static_q_power=float(load["q_power"]),
        impedance_below_pu=float(load["impedance_below_pu"]),
        fault_start_s=float(fault["start_s"]),
        fault_r_pu=float(fault["r_pu"]),
        fault_x_pu=float(fault["x_pu"]),
        network_tolerance_pu=float(net["tolerance_pu"]),
        network_max_iterations=int(net["max_iterations"]),
        sync_angle_spread_deg=float(sync["angle_spread_deg"]),
        stop_on_loss_of_sync=sync["stop"],
        swing_equation=sim["swing_equation"],
    )
    if settings.fault_r_pu == 0.0 and settings.fault_x_pu == 0.0:
        raise InputError("a fault needs r_pu or x_pu > 0 (use 1e-6 for a bolted fault)",
                         field="simulation.fault.x_pu", value=0.0)
    settings.steps(settings.horizon_s, "simulation.horizon_s")
    settings.steps(settings.fault_start_s, "simulation.fault.start_s")
    return settings
