"""The sensitivity study: its rows are the evaluation's own numbers, each variant's setting
reaches the simulation, and a bad variant or section is an error naming it."""

from __future__ import annotations

import pytest

from safeshed.case.build import make_case
from safeshed.errors import InputError
from safeshed.eval.evaluate import metrics_table, run_controller
from safeshed.eval.metrics import envelope_margin_pu
from safeshed.eval.sensitivity import (
    interacting_pairs,
    pairs_table,
    sensitivity_table,
    variant_config,
)
from safeshed.rl.env import env_from_config
from safeshed.settings.sensitivity import (
    VARIANTS,
    Variant,
    restores_commented_out,
    variant_of,
    variant_pairs,
)
from safeshed.sim import acmotor as am
from safeshed.sim.simulator import Simulator
from safeshed.studies.stability import critical_clearing_time

from conftest import checked


@pytest.fixture(scope="module")
def short(project_config):
    """The default configuration on a 3-s horizon, three variants and their pair, no
    feasibility search."""
    config = project_config.as_dict()
    config["simulation"]["horizon_s"] = 3.0
    # judged within the run after the longest fault (0.28 s), as the configuration check asks
    config["reward"]["unstable_after_clearing_s"] = 1.5
    config["sensitivity"] = {"variants": ["default", "swing_torque", "static_zp"],
                             "cct_max_s": 0.2, "feasibility": False, "pairs": True}
    return checked(config)


@pytest.fixture(scope="module")
def table(short):
    return sensitivity_table(short)


def test_the_default_rows_are_the_evaluations(short, table):
    tasks = list(short.evaluation_tasks)
    case = make_case(short)
    env = env_from_config(short, case, tasks)
    quiet = metrics_table(env, run_controller(short, env, "no_control", None, tasks))
    most = metrics_table(env, run_controller(short, env, "max_shed", None, tasks))
    rows = table[table.variant == "default"].reset_index(drop=True)
    assert list(rows.bus) == [t.bus for t in tasks]
    observed = case.network.bus[case.network.observed_buses]
    sim = Simulator(case, short.simulation)
    for k, task in enumerate(tasks):
        for name in (c for c in quiet.columns if c.startswith("min_v_bus")):
            assert rows[f"no_control_{name}"][k] == quiet[name][k]
        assert rows.no_control_margin_pu[k] == envelope_margin_pu(
            quiet.iloc[k].to_dict(), env.envelope, observed)
        assert rows.max_shed_margin_pu[k] == envelope_margin_pu(
            most.iloc[k].to_dict(), env.envelope, observed)
        assert rows.max_shed_shed_mw[k] == most.shed_mw[k] > 0
        assert rows.cct_s[k] == critical_clearing_time(sim, task.bus, 0.2)


def test_the_torque_form_reaches_the_simulation(table):
    power = table[table.variant == "default"].reset_index(drop=True)
    torque = table[table.variant == "swing_torque"].reset_index(drop=True)
    column = "no_control_min_v_bus4_from_window0_pu"
    assert (power[column] != torque[column]).all()


def test_generator_31_records_restored(project_config):
    default = make_case(project_config).dynamics
    restored = make_case(variant_config(project_config, variant_of("gen31_restored"))).dynamics
    assert not any(r["gen_bus"] == 31 for r in default["exciters"] + default["governors"])
    [exciter] = [r for r in restored["exciters"] if r["gen_bus"] == 31]
    [governor] = [r for r in restored["governors"] if r["gen_bus"] == 31]
    assert exciter["params"]["ka"] == 6.2 and exciter["params"]["kf"] == 0.057
    assert governor["model"] == "TGOV1" and governor["params"]["vmax_pu"] == 15.0
    assert len(restored["exciters"]) == len(default["exciters"]) + 1


def test_gridpack_s_motor_sizing_and_contactor_reach_the_model(project_config):
    """motor_share_0.172: a motor of 0.43 of record '2' (40 % of the bus), the bus's load
    unchanged; contactor_gridpack: GridPACK's rule on every motor row."""
    sized = make_case(variant_config(project_config, variant_of("motor_share_0.172"))).network
    default = make_case(project_config).network
    for bus in (504, 507, 518):
        at, at_default = sized.bus[sized.load_bus] == bus, default.bus[default.load_bus] == bus
        motor = at & (sized.load_kind == "motor")
        record_2 = default.load_p_mw[at_default & (default.load_kind == "motor")].sum()
        assert sized.load_p_mw[motor].sum() == pytest.approx(0.43 * record_2, rel=1e-12)
        assert sized.load_p_mw[at].sum() == pytest.approx(default.load_p_mw[at_default].sum(),
                                                          rel=1e-12)
    config = variant_config(project_config, variant_of("contactor_gridpack"))
    sim = Simulator(make_case(config), config.simulation)
    assert (sim.model.mo_cst[:, am.C_CONTACTOR_GRIDPACK] == 1.0).all()


def test_only_gen31_restored_reads_the_commented_out_records():
    names = tuple(v.name for v in VARIANTS)
    assert restores_commented_out(names) and restores_commented_out(("gen31_restored",))
    assert not restores_commented_out(tuple(n for n in names if n != "gen31_restored"))


def test_every_variant_is_a_valid_configuration(project_config):
    names = [v.name for v in VARIANTS]
    assert len(set(names)) == len(names) and names[0] == "default"
    for variant in VARIANTS:
        variant_config(project_config, variant)


def test_a_bad_variant_is_an_error_naming_it(project_config):
    bad = Variant("tork", "a typo", {"simulation": {"swing_equation": "tork"}})
    with pytest.raises(InputError, match="sensitivity variant 'tork'.*swing_equation"):
        variant_config(project_config, bad)
    typo = Variant("typo", "a typo", {"simulation": {"swing": "torque"}})
    with pytest.raises(InputError, match="unknown key"):
        variant_config(project_config, typo)


def test_an_unknown_variant_name_is_an_error(project_config):
    config = project_config.as_dict()
    config["sensitivity"]["variants"] = ["default", "no_such_variant"]
    with pytest.raises(InputError, match="sensitivity.variants.*no_such_variant"):
        checked(config)


def test_a_cct_bound_past_the_run_is_an_error(project_config):
    config = project_config.as_dict()
    config["sensitivity"]["cct_max_s"] = 9.5  # the fault starts at 1 s of 10
    with pytest.raises(InputError, match="test configuration.*sensitivity.cct_max_s.*9.5"):
        sensitivity_table(checked(config))


def test_pairs_are_the_variants_that_set_no_key_in_common():
    names = tuple(v.name for v in VARIANTS)
    pairs = [(a.name, b.name) for a, b in variant_pairs(names)]
    assert len(set(pairs)) == len(pairs) and all(a != b for a, b in pairs)
    flat = {name for pair in pairs for name in pair}
    assert "default" not in flat and flat == set(names) - {"default"}
    # alternatives of one choice are no pair
    assert ("fault_x_1e-9", "fault_x_0.1") not in pairs
    assert ("motor_share_0.43", "motor_share_0.172") not in pairs
    assert ("static_zp", "static_zip") not in pairs
    assert ("swing_torque", "static_zp") in pairs and ("q0_rule_b", "contactor_gridpack") in pairs
    # 18 choices in 10 groups of alternatives (7 fault reactances, 2 shares, 2 static mixes)
    assert len(pairs) == (18 * 18 - (7 * 7 + 2 * 2 + 2 * 2 + 7)) // 2


def test_a_pair_row_is_both_choices_together(short, table):
    pairs = pairs_table(short)
    tasks = list(short.evaluation_tasks)
    assert list(pairs.variant) == ["swing_torque+static_zp"] * len(tasks)
    assert list(pairs.variant_a) == ["swing_torque"] * len(tasks)
    assert list(pairs.bus) == [t.bus for t in tasks]
    column = "no_control_min_v_bus4_from_window0_pu"
    for alone in ("default", "swing_torque", "static_zp"):
        rows = table[table.variant == alone].reset_index(drop=True)
        assert (pairs[column] != rows[column]).all()
    # the same rows from two workers, for the pairs and for the choices one at a time
    assert pairs.equals(pairs_table(short, n_jobs=2))
    assert table.equals(sensitivity_table(short, n_jobs=2))


def test_no_pairs_is_an_empty_table(short):
    config = short.as_dict()
    config["sensitivity"]["pairs"] = False
    assert pairs_table(checked(config)).empty
    config["sensitivity"] = {**config["sensitivity"], "pairs": True,
                             "variants": ["default", "fault_x_0.1", "fault_x_0.05"]}
    assert pairs_table(checked(config)).empty


def test_interacting_pairs_change_what_neither_choice_alone_changes():
    import pandas as pd

    single = pd.DataFrame({"variant": ["default", "a", "b", "c"], "bus": 4, "duration_s": 0.15,
                           "feasible": ["no", "no", "no", "yes"]})
    pairs = pd.DataFrame({"variant_a": ["a", "a"], "variant_b": ["b", "c"], "bus": 4,
                          "duration_s": 0.15, "feasible": ["yes", "yes"]})
    found = interacting_pairs(pairs, single)
    assert list(zip(found.variant_a, found.variant_b, strict=True)) == [("a", "b")]
    pairs.loc[0, "feasible"] = "no"
    assert interacting_pairs(pairs, single).empty
    with pytest.raises(InputError, match="default"):
        interacting_pairs(pairs, single[single.variant != "default"])
