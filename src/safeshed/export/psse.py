"""Export a case as PSS/E RAW (version 33) and DYR text, for PSS/E, GridPACK or ANDES.

RAW: the network with our solved power flow as the stored bus voltages, so a PSS/E user
starts from our solution. Every load record is a constant-power load (PL, QL), the
generators carry their solved PG/QG, the voltage setpoint and the source impedance
(ZSORCE, per unit on MBASE), lines are pi branches with total charging B, and transformers
are two-winding records with CW = CZ = CM = 1 (ratio per unit of the bus base voltage at
winding 1, R and X per unit on the system base, no magnetising branch), WINDV1 = our
off-nominal ratio and WINDV2 = 1.

DYR: one record per machine, exciter and governor model in PSS/E parameter order, and the
WECC A/C motor as a USRLOD 'ACMTBLU1' record on each motor load record, unless
``motors_as_static``. PSS/E's ACMTBLU1 takes its size from the load record it is attached
to, so the RAW is the same either way: with ``motors_as_static`` the motor record is just
a constant-power load of the power flow (and whatever static load model the reader
applies in dynamics).

Numbers are written with ``repr`` (shortest text that reads back to the same double), so a
round trip through either file is exact. Both writers produce their text record by record
inside :func:`safeshed.atomic.atomic_path`: a failure half-way leaves no file (and an
existing file untouched).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np

from safeshed.atomic import atomic_path
from safeshed.case.artifact import Case
from safeshed.case.dynamics import (
    EXCITER_PARAMS,
    GOVERNOR_PARAMS,
    MACHINE_PARAMS,
    MOTOR_PARAMS,
)
from safeshed.case.network import MOTOR, STATIC
from safeshed.errors import InputError

RAW_VERSION = 33

# PSS/E parameter order of each DYR model written here (after IBUS 'MODEL' ID).
DYR_PARAMS: dict[str, tuple[str, ...]] = {**MACHINE_PARAMS, **EXCITER_PARAMS, **GOVERNOR_PARAMS}
# ICONs (written as integers) of the models above.
_INTEGER_PARAMS = {"IEEEG1": ("jbus", "m"), "WSIEG1": ("jbus", "m", "iblock")}

# USRLOD 'ACMTBLU1' header after the model name: IC IT NI NC NS NV NREF. 35 CONs, no ICONs.
ACMTBLU1_HEADER = (12, 1, 0, 35, 9, 29, 16)
ACMTBLU1_PARAMS = MOTOR_PARAMS

# The sections of a v33 RAW file after the transformers, each closed by its '0 /' line.
# Each entry: (name in the terminator, next section's name or None for the last).
_TRAILING_SECTIONS = (
    ("AREA", "TWO-TERMINAL DC"),
    ("TWO-TERMINAL DC", "VSC DC LINE"),
    ("VSC DC LINE", "IMPEDANCE CORRECTION"),
    ("IMPEDANCE CORRECTION", "MULTI-TERMINAL DC"),
    ("MULTI-TERMINAL DC", "MULTI-SECTION LINE"),
    ("MULTI-SECTION LINE", "ZONE"),
    ("ZONE", "INTER-AREA TRANSFER"),
    ("INTER-AREA TRANSFER", "OWNER"),
    ("OWNER", "FACTS DEVICE"),
    ("FACTS DEVICE", "SWITCHED SHUNT"),
    ("SWITCHED SHUNT", "GNE"),
    ("GNE", "INDUCTION MACHINE"),
    ("INDUCTION MACHINE", None),
)

AREA = ZONE = OWNER = 1
# Wide reactive and active limits: the power flow written here has none.
Q_LIMIT_MVAR = 9999.0
P_LIMIT_MW = 9999.0

_DYR_VALUES_PER_LINE = 6


def write_raw(case: Case, path: str | Path, *, motors_as_static: bool) -> None:
    """Write ``case`` as a PSS/E version 33 RAW file at ``path`` (atomically)."""
    _write_lines(path, _raw_lines(case, motors_as_static=motors_as_static))


def write_dyr(case: Case, path: str | Path, *, motors_as_static: bool) -> None:
    """Write the dynamic data of ``case`` as a PSS/E DYR file at ``path`` (atomically).

    One record per machine (GENROU, GENCLS), exciter (IEEET1) and governor (TGOV1, IEEEG1,
    GAST, IEESGO), then, unless ``motors_as_static``, one USRLOD 'ACMTBLU1' record per
    motor load record.
    """
    _write_lines(path, _dyr_lines(case, motors_as_static=motors_as_static))


def raw_text(case: Case, *, motors_as_static: bool) -> str:
    """The RAW file's text (what :func:`write_raw` writes)."""
    return "".join(_raw_lines(case, motors_as_static=motors_as_static))


def dyr_text(case: Case, *, motors_as_static: bool) -> str:
    """The DYR file's text (what :func:`write_dyr` writes)."""
    return "".join(_dyr_lines(case, motors_as_static=motors_as_static))


# ---------------------------------------------------------------------------------------
# Writing


def _write_lines(path: str | Path, lines: Iterator[str]) -> None:
    with atomic_path(path) as tmp:
        with tmp.open("w", encoding="ascii", newline="\n") as handle:
            for line in lines:
                handle.write(line)


def _num(value: object, what: str) -> str:
    """A float as the shortest text that reads back to the same double."""
    x = float(value)  # type: ignore[arg-type]
    if not math.isfinite(x):
        raise InputError("cannot be written to a PSS/E file (not finite)", field=what,
                         value=x)
    if x == 0.0:
        return "0.0"  # no '-0.0'
    return repr(x)


def _quote(text: object, what: str) -> str:
    text = str(text)
    if "'" in text or not text.isascii():
        raise InputError("a PSS/E identifier must be ASCII without quotes", field=what,
                         value=text)
    return f"'{text}'"


def _bus_name(number: int) -> str:
    return f"BUS {number}"[:12]


# ---------------------------------------------------------------------------------------
# RAW


def _raw_lines(case: Case, *, motors_as_static: bool) -> Iterator[str]:
    net = case.network
    bus = net.bus
    n_bus = net.n_bus
    v0 = np.asarray(case.v0)
    if v0.shape != (n_bus,):
        raise InputError(f"case v0 has shape {v0.shape}, the network {n_bus} buses",
                         field="v0")
    motors = "motors static" if motors_as_static else "ACMTBLU1 in DYR"

    # Case identification: IC, SBASE, REV, XFRRAT, NXFRAT, BASFRQ, then two title lines.
    yield (f"0, {_num(net.base_mva, 'base_mva')}, {RAW_VERSION}, 0, 1, "
           f"{_num(net.frequency_hz, 'frequency_hz')}     / PSS(R)E-33 RAW created by "
           f"safeshed\n")
    yield f"{_ascii_title(net.name)}\n"
    yield f"safeshed solved power flow, constant PQ loads, {motors}"[:60] + "\n"

    # Buses: I, 'NAME', BASKV, IDE, AREA, ZONE, OWNER, VM, VA, NVHI, NVLO, EVHI, EVLO
    vm = np.abs(v0)
    va = np.degrees(np.angle(v0))
    for i in range(n_bus):
        number = int(bus[i])
        yield (f"{number}, {_quote(_bus_name(number), 'bus')}, "
               f"{_num(net.base_kv[i], f'base_kv of bus {number}')}, {int(net.bus_type[i])}, "
               f"{AREA}, {ZONE}, {OWNER}, {_num(vm[i], f'vm of bus {number}')}, "
               f"{_num(va[i], f'va of bus {number}')}, 1.1, 0.9, 1.1, 0.9\n")
    yield "0 / END OF BUS DATA, BEGIN LOAD DATA\n"

    # Loads: I, ID, STATUS, AREA, ZONE, PL, QL, IP, IQ, YP, YQ, OWNER, SCALE, INTRPT
    for k in range(len(net.load_bus)):
        number = int(bus[net.load_bus[k]])
        kind = str(net.load_kind[k])
        if kind not in (STATIC, MOTOR):
            raise InputError("unknown load record kind", field="load_kind", value=kind)
        what = f"load {number} '{net.load_id[k]}'"
        yield (f"{number}, {_quote(net.load_id[k], what)}, 1, {AREA}, {ZONE}, "
               f"{_num(net.load_p_mw[k], what)}, {_num(net.load_q_mvar[k], what)}, "
               f"0.0, 0.0, 0.0, 0.0, {OWNER}, 1, 0\n")
    yield "0 / END OF LOAD DATA, BEGIN FIXED SHUNT DATA\n"
    yield "0 / END OF FIXED SHUNT DATA, BEGIN GENERATOR DATA\n"

    # Generators: I, ID, PG, QG, QT, QB, VS, IREG, MBASE, ZR, ZX, RT, XT, GTAP, STAT,
    # RMPCT, PT, PB, O1, F1, ..., O4, F4, WMOD, WPF
    for k in range(len(net.gen_bus)):
        number = int(bus[net.gen_bus[k]])
        what = f"generator {number} '{net.gen_id[k]}'"
        yield (f"{number}, {_quote(net.gen_id[k], what)}, {_num(case.gen_p_mw[k], what)}, "
               f"{_num(case.gen_q_mvar[k], what)}, {_num(Q_LIMIT_MVAR, what)}, "
               f"{_num(-Q_LIMIT_MVAR, what)}, {_num(net.gen_v_set_pu[k], what)}, 0, "
               f"{_num(net.gen_mbase_mva[k], what)}, {_num(net.gen_r_source_pu[k], what)}, "
               f"{_num(net.gen_x_source_pu[k], what)}, 0.0, 0.0, 1.0, 1, 100.0, "
               f"{_num(P_LIMIT_MW, what)}, {_num(-P_LIMIT_MW, what)}, "
               f"{OWNER}, 1.0, 0, 1.0, 0, 1.0, 0, 1.0, 0, 1.0\n")
    yield "0 / END OF GENERATOR DATA, BEGIN BRANCH DATA\n"

    circuits = _circuit_ids(net.branch_from, net.branch_to)
    # Non-transformer branches: I, J, CKT, R, X, B, RATEA, RATEB, RATEC, GI, BI, GJ, BJ,
    # ST, MET, LEN, O1, F1, ..., O4, F4
    for k in np.flatnonzero(~net.branch_is_transformer):
        i, j = int(bus[net.branch_from[k]]), int(bus[net.branch_to[k]])
        what = f"branch {i}-{j}"
        if net.branch_ratio_pu[k] != 1.0:
            raise InputError("a non-transformer branch must have ratio 1", field=what,
                             value=float(net.branch_ratio_pu[k]))
        yield (f"{i}, {j}, {_quote(circuits[k], what)}, {_num(net.branch_r_pu[k], what)}, "
               f"{_num(net.branch_x_pu[k], what)}, {_num(net.branch_b_pu[k], what)}, "
               f"0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1, 1, 0.0, {OWNER}, 1.0\n")
    yield "0 / END OF BRANCH DATA, BEGIN TRANSFORMER DATA\n"

    # Two-winding transformers, four lines each:
    # I, J, K, CKT, CW, CZ, CM, MAG1, MAG2, NMETR, 'NAME', STAT, O1, F1, ..., O4, F4, VECGRP
    # R1-2, X1-2, SBASE1-2
    # WINDV1, NOMV1, ANG1, RATA1, RATB1, RATC1, COD1, CONT1, RMA1, RMI1, VMA1, VMI1, NTP1,
    #   TAB1, CR1, CX1, CNXA1
    # WINDV2, NOMV2
    for k in np.flatnonzero(net.branch_is_transformer):
        i, j = int(bus[net.branch_from[k]]), int(bus[net.branch_to[k]])
        what = f"transformer {i}-{j}"
        if net.branch_b_pu[k] != 0.0:
            raise InputError("a transformer has no charging B in this export", field=what,
                             value=float(net.branch_b_pu[k]))
        name = f"T{i}-{j}"[:12]
        yield (f"{i}, {j}, 0, {_quote(circuits[k], what)}, 1, 1, 1, 0.0, 0.0, 2, "
               f"{_quote(name, what)}, 1, {OWNER}, 1.0, 0, 1.0, 0, 1.0, 0, 1.0, "
               f"'            '\n")
        yield (f"{_num(net.branch_r_pu[k], what)}, {_num(net.branch_x_pu[k], what)}, "
               f"{_num(net.base_mva, 'base_mva')}\n")
        yield (f"{_num(net.branch_ratio_pu[k], what)}, 0.0, 0.0, 0.0, 0.0, 0.0, 0, 0, "
               f"1.1, 0.9, 1.1, 0.9, 33, 0, 0.0, 0.0, 0.0\n")
        yield "1.0, 0.0\n"
    yield "0 / END OF TRANSFORMER DATA, BEGIN AREA DATA\n"

    # One area (I, ISW, PDES, PTOL, 'ARNAME'), zone (I, 'ZONAME') and owner (I, 'OWNAME').
    swing = [int(b) for b, t in zip(bus, net.bus_type, strict=True) if int(t) == 3]
    for section, following in _TRAILING_SECTIONS:
        if section == "AREA":
            yield f"{AREA}, {swing[0] if swing else 0}, 0.0, 10.0, 'AREA 1'\n"
        elif section == "ZONE":
            yield f"{ZONE}, 'ZONE 1'\n"
        elif section == "OWNER":
            yield f"{OWNER}, 'OWNER 1'\n"
        end = f"0 / END OF {section} DATA"
        yield f"{end}, BEGIN {following} DATA\n" if following else f"{end}\n"
    yield "Q\n"


def _ascii_title(name: str) -> str:
    text = "".join(c if c.isascii() and c.isprintable() else "?" for c in str(name))
    return text[:60]


def _circuit_ids(branch_from: np.ndarray, branch_to: np.ndarray) -> list[str]:
    """'1', '2', ... for the parallel branches of each bus pair, in branch order."""
    count: dict[tuple[int, int], int] = {}
    ids = []
    for f, t in zip(branch_from, branch_to, strict=True):
        key = (min(int(f), int(t)), max(int(f), int(t)))
        count[key] = count.get(key, 0) + 1
        ids.append(str(count[key]))
    return ids


# ---------------------------------------------------------------------------------------
# DYR


def _dyr_lines(case: Case, *, motors_as_static: bool) -> Iterator[str]:
    dynamics = case.dynamics
    net = case.network
    for group in ("machines", "exciters", "governors"):
        for record in dynamics.get(group, ()):
            yield _dyr_record(record)
    if motors_as_static:
        return
    motor = dynamics.get("motor")
    kinds = [str(k) for k in net.load_kind]
    if MOTOR in kinds and not motor:
        raise InputError("the case has motor load records but no motor model",
                         field="dynamics.motor")
    for k, kind in enumerate(kinds):
        if kind != MOTOR:
            continue
        number = int(net.bus[net.load_bus[k]])
        yield _acmtblu1_record(number, str(net.load_id[k]), motor)


def _dyr_record(record: Mapping) -> str:
    model = str(record.get("model"))
    if model not in DYR_PARAMS:
        raise InputError("no PSS/E DYR writer for this model", field="model", value=model)
    where = f"{model} at {record.get('gen_bus')} '{record.get('gen_id')}'"
    values = _ordered_values(record.get("params"), DYR_PARAMS[model], where,
                             integers=_INTEGER_PARAMS.get(model, ()))
    head = (f"{int(record['gen_bus'])} {_quote(model, where)} "
            f"{_quote(record['gen_id'], where)}")
    return _wrap(head, values)


def _acmtblu1_record(bus_number: int, load_id: str, motor: Mapping) -> str:
    model = str(motor.get("model"))
    where = f"ACMTBLU1 at {bus_number} '{load_id}'"
    if model != "ACMTBLU1":
        raise InputError("the motor model must be ACMTBLU1", field="dynamics.motor.model",
                         value=model)
    values = _ordered_values(motor.get("params"), ACMTBLU1_PARAMS, where, integers=())
    head = (f"{bus_number} 'USRLOD' {_quote(load_id, where)} 'ACMTBLU1' "
            + " ".join(str(v) for v in ACMTBLU1_HEADER))
    return _wrap(head, values)


def _ordered_values(params: object, names: Sequence[str], where: str, *,
                    integers: Sequence[str]) -> list[str]:
    if not isinstance(params, Mapping):
        raise InputError("parameters must be a mapping", field=where)
    missing = [n for n in names if n not in params]
    unknown = sorted(set(params) - set(names))
    if missing or unknown:
        raise InputError(f"parameters do not match the PSS/E model (missing {missing}, "
                         f"unknown {unknown})", field=where)
    out = []
    for name in names:
        value = params[name]
        if name in integers:
            if float(value) != int(float(value)):
                raise InputError("must be an integer (ICON)", field=f"{where}: {name}",
                                 value=value)
            out.append(str(int(float(value))))
        else:
            out.append(_num(value, f"{where}: {name}"))
    return out


def _wrap(head: str, values: Sequence[str]) -> str:
    """A DYR record: the head, then the values a few to a line, closed by '/'."""
    lines = [head]
    for start in range(0, len(values), _DYR_VALUES_PER_LINE):
        lines.append("    " + "  ".join(values[start:start + _DYR_VALUES_PER_LINE]))
    lines[-1] += "  /"
    return "\n".join(lines) + "\n"
