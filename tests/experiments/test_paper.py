"""The transcription of the paper's tables, spot-checked cell by cell against the printed text."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from lfckit.errors import ConfigError
from lfckit.experiments import paper as P
from lfckit.experiments.tables import paper_consistency

#: the paper's tables and the sentences transcribed in paper_tables.json, verbatim (shipped)
PAPER_TEXT = Path(__file__).parent / "data" / "paper_excerpt.md"

# (table, row, column, printed string as in the paper)
SPOT = [
    ("3", "GA", "min", "0.03323"),
    ("3", "PSO", "max", "0.05647"),
    ("3", "WCA", "std", "0.0018"),
    ("4", "CDM-OPT", "df1.ts", "6.71"),
    ("4", "CDM-OPT", "dptie.US", "0.3647e-04"),
    ("4", "PID", "df1.OS", "-5.287e-04"),
    ("4", "PID", "df2.US", "6.394-04"),
    ("4", "Fuzzy", "df1.OS", "7.701e-04"),
    ("4", "Fuzzy", "dptie.IAE", "0.687"),
    ("4", "CDM", "df2.ts", "30>"),
    ("4", "PI", "dptie.OS", "-9.005e-03"),
    ("5", "case2.ISE", "CDM-OPT", "6.422e-6"),
    ("5", "case2.IAE", "PID", "6.439e-3"),
    ("5", "case3.IAE", "PI", "4745e-2"),
    ("5", "case4.ITAE", "CDM", "2.339"),
    ("5", "case5.ITSE", "Fuzzy", "14.18e-3"),
    ("6", "nominal", "Fuzzy.IAE", "6.877"),
    ("6", "Tg1+50", "Fuzzy.ITAE", "12.23"),
    ("6", "Tt1-50", "PID.ISE", "8.284"),
    ("6", "Tt2+50", "CDM-OPT.ITSE", "9.523"),
    ("6", "Tg2-25", "PID.IAE", "6.487"),
]


def _cell(table: str, row: str, col: str) -> str:
    t = P.paper_tables()["tables"][table]
    return t["rows"][row][t["columns"].index(col)]


@pytest.mark.parametrize(("table", "row", "col", "printed"), SPOT)
def test_spot_cells_as_printed(table, row, col, printed):
    assert _cell(table, row, col) == printed


def _latex_form(s: str) -> str:
    """'6.422e-6' -> '6.422 \\times 10^{-6}' (Table 5 prints powers of ten in LaTeX)."""
    m = re.fullmatch(r"([\d.]+)e(-?\d+)", s)
    return f"{m.group(1)} \\times 10^{{{m.group(2)}}}" if m else s


def test_spot_cells_occur_in_the_paper_text():
    text = PAPER_TEXT.read_text(encoding="utf-8")
    lines = {ln for ln in text.splitlines() if ln.startswith("|")}
    for table, row, col, printed in SPOT:
        needle = _latex_form(printed) if table == "5" and "e" in printed else printed
        assert any(needle in ln for ln in lines), (table, row, col, needle)


def test_whole_table6_rows_match_the_paper_text():
    text = PAPER_TEXT.read_text(encoding="utf-8")
    t = P.paper_tables()["tables"]["6"]
    for key, cells in t["rows"].items():
        joined = " | ".join(cells)
        assert joined in text, key


def _table_rows(text: str, header: str) -> list[list[str]]:
    """Cells of the rows of the Markdown table whose header line starts with ``header``."""
    lines = text.splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith(header))
    rows = []
    for ln in lines[i + 2 :]:
        if not ln.startswith("|"):
            break
        rows.append([c.strip() for c in ln.strip().strip("|").split("|")])
    return rows


def test_table2_and_section5_occur_in_the_paper_text():
    text = PAPER_TEXT.read_text(encoding="utf-8")
    t = P.paper_tables()["tables"]
    printed = _table_rows(text, "| Method | area |")
    assert len(printed) == len(t["2"]["rows"])
    for (key, row), cells in zip(t["2"]["rows"].items(), printed, strict=True):
        assert cells[1] == f"area {key[-1]}", key
        assert cells[2:] == [row["tau"], row["KB0"], row["gamma"], f"${row['A']}$", f"${row['B']}$"]
    for key, row in t["sec5"]["rows"].items():
        k = key[-1]
        for name, printed in (
            ("N", row["N"]),
            ("D", row["D"]),
            ("A", row["A"]),
            ("B", row["B"]),
        ):
            assert f"${name}_{k}(s) = {printed}$" in text, (key, name)
        assert f"$P_{{target,{k}}} = {row['P_target']}$" in text, key
        assert (
            f"$\\gamma_i = {row['gamma']},\\ \\tau = {row['tau']}\\ \\ K_{{B0,{k}}} = "
            f"{row['KB0']}$" in text
        ), key


def test_text_numbers_occur_in_the_paper_text():
    text = PAPER_TEXT.read_text(encoding="utf-8")
    data = P.paper_tables()["text"]
    sec6 = data["sec6"]
    assert sec6["quote"] in text
    assert sec6["grc"] in sec6["quote"] and sec6["gdb"] in sec6["quote"]
    for name, (value, change) in data["case5"]["rows"].items():
        latex = f"$T_{{{name[:2].lower()[1]}{name[2:]}}}$={value} ({change} change)"
        assert latex in text, name
    assert P.LITERAL_GRC == pytest.approx(0.1 / 60, rel=1e-15)  # "10% per minute"
    for case in ("case1", "case2"):
        assert data[case]["quote"] in text, case
    c1 = data["case1"]
    assert f"{c1['step']} step" in c1["quote"]
    assert all(f"t={v}sec" in c1["quote"] for v in c1["times"])
    assert f"{data['case2']['step']} step" in data["case2"]["quote"]
    assert f"area-{data['case2']['area']}" in data["case2"]["quote"]
    assert (P.STEP_TIME, P.CASE2_STEP) == (1.0, (1, 0.01))


def test_section5_and_table2_agree_where_both_print():
    t = P.paper_tables()["tables"]
    for a in (1, 2):
        s5, t2 = t["sec5"]["rows"][f"area{a}"], t["2"]["rows"][f"CDM-OPT.area{a}"]
        assert (s5["A"], s5["B"], s5["KB0"]) == (t2["A"], t2["B"], t2["KB0"])
        assert P.parse_vector(s5["gamma"]) == P.parse_vector(
            t["2"]["rows"]["CDM-OPT.area1"]["gamma"]
        )


def test_the_simulated_system_is_table1():
    t1 = P.paper_tables()["tables"]["1"]
    col = {k: i for i, k in enumerate(t1["keys"])}
    system = P.paper_system()
    for area, row in zip(system.areas, (t1["rows"]["1"], t1["rows"]["2"]), strict=True):
        for k in ("D", "M", "R", "Tg", "Tt"):
            assert getattr(area, k) == float(row[col[k]]), k
    assert system.tie_lines[0].T == float(t1["rows"]["1"][col["T12"]])


def test_table_shapes():
    t = P.paper_tables()["tables"]
    assert len(t["4"]["rows"]) == 5 and all(len(r) == 12 for r in t["4"]["rows"].values())
    assert len(t["5"]["rows"]) == 16 and all(len(r) == 5 for r in t["5"]["rows"].values())
    assert len(t["6"]["rows"]) == 17 and all(len(r) == 12 for r in t["6"]["rows"].values())
    assert set(t["6"]["rows"]) == set(t["6"]["row_info"])


def test_parse_vector_and_polynomial():
    assert P.parse_vector("[25.33, 0.01 17.62, 9.88, 29.98]") == [25.33, 0.01, 17.62, 9.88, 29.98]
    assert P.parse_polynomial("0.005334 S^4+0.805 S^3+0.1739 S^2+0.348 S") == [
        0.005334,
        0.805,
        0.1739,
        0.348,
        0.0,
    ]
    for bad in ("", "[]", "[1, x]", "25.33, 0.01"):
        with pytest.raises(ConfigError):
            P.parse_vector(bad)
    with pytest.raises(ConfigError):
        P.parse_polynomial("2S+x")


def test_parse_cell():
    assert P.parse_cell("6.71") == 6.71
    assert P.parse_cell("0.3647e-04") == pytest.approx(3.647e-5)
    assert P.parse_cell("6.394-04") == pytest.approx(6.394e-4)
    assert math.isinf(P.parse_cell("30>"))
    assert P.parse_cell("N.O") is None
    with pytest.raises(ConfigError):
        P.parse_cell("abc")


def test_cell_value_applies_the_column_scale():
    assert P.cell_value("4", "PID", "df1.IAE") == pytest.approx(3.278e-3)
    assert P.cell_value("6", "Tg1+25", "CDM-OPT.ISE") == pytest.approx(7.311e-6)
    assert P.cell_value("5", "case2.ITSE", "PI") == pytest.approx(4149e-6)


def test_controllers_built_from_the_transcribed_tables():
    c = P.paper_controllers()
    assert list(c) == list(P.CONTROLLER_ORDER)
    assert c["CDM-OPT"].ac == [[0.0014, 2.0318, 0.0], [0.0027, 3.9521, 0.0]]
    assert c["CDM-OPT"].bc == [[6.9261, 12.4314, 20.5126], [11.917, 23.1225, 39.9347]]
    assert c["CDM"].ac == [[2.0, 150.0, 0.0], [3.0, 60.0, 0.0]]
    assert c["PID"].kp == [3.883, 4.442] and c["PID"].n == 100.0
    assert c["Fuzzy"].kpd == [2.1726, 7.9261]
    assert c["I"].ki == [0.3, 0.2]


def test_misprints_refer_to_printed_cells():
    data = P.paper_tables()
    for m in data["misprints"]:
        assert {"table", "row", "col", "kind", "printed", "likely", "evidence"} <= set(m)
        if m["table"] in ("3", "4", "5", "6") and m["row"] in data["tables"][m["table"]]["rows"]:
            assert _cell(m["table"], m["row"], m["col"]) == m["printed"]


def test_paper_consistency_finds_the_three_internal_contradictions():
    found = {(c["table"], c["row"], c["col"]) for c in paper_consistency()}
    assert found == {
        ("5", "case3", "PI"),
        ("6", "Tg1+50", "Fuzzy.ITAE"),
        ("5/6", "case2/nominal", "Fuzzy.IAE"),
    }


def test_cases_as_data():
    cases = P.paper_cases()
    c2 = cases[2]
    assert c2.windows == ((0.0, 30.0), (0.0, 50.0)) and c2.table_window == 1
    step = c2.scenario.loads[0]
    assert (step.area, step.size, step.at) == (1, 0.01, 1.0)
    assert c2.scenario.t_end == 50.0 and c2.settling_band == 1e-5
    assert all(cases[k].assumed for k in (3, 4, 5))
    ch = {(x.param, x.area): x.set for x in cases[5].scenario.changes}
    assert ch == {("Tg", 1): 0.105, ("Tg", 2): 0.105, ("Tt", 1): 0.785, ("Tt", 2): 0.6}
    rows = P.table6_rows()
    assert len(rows) == 17
    assert rows["Tg1+25"].changes[0].scale == pytest.approx(1.25)
    assert len(P.fig9_scenarios()) == 25
