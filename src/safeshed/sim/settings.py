"""Simulation settings: the ``simulation`` section of the configuration, checked."""

from __future__ import annotations

import math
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
    static_p_current: float
    static_p_power: float
    static_q_current: float
    static_q_power: float
    power_to_impedance_below_pu: float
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


def _number(section: dict, key: str, path: str, source: str, *, low=-math.inf, high=math.inf,
            low_open=False) -> float:
    value = section[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError("must be a number", file=source, field=f"{path}.{key}", value=value)
    if value < low or value > high or (low_open and value == low):
        raise InputError(f"must lie in {'(' if low_open else '['}{low}, {high}]", file=source,
                         field=f"{path}.{key}", value=value)
    return float(value)


def parse_settings(config: dict, source: str = "config") -> SimulationSettings:
    """SimulationSettings from config['simulation'] (every key required, see config/README.md)."""
    try:
        sim = config["simulation"]
        load, fault = sim["static_load"], sim["fault"]
        net, sync = sim["network"], sim["loss_of_synchronism"]
        flags = {key: sim[key] for key in ("motors", "b_restall")}
        flags["stop"] = sync["stop"]
        q0_rule = sim["q0_rule"]
        motor_logic = sim["motor_logic"]
        swing = sim["swing_equation"]
        max_iter = net["max_iterations"]
    except (KeyError, TypeError) as exc:
        raise InputError(f"missing key {exc}", file=source, field="simulation") from None
    for key, value in flags.items():
        if not isinstance(value, bool):
            raise InputError("must be true or false", file=source, field=f"simulation.{key}",
                             value=value)
    if q0_rule not in ("a", "b"):
        raise InputError("must be 'a' (WECC) or 'b' (GridPACK)", file=source,
                         field="simulation.q0_rule", value=q0_rule)
    if motor_logic not in ("per_step", "convergent"):
        raise InputError("must be 'per_step' (PSS/E, GridPACK) or 'convergent'", file=source,
                         field="simulation.motor_logic", value=motor_logic)
    if swing not in ("power", "torque"):
        raise InputError("must be 'power' (PSS/E) or 'torque' (ANDES)", file=source,
                         field="simulation.swing_equation", value=swing)
    if isinstance(max_iter, bool) or not isinstance(max_iter, int) or max_iter < 1:
        raise InputError("must be an integer >= 1", file=source,
                         field="simulation.network.max_iterations", value=max_iter)
    shares = {key: _number(load, key, "simulation.static_load", source, low=0.0, high=1.0)
              for key in ("p_current", "p_power", "q_current", "q_power")}
    for part in ("p", "q"):
        if shares[f"{part}_current"] + shares[f"{part}_power"] > 1.0:
            raise InputError("constant-current and constant-power shares add up to more than 1",
                             file=source, field=f"simulation.static_load.{part}_power",
                             value=shares[f"{part}_power"])
    settings = SimulationSettings(
        step_s=_number(sim, "step_s", "simulation", source, low=0.0, low_open=True),
        horizon_s=_number(sim, "horizon_s", "simulation", source, low=0.0, low_open=True),
        motors=flags["motors"],
        q0_rule=q0_rule,
        b_restall=flags["b_restall"],
        motor_logic=motor_logic,
        static_p_current=shares["p_current"],
        static_p_power=shares["p_power"],
        static_q_current=shares["q_current"],
        static_q_power=shares["q_power"],
        power_to_impedance_below_pu=_number(load, "power_to_impedance_below_pu",
                                            "simulation.static_load", source, low=0.0,
                                            low_open=True),
        fault_start_s=_number(fault, "start_s", "simulation.fault", source, low=0.0),
        fault_r_pu=_number(fault, "r_pu", "simulation.fault", source, low=0.0),
        fault_x_pu=_number(fault, "x_pu", "simulation.fault", source, low=0.0),
        network_tolerance_pu=_number(net, "tolerance_pu", "simulation.network", source, low=0.0,
                                     low_open=True),
        network_max_iterations=max_iter,
        sync_angle_spread_deg=_number(sync, "angle_spread_deg", "simulation.loss_of_synchronism",
                                      source, low=0.0, low_open=True),
        stop_on_loss_of_sync=flags["stop"],
        swing_equation=swing,
    )
    if settings.fault_r_pu == 0.0 and settings.fault_x_pu == 0.0:
        raise InputError("a fault needs r_pu or x_pu > 0 (use 1e-6 for a bolted fault)",
                         file=source, field="simulation.fault.x_pu", value=0.0)
    settings.steps(settings.horizon_s, "simulation.horizon_s")
    settings.steps(settings.fault_start_s, "simulation.fault.start_s")
    return settings
