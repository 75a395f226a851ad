"""``reproduce`` end to end on Cases 2 and 6 (one run shared by the tests), the report's HTML,
the COMPLETE/INCOMPLETE markers and the CLI."""

from __future__ import annotations

import base64
import csv
import io
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from lfckit.cli import main
from lfckit.errors import ConfigError
from lfckit.experiments import reproduce
from lfckit.experiments.paper import cell_value
from lfckit.experiments.reproduce import check_writable

REPRODUCED = ("CDM-OPT", "PID", "CDM", "I")
PAPER_LABEL = {"CDM-OPT": "CDM-OPT", "PID": "PID", "CDM": "CDM", "I": "PI"}
INDICES = ("ISE", "ITSE", "ITAE", "IAE")


@pytest.fixture(scope="module")
def out(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("repro") / "out"
    reproduce(d, cases=(2, 6), quick=True, progress=False)
    return d


def _rows(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))


def test_every_table_file_has_every_cell(out):
    expected = {"4": 5 * 12, "5": 16 * 5, "6": 17 * 12}
    for k, n in expected.items():
        rows = _rows(out / f"table{k}.csv")
        assert len(rows) == n, k
        assert {"paper", "ours", "ratio", "status"} <= set(rows[0])
        md = (out / f"table{k}.md").read_text(encoding="utf-8")
        assert md.count("\n| ") >= len({r["row"] for r in rows}), k
    # every Case 2 / Table 4 / Table 6 cell has a number of ours
    for k in ("4", "6"):
        assert all(r["ours"] for r in _rows(out / f"table{k}.csv"))
    assert all(r["ours"] for r in _rows(out / "table5.csv") if r["row"].startswith("case2"))
    assert not (out / "table3.csv").exists()  # Case 1 not run


def _ours(out: Path, table: str) -> dict[tuple[str, str], float]:
    return {
        (r["row"], r["col"]): float(r["ours"])
        for r in _rows(out / f"table{table}.csv")
        if r["ours"] not in ("", "inf")
    }


@pytest.mark.parametrize("ctrl", REPRODUCED)
@pytest.mark.parametrize("index", INDICES)
def test_case2_table5_within_one_percent(out, ctrl, index):
    ours = _ours(out, "5")[(f"case2.{index}", PAPER_LABEL[ctrl])]
    paper = cell_value("5", f"case2.{index}", PAPER_LABEL[ctrl])
    assert ours == pytest.approx(paper, rel=0.01)


@pytest.mark.parametrize("ctrl", ("CDM-OPT", "PID"))
@pytest.mark.parametrize("index", INDICES)
def test_table6_nominal_row_within_one_percent(out, ctrl, index):
    ours = _ours(out, "6")[("nominal", f"{ctrl}.{index}")]
    assert ours == pytest.approx(cell_value("6", "nominal", f"{ctrl}.{index}"), rel=0.01)


@pytest.mark.parametrize("ctrl", REPRODUCED)
@pytest.mark.parametrize("signal", ("df1", "df2", "dptie"))
def test_table4_iae_within_one_percent(out, ctrl, signal):
    ours = _ours(out, "4")[(PAPER_LABEL[ctrl], f"{signal}.IAE")]
    assert ours == pytest.approx(cell_value("4", PAPER_LABEL[ctrl], f"{signal}.IAE"), rel=0.01)


def test_table4_settling_times_and_misprints(out):
    rows = {(r["row"], r["col"]): r for r in _rows(out / "table4.csv")}
    assert float(rows[("PID", "df1.ts")]["ours"]) == pytest.approx(8.41, abs=0.01)
    assert float(rows[("CDM-OPT", "df1.ts")]["ours"]) == pytest.approx(6.71, abs=0.01)
    assert rows[("PI", "df1.ts")]["ours"] == "inf"  # the paper's "30>"
    mp = rows[("PID", "df1.OS")]
    assert mp["status"] == "misprint" and float(mp["ratio_intended"]) == pytest.approx(1, abs=0.01)
    assert rows[("Fuzzy", "df1.OS")]["status"] == "misprint"


class _Images(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.srcs: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.srcs.append(dict(attrs)["src"])


def test_html_report_renders(out):
    from matplotlib.image import imread

    page = (out / "report.html").read_text(encoding="utf-8")
    parser = _Images()
    parser.feed(page)
    parser.close()
    assert len(parser.srcs) >= 5
    for src in parser.srcs:
        assert src.startswith("data:image/png;base64,")
        data = base64.b64decode(src.split(",", 1)[1], validate=True)
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        img = imread(io.BytesIO(data), format="png")
        assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
    assert "<table>" in page and "Assumptions" in page


def test_markdown_figures_exist(out):
    md = (out / "report.md").read_text(encoding="utf-8")
    refs = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert {"fig5_case2.png", "fig9_sensitivity.png", "fig10_robustness.png"} <= set(refs)
    for ref in refs:
        assert (out / ref).is_file(), ref
    for section in ("## Summary", "## Assumptions", "## Literal reading", "## Misprints"):
        assert section in md


def test_marked_complete(out):
    assert not (out / "INCOMPLETE").exists()
    summary = json.loads((out / "COMPLETE").read_text(encoding="utf-8"))
    assert summary["state"] == "complete" and summary["cases"] == [2, 6]
    assert summary["tables"]["5 (Case 2)"]["n"] == 20
    lit = _rows(out / "literal.csv")
    assert {r["controller"] for r in lit} == {"CDM-OPT", "PID", "Fuzzy", "CDM", "I"}
    act = _rows(out / "channel_activity.csv")
    assert any(
        r["reading"] == "literal" and r["channel"].startswith("grc") and float(r["active_s"]) > 40
        for r in act
    )


def test_failure_mid_run_leaves_incomplete(tmp_path):
    def hook(stage: str) -> None:
        if stage == "figures":
            raise RuntimeError("injected failure")

    d = tmp_path / "fail"
    with pytest.raises(RuntimeError, match="injected"):
        reproduce(d, cases=(2,), progress=False, hook=hook)
    assert not (d / "COMPLETE").exists()
    state = json.loads((d / "INCOMPLETE").read_text(encoding="utf-8"))
    assert state["state"] == "failed" and "injected" in state["error"]
    assert (d / "table4.csv").exists()  # what was finished is kept
    with pytest.raises(ConfigError, match="already holds"):
        check_writable(d)


def test_output_dir_checks(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ConfigError, match="not a folder"):
        check_writable(f)
    assert main(["reproduce", "--case", "2", "--no-progress", "--out", str(f)]) == 2
    with pytest.raises(SystemExit):
        main(["reproduce", "--case", "7", "--out", str(tmp_path / "x")])
    with pytest.raises(ConfigError):
        reproduce(tmp_path / "y", cases=(9,), progress=False)
