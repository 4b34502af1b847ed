"""PSS/E RAW v33 and DYR export: the files read back to the case, section by section."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from safeshed.case.build import make_case
from safeshed.errors import InputError
from safeshed.export.psse import dyr_text, raw_text, write_dyr, write_raw

RAW_SECTIONS = ("bus", "load", "fixed shunt", "generator", "branch", "transformer", "area",
                "two-terminal dc", "vsc dc", "impedance correction", "multi-terminal dc",
                "multi-section line", "zone", "inter-area transfer", "owner", "facts",
                "switched shunt", "gne", "induction machine")

DYR_PARAM_COUNT = {"GENROU": 14, "GENCLS": 2, "IEEET1": 14, "TGOV1": 7, "IEEEG1": 22,
                   "GAST": 9, "IEESGO": 11}


# ----------------------------------------------------------------------------------------
# A small, independent reader of the two formats (the tests' own, not the writer's code).


def _split_fields(text: str) -> list:
    """Comma- or blank-separated fields; single-quoted strings kept whole, quotes removed."""
    fields, current, quoted, was_quoted = [], "", False, False
    for char in text:
        if char == "'":
            quoted = not quoted
            was_quoted = True
        elif not quoted and char in ", \t":
            if current or was_quoted:
                fields.append(current if was_quoted else _number(current))
            current, was_quoted = "", False
        else:
            current += char
    if current or was_quoted:
        fields.append(current if was_quoted else _number(current))
    return fields


def _number(token: str):
    try:
        return int(token)
    except ValueError:
        return float(token)


def _data_part(line: str) -> str:
    """The line without its '/' comment (a '/' inside quotes is data)."""
    quoted = False
    for k, char in enumerate(line):
        if char == "'":
            quoted = not quoted
        elif char == "/" and not quoted:
            return line[:k]
    return line


def read_raw(text: str) -> dict:
    lines = text.splitlines()
    header = _split_fields(_data_part(lines[0]))
    sections: dict[str, list] = {name: [] for name in RAW_SECTIONS}
    k, index = 3, 0
    while True:
        line = lines[k]
        if line.strip() == "Q":
            break
        fields = _split_fields(_data_part(line))
        if fields == [0]:
            index += 1
            k += 1
            continue
        name = RAW_SECTIONS[index]
        if name == "transformer":
            assert fields[2] == 0, "only two-winding transformers are written"
            record = [fields] + [_split_fields(_data_part(lines[k + j])) for j in (1, 2, 3)]
            k += 4
        else:
            record = fields
            k += 1
        sections[name].append(record)
    return {"header": header, "titles": lines[1:3], "sections": sections,
            "terminators": index, "last_line": lines[k], "after_q": lines[k + 1:]}


def read_dyr(text: str) -> list[list]:
    records = []
    for chunk in text.split("/"):
        fields = _split_fields(chunk.replace("\n", " "))
        if fields:
            records.append(fields)
    return records


# ----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def case(project_config):
    return make_case(project_config)


@pytest.fixture(scope="module")
def raw(case):
    return read_raw(raw_text(case, motors_as_static=True))


def test_raw_header_sections_and_end(case, raw):
    ic, sbase, rev, _xfrrat, _nxfrat, basfrq = raw["header"][:6]
    assert (ic, sbase, rev, basfrq) == (0, case.network.base_mva, 33, case.network.frequency_hz)
    net = case.network
    counts = {name: len(records) for name, records in raw["sections"].items()}
    n_tr = int(net.branch_is_transformer.sum())
    assert counts == {
        "bus": net.n_bus, "load": len(net.load_bus), "fixed shunt": 0,
        "generator": len(net.gen_bus), "branch": len(net.branch_from) - n_tr,
        "transformer": n_tr, "area": 1, "two-terminal dc": 0, "vsc dc": 0,
        "impedance correction": 0, "multi-terminal dc": 0, "multi-section line": 0,
        "zone": 1, "inter-area transfer": 0, "owner": 1, "facts": 0, "switched shunt": 0,
        "gne": 0, "induction machine": 0,
    }
    assert (counts["bus"], counts["load"], counts["generator"], counts["branch"],
            counts["transformer"]) == (43, 23, 10, 34, 16)
    assert raw["terminators"] == len(RAW_SECTIONS)
    assert raw["last_line"] == "Q" and raw["after_q"] == []


def test_raw_buses_carry_the_solved_voltages(case, raw):
    net = case.network
    buses = raw["sections"]["bus"]
    assert [b[0] for b in buses] == [int(n) for n in net.bus]
    assert [b[3] for b in buses] == [int(t) for t in net.bus_type]
    np.testing.assert_array_equal([b[2] for b in buses], net.base_kv)
    # Written repr-exact: the parsed values are the very doubles of the case.
    np.testing.assert_array_equal([b[7] for b in buses], np.abs(case.v0))
    np.testing.assert_array_equal([b[8] for b in buses], np.degrees(np.angle(case.v0)))
    assert {(b[4], b[5], b[6]) for b in buses} == {(1, 1, 1)}


def test_raw_loads_and_generators(case, raw):
    net = case.network
    loads = raw["sections"]["load"]
    assert [(r[0], r[1]) for r in loads] == [
        (int(net.bus[b]), str(i)) for b, i in zip(net.load_bus, net.load_id, strict=True)]
    np.testing.assert_array_equal([r[5] for r in loads], net.load_p_mw)
    np.testing.assert_array_equal([r[6] for r in loads], net.load_q_mvar)
    assert all(r[2] == 1 and r[7:11] == [0.0, 0.0, 0.0, 0.0] for r in loads)  # constant PQ
    assert ("504", "2") in {(str(r[0]), r[1]) for r in loads}  # the motor record

    gens = raw["sections"]["generator"]
    assert [(g[0], g[1]) for g in gens] == [
        (int(net.bus[b]), str(i)) for b, i in zip(net.gen_bus, net.gen_id, strict=True)]
    for column, expected in ((2, case.gen_p_mw), (3, case.gen_q_mvar), (6, net.gen_v_set_pu),
                             (8, net.gen_mbase_mva), (9, net.gen_r_source_pu),
                             (10, net.gen_x_source_pu)):
        np.testing.assert_array_equal([g[column] for g in gens], expected)
    assert all(g[4] >= 9999 and g[5] <= -9999 and g[14] == 1 for g in gens)
    assert all(len(g) == 28 for g in gens)  # v33: ... O4, F4, WMOD, WPF


def test_raw_branches_rebuild_the_case_ybus(case, raw):
    """Lines and transformers, with PSS/E's meaning of each field, give our Y-bus back."""
    net = case.network
    position = {int(n): i for i, n in enumerate(net.bus)}
    y = np.zeros((net.n_bus, net.n_bus), dtype=complex)

    def add(i, j, r, x, b, tap):
        ys = 1.0 / complex(r, x)
        f, t = position[i], position[j]
        y[f, f] += (ys + 0.5j * b) / tap**2
        y[t, t] += ys + 0.5j * b
        y[f, t] -= ys / tap
        y[t, f] -= ys / tap

    for line in raw["sections"]["branch"]:
        assert len(line) == 18 and line[13] == 1  # v33: ST at 13, MET, LEN, O1, F1
        add(line[0], line[1], line[3], line[4], line[5], 1.0)
    for first, impedance, winding1, winding2 in raw["sections"]["transformer"]:
        assert first[4:7] == [1, 1, 1] and first[7:9] == [0.0, 0.0] and first[11] == 1
        assert impedance[2] == net.base_mva
        assert winding1[1] == 0.0 and winding1[2] == 0.0  # NOMV1 = 0, ANG1 = 0
        assert winding2 == [1.0, 0.0]
        add(first[0], first[1], impedance[0], impedance[1], 0.0, winding1[0])
    np.testing.assert_allclose(y, case.ybus.toarray(), rtol=0, atol=1e-9)


def test_raw_is_the_same_network_with_or_without_motors(case):
    static = read_raw(raw_text(case, motors_as_static=True))
    motors = read_raw(raw_text(case, motors_as_static=False))
    assert static["sections"] == motors["sections"]


def test_dyr_one_record_per_model_in_pss_e_order(case):
    records = read_dyr(dyr_text(case, motors_as_static=True))
    dyn = case.dynamics
    expected = dyn["machines"] + dyn["exciters"] + dyn["governors"]
    assert len(records) == len(expected) == 10 + 8 + 8
    for record, source in zip(records, expected, strict=True):
        bus, model, gen_id, *values = record
        assert (bus, model, gen_id) == (source["gen_bus"], source["model"], source["gen_id"])
        assert len(values) == DYR_PARAM_COUNT[model]
        assert values == list(source["params"].values())
    models = [r[1] for r in records]
    assert {m: models.count(m) for m in set(models)} == {
        "GENROU": 9, "GENCLS": 1, "IEEET1": 8, "TGOV1": 2, "IEEEG1": 3, "GAST": 1,
        "IEESGO": 2}
    ieeeg1 = next(r for r in records if r[1] == "IEEEG1")
    assert isinstance(ieeeg1[3], int) and isinstance(ieeeg1[4], int)  # JBUS, M are ICONs
    assert "USRLOD" not in models


def test_dyr_motor_records(case):
    records = read_dyr(dyr_text(case, motors_as_static=False))
    motors = [r for r in records if r[1] == "USRLOD"]
    net = case.network
    on = [(int(net.bus[b]), str(i)) for b, i, k in
          zip(net.load_bus, net.load_id, net.load_kind, strict=True) if k == "motor"]
    assert [(r[0], r[2]) for r in motors] == on == [(504, "2"), (507, "2"), (518, "2")]
    params = case.dynamics["motor"]["params"]
    for record in motors:
        assert record[3] == "ACMTBLU1"
        assert record[4:11] == [12, 1, 0, 35, 9, 29, 16]
        assert len(record[11:]) == 35
        assert record[11:] == list(params.values())
    assert len(records) == 26 + 3


def test_files_written(case, tmp_path):
    write_raw(case, tmp_path / "case.raw", motors_as_static=True)
    write_dyr(case, tmp_path / "case.dyr", motors_as_static=False)
    assert (tmp_path / "case.raw").read_text() == raw_text(case, motors_as_static=True)
    assert (tmp_path / "case.dyr").read_text() == dyr_text(case, motors_as_static=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.dyr", "case.raw"]


def test_a_failed_raw_write_leaves_no_file(case, tmp_path):
    v0 = case.v0.copy()
    v0[-1] = np.nan  # the last bus: the writer fails after most of the file is out
    broken = dataclasses.replace(case, v0=v0)
    target = tmp_path / "case.raw"
    with pytest.raises(InputError, match="not finite"):
        write_raw(broken, target, motors_as_static=True)
    assert list(tmp_path.iterdir()) == []
    target.write_text("old")
    with pytest.raises(InputError):
        write_raw(broken, target, motors_as_static=True)
    assert target.read_text() == "old" and list(tmp_path.iterdir()) == [target]


def test_a_failed_dyr_write_leaves_no_file(case, tmp_path):
    governors = list(case.dynamics["governors"]) + [
        {"gen_bus": 30, "gen_id": "1", "model": "HYGOV", "params": {}}]
    broken = dataclasses.replace(case, dynamics=dict(case.dynamics, governors=governors))
    with pytest.raises(InputError, match="no PSS/E DYR writer"):
        write_dyr(broken, tmp_path / "case.dyr", motors_as_static=True)
    assert list(tmp_path.iterdir()) == []
