"""The case section of the configuration: where the tables are and how the FIDVR load
centre is made."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from safeshed.errors import InputError


@dataclass(frozen=True)
class LoadCentreBus:
    """A new load bus fed from ``bus`` through the load-centre transformer."""

    bus: int
    load_bus: int
    move_load: bool
    added_p_mw: float
    added_q_mvar: float


@dataclass(frozen=True)
class CaseSpec:
    name: str
    tables_dir: Path
    transformer_r_pu: float
    transformer_x_pu: float
    transformer_ratio_pu: float
    load_centre: tuple[LoadCentreBus, ...]
    motor_share: float
    motor_buses: tuple[int, ...]
    controlled_buses: tuple[int, ...]
    observed_buses: tuple[int, ...]
    pf_tolerance_pu: float
    pf_max_iterations: int
    restore_commented_out: bool


def parse_case_spec(case: dict, project: Path | None = None) -> CaseSpec:
    """CaseSpec of the ``case`` section, which the schema checked (safeshed.config, the one
    caller). A relative ``tables_dir`` is taken from ``project`` (the project folder), else
    from the working directory; it must be a folder. The configuration's mapping keeps the
    path as configured (the training key and the case artifact hold it, the same from any
    working directory); the settings hold where it is."""
    tables_dir = Path(case["tables_dir"])
    if not tables_dir.is_absolute() and project is not None:
        tables_dir = project / tables_dir
    if not tables_dir.is_dir():
        raise InputError(f"is not a folder (a relative path is taken from the project "
                         f"folder, else from the working directory {Path.cwd()})",
                         field="case.tables_dir", value=str(tables_dir))
    centre, pf = case["load_centre"], case["power_flow"]
    transformer = centre["transformer"]
    return CaseSpec(
        name=case["name"],
        tables_dir=tables_dir,
        transformer_r_pu=float(transformer["r_pu"]),
        transformer_x_pu=float(transformer["x_pu"]),
        transformer_ratio_pu=float(transformer["ratio_pu"]),
        load_centre=tuple(
            LoadCentreBus(bus=int(entry["bus"]), load_bus=int(entry["load_bus"]),
                          move_load=entry["move_load"],
                          added_p_mw=float(entry.get("added_p_mw", 0.0)),
                          added_q_mvar=float(entry.get("added_q_mvar", 0.0)))
            for entry in centre["buses"]),
        motor_share=float(case["motor_share"]),
        motor_buses=tuple(map(int, case["motor_buses"])),
        controlled_buses=tuple(map(int, case["controlled_buses"])),
        observed_buses=tuple(map(int, case["observed_buses"])),
        pf_tolerance_pu=float(pf["tolerance_pu"]),
        pf_max_iterations=int(pf["max_iterations"]),
        restore_commented_out=bool(case["restore_commented_out"]),
    )


def check_bus(case_buses, bus: int, *, field: str, file: str | None = None) -> None:
    """An InputError naming ``bus`` and the buses of the case, unless ``bus`` is one of them."""
    known = sorted(int(b) for b in case_buses)
    if isinstance(bus, bool) or not isinstance(bus, int) or bus not in known:
        raise InputError(f"is not a bus of the case; its buses are {known}", file=file,
                         field=field, value=bus)


def fault_buses(data: dict) -> list[tuple[str, object]]:
    """(key, bus) of every fault of a configuration mapping: training, evaluation and the
    uncontrolled runs."""
    faults = data.get("faults") or {}
    keys = [(f"faults.training.buses[{k}]", bus)
            for k, bus in enumerate((faults.get("training") or {}).get("buses", ()))]
    keys += [(f"faults.evaluation[{k}].bus", entry["bus"])
             for k, entry in enumerate(faults.get("evaluation") or ())]
    keys += [(f"no_control_faults[{k}].bus", entry["bus"])
             for k, entry in enumerate(data.get("no_control_faults") or ())]
    return keys
