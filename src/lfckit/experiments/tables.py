"""Our values beside the paper's, cell by cell: Tables 3, 4, 5 and 6.

Every comparison is a list of :class:`Cell` (one per printed cell) with the printed string, the
paper's number, ours, the ratio ours/paper and a status:

``ok``         within the tolerance (1 %), or both "not settled", or both "no overshoot";
``dev``        deviates by more than the tolerance;
``misprint``   a cell listed in ``paper_tables.json`` ``misprints`` (not counted as a failure;
               ``ratio_intended`` compares with the likely intended value);
``candidate``  a deviation that looks like a misprint (off by a power of ten or by the sign
               while its neighbours agree), found by :func:`misprint_candidates` — flagged,
               never corrected, not counted as a failure;
``n/a``        nothing to compare (e.g. Tables 3 and 5 cases 3–5 are reported, not judged).

:func:`table_markdown` renders one compared table (caption, units, legend, score, notes): the
``table{k}.md`` files and the report's tables are that one function.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

from lfckit.experiments.paper import PAPER_LABEL, paper_cases, paper_tables, parse_cell
from lfckit.experiments.prose import pct, power_of_ten, ranges, window_text
from lfckit.sim import SimulationResult

__all__ = [
    "DIGITS",
    "LEGEND",
    "TOLERANCE",
    "Cell",
    "cells_to_csv",
    "cells_to_markdown",
    "misprint_candidates",
    "paper_consistency",
    "summarize",
    "table3_cells",
    "table4_cells",
    "table5_cells",
    "table6_cells",
    "table_markdown",
]

#: relative tolerance of "reproduced"
TOLERANCE = 0.01
#: a positive peak below this (the settling band) counts as "no overshoot" (the paper's N.O)
NO_OVERSHOOT = 1e-5
_SIGNAL = {"df1": "df1", "df2": "df2", "dptie": "dptie1"}
_METRIC = {"ts": "settling_time", "US": "overshoot", "OS": "undershoot", "IAE": "IAE"}
_SIGNAL_LABEL = {"df1": "Δf1", "df2": "Δf2", "dptie": "ΔPtie"}


@dataclass(frozen=True)
class Cell:
    """One printed cell beside ours (see the module notes for ``status``)."""

    table: str
    row: str
    col: str
    printed: str
    paper: float | None
    ours: float | None
    ratio: float | None
    status: str
    scale: float = 1.0
    tuned: float | None = None
    intended: str | None = None
    ratio_intended: float | None = None
    note: str = ""

    @property
    def counted(self) -> bool:
        """The cell counts in the reproduction score (status ok or dev)."""
        return self.status in ("ok", "dev")


def _misprints() -> dict[tuple[str, str, str], dict[str, Any]]:
    return {(m["table"], m["row"], m["col"]): m for m in paper_tables()["misprints"]}


def _compare(paper: float | None, ours: float | None, tol: float) -> tuple[float | None, str]:
    if ours is None:
        return None, "n/a"
    if paper is None:  # N.O
        return None, "ok" if ours <= NO_OVERSHOOT else "dev"
    if math.isinf(paper) or math.isinf(ours):
        return None, "ok" if math.isinf(paper) and math.isinf(ours) else "dev"
    if paper == 0:
        return None, "ok" if ours == 0 else "dev"
    r = ours / paper
    return r, "ok" if abs(r - 1) <= tol else "dev"


def _make(
    table: str,
    row: str,
    col: str,
    printed: str,
    scale: float,
    ours: float | None,
    tuned: float | None,
    *,
    judge: bool,
    tol: float,
    note: str = "",
) -> Cell:
    v = parse_cell(printed)
    paper = v * scale if v is not None and math.isfinite(v) else v
    ratio, status = _compare(paper, ours, tol)
    if not judge:
        status = "n/a"
    cell = Cell(table, row, col, printed, paper, ours, ratio, status, scale, tuned, note=note)
    mp = _misprints().get((table, row, col))
    if mp is not None and mp.get("kind") != "value":
        cell = replace(cell, intended=mp["likely"], note=f"{mp['kind']}: {mp['evidence']}")
    elif mp is not None:
        iv = parse_cell(mp["likely"]) if mp.get("likely_numeric", True) else None
        ri = None
        if iv is not None and ours is not None and math.isfinite(iv) and iv != 0:
            ri = ours / (iv * scale)
        cell = replace(
            cell,
            status="misprint",
            intended=mp["likely"],
            ratio_intended=ri,
            note=mp.get("evidence", ""),
        )
    return cell


def table4_cells(
    results: Mapping[str, SimulationResult],
    tuned: Mapping[str, SimulationResult] | None = None,
    *,
    tol: float = TOLERANCE,
    window: int = 0,
) -> list[Cell]:
    """Table 4 (Case 2, 0–30 s): ts, US (positive peak), OS (negative peak), IAE per signal.

    ``results`` maps our controller names (``CDM-OPT, PID, Fuzzy, CDM, I``) to Case 2 results
    whose window ``window`` is 0–30 s. The paper's US/OS labels are swapped: its "OS" holds the
    negative peak (our ``undershoot``) and its "US" the positive one (our ``overshoot``).
    """
    t = paper_tables()["tables"]["4"]
    inv = {v: k for k, v in PAPER_LABEL.items()}
    out = []
    for row, cells in t["rows"].items():
        name = inv[row]
        for col, printed in zip(t["columns"], cells, strict=True):
            sig, met = col.split(".")
            ind = results[name].indices(_SIGNAL[sig], window) if name in results else None
            ours = ind[_METRIC[met]] if ind else None
            tr = tuned.get(name) if tuned else None
            tv = tr.indices(_SIGNAL[sig], window)[_METRIC[met]] if tr is not None else None
            out.append(
                _make("4", row, col, printed, t["scale"][met], ours, tv, judge=True, tol=tol)
            )
    return misprint_candidates(out)


def table5_cells(
    results: Mapping[int, Mapping[str, SimulationResult]],
    windows: Mapping[int, int],
    tuned: Mapping[int, Mapping[str, SimulationResult]] | None = None,
    *,
    tol: float = TOLERANCE,
    judged_cases: Sequence[int] = (2,),
) -> list[Cell]:
    """Table 5: J (ISE, ITSE, ITAE, IAE summed over Δf1, Δf2) per case and controller.

    Only ``judged_cases`` get a status (Cases 3–5 use load profiles of our choice: reported,
    not judged).
    """
    t = paper_tables()["tables"]["5"]
    inv = {v: k for k, v in PAPER_LABEL.items()}
    out = []
    for row, cells in t["rows"].items():
        case_s, index = row.split(".")
        k = int(case_s.removeprefix("case"))
        for col, printed in zip(t["columns"], cells, strict=True):
            name = inv[col]
            r = results.get(k, {}).get(name)
            ours = r.J(windows[k])[index] if r is not None else None
            tr = (tuned or {}).get(k, {}).get(name)
            tv = tr.J(windows[k])[index] if tr is not None else None
            out.append(
                _make("5", row, col, printed, 1.0, ours, tv, judge=k in judged_cases, tol=tol)
            )
    return misprint_candidates(out)


def table6_cells(
    results: Mapping[tuple[str, str], SimulationResult],
    tuned: Mapping[tuple[str, str], SimulationResult] | None = None,
    *,
    tol: float = TOLERANCE,
    window: int = 1,
) -> list[Cell]:
    """Table 6: J over 0–50 s for each Tg/Tt variation (``results[(controller, row)]``)."""
    t = paper_tables()["tables"]["6"]
    out = []
    for row, cells in t["rows"].items():
        for col, printed in zip(t["columns"], cells, strict=True):
            name, index = col.split(".")
            r = results.get((name, row))
            ours = r.J(window)[index] if r is not None else None
            tr = (tuned or {}).get((name, row))
            tv = tr.J(window)[index] if tr is not None else None
            out.append(
                _make("6", row, col, printed, t["scale"][index], ours, tv, judge=True, tol=tol)
            )
    return misprint_candidates(out)


def table3_cells(ours: Mapping[str, Mapping[str, float]] | None) -> list[Cell]:
    """Table 3 (statistics of the final J over the runs of each optimizer); reported only.

    ``ours`` maps ``GA, PSO, WCA`` to ``{"min", "max", "mean", "std"}``.
    """
    t = paper_tables()["tables"]["3"]
    out = []
    for row, cells in t["rows"].items():
        for col, printed in zip(t["columns"], cells, strict=True):
            v = None
            if ours and row in ours:
                v = ours[row].get(col)
                v = None if v is None or (isinstance(v, float) and math.isnan(v)) else v
            out.append(_make("3", row, col, printed, 1.0, v, None, judge=False, tol=TOLERANCE))
    return out


def misprint_candidates(cells: list[Cell], *, tol: float = 0.03) -> list[Cell]:
    """Mark deviating cells that look like misprints (status ``candidate``).

    A deviating cell is a candidate when ours/paper is close (within ``tol``) to −1 or to a
    power of ten other than 1, while at least half of the judged cells of its row agree within
    the table's tolerance, i.e. the row reproduces and this one cell does not.
    """
    by_row: dict[tuple[str, str], list[Cell]] = {}
    for c in cells:
        by_row.setdefault((c.table, c.row), []).append(c)
    out = []
    for c in cells:
        if c.status != "dev" or c.ratio is None or c.ratio == 0:
            out.append(c)
            continue
        row = [x for x in by_row[(c.table, c.row)] if x.counted]
        agree = sum(x.status == "ok" for x in row)
        r = c.ratio
        k = round(math.log10(abs(r)))
        pow10 = k != 0 and abs(abs(r) / 10.0**k - 1) <= tol
        sign = r < 0
        if agree >= len(row) / 2 and (pow10 or sign):
            what = []
            if sign:
                what.append("sign")
            if pow10:
                what.append(f"a factor 10^{k}")
            note = (
                f"automatic: ours/paper = {r:.4g}, off by {' and '.join(what)} while "
                f"{agree} of {len(row)} cells of the row agree within {100 * TOLERANCE:g} %"
            )
            out.append(replace(c, status="candidate", note=note))
        else:
            out.append(c)
    return out


def summarize(cells: Sequence[Cell]) -> dict[str, Any]:
    """Counts and deviations of the judged cells: ``n, ok, dev, misprint, candidate,
    median_dev, max_dev`` (relative deviations |ours/paper − 1| over cells with a ratio)."""
    judged = [c for c in cells if c.counted]
    devs = sorted(abs(c.ratio - 1) for c in judged if c.ratio is not None)
    med = devs[len(devs) // 2] if devs else None
    return {
        "n": len(judged),
        "ok": sum(c.status == "ok" for c in judged),
        "dev": sum(c.status == "dev" for c in judged),
        "misprint": sum(c.status == "misprint" for c in cells),
        "candidate": sum(c.status == "candidate" for c in cells),
        "median_dev": med,
        "max_dev": devs[-1] if devs else None,
    }


#: significant digits of every number of a compared table (values, paper's values, ratios)
DIGITS = 4


def fmt(v: float | None, scale: float = 1.0) -> str:
    """A number in the paper's column units (``v / scale``), :data:`DIGITS` significant digits.

    Examples
    --------
    >>> fmt(0.0002914), fmt(1.0004), fmt(24436.997)
    ('0.0002914', '1', '2.444e+04')
    """
    if v is None:
        return "—"
    if math.isinf(v):
        return "not settled" if v > 0 else "-inf"
    return f"{v / scale:.{DIGITS}g}"


_FIELDS = (
    "table",
    "row",
    "col",
    "printed",
    "paper",
    "ours",
    "ratio",
    "status",
    "tuned",
    "intended",
    "ratio_intended",
    "scale",
    "note",
)


def cells_to_csv(cells: Sequence[Cell]) -> str:
    """Long-format CSV: one line per printed cell (values in SI units; ``scale`` is the
    paper's column unit)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(_FIELDS), lineterminator="\n")
    w.writeheader()
    for c in cells:
        d = asdict(c)
        row = {}
        for k in _FIELDS:
            v = d[k]
            if isinstance(v, float):
                v = "inf" if math.isinf(v) else repr(v)
            row[k] = "" if v is None else v
        w.writerow(row)
    return buf.getvalue()


_MARK = {"dev": "**", "misprint": "", "candidate": "", "ok": "", "n/a": ""}


def cell_text(c: Cell, *, tuned: bool = False) -> str:
    """Markdown text of a cell: ``ours / paper (ratio)``, every number with :data:`DIGITS`
    significant digits (:func:`fmt`); bold when it deviates by more than 1 %, ``†`` for a
    listed misprint, ``‡`` for an automatic misprint candidate."""
    ours = fmt(c.ours, c.scale)
    paper = c.printed if c.paper is None or math.isinf(c.paper) else fmt(c.paper, c.scale)
    ratio = "" if c.ratio is None else f" ({fmt(c.ratio)})"
    text = f"{ours} / {paper}{ratio}"
    if c.status == "dev":
        text = f"**{text}**"
    elif c.status == "misprint":
        text += f" † ({c.intended}?)"
    elif c.status == "candidate":
        text += " ‡"
    if tuned and c.tuned is not None:
        text += f"<br>ours-tuned {fmt(c.tuned, c.scale)}"
    return text


def cells_to_markdown(
    cells: Sequence[Cell],
    *,
    row_label: Callable[[str], str] = str,
    col_label: Callable[[str], str] = str,
    tuned: bool = False,
) -> str:
    """Wide Markdown table (rows × columns as printed) of ``cell_text`` entries."""
    rows: dict[str, dict[str, Cell]] = {}
    cols: list[str] = []
    for c in cells:
        rows.setdefault(c.row, {})[c.col] = c
        if c.col not in cols:
            cols.append(c.col)
    lines = ["| | " + " | ".join(col_label(c) for c in cols) + " |", "|---|" + "---|" * len(cols)]
    for r, d in rows.items():
        lines.append(
            f"| {row_label(r)} | "
            + " | ".join(cell_text(d[c], tuned=tuned) if c in d else "" for c in cols)
            + " |"
        )
    return "\n".join(lines)


def table4_col_label(col: str) -> str:
    """Column label of Table 4: ``"df1.IAE"`` -> ``"Δf1 IAE(x10^-3)"``."""
    sig, met = col.split(".")
    t = paper_tables()["tables"]["4"]
    return f"{_SIGNAL_LABEL[sig]} {t['metric_labels'][met]}"


LEGEND = (
    f"Cells: `lfckit / paper (ratio)` in the paper's column units, {DIGITS} significant "
    "digits; **bold** = deviates "
    f"by more than {100 * TOLERANCE:g} %; † = listed misprint (likely intended value in brackets; "
    "not counted); ‡ = automatic misprint candidate (off by a power of ten or a sign while "
    "the row agrees; not counted)."
)


def row6_label(r: str) -> str:
    """Row label of Table 6: ``"Tg1+25"`` -> ``"Tg1 +25 % (0.1 s)"``."""
    if r == "nominal":
        return "Nominal"
    info = paper_tables()["tables"]["6"]["row_info"][r]
    return f"{info['param']}{info['area']} {info['variation']:+d} % ({info['value']} s)"


def _units(k: str) -> str:
    t = paper_tables()["tables"][k]
    cases = paper_cases()
    if k == "4":
        iae = power_of_ten(t["scale"]["IAE"])
        return (
            f"Δf in Hz, ΔPtie in pu, ts in s, IAE in {iae} Hz·s (pu·s); window "
            f"{window_text(t['window'])}."
        )
    if k == "5":
        c2 = cases[2]
        assumed = ranges([c for c, pc in cases.items() if pc.assumed])
        return (
            "J = Σ over Δf1, Δf2 (eqs. 30–33), SI units (Hz² s, Hz s …). Case 2 over "
            f"{window_text(c2.windows[c2.table_window])}; Cases {assumed} use load profiles of "
            "our choice and are reported, not judged."
        )
    if k == "6":
        c6 = cases[6]
        by: dict[float, list[str]] = {}
        for idx, sc in t["scale"].items():
            by.setdefault(sc, []).append(idx)
        units = ", ".join(f"{', '.join(v)} in {power_of_ten(sc)}" for sc, v in by.items())
        return f"{units} (J over Δf1 + Δf2, {window_text(c6.windows[c6.table_window])})."
    return (
        "Final J of each run (ΣIAE(Δf) of the tuning problem); reported, not judged "
        "(a stochastic search on our reading of the tuning problem)."
    )


def table_markdown(k: str, cells: list[Cell]) -> str:
    """Markdown of one compared table (title, units, legend, wide table, score, notes).

    Parameters
    ----------
    k : {"3", "4", "5", "6"}
        The paper's table.
    cells : list of Cell
        Its cells (:func:`table3_cells` … :func:`table6_cells`).

    Returns
    -------
    str
    """
    t = paper_tables()["tables"][k]
    title = f"### Table {k}: {t['caption']}"
    if k == "4":
        body = cells_to_markdown(cells, col_label=table4_col_label, tuned=False)
    elif k == "6":
        body = cells_to_markdown(cells, row_label=row6_label)
    else:
        body = cells_to_markdown(cells)
    s = summarize(cells)
    score = ""
    if s["n"]:
        score = (
            f"\n\nJudged cells: {s['ok']} of {s['n']} within {100 * TOLERANCE:g} %; median "
            f"deviation {pct(s['median_dev'])}, largest {pct(s['max_dev'])}; {s['misprint']} "
            f"listed misprint(s), {s['candidate']} automatic candidate(s)."
        )
    notes = [
        f"- `{c.row} / {c.col}` printed `{c.printed}`: {c.note}"
        for c in cells
        if c.status in ("misprint", "candidate") or (c.note and c.status != "n/a")
    ]
    extra = ("\n\nNotes:\n" + "\n".join(notes)) if notes else ""
    return f"{title}\n\n{_units(k)} {LEGEND}\n\n{body}{score}{extra}"


def paper_consistency(step_time: float = 1.0) -> list[dict[str, Any]]:
    """Checks of the paper's numbers against each other (no simulation involved).

    * ITAE ≥ t₀·IAE and ITSE ≥ t₀·ISE for the step cases (the error is zero before the step at
      t₀ = 1 s): Table 5 Cases 2 and 3, every Table 6 row.
    * Table 6's nominal row is Table 5's Case 2: the same quantity printed twice must agree.

    Returns
    -------
    list of dict
        ``{"table", "row", "col", "check", "detail"}`` per violated check.
    """
    t = paper_tables()["tables"]
    out: list[dict[str, Any]] = []

    def val(table: str, row: str, col: str) -> float | None:
        tab = t[table]
        v = parse_cell(tab["rows"][row][tab["columns"].index(col)])
        if v is None:
            return None
        sc = tab.get("scale", 1.0)
        return v * (sc[col.split(".")[-1]] if isinstance(sc, dict) else sc)

    def check(table: str, row: str, cols: dict[str, str], where: str) -> None:
        for a, b in (("ITAE", "IAE"), ("ITSE", "ISE")):
            num, den = val(table, row, cols[a]), val(table, row, cols[b])
            if num is not None and den and num / den < step_time:
                out.append(
                    {
                        "table": table,
                        "row": row,
                        "col": cols[a],
                        "check": f"{a} >= {step_time:g} s x {b}",
                        "detail": f"{where}: {a}/{b} = {num / den:.3g} s < {step_time:g} s",
                    }
                )

    for case in (2, 3):
        for c in t["5"]["columns"]:
            vals = {i: val("5", f"case{case}.{i}", c) for i in ("ISE", "ITSE", "ITAE", "IAE")}
            for a, b in (("ITAE", "IAE"), ("ITSE", "ISE")):
                if vals[a] is not None and vals[b] and vals[a] / vals[b] < step_time:
                    out.append(
                        {
                            "table": "5",
                            "row": f"case{case}",
                            "col": c,
                            "check": f"{a} >= {step_time:g} s x {b}",
                            "detail": f"{c}: {a}/{b} = {vals[a] / vals[b]:.3g} s",
                        }
                    )
    for row in t["6"]["rows"]:
        for ctrl in t["6"]["controllers"]:
            check("6", row, {i: f"{ctrl}.{i}" for i in ("ISE", "ITSE", "ITAE", "IAE")}, ctrl)
    inv = {"PI": "I"}
    for ctrl in t["6"]["controllers"]:
        for idx in ("ISE", "ITSE", "ITAE", "IAE"):
            a = val("5", f"case2.{idx}", inv.get(ctrl, ctrl))
            b = val("6", "nominal", f"{ctrl}.{idx}")
            if a is not None and b is not None and abs(a / b - 1) > 1e-9:
                out.append(
                    {
                        "table": "5/6",
                        "row": "case2/nominal",
                        "col": f"{ctrl}.{idx}",
                        "check": "Table 6 nominal == Table 5 Case 2",
                        "detail": f"Table 5 prints {a:.5g}, Table 6 prints {b:.5g}",
                    }
                )
    return out
