"""WSIEG1: the WECC's IEEEG1, with an intentional deadband and a gate-valve table
(docs/models.md section 5.2a).

PSS/E DYR record (2 ICONs, 33 CONs, 1 ICON; per unit on the machine's MBASE):

    IBUS 'WSIEG1' ID  JBUS M  K T1 T2 T3 UO UC PMAX PMIN T4 K1 K2 T5 K3 K4 T6 K5 K6 T7 K7 K8
                      DB1 ERR DB2 GV1 PGV1 GV2 PGV2 GV3 PGV3 GV4 PGV4 GV5 PGV5 IBLOCK /

| key | unit | meaning |
|---|---|---|
| jbus, m | - | ICONs as IEEEG1's: only JBUS = 0 (one machine) is accepted |
| k ... k8 | | IEEEG1's twenty parameters, same keys and meaning (safeshed.sim.governors) |
| db1 | pu | intentional deadband on the speed deviation, pu of nominal speed |
| err | pu | ERR, the deadband's hysteresis; only 0 is accepted |
| db2 | pu | unintentional deadband (backlash) on the valve position; only 0 is accepted |
| gv1_pu ... gv5_pu | pu | gate-valve table: valve positions, increasing (see below) |
| pgv1_pu ... pgv5_pu | pu | gate-valve table: flow at each position, increasing |
| iblock | - | IBLOCK, blocking of the valve limits at the initial point; only 0 is accepted |

Equations (IEEEG1's, docs/models.md 5.2, with the two additions):

    u = DB(dw; DB1)                 0 for |dw| <= DB1, else dw -+ DB1
    y = K (1 + sT2)/(1 + sT1) u
    dGV/dt = clip((Pref - y - GV)/T3, UC, UO),  PMIN <= GV <= PMAX (non-windup)
    F = PGV(GV)                     the table, linear between its points and beyond its ends
    x4 = F/(1 + sT4), x5 = x4/(1 + sT5), x6 = x5/(1 + sT6), x7 = x6/(1 + sT7)
    Pm = (K1 + K2) x4 + (K3 + K4) x5 + (K5 + K6) x6 + (K7 + K8) x7

A table of ten zeros is no table (F = GV), as in PSS/E. PSS/E and GridPACK data often fill
only the first points and leave the rest zero (GV4 = PGV4 = GV5 = PGV5 = 0): trailing pairs of
zeros after at least two points are unused, and the table is its used points; a pair of zeros
between used points is refused. The initial valve position is the
table's inverse at Pm0/(K1 + ... + K8). With DB1 = 0 and no table (or a table that is the
identity), WSIEG1 is IEEEG1 (a test holds them equal bit for bit), and a WSIEG1 is packed
into a row of the IEEEG1 table and runs in its kernels.

Sources: the WECC's WSIEG1 (PSS/E model library), OpenIPSL ``Electrical/Controls/PSSE/TG/
WSIEG1.mo`` (the placement of the blocks: deadband on the speed before the lead-lag, backlash
and table after the valve integrator, the valve position fed back; the table extrapolated
from its end segments), GridPACK ``wsieg1.cpp``. Not modelled, and refused where they would
matter: ERR (OpenIPSL and the PSS/E description differ on it), DB2 (a backlash needs a
discrete memory state), IBLOCK other than 0. GridPACK's table reader fills only its first
point (``yin[0]`` five times); its 39-bus case has no table, DB1 = DB2 = 0 and IBLOCK = 0.
GridPACK also widens a valve limit the initial point violates to GV0 + 0.1 (PMAX, PMIN; and
compares GV0 with the rate limits UO, UC alike), where the simulator widens it to GV0 with a
warning (docs/models.md section 5, PowerWorld's rule). In GridPACK's 39-bus case neither acts
once GridPACK's machine-base rule has rebased unit 31, the swing (it starts above PMAX = 1.01
only on the RAW file's MBASE; config/case/gridpack39/README.md), so the simulator offers no
GV0 + 0.1 choice. GridPACK's DYR parser stores a WSIEG1's T2 as its T3
(``parser/parser_classes/wsieg1.hpp`` at bea5ce1a), so its 39-bus case runs with T3 = 0; the
simulator follows the record (docs/simulator.md, GridPACK finding 6).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from safeshed.sim import governors as gv
from safeshed.sim.blocks import RULE_FINITE, RULE_NON_NEGATIVE, bad_value, read_records

_TABLE_KEYS = tuple(key for k in range(1, gv.IEEEG1_GV_POINTS + 1)
                    for key in (f"gv{k}_pu", f"pgv{k}_pu"))
WSIEG1_PARAMS = (tuple(key for key, _, _ in gv.IEEEG1_SPEC)
                 + ("db1", "err", "db2") + _TABLE_KEYS + ("iblock",))

_ERR = gv.IEEEG1_READ_END
_DB2 = gv.IEEEG1_READ_END + 1
_IBLOCK = gv.IEEEG1_READ_END + 2
_SPEC = (gv.IEEEG1_SPEC
         + (("db1", gv.IEEEG1_DB1_PU, RULE_NON_NEGATIVE), ("err", _ERR, RULE_FINITE),
            ("db2", _DB2, RULE_FINITE))
         + tuple(entry for k in range(gv.IEEEG1_GV_POINTS)
                 for entry in ((f"gv{k + 1}_pu", gv.IEEEG1_GV1_PU + k, RULE_FINITE),
                               (f"pgv{k + 1}_pu", gv.IEEEG1_PGV1_PU + k, RULE_FINITE)))
         + (("iblock", _IBLOCK, RULE_FINITE),))


def table_problem(xs: Sequence[float], ys: Sequence[float]
                  ) -> tuple[int, tuple[str, float, str] | None]:
    """(the used points, None) of a gate-valve table (positions ``xs``, flows ``ys``; 0 used
    points: no table), else (0, (key, value, what it must be)). The used points are those
    before the trailing pairs of zeros (PSS/E and GridPACK data often fill only the first
    points): at least two, with no pair of zeros among them, positions and flows increasing.
    Pure Python: safeshed.case.dynamics checks the case's tables with it too."""
    used = len(xs)
    while used > 0 and xs[used - 1] == 0.0 and ys[used - 1] == 0.0:
        used -= 1
    if used == 0:
        return 0, None
    if used < 2:
        return 0, ("gv2_pu", float(xs[1]), "set with pgv2_pu: a table needs two points (the "
                   "trailing pairs of zeros are unused points)")
    for k in range(1, used):
        if xs[k] == ys[k] == 0.0:
            return 0, (f"gv{k + 1}_pu", 0.0, f"set with pgv{k + 1}_pu: a pair of zeros within "
                       f"the table (only the trailing pairs of zeros are unused points)")
    for name, values in (("gv", xs), ("pgv", ys)):
        for k in range(1, used):
            if not values[k] > values[k - 1]:
                return 0, (f"{name}{k + 1}_pu", float(values[k]),
                           f"> {name}{k}_pu = {values[k - 1]} (the table must increase)")
    return used, None


def pack_wsieg1(records: Sequence[Mapping[str, object]], min_lag_s: float = 0.0) -> np.ndarray:
    """WSIEG1 units as rows of the IEEEG1 table [n, IEEEG1_N_PARAMS]: IEEEG1's checks, and
    ERR = DB2 = IBLOCK = 0, a table of zeros or of increasing positions and flows: at least two
    points, then any number of trailing pairs of zeros (unused points). IEEEG1_GV_TABLE holds
    the number of used points (0: no table)."""
    model = "WSIEG1"
    table = read_records(model, records, _SPEC, _IBLOCK + 1)
    n_points = gv.IEEEG1_GV_POINTS
    for unit, row in enumerate(table):
        for column, key in ((_ERR, "err"), (_DB2, "db2"), (_IBLOCK, "iblock")):
            if row[column] != 0.0:
                raise bad_value(model, unit, key, row[column], "0 (the only value modelled)")
        xs = row[gv.IEEEG1_GV1_PU:gv.IEEEG1_GV1_PU + n_points]
        ys = row[gv.IEEEG1_PGV1_PU:gv.IEEEG1_PGV1_PU + n_points]
        used, problem = table_problem(xs.tolist(), ys.tolist())
        if problem is not None:
            raise bad_value(model, unit, *problem)
        row[gv.IEEEG1_GV_TABLE] = float(used)  # 0: no table
    return gv.finish_ieeeg1_rows(model, table, min_lag_s)
