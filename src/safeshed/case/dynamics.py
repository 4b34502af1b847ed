"""Dynamic data of a case: machine, exciter, governor and A/C motor records, checked.

The records stay plain mappings of named parameters (PSS/E DYR order and meaning, per unit
on each machine's MBASE); the simulator packs them into arrays. What is checked here is what
makes a record unusable whatever the integration: missing or unknown parameters, values
out of their physical range, references to machines that do not exist.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from safeshed.case.network import Network
from safeshed.case.tables import (
    Column,
    non_negative,
    one_of,
    positive,
    read_csv,
    require_number,
)
from safeshed.errors import InputError
from safeshed.yamlfile import read_yaml

GENROU_PARAMS = ("td0p_s", "td0pp_s", "tq0p_s", "tq0pp_s", "h_s", "d_pu", "xd_pu", "xq_pu",
                 "xdp_pu", "xqp_pu", "xdpp_pu", "xl_pu", "s10", "s12")
GENCLS_PARAMS = ("h_s", "d_pu")
# GENSAL: GENROU's columns without the q-axis transient circuit (safeshed.sim.gensal)
GENSAL_PARAMS = tuple(name for name in GENROU_PARAMS if name not in ("tq0p_s", "xqp_pu"))
MACHINE_PARAMS = {"GENROU": GENROU_PARAMS, "GENSAL": GENSAL_PARAMS, "GENCLS": GENCLS_PARAMS}
# The machine models with a field winding and a shaft that exciters and governors act on.
CONTROLLED_MACHINES = ("GENROU", "GENSAL")
MACHINE_COLUMNS = (
    Column("gen_bus", int),
    Column("gen_id", str),
    Column("model", str, check=one_of(*MACHINE_PARAMS)),
    *(Column(name, float, required=False,
             check=non_negative if name in ("d_pu", "s10", "s12", "h_s") else positive)
      for name in GENROU_PARAMS),
)
IEEET1_PARAMS = ("tr_s", "ka", "ta_s", "vrmax_pu", "vrmin_pu", "ke", "te_s", "kf", "tf_s",
                 "switch", "e1_pu", "se1", "e2_pu", "se2")
# EXDC1: IEEET1's parameters and the lead-lag TB, TC after TA, in PSS/E order
# (safeshed.sim.exdc1); a table of IEEET1 rows only may leave these two columns out.
EXDC1_PARAMS = IEEET1_PARAMS[:3] + ("tb_s", "tc_s") + IEEET1_PARAMS[3:]
EXCITER_PARAMS = {"IEEET1": IEEET1_PARAMS, "EXDC1": EXDC1_PARAMS}
EXCITER_COLUMNS = (
    Column("gen_bus", int),
    Column("gen_id", str),
    Column("model", str, check=one_of(*EXCITER_PARAMS)),
    Column("tr_s", check=non_negative),
    Column("ka", check=positive),
    Column("ta_s", check=non_negative),
    Column("tb_s", required=False, check=non_negative, may_be_absent=True),
    Column("tc_s", required=False, check=non_negative, may_be_absent=True),
    Column("vrmax_pu"),
    Column("vrmin_pu"),
    Column("ke"),
    Column("te_s", check=positive),
    Column("kf", check=non_negative),
    Column("tf_s", check=positive),
    Column("switch"),
    Column("e1_pu", check=non_negative),
    Column("se1", check=non_negative),
    Column("e2_pu", check=non_negative),
    Column("se2", check=non_negative),
)
_IEEEG1_PARAMS = ("jbus", "m", "k", "t1_s", "t2_s", "t3_s", "uo", "uc", "pmax_pu", "pmin_pu",
                  "t4_s", "k1", "k2", "t5_s", "k3", "k4", "t6_s", "k5", "k6", "t7_s", "k7", "k8")
# WSIEG1's gate-valve table, PSS/E order GV1 PGV1 ... GV5 PGV5 (safeshed.sim.wsieg1)
WSIEG1_TABLE = tuple(f"{name}{k}_pu" for k in range(1, 6) for name in ("gv", "pgv"))
GOVERNOR_PARAMS = {
    "TGOV1": ("r", "t1_s", "vmax_pu", "vmin_pu", "t2_s", "t3_s", "dt"),
    "IEEEG1": _IEEEG1_PARAMS,
    "WSIEG1": _IEEEG1_PARAMS + ("db1", "err", "db2") + WSIEG1_TABLE + ("iblock",),
    "GAST": ("r", "t1_s", "t2_s", "t3_s", "at", "kt", "vmax_pu", "vmin_pu", "dturb"),
    "IEESGO": ("t1_s", "t2_s", "t3_s", "t4_s", "t5_s", "t6_s", "k1", "k2", "k3", "pmax_pu",
               "pmin_pu"),
}
MOTOR_PARAMS = ("tstall_s", "trestart_s", "tv_s", "tf_s", "comp_lf", "comp_pf", "vstall_pu",
                "rstall_pu", "xstall_pu", "lfadj", "kp1", "np1", "kq1", "nq1", "kp2", "np2",
                "kq2", "nq2", "vbrk_pu", "frst", "vrst_pu", "cmpkpf", "cmpkqf", "vc1off_pu",
                "vc2off_pu", "vc1on_pu", "vc2on_pu", "tth_s", "th1t", "th2t", "fuvr",
                "uvtr1_pu", "ttr1_s", "uvtr2_pu", "ttr2_s")


def _time_constant(name: str) -> bool:
    return name.endswith("_s")


# The records the authors' case file comments out, in the formats of exciters.csv and
# governors.yaml: added with case.restore_commented_out (README.md of the tables).
COMMENTED_OUT_FILES = {"exciters": "exciters_commented_out.csv",
                       "governors": "governors_commented_out.yaml"}


def read_dynamics(tables_dir: Path, net: Network, restore_commented_out: bool = False
                  ) -> dict[str, Any]:
    """Read and check machines.csv, exciters.csv, governors.yaml and motor.yaml; with
    ``restore_commented_out``, add the records of COMMENTED_OUT_FILES."""
    generators = {(int(net.bus[b]), str(g)): (b, x_src)
                  for b, g, x_src in zip(net.gen_bus, net.gen_id, net.gen_x_source_pu, strict=True)}
    machines = _read_machines(tables_dir / "machines.csv", generators)
    genrou = {(m["gen_bus"], m["gen_id"]) for m in machines
              if m["model"] in CONTROLLED_MACHINES}
    exciters = _read_exciters(tables_dir / "exciters.csv", genrou)
    governors = _read_governors(tables_dir / "governors.yaml", genrou)
    if restore_commented_out:
        for group, read, records in (("exciters", _read_exciters, exciters),
                                     ("governors", _read_governors, governors)):
            path = tables_dir / COMMENTED_OUT_FILES[group]
            have = {(r["gen_bus"], r["gen_id"]) for r in records}
            for record in read(path, genrou):
                key = (record["gen_bus"], record["gen_id"])
                if key in have:
                    raise InputError(f"generator {key} already has a record in the case's "
                                     f"{group}; a commented-out record adds one, it does not "
                                     f"replace one", file=path, field="gen_bus", value=key[0])
                records.append(record)
    motor = _read_motor(tables_dir / "motor.yaml")
    return {"machines": machines, "exciters": exciters, "governors": governors, "motor": motor}


def _read_machines(path: Path, generators: dict) -> list[dict]:
    machines, seen = [], {}
    for record in read_csv(path, MACHINE_COLUMNS):
        key = (record["gen_bus"], record["gen_id"])
        if key not in generators:
            raise record.error("no such generator in generators.csv", "gen_bus", key[0])
        if key in seen:
            raise record.error(f"second machine model for generator {key} (first at line "
                               f"{seen[key]})", "gen_id", key[1])
        seen[key] = record.line
        model = record["model"]
        names = MACHINE_PARAMS[model]
        for name in names:
            if record[name] is None:
                raise record.error(f"is required by {model}", name)
        for name in GENROU_PARAMS:
            if name not in names and record[name] is not None:
                raise record.error(f"is not a {model} parameter: leave it empty", name,
                                   record[name])
        params = {name: record[name] for name in names}
        if model in CONTROLLED_MACHINES:
            _check_genrou(record, params, generators[key][1])
        machines.append({"gen_bus": key[0], "gen_id": key[1], "model": record["model"],
                         "params": params})
    missing = sorted(set(generators) - set(seen))
    if missing:
        raise InputError(f"generators {missing} have no machine model", file=path)
    return machines


def _check_genrou(record, p: dict, x_source_pu: float) -> None:
    """The reactance ordering the GENROU and GENSAL equations assume (PSS/E's own data
    checks); GENSAL has no X'q: its X''q = X''d must not exceed Xq."""
    model = record["model"]
    xqp = p.get("xqp_pu", p["xdpp_pu"])
    if not p["xl_pu"] < p["xdpp_pu"] <= min(p["xdp_pu"], xqp):
        raise record.error(f"{model} needs xl_pu < xdpp_pu <= "
                           f"{'min(xdp_pu, xqp_pu)' if 'xqp_pu' in p else 'xdp_pu'}",
                           "xdpp_pu", p["xdpp_pu"])
    if p["xdp_pu"] > p["xd_pu"]:
        raise record.error(f"{model} needs xdp_pu <= xd_pu", "xdp_pu", p["xdp_pu"])
    if xqp > p["xq_pu"]:
        name = "xqp_pu" if "xqp_pu" in p else "xdpp_pu"
        raise record.error(f"{model} needs {name} <= xq_pu", name, p[name])
    if abs(p["xdpp_pu"] - x_source_pu) > 1e-9:
        raise record.error(f"{model} xdpp_pu must equal the generator's x_source_pu "
                           f"({x_source_pu}) as PSS/E requires", "xdpp_pu", p["xdpp_pu"])
    if (p["s10"] == 0.0) != (p["s12"] == 0.0) or (p["s10"] > 0 and p["s10"] == 1.2 * p["s12"]):
        raise record.error("saturation needs both s10 and s12 (or neither) and "
                           "s10 != 1.2 * s12", "s12", p["s12"])


def _read_exciters(path: Path, genrou: set) -> list[dict]:
    exciters, seen = [], {}
    for record in read_csv(path, EXCITER_COLUMNS):
        key = (record["gen_bus"], record["gen_id"])
        if key not in genrou:
            raise record.error("no GENROU or GENSAL machine for this exciter", "gen_bus",
                               key[0])
        if key in seen:
            raise record.error(f"second exciter for generator {key}", "gen_id", key[1])
        seen[key] = record.line
        if record["vrmax_pu"] != 0.0 and record["vrmin_pu"] >= record["vrmax_pu"]:
            raise record.error("must be below vrmax_pu", "vrmin_pu", record["vrmin_pu"])
        model = record["model"]
        for name in ("tb_s", "tc_s"):
            if (record[name] is None) == (name in EXCITER_PARAMS[model]):
                raise record.error(f"is required by {model}" if record[name] is None else
                                   f"is not an {model} parameter: leave it empty", name,
                                   record[name])
        if model == "EXDC1" and record["switch"] != 0.0:
            raise record.error("EXDC1: only SWITCH = 0 is modelled", "switch", record["switch"])
        exciters.append({"gen_bus": key[0], "gen_id": key[1], "model": model,
                         "params": {name: record[name] for name in EXCITER_PARAMS[model]}})
    return exciters


def _read_governors(path: Path, genrou: set) -> list[dict]:
    data = read_yaml(path)
    if not isinstance(data, list):
        raise InputError("must be a list of governor records", file=path)
    governors, seen = [], set()
    for i, entry in enumerate(data):
        context = f"governor record {i + 1}"
        if not isinstance(entry, dict):
            raise InputError(f"{context}: must be a mapping", file=path)
        for key in ("gen_bus", "gen_id", "model", "params"):
            if key not in entry:
                raise InputError(f"{context}: missing", file=path, field=key)
        key = (entry["gen_bus"], str(entry["gen_id"]))
        if key not in genrou:
            raise InputError(f"{context}: no GENROU or GENSAL machine for this governor", file=path,
                             field="gen_bus", value=entry["gen_bus"])
        if key in seen:
            raise InputError(f"{context}: second governor for generator {key}", file=path,
                             field="gen_bus", value=entry["gen_bus"])
        seen.add(key)
        model = entry["model"]
        if model not in GOVERNOR_PARAMS:
            raise InputError(f"{context}: unknown governor model", file=path, field="model",
                             value=model)
        params = entry["params"]
        if not isinstance(params, dict):
            raise InputError(f"{context}: must be a mapping", file=path, field="params")
        unknown = sorted(set(params) - set(GOVERNOR_PARAMS[model]))
        if unknown:
            raise InputError(f"{context}: unknown {model} parameters {unknown}", file=path,
                             field="params")
        values = {name: require_number(params, name, file=path, context=f"{context} ({model})",
                                       check=non_negative if _time_constant(name) else None)
                  for name in GOVERNOR_PARAMS[model]}
        if model == "WSIEG1":
            _check_wsieg1(values, path, context)
        governors.append({"gen_bus": key[0], "gen_id": key[1], "model": model, "params": values})
    return governors


def _check_wsieg1(values: dict, path: Path, context: str) -> None:
    """What safeshed.sim.wsieg1 models: DB1 >= 0; ERR, DB2 and IBLOCK 0; no table (ten zeros)
    or one whose used points (before any trailing pairs of zeros) increase
    (safeshed.sim.wsieg1.table_problem)."""
    if values["db1"] < 0.0:
        raise InputError(f"{context} (WSIEG1): must be >= 0", file=path, field="db1",
                         value=values["db1"])
    for name in ("err", "db2", "iblock"):
        if values[name] != 0.0:
            raise InputError(f"{context} (WSIEG1): only 0 is modelled", file=path, field=name,
                             value=values[name])
    if not any(values[name] for name in WSIEG1_TABLE):
        return
    from safeshed.sim.wsieg1 import table_problem  # the simulator's rule (numba: only here)

    _, problem = table_problem([values[f"gv{k}_pu"] for k in range(1, 6)],
                               [values[f"pgv{k}_pu"] for k in range(1, 6)])
    if problem is not None:
        key, value, requirement = problem
        raise InputError(f"{context} (WSIEG1): the gate-valve table: must be {requirement}",
                         file=path, field=key, value=value)


def _read_motor(path: Path) -> dict:
    data = read_yaml(path)
    if not isinstance(data, dict) or data.get("model") != "ACMTBLU1":
        raise InputError("must be a mapping with model: ACMTBLU1 and params", file=path,
                         field="model")
    params = data.get("params")
    if not isinstance(params, dict):
        raise InputError("must be a mapping of the ACMTBLU1 parameters", file=path,
                         field="params")
    unknown = sorted(set(params) - set(MOTOR_PARAMS))
    if unknown:
        raise InputError(f"unknown ACMTBLU1 parameters {unknown}", file=path, field="params")
    values = {name: require_number(params, name, file=path, context="ACMTBLU1",
                                   check=non_negative if _time_constant(name) else None)
              for name in MOTOR_PARAMS}
    for name in ("frst", "fuvr"):
        if not 0.0 <= values[name] <= 1.0:
            raise InputError("ACMTBLU1: a fraction must lie in [0, 1]", file=path, field=name,
                             value=values[name])
    if not 0.0 < values["comp_pf"] <= 1.0:
        raise InputError("ACMTBLU1: a power factor must lie in (0, 1]", file=path,
                         field="comp_pf", value=values["comp_pf"])
    return {"model": "ACMTBLU1", "params": values}
