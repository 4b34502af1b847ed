"""Bad case input: each error names the file, line and field (or the buses) and writes nothing."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from safeshed.case.artifact import load_case
from safeshed.case.build import build_case
from safeshed.errors import InputError

from conftest import checked


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, f"fixture text {old!r} not in {path}"
    path.write_text(text.replace(old, new, 1))


def _outputs(tmp_path: Path) -> tuple[Path, Path, Path]:
    out = tmp_path / "out"
    return out / "case.npz", out / "buses.csv", out / "gens.csv"


def _build(config: dict, tmp_path: Path):
    """Check ``config`` as a file config.yaml holding it, then build: the checks and the
    build both name that file."""
    return build_case(checked(config, "config.yaml"), *_outputs(tmp_path))


def _fails(config: dict, tmp_path: Path, pattern: str) -> InputError:
    with pytest.raises(InputError) as caught:
        _build(config, tmp_path)
    assert re.search(pattern, str(caught.value)), str(caught.value)
    out = tmp_path / "out"
    assert not out.exists() or not any(out.iterdir()), "a failed build wrote files"
    return caught.value


def tables(config: dict) -> Path:
    return Path(config["case"]["tables_dir"])


def test_the_fixture_builds(case_config, tmp_path):
    case = _build(case_config, tmp_path)
    assert all(p.is_file() for p in _outputs(tmp_path))
    assert load_case(_outputs(tmp_path)[0]).network.n_bus == case.network.n_bus == 43


def test_missing_table(case_config, tmp_path):
    (tables(case_config) / "lines.csv").unlink()
    error = _fails(case_config, tmp_path, r"lines\.csv: table not found")
    assert error.file.endswith("lines.csv")


def test_non_numeric_cell(case_config, tmp_path):
    _edit(tables(case_config) / "lines.csv", "1,2,1,0.00350", "1,2,1,zero")
    _fails(case_config, tmp_path,
           r"lines\.csv, line 2, field 'r_pu', value 'zero': is not a valid float")


def test_missing_column(case_config, tmp_path):
    _edit(tables(case_config) / "buses.csv", "bus,base_kv,type", "bus,kv,type")
    _fails(case_config, tmp_path, r"buses\.csv, line 1: header .* missing \['base_kv'\]")


def test_short_row(case_config, tmp_path):
    _edit(tables(case_config) / "loads.csv", "3,1,322.000,2.400", "3,1,322.000")
    _fails(case_config, tmp_path, r"loads\.csv, line 2: has 3 cells, the header has 4")


def test_branch_to_unknown_bus(case_config, tmp_path):
    _edit(tables(case_config) / "lines.csv", "2,25,1,", "2,99,1,")
    _fails(case_config, tmp_path,
           r"lines\.csv, line 5, field 'to_bus', value 99: refers to an unknown bus")


def test_duplicate_bus(case_config, tmp_path):
    _edit(tables(case_config) / "buses.csv", "\n5,345,", "\n4,345,")
    _fails(case_config, tmp_path,
           r"buses\.csv, line 6, field 'bus', value 4: duplicate bus \(first at line 5\)")


@pytest.mark.parametrize(
    ("file", "old", "new", "pattern"),
    [
        ("system.yaml", "base_mva: 100.0", "base_mva: 0.0",
         r"system\.yaml, field 'base_mva', value 0\.0: system: must be > 0"),
        ("buses.csv", "\n1,345,", "\n1,-345,",
         r"buses\.csv, line 2, field 'base_kv', value -345\.0: must be > 0"),
        ("generators.csv", "250.000,1.04750,300.000", "250.000,1.04750,0",
         r"generators\.csv, line 2, field 'mbase_mva', value 0\.0: must be > 0"),
    ],
)
def test_non_positive_base(case_config, tmp_path, file, old, new, pattern):
    _edit(tables(case_config) / file, old, new)
    _fails(case_config, tmp_path, pattern)


@pytest.mark.parametrize("share", [-0.1, 1.5])
def test_motor_share_outside_unit_interval(case_config, tmp_path, share):
    case_config["case"]["motor_share"] = share
    _fails(case_config, tmp_path,
           rf"config\.yaml, field 'case\.motor_share', value {share}: must lie in \[0, 1\]")


def test_islanded_network(case_config, tmp_path):
    # buses 12 and its two transformers: cutting both leaves bus 12 alone
    path = tables(case_config) / "transformers.csv"
    text = "".join(line for line in path.read_text().splitlines(keepends=True)
                   if not line.startswith("12,"))
    path.write_text(text)
    _fails(case_config, tmp_path, r"the network is islanded: buses \[\[12\]\] are not connected "
                                  r"to the swing bus 31")


def test_power_flow_does_not_converge(case_config, tmp_path):
    _edit(tables(case_config) / "loads.csv", "3,1,322.000", "3,1,32200.000")
    case_config["case"]["power_flow"]["max_iterations"] = 15
    _fails(case_config, tmp_path, r"did not converge in 15 Newton iterations .* worst buses")


def test_unknown_load_centre_bus(case_config, tmp_path):
    case_config["case"]["load_centre"]["buses"][0]["bus"] = 400
    _fails(case_config, tmp_path,
           r"field 'case\.load_centre\.buses\[0\]\.bus', value 400: is not a bus")


def test_controlled_bus_without_load(case_config, tmp_path):
    case_config["case"]["controlled_buses"] = [504, 5]
    _fails(case_config, tmp_path, r"field 'case\.controlled_buses', value 5: has no load")


def test_generator_at_pq_bus(case_config, tmp_path):
    _edit(tables(case_config) / "generators.csv", "\n30,1,", "\n29,1,")
    _fails(case_config, tmp_path,
           r"generators\.csv, line 2, field 'bus', value 29: generator at a PQ bus")


def test_genrou_missing_parameter(case_config, tmp_path):
    _edit(tables(case_config) / "machines.csv", "30,1,GENROU,3.797,", "30,1,GENROU,,")
    _fails(case_config, tmp_path, r"machines\.csv, line 2, field 'td0p_s': is required by GENROU")


def test_genrou_source_reactance_mismatch(case_config, tmp_path):
    _edit(tables(case_config) / "generators.csv", "300.000,0.0,0.22400", "300.000,0.0,0.3")
    _fails(case_config, tmp_path,
           r"machines\.csv, line 2, field 'xdpp_pu', value 0\.224: .*x_source_pu")


def test_unknown_governor_model(case_config, tmp_path):
    _edit(tables(case_config) / "governors.yaml", "model: GAST", "model: GASTX")
    _fails(case_config, tmp_path,
           r"governors\.yaml, field 'model', value 'GASTX': governor record 1")


def test_missing_motor_parameter(case_config, tmp_path):
    _edit(tables(case_config) / "motor.yaml", "  tstall_s: 0.033\n", "")
    _fails(case_config, tmp_path, r"motor\.yaml, field 'tstall_s': ACMTBLU1: missing")


def test_failed_build_keeps_the_previous_artifact(case_config, tmp_path):
    _build(case_config, tmp_path)
    artifact = _outputs(tmp_path)[0]
    before = artifact.read_bytes()
    _edit(tables(case_config) / "lines.csv", "1,2,1,0.00350", "1,2,1,zero")
    with pytest.raises(InputError):
        _build(case_config, tmp_path)
    assert artifact.read_bytes() == before
    assert sorted(p.name for p in artifact.parent.iterdir()) == ["buses.csv", "case.npz",
                                                                  "gens.csv"]


def test_damaged_artifact(tmp_path):
    path = tmp_path / "case.npz"
    path.write_bytes(b"PK\x03\x04 not really a zip")
    with pytest.raises(InputError, match=r"case\.npz: not a readable case artifact"):
        load_case(path)


@pytest.mark.parametrize("copy", ["1,2,1,0.00350,0.04110,0.69870", "2,1,1,0.00350,0.04110,0.69870"])
def test_duplicated_branch(case_config, tmp_path, copy):
    """The same ends (either way round) and circuit id twice: a second copy of one line,
    which would double its admittance and shift the power flow."""
    path = tables(case_config) / "lines.csv"
    assert "\n1,2,1,0.00350,0.04110,0.69870" in path.read_text()
    path.write_text(path.read_text().rstrip("\n") + "\n" + copy + "\n")
    _fails(case_config, tmp_path,
           r"lines\.csv, line \d+, field 'circuit', value '1': duplicate "
           r"branch: the same ends and circuit \(first at lines\.csv line 2\)")


def test_parallel_branch_with_its_own_circuit_id_is_accepted(case_config, tmp_path):
    path = tables(case_config) / "lines.csv"
    path.write_text(path.read_text().rstrip("\n") + "\n1,2,2,0.00350,0.04110,0.69870\n")
    assert _build(case_config, tmp_path).network.n_bus == 43


def test_tables_with_a_byte_order_mark(case_config, tmp_path):
    reference = _build(case_config, tmp_path / "plain")
    for name in ("buses.csv", "lines.csv", "system.yaml"):
        path = tables(case_config) / name
        path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    case = _build(case_config, tmp_path / "bom")
    assert (case.v0 == reference.v0).all()


def test_damaged_checkpoint_says_how_to_start_over(tmp_path):
    from safeshed.npzfile import load_npz

    path = tmp_path / "checkpoint.npz"
    path.write_bytes(b"PK\x03\x04 cut short by a kill")
    with pytest.raises(InputError, match=r"checkpoint\.npz: not a readable ARS checkpoint .*; "
                                         r"delete it \(or move it aside\) and rerun"):
        load_npz(path, "ARS checkpoint", "safeshed-ars-checkpoint")


# --- GENSAL, EXDC1 and WSIEG1 rows (safeshed.sim.gensal, exdc1, wsieg1) ---------------------

_GENROU_30 = "30,1,GENROU,3.797,0.033,0.438,0.070,5.800,0,2.1340,2.0490,0.3190,0.4780,0.2240,"
_GENSAL_30 = "30,1,GENSAL,3.797,0.033,,0.070,5.800,0,2.1340,2.0490,0.3190,,0.2240,"


def test_a_gensal_row_is_read(case_config, tmp_path):
    _edit(tables(case_config) / "machines.csv", _GENROU_30, _GENSAL_30)
    case = _build(case_config, tmp_path)
    gensal = [m for m in case.dynamics["machines"] if m["model"] == "GENSAL"]
    assert [m["gen_bus"] for m in gensal] == [30] and "tq0p_s" not in gensal[0]["params"]


def test_a_gensal_row_refuses_genrou_only_values(case_config, tmp_path):
    _edit(tables(case_config) / "machines.csv", "30,1,GENROU,", "30,1,GENSAL,")
    _fails(case_config, tmp_path,
           r"machines\.csv, line 2, field 'tq0p_s', value 0\.438: is not a GENSAL parameter")


def test_exdc1_needs_its_lead_lag_columns_and_ieeet1_leaves_them_empty(case_config, tmp_path):
    path = tables(case_config) / "exciters.csv"
    rows = [line.split(",") for line in path.read_text().splitlines()]
    assert rows[0][5] == "ta_s"
    rows = [row[:6] + (["tb_s", "tc_s"] if k == 0 else ["", ""]) + row[6:]
            for k, row in enumerate(rows)]
    path.write_text("\n".join(",".join(row) for row in rows) + "\n")
    _build(case_config, tmp_path / "a")  # IEEET1 rows with the two columns empty
    _edit(path, "30,1,IEEET1,0.0,5,0.06,,,", "30,1,EXDC1,0.0,5,0.06,,,")
    _fails(case_config, tmp_path / "b",
           r"exciters\.csv, line 2, field 'tb_s': is required by EXDC1")
    _edit(path, "30,1,EXDC1,0.0,5,0.06,,,", "30,1,IEEET1,0.0,5,0.06,0.1,,")
    _fails(case_config, tmp_path / "c",
           r"exciters\.csv, line 2, field 'tb_s', value 0\.1: is not an IEEET1 parameter")


def test_wsieg1_refuses_what_is_not_modelled(case_config, tmp_path):
    table = ", ".join(f"{a}{k}_pu: 0.0" for k in range(1, 6) for a in ("gv", "pgv"))
    _edit(tables(case_config) / "governors.yaml", "  model: IEEEG1\n  params: {jbus: 0,",
          f"  model: WSIEG1\n  params: {{db1: 0.0, err: 0.0, db2: 0.01, {table}, iblock: 0, "
          "jbus: 0,")
    _fails(case_config, tmp_path,
           r"governors\.yaml, field 'db2', value 0\.01: governor record 4 \(WSIEG1\): only 0")


def _wsieg1_table(case_config, points) -> None:
    pairs = [*points, *[(0.0, 0.0)] * (5 - len(points))]
    table = ", ".join(f"gv{k}_pu: {x}, pgv{k}_pu: {y}" for k, (x, y) in enumerate(pairs, 1))
    _edit(tables(case_config) / "governors.yaml", "  model: IEEEG1\n  params: {jbus: 0,",
          f"  model: WSIEG1\n  params: {{db1: 0.0, err: 0.0, db2: 0.0, {table}, iblock: 0, "
          "jbus: 0,")


def test_a_wsieg1_table_may_leave_its_trailing_points_zero(case_config, tmp_path):
    _wsieg1_table(case_config, [(0.0, 0.0), (0.5, 0.6), (1.0, 1.0)])
    case = _build(case_config, tmp_path)
    assert [g["model"] for g in case.dynamics["governors"]].count("WSIEG1") == 1


def test_a_wsieg1_table_refuses_zeros_between_its_points(case_config, tmp_path):
    _wsieg1_table(case_config, [(0.2, 0.2), (0.0, 0.0), (1.0, 1.0)])
    _fails(case_config, tmp_path,
           r"governors\.yaml, field 'gv2_pu', value 0\.0: governor record 4 \(WSIEG1\): the "
           r"gate-valve table: must be set with pgv2_pu: a pair of zeros within the table")
