"""The network of a case: buses, branches, generators and load records, as arrays.

Built from the case tables plus the FIDVR load-centre modification of the case spec. Every
reference between tables is checked here, so that later stages can index without checks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from safeshed.case.tables import (
    Column,
    Record,
    non_negative,
    one_of,
    positive,
    read_csv,
    reject_duplicates,
    require_number,
)
from safeshed.errors import InputError
from safeshed.settings.case import CaseSpec, check_bus, fault_buses
from safeshed.yamlfile import read_yaml

PQ, PV, SWING = 1, 2, 3

BUS_COLUMNS = (
    Column("bus", int, check=positive),
    Column("base_kv", check=positive),
    Column("type", int, check=one_of(PQ, PV, SWING)),
    Column("v_guess_pu", check=positive),
    Column("angle_guess_deg"),
)
LINE_COLUMNS = (
    Column("from_bus", int),
    Column("to_bus", int),
    Column("circuit", str),
    Column("r_pu", check=non_negative),
    Column("x_pu"),
    Column("b_pu"),
)
TRANSFORMER_COLUMNS = (
    Column("from_bus", int),
    Column("to_bus", int),
    Column("circuit", str),
    Column("r_pu", check=non_negative),
    Column("x_pu"),
    Column("ratio_pu", check=positive),
)
GENERATOR_COLUMNS = (
    Column("bus", int),
    Column("gen_id", str),
    Column("p_mw"),
    Column("v_set_pu", check=positive),
    Column("mbase_mva", check=positive),
    Column("r_source_pu", check=non_negative),
    Column("x_source_pu", check=positive),
)
LOAD_COLUMNS = (
    Column("bus", int),
    Column("load_id", str),
    Column("p_mw"),
    Column("q_mvar"),
)

STATIC, MOTOR = "static", "motor"
MOTOR_LOAD_ID = "2"
STATIC_LOAD_ID = "1"


@dataclass(frozen=True)
class Network:
    """Arrays of a case's network. Bus references are positions in ``bus``."""

    name: str
    base_mva: float
    frequency_hz: float
    bus: np.ndarray
    bus_type: np.ndarray
    base_kv: np.ndarray
    v_guess_pu: np.ndarray
    angle_guess_deg: np.ndarray
    branch_from: np.ndarray
    branch_to: np.ndarray
    branch_r_pu: np.ndarray
    branch_x_pu: np.ndarray
    branch_b_pu: np.ndarray
    branch_ratio_pu: np.ndarray
    branch_is_transformer: np.ndarray
    gen_bus: np.ndarray
    gen_id: np.ndarray
    gen_p_mw: np.ndarray
    gen_v_set_pu: np.ndarray
    gen_mbase_mva: np.ndarray
    gen_r_source_pu: np.ndarray
    gen_x_source_pu: np.ndarray
    load_bus: np.ndarray
    load_id: np.ndarray
    load_kind: np.ndarray
    load_p_mw: np.ndarray
    load_q_mvar: np.ndarray
    motor_buses: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    controlled_buses: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    observed_buses: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def n_bus(self) -> int:
        return len(self.bus)

    def index_of(self, bus_number: int) -> int:
        hits = np.flatnonzero(self.bus == bus_number)
        if len(hits) != 1:
            raise KeyError(bus_number)
        return int(hits[0])


def read_system(tables_dir: Path) -> tuple[str, float, float]:
    path = tables_dir / "system.yaml"
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise InputError("must be a mapping with name, base_mva and frequency_hz", file=path)
    base = require_number(data, "base_mva", file=path, context="system", check=positive)
    freq = require_number(data, "frequency_hz", file=path, context="system", check=positive)
    return str(data.get("name", tables_dir.name)), base, freq


def build_network(spec: CaseSpec, source: str = "config") -> Network:
    """Read the tables of ``spec.tables_dir``, apply the load-centre modification, check it all."""
    tables = spec.tables_dir
    name, base_mva, frequency_hz = read_system(tables)
    buses = read_csv(tables / "buses.csv", BUS_COLUMNS)
    lines = read_csv(tables / "lines.csv", LINE_COLUMNS)
    transformers = read_csv(tables / "transformers.csv", TRANSFORMER_COLUMNS)
    generators = read_csv(tables / "generators.csv", GENERATOR_COLUMNS)
    loads = read_csv(tables / "loads.csv", LOAD_COLUMNS)
    # the same ends (either way round) and circuit id: a second copy of one branch
    reject_duplicates([*lines, *transformers],
                      lambda r: (frozenset((r["from_bus"], r["to_bus"])), r["circuit"]),
                      "branch: the same ends and circuit", "circuit")

    bus_rows: dict[int, dict] = {}
    for record in buses:
        number = record["bus"]
        if number in bus_rows:
            raise record.error(
                f"duplicate bus (first at line {bus_rows[number]['line']})", "bus", number
            )
        bus_rows[number] = dict(record.values, line=record.line)

    def spec_error(key: str, message: str, value: object) -> InputError:
        return InputError(message, file=source, field=key, value=value)

    branch_rows = [dict(r.values, is_transformer=False, ratio_pu=1.0, _rec=r) for r in lines]
    branch_rows += [dict(r.values, is_transformer=True, b_pu=0.0, _rec=r) for r in transformers]
    load_rows = [dict(r.values, _rec=r) for r in loads]

    for i, centre in enumerate(spec.load_centre):
        key = f"case.load_centre.buses[{i}]"
        if centre.bus not in bus_rows:
            raise spec_error(f"{key}.bus", "is not a bus of the case tables", centre.bus)
        if centre.load_bus in bus_rows:
            raise spec_error(f"{key}.load_bus", "is already a bus of the case", centre.load_bus)
        parent = bus_rows[centre.bus]
        bus_rows[centre.load_bus] = dict(
            bus=centre.load_bus,
            base_kv=parent["base_kv"],
            type=PQ,
            v_guess_pu=parent["v_guess_pu"],
            angle_guess_deg=parent["angle_guess_deg"],
            line=None,
        )
        branch_rows.append(
            dict(
                from_bus=centre.bus,
                to_bus=centre.load_bus,
                circuit="1",
                r_pu=spec.transformer_r_pu,
                x_pu=spec.transformer_x_pu,
                b_pu=0.0,
                ratio_pu=spec.transformer_ratio_pu,
                is_transformer=True,
                _rec=None,
            )
        )
        if centre.move_load:
            for row in load_rows:
                if row["bus"] == centre.bus:
                    row["bus"] = centre.load_bus
        if centre.added_p_mw or centre.added_q_mvar:
            load_rows.append(
                dict(bus=centre.load_bus, load_id="added", p_mw=centre.added_p_mw,
                     q_mvar=centre.added_q_mvar, _rec=None)
            )

    numbers = np.array(sorted(bus_rows), dtype=np.int64)
    position = {int(n): i for i, n in enumerate(numbers)}

    def bus_index(row: dict, key: str) -> int:
        number = row[key]
        if number not in position:
            record: Record | None = row["_rec"]
            raise (record.error("refers to an unknown bus", key, number) if record
                   else InputError(f"refers to an unknown bus {number}", file=source))
        return position[number]

    for row in branch_rows:
        if row["from_bus"] == row["to_bus"]:
            raise row["_rec"].error("connects a bus to itself", "to_bus", row["to_bus"])
        if row["r_pu"] == 0.0 and row["x_pu"] == 0.0:
            raise (row["_rec"].error("branch has zero impedance (r_pu = x_pu = 0)", "x_pu", 0.0)
                   if row["_rec"] else spec_error("case.load_centre.transformer.x_pu",
                                                 "zero impedance", 0.0))
    branch_from = np.array([bus_index(r, "from_bus") for r in branch_rows], dtype=np.int64)
    branch_to = np.array([bus_index(r, "to_bus") for r in branch_rows], dtype=np.int64)

    seen_gen: dict[tuple[int, str], int] = {}
    gen_at_bus: dict[int, int] = {}
    for record in generators:
        key = (record["bus"], record["gen_id"])
        if key in seen_gen:
            raise record.error(f"duplicate generator (first at line {seen_gen[key]})", "gen_id",
                               record["gen_id"])
        seen_gen[key] = record.line
        index = bus_index(dict(record.values, _rec=record), "bus")
        if bus_rows[record["bus"]]["type"] == PQ:
            raise record.error("generator at a PQ bus (type 1)", "bus", record["bus"])
        if record["bus"] in gen_at_bus:
            raise record.error("a second generator at the same bus is not supported", "bus",
                               record["bus"])
        gen_at_bus[record["bus"]] = index
    for number, row in bus_rows.items():
        if row["type"] in (PV, SWING) and number not in gen_at_bus:
            raise InputError(
                f"bus of type {row['type']} has no generator in generators.csv",
                file=tables / "buses.csv", line=row["line"], field="type", value=row["type"],
            )
    swings = [n for n, row in bus_rows.items() if row["type"] == SWING]
    if len(swings) != 1:
        raise InputError(f"the case needs exactly one swing bus (type 3); found {swings}",
                         file=tables / "buses.csv", field="type")

    seen_load: dict[tuple[int, str], int] = {}
    for row in load_rows:
        bus_index(row, "bus")
        key = (row["bus"], row["load_id"])
        if key in seen_load and row["_rec"] is not None:
            raise row["_rec"].error(f"duplicate load record at bus {row['bus']}", "load_id",
                                    row["load_id"])
        seen_load[key] = 1

    def check_buses(buses: tuple[int, ...], key: str, *, needs_load: bool) -> np.ndarray:
        loaded = {row["bus"] for row in load_rows if row["p_mw"] != 0.0 or row["q_mvar"] != 0.0}
        for number in buses:
            if number not in position:
                raise spec_error(f"case.{key}", "is not a bus of the case", number)
            if needs_load and number not in loaded:
                raise spec_error(f"case.{key}", "has no load to act on", number)
        return np.array([position[n] for n in buses], dtype=np.int64)

    motor_idx = check_buses(spec.motor_buses, "motor_buses", needs_load=True)
    controlled_idx = check_buses(spec.controlled_buses, "controlled_buses", needs_load=True)
    observed_idx = check_buses(spec.observed_buses, "observed_buses", needs_load=False)

    load_records = _split_motor_loads(load_rows, set(spec.motor_buses), spec.motor_share)

    gen_order = sorted(generators, key=lambda r: position[r["bus"]])
    return Network(
        name=name,
        base_mva=base_mva,
        frequency_hz=frequency_hz,
        bus=numbers,
        bus_type=np.array([bus_rows[n]["type"] for n in numbers], dtype=np.int64),
        base_kv=np.array([bus_rows[n]["base_kv"] for n in numbers], dtype=float),
        v_guess_pu=np.array([bus_rows[n]["v_guess_pu"] for n in numbers], dtype=float),
        angle_guess_deg=np.array([bus_rows[n]["angle_guess_deg"] for n in numbers], dtype=float),
        branch_from=branch_from,
        branch_to=branch_to,
        branch_r_pu=np.array([r["r_pu"] for r in branch_rows], dtype=float),
        branch_x_pu=np.array([r["x_pu"] for r in branch_rows], dtype=float),
        branch_b_pu=np.array([r["b_pu"] for r in branch_rows], dtype=float),
        branch_ratio_pu=np.array([r["ratio_pu"] for r in branch_rows], dtype=float),
        branch_is_transformer=np.array([r["is_transformer"] for r in branch_rows], dtype=bool),
        gen_bus=np.array([position[r["bus"]] for r in gen_order], dtype=np.int64),
        gen_id=np.array([r["gen_id"] for r in gen_order], dtype=str),
        gen_p_mw=np.array([r["p_mw"] for r in gen_order], dtype=float),
        gen_v_set_pu=np.array([r["v_set_pu"] for r in gen_order], dtype=float),
        gen_mbase_mva=np.array([r["mbase_mva"] for r in gen_order], dtype=float),
        gen_r_source_pu=np.array([r["r_source_pu"] for r in gen_order], dtype=float),
        gen_x_source_pu=np.array([r["x_source_pu"] for r in gen_order], dtype=float),
        load_bus=np.array([position[r[0]] for r in load_records], dtype=np.int64),
        load_id=np.array([r[1] for r in load_records], dtype=str),
        load_kind=np.array([r[2] for r in load_records], dtype=str),
        load_p_mw=np.array([r[3] for r in load_records], dtype=float),
        load_q_mvar=np.array([r[4] for r in load_records], dtype=float),
        motor_buses=motor_idx,
        controlled_buses=controlled_idx,
        observed_buses=observed_idx,
    )


def _split_motor_loads(
    load_rows: list[dict], motor_buses: set[int], share: float
) -> list[tuple[int, str, str, float, float]]:
    """Load records as (bus, id, kind, P, Q), sorted by bus then id.

    At a motor bus the bus's whole load becomes a motor record (id '2') of ``share`` of its
    P and Q and a static record (id '1') of the rest, as in the source case's load-centre
    records. Elsewhere the records stay as they are (records of one bus with the same id,
    which only the load-centre merge can create, are summed).
    """
    totals: dict[tuple[int, str], list[float]] = {}
    for row in load_rows:
        bus = row["bus"]
        load_id = (STATIC_LOAD_ID if bus in motor_buses or row["load_id"] == "added"
                   else row["load_id"])
        total = totals.setdefault((bus, load_id), [0.0, 0.0])
        total[0] += row["p_mw"]
        total[1] += row["q_mvar"]
    records = []
    for (bus, load_id), (p_mw, q_mvar) in totals.items():
        if bus in motor_buses:
            if share > 0.0:
                records.append((bus, MOTOR_LOAD_ID, MOTOR, share * p_mw, share * q_mvar))
            if share < 1.0:
                records.append((bus, STATIC_LOAD_ID, STATIC, (1 - share) * p_mw,
                                (1 - share) * q_mvar))
        else:
            records.append((bus, load_id, STATIC, p_mw, q_mvar))
    return sorted(records, key=lambda r: (r[0], r[1]))


def check_fault_buses(config) -> None:
    """Every configured fault is at a bus of the case (its tables with the load centre), the
    error naming the file and key that set it: the workflow checks this with the
    configuration, before a rule builds the case."""
    with config.located():
        known = build_network(config.case).bus
        for key, bus in fault_buses(config.as_dict()):
            check_bus(known, bus, field=key)
