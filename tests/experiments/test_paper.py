"""The transcription of the paper's tables, spot-checked cell by cell against the printed text."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from lfckit.errors import ConfigError
from lfckit.experiments import paper as P
from lfckit.experiments.tables import paper_consistency

PAPER_TEXT = Path("/work/shared/seed/000_7b2cee8ac11f6196.txt")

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


@pytest.mark.skipif(not PAPER_TEXT.exists(), reason="paper text not available")
def test_spot_cells_occur_in_the_paper_text():
    text = PAPER_TEXT.read_text(encoding="utf-8")
    lines = {ln for ln in text.splitlines() if ln.startswith("|")}
    for table, row, col, printed in SPOT:
        needle = _latex_form(printed) if table == "5" and "e" in printed else printed
        assert any(needle in ln for ln in lines), (table, row, col, needle)


@pytest.mark.skipif(not PAPER_TEXT.exists(), reason="paper text not available")
def test_whole_table6_rows_match_the_paper_text():
    text = PAPER_TEXT.read_text(encoding="utf-8")
    t = P.paper_tables()["tables"]["6"]
    for key, cells in t["rows"].items():
        joined = " | ".join(cells)
        assert joined in text, key


def test_table_shapes():
    t = P.paper_tables()["tables"]
    assert len(t["4"]["rows"]) == 5 and all(len(r) == 12 for r in t["4"]["rows"].values())
    assert len(t["5"]["rows"]) == 16 and all(len(r) == 5 for r in t["5"]["rows"].values())
    assert len(t["6"]["rows"]) == 17 and all(len(r) == 12 for r in t["6"]["rows"].values())
    assert set(t["6"]["rows"]) == set(t["6"]["row_info"])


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
