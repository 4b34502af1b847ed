"""Sensitivity of the evaluation faults' results to the modelling choices (issue 17, part 4).

Each variant of safeshed.settings.sensitivity.VARIANTS (its docstring says what each is and
why) changes one documented modelling choice of the configuration (its ``override``, merged
over the run's configuration key by key) and is checked by the project's one configuration
path (safeshed.config.check), so a variant is validated exactly as a user's configuration
file is. For each variant and each fault of ``faults.evaluation``, the row gives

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

``pairs_table`` gives the same row for every pair of the configured variants
(safeshed.settings.sensitivity.variant_pairs), both overrides merged over the configuration,
with the columns ``variant_a`` and ``variant_b``; ``interacting_pairs`` reads from it the
pairs that change a fault's verdict (envelope reachable, max_shed meets it) though neither
choice alone does.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from safeshed.errors import InputError
from safeshed.names import yes_no
from safeshed.settings.sensitivity import (
    SensitivitySettings,
    Variant,
    variant_of,
    variant_pairs,
)

if TYPE_CHECKING:
    import pandas as pd

    from safeshed.config import Config
    from safeshed.rl.env import LoadSheddingEnv
    from safeshed.settings.environment import Task


def variant_config(config: Config, *variants: Variant) -> Config:
    """``config`` with the variants' keys on top, in order, checked as any configuration is;
    an error names the variant as the layer of a bad key."""
    from safeshed.config import check, merge_layers

    layers = [(f"sensitivity variant {v.name!r} (safeshed.settings.sensitivity.VARIANTS)",
               v.override) for v in variants]
    data, origins = merge_layers([(config.source, config.as_dict()), *layers])
    return check(data, origins, " + ".join([config.source, *(name for name, _ in layers)]))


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


def variant_rows(config: Config, variant: Variant, settings: SensitivitySettings,
                 *also: Variant) -> list[dict]:
    """The rows of one variant (with ``also``: of the variants together, named
    ``a+b``): one per evaluation fault."""
    from safeshed.case.build import make_case
    from safeshed.eval.evaluate import metrics_row, run_controller
    from safeshed.rl.env import env_from_config
    from safeshed.sim.simulator import Fault
    from safeshed.studies.stability import critical_clearing_time

    checked = variant_config(config, variant, *also)
    name = "+".join(v.name for v in (variant, *also))
    description = "; ".join(v.description for v in (variant, *also))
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
        row = {"variant": name, "description": description,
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


def _checked_settings(config: Config) -> SensitivitySettings:
    settings = config.sensitivity
    simulation = config.simulation  # no variant changes the step, the horizon or the start
    longest = simulation.horizon_s - simulation.fault_start_s
    if not simulation.step_s <= settings.cct_max_s <= longest:
        # checked here, not with the configuration: a short run of `safeshed simulate` is fine
        raise config.locate(InputError(
            f"must lie in [simulation.step_s, simulation.horizon_s - simulation.fault.start_s]"
            f" = [{simulation.step_s:g}, {longest:g}] s", field="sensitivity.cct_max_s",
            value=settings.cct_max_s))
    return settings


def sensitivity_table(config: Config, n_jobs: int = 1) -> pd.DataFrame:
    """One row per variant of ``config.sensitivity`` and evaluation fault, in order. Each
    variant runs alone, so the table does not depend on the number of workers."""
    import pandas as pd
    from joblib import Parallel, delayed

    settings = _checked_settings(config)
    parts = Parallel(n_jobs=n_jobs)(delayed(variant_rows)(config, variant_of(name), settings)
                                    for name in settings.variants)
    return pd.DataFrame([row for part in parts for row in part])


def pairs_table(config: Config, n_jobs: int = 1) -> pd.DataFrame:
    """One row per pair of ``variant_pairs`` and evaluation fault, in order, with the
    columns ``variant_a`` and ``variant_b`` first; empty (no rows) when the section's
    ``pairs`` is off or no two variants pair. Each pair runs alone, so the table does not
    depend on the number of workers."""
    import pandas as pd
    from joblib import Parallel, delayed

    settings = _checked_settings(config)
    pairs = variant_pairs(settings.variants) if settings.pairs else ()
    parts = Parallel(n_jobs=n_jobs)(delayed(variant_rows)(config, a, settings, b)
                                    for a, b in pairs)
    rows = [{"variant_a": a.name, "variant_b": b.name, **row}
            for (a, b), part in zip(pairs, parts, strict=True) for row in part]
    return pd.DataFrame(rows, columns=None if rows else ["variant_a", "variant_b", "variant"])


def interacting_pairs(pairs: pd.DataFrame, single: pd.DataFrame, column: str = "feasible"
                      ) -> pd.DataFrame:
    """The rows of ``pairs`` where ``column`` (a yes/no column: ``feasible``,
    ``max_shed_envelope_met``) differs from the default's although under each of the pair's
    choices alone it is the default's (``single``: the one-at-a-time table of the same
    faults): what the two change together and neither alone."""
    alone = {(r.variant, r.bus, r.duration_s): r[column] for _, r in single.iterrows()}

    def interacts(row) -> bool:
        default = alone[("default", row.bus, row.duration_s)]
        return (row[column] != default
                and alone[(row.variant_a, row.bus, row.duration_s)] == default
                and alone[(row.variant_b, row.bus, row.duration_s)] == default)

    if pairs.empty:
        return pairs
    if "default" not in set(single.variant):
        raise InputError("has no row of the variant 'default' to compare the pairs with",
                         field="sensitivity table", value=sorted(set(single.variant)))
    return pairs[pairs.apply(interacts, axis=1)]


def sensitivity_to_file(config: Config, out_csv: Path, n_jobs: int = 1) -> pd.DataFrame:
    """The table, written atomically."""
    from safeshed.eval.evaluate import write_table

    table = sensitivity_table(config, n_jobs)
    write_table(table, Path(out_csv))
    return table


def pairs_to_file(config: Config, out_csv: Path, n_jobs: int = 1) -> pd.DataFrame:
    """The pairs' table, written atomically."""
    from safeshed.eval.evaluate import write_table

    table = pairs_table(config, n_jobs)
    write_table(table, Path(out_csv))
    return table


def describe(table: Any) -> str:
    """The table's main columns, for the log."""
    columns = ["variant", "bus", "no_control_envelope_met", "no_control_margin_pu", "cct_s",
               "max_shed_envelope_met", "max_shed_margin_pu"]
    return table[[c for c in columns if c in table] +
                 [c for c in ("feasible", "least_shed_mw", "best_min_f") if c in table]
                 ].to_string()
