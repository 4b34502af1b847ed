"""Sensitivity of the evaluation faults' results to the modelling choices (issue 17, part 4).

Each variant of VARIANTS changes one documented modelling choice of the configuration (its
``override``, merged over the run's configuration key by key) and is checked by the project's
one configuration path (safeshed.config.check), so a variant is validated exactly as a user's
configuration file is. For each variant and each fault of ``faults.evaluation``, the row gives

- no control: status, whether it meets the envelope, its worst margin to the envelope and the
  lowest |V| of each observed bus from each window's start on (safeshed.eval.metrics, the
  evaluation's metrics of the ``no_control`` baseline);
- the critical clearing time of a fault at the fault's bus, its impedance the variant's
  (safeshed.studies.stability.critical_clearing_time, as ``safeshed cct`` runs it: the
  variant's case and simulation settings, motors as configured, durations up to
  ``sensitivity.cct_max_s``; ``cct_at_least`` says when even that keeps synchronism, NaN
  when a one-step fault does not (a failed simulation does not count as keeping
  synchronism); ``cct_status`` is how the run at the CCT ended);
- the ``max_shed`` baseline (safeshed.eval.episodes.max_shed_controller, run by
  safeshed.eval.evaluate.run_controller): whether it meets the envelope and its worst margin
  (pu; >= 0: met);
- the search of the action space (issue 17, part 3), when ``sensitivity.feasibility`` is on:
  see ``feasibility_columns``.

The margin is safeshed.eval.metrics.envelope_margin_pu: the least, over observed buses and
windows, of the lowest |V| from the window's start on less the window's level.

The variants, one choice at a time against the configuration they are merged over:

- ``swing_torque``: the machines' swing equation in ANDES's torque form instead of the power
  form of PSS/E and GridPACK.
- ``motor_share_0.43``: GridPACK's default A/C motor share instead of the authors' 0.40.
- ``motor_share_0.172``: GridPACK's motor sizing on this case's records: GridPACK's ACMTBLU1
  takes ``acload_perc`` = 0.43 of the record it sits on (acmotor.cpp), here record '2', 40 %
  of the bus, so a motor of 0.43 x 0.40 = 17.2 % of the bus's P; the rest of the bus is
  constant impedance, as GridPACK's static remainder (config/case/gridpack39/README.md).
- ``motor_logic_per_step``: the A/C motors' discrete logic once per step, after it (PSS/E,
  GridPACK), instead of within the step.
- ``q0_rule_b``: the motors' reactive base at the power-flow voltage (GridPACK) instead of
  CompPF held at 1 pu.
- ``contactor_gridpack``: GridPACK's contactor rule on recovery (its dropout ramp applies
  while the voltage rises too, reconnecting motors before the reclose ramp) instead of the
  WECC description's (``simulation.contactor_rule``, docs/models.md 6.7).
- ``fault_x_*``: the fault's reactance. The default 1e-6 pu is bolted. GridPACK's full-Y
  dynamic simulation (dsf_components.cpp, mode ``onFY``) adds -j1e5 pu to the faulted bus's
  diagonal, a fault reactance of 1e-5 pu, up to commit 83617924 (2023-03-08), and -j1e9 pu
  (1e-9 pu) since: both are bolted faults too, so 1e-9 and 1e-5 pu bracket the anchor. Above
  it the sweep goes by decades and then in steps to 0.1 pu (1e-3, 1e-2, 0.02, 0.05, 0.1), on
  the system base of 100 MVA: at 0.1 pu a 345-kV bus keeps a sizeable part of its voltage
  during the fault, so the sweep reaches a fault mild enough that the results change (no
  control meeting the envelope, the critical clearing time growing); the table shows where.
- ``static_zp``, ``static_zip``: the static loads as a mix (ours; the default is all
  constant impedance) for both P and Q: ``static_zp`` 30 % constant power and 70 % constant
  impedance; ``static_zip`` 30 % constant current, 30 % constant power and 40 % constant
  impedance, an even split. The constant-power and constant-current parts turn into impedance below
  ``simulation.static_load.impedance_below_pu`` as in PSS/E.
- ``gen31_restored``: generator 31 with the IEEET1 exciter and TGOV1 governor that the
  authors' case file comments out (``case.restore_commented_out``).
- ``control_step_0.05``: 0.05-s control steps instead of 0.1 s, with 0.01-s samples (a
  control step must be a whole number of samples). It acts only on the controlled runs
  (``max_shed``, the feasibility search): its no-control and critical-clearing columns repeat
  the default's, a check that the override reaches nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from safeshed.errors import InputError
from safeshed.names import yes_no

if TYPE_CHECKING:
    import pandas as pd

    from safeshed.config import Config
    from safeshed.rl.env import LoadSheddingEnv, Task


@dataclass(frozen=True)
class Variant:
    """One modelling choice: its name (the ``variant`` column), what it is, and the
    configuration keys it sets (merged over the configuration, key by key)."""

    name: str
    description: str
    override: dict = field(default_factory=dict)


def _fault_x(x_pu: float, why: str) -> Variant:
    text = f"{x_pu:g}".replace("e-0", "e-")
    return Variant(f"fault_x_{text}", f"fault reactance {text} pu ({why})",
                   {"simulation": {"fault": {"x_pu": x_pu}}})


VARIANTS: tuple[Variant, ...] = (
    Variant("default", "the configuration as it is"),
    Variant("swing_torque", "swing equation in torque form (ANDES)",
            {"simulation": {"swing_equation": "torque"}}),
    Variant("motor_share_0.43", "A/C motor share 0.43 (GridPACK's default)",
            {"case": {"motor_share": 0.43}}),
    Variant("motor_share_0.172",
            "A/C motor of 0.43 of record '2': 17.2 % of the bus (GridPACK's sizing)",
            {"case": {"motor_share": 0.172}}),
    Variant("motor_logic_per_step", "motor logic once per step (PSS/E, GridPACK)",
            {"simulation": {"motor_logic": "per_step"}}),
    Variant("q0_rule_b", "motor reactive base: q0 rule b (GridPACK)",
            {"simulation": {"q0_rule": "b"}}),
    Variant("contactor_gridpack", "motor contactor: GridPACK's rule on recovery",
            {"simulation": {"contactor_rule": "gridpack"}}),
    _fault_x(1e-9, "GridPACK onFY since commit 83617924"),
    _fault_x(1e-5, "GridPACK onFY up to commit 83617924"),
    _fault_x(1e-3, "sweep above GridPACK's"),
    _fault_x(1e-2, "sweep above GridPACK's"),
    _fault_x(0.02, "sweep above GridPACK's"),
    _fault_x(0.05, "sweep above GridPACK's"),
    _fault_x(0.1, "sweep above GridPACK's"),
    Variant("static_zp", "static loads 70 % Z, 30 % P (P and Q)",
            {"simulation": {"static_load": {"p_power": 0.3, "q_power": 0.3}}}),
    Variant("static_zip", "static loads 40 % Z, 30 % I, 30 % P (P and Q)",
            {"simulation": {"static_load": {"p_current": 0.3, "p_power": 0.3,
                                            "q_current": 0.3, "q_power": 0.3}}}),
    Variant("gen31_restored", "generator 31 with its commented-out IEEET1 and TGOV1",
            {"case": {"restore_commented_out": True}}),
    Variant("control_step_0.05", "0.05-s control steps (0.01-s samples)",
            {"environment": {"control_step_s": 0.05, "sample_s": 0.01}}),
)


@dataclass(frozen=True)
class SensitivitySettings:
    """The ``sensitivity`` section: which variants, the longest fault duration the critical
    clearing time's bisection tries, and whether the feasibility search runs."""

    variants: tuple[str, ...]
    cct_max_s: float
    feasibility: bool

    @classmethod
    def from_section(cls, section: dict) -> SensitivitySettings:
        """The section, which the schema checked key by key (safeshed.config, the one
        caller); here the variants' names."""
        known = [v.name for v in VARIANTS]
        names = section["variants"]
        if names == "all":
            names = known
        for name in names:
            if name not in known:
                raise InputError(f"is not a variant of safeshed.eval.sensitivity; use 'all' "
                                 f"or some of {known}", field="sensitivity.variants",
                                 value=name)
        return cls(tuple(names), float(section["cct_max_s"]), bool(section["feasibility"]))


def variant_of(name: str) -> Variant:
    return next(v for v in VARIANTS if v.name == name)


def restores_commented_out(names: tuple[str, ...]) -> bool:
    """Whether a variant of ``names`` adds the records the case file comments out
    (``case.restore_commented_out``), so that the study reads those tables too (the
    workflow's sensitivity rule; a case without them lists variants without such one)."""
    return any(variant_of(name).override.get("case", {}).get("restore_commented_out", False)
               for name in names)


def variant_config(config: Config, variant: Variant) -> Config:
    """``config`` with the variant's keys on top, checked as any configuration is; an error
    names the variant as the layer of a bad key."""
    from safeshed.config import check, merge_layers

    layer = f"sensitivity variant {variant.name!r} (safeshed.eval.sensitivity.VARIANTS)"
    data, origins = merge_layers([(config.source, config.as_dict()),
                                  (layer, variant.override)])
    return check(data, origins, f"{config.source} + {layer}")


def run_columns(prefix: str, env: LoadSheddingEnv, row: dict, lowest: bool) -> dict:
    """Columns of a run_metrics row: status, when it lost synchronism (NaN: never), envelope
    met, worst margin, load shed, and with ``lowest`` the lowest |V| of each observed bus from
    each window on."""
    from safeshed.eval.metrics import envelope_margin_pu

    net = env.sim.case.network
    observed = net.bus[net.observed_buses]
    out = {f"{prefix}_status": row["status"],
           f"{prefix}_lost_synchronism_s": row["lost_synchronism_s"],
           f"{prefix}_envelope_met": yes_no(row["envelope_met"]),
           f"{prefix}_margin_pu": envelope_margin_pu(row, env.envelope, observed),
           f"{prefix}_shed_mw": row["shed_mw"]}
    if lowest:
        for k in range(len(env.envelope.min_v_pu)):
            for bus in observed:
                name = f"min_v_bus{int(bus)}_from_window{k}_pu"
                out[f"{prefix}_{name}"] = row[name]
    return out


def feasibility_columns(config: Config, env: LoadSheddingEnv, task: Task) -> dict:
    """Issue 17 part 3's search of the action space (safeshed.eval.feasibility.search, with
    the ``feasibility`` section's budget) on this variant's environment and fault: whether a
    searched schedule meets the envelope, the least MW of one that does, the largest least
    safety value f reached, the episodes run."""
    from safeshed.eval.feasibility import search

    result = search(env, task, config.feasibility)
    return {"feasible": yes_no(result.feasible),
            "least_shed_mw": result.least.shed_mw if result.feasible else math.nan,
            "best_min_f": result.best_f.f_min, "feasibility_episodes": result.episodes}


def variant_rows(config: Config, variant: Variant, settings: SensitivitySettings) -> list[dict]:
    """The rows of one variant: one per evaluation fault."""
    from safeshed.case.build import make_case
    from safeshed.eval.evaluate import metrics_row, run_controller
    from safeshed.rl.env import env_from_config
    from safeshed.sim.simulator import Fault
    from safeshed.studies.stability import critical_clearing_time

    checked = variant_config(config, variant)
    tasks = list(checked.evaluation_tasks)
    with checked.located():
        case = make_case(checked)
        env = env_from_config(checked, case, tasks)
    no_control = run_controller(checked, env, "no_control", None, tasks)
    max_shed = run_controller(checked, env, "max_shed", None, tasks)
    cct_sim = env.sim  # simulate() resets it: the same case and settings, assembled once
    rows = []
    for task, quiet, most in zip(tasks, no_control, max_shed, strict=True):
        cct_s = critical_clearing_time(cct_sim, task.bus, settings.cct_max_s)
        # how the run at the CCT ended
        at_cct = cct_sim.simulate(Fault(task.bus, cct_s, checked.simulation.fault_start_s)
                                  ) if cct_s is not None else None
        row = {"variant": variant.name, "description": variant.description,
               "bus": task.bus, "duration_s": task.duration_s,
               **run_columns("no_control", env, metrics_row(env, quiet), lowest=True),
               "cct_s": math.nan if cct_s is None else cct_s,
               "cct_at_least": yes_no(cct_s is not None
                                    and cct_s >= settings.cct_max_s - 1e-12),
               "cct_status": "" if at_cct is None else at_cct.status,
               **run_columns("max_shed", env, metrics_row(env, most), lowest=False)}
        del row["no_control_shed_mw"]
        if settings.feasibility:
            row.update(feasibility_columns(checked, env, task))
        rows.append(row)
    return rows


def sensitivity_table(config: Config) -> pd.DataFrame:
    """One row per variant of ``config.sensitivity`` and evaluation fault, in order."""
    import pandas as pd

    settings = config.sensitivity
    simulation = config.simulation  # no variant changes the step, the horizon or the start
    longest = simulation.horizon_s - simulation.fault_start_s
    if not simulation.step_s <= settings.cct_max_s <= longest:
        # checked here, not with the configuration: a short run of `safeshed simulate` is fine
        raise config.locate(InputError(
            f"must lie in [simulation.step_s, simulation.horizon_s - simulation.fault.start_s]"
            f" = [{simulation.step_s:g}, {longest:g}] s", field="sensitivity.cct_max_s",
            value=settings.cct_max_s))
    rows = [row for name in settings.variants
            for row in variant_rows(config, variant_of(name), settings)]
    return pd.DataFrame(rows)


def sensitivity_to_file(config: Config, out_csv: Path) -> pd.DataFrame:
    """The table, written atomically."""
    from safeshed.eval.evaluate import write_table

    table = sensitivity_table(config)
    write_table(table, Path(out_csv))
    return table


def describe(table: Any) -> str:
    """The table's main columns, for the log."""
    columns = ["variant", "bus", "no_control_envelope_met", "no_control_margin_pu", "cct_s",
               "max_shed_envelope_met", "max_shed_margin_pu"]
    return table[[c for c in columns if c in table] +
                 [c for c in ("feasible", "least_shed_mw", "best_min_f") if c in table]
                 ].to_string()
