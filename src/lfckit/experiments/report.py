"""``report.md`` and a self-contained ``report.html`` (figures embedded as base64 data URIs).

The report only reads a :class:`~lfckit.experiments.reproduce.Reproduction`.
"""

from __future__ import annotations

import base64
import html
import math
import re
from pathlib import Path
from typing import Any

from lfckit._io import atomic_write_text
from lfckit.experiments import paper as P
from lfckit.experiments import tables as T

__all__ = ["ASSUMPTIONS", "markdown_to_html", "table_markdown", "write_report"]

LEGEND = (
    "Cells: `lfckit / paper (ratio)` in the paper's column units; **bold** = deviates "
    "by more than 1 %; † = listed misprint (likely intended value in brackets; not "
    "counted); ‡ = automatic misprint candidate (off by a power of ten or a sign while "
    "the row agrees; not counted)."
)

_T6_ROW = {"nominal": "Nominal"}


def _row6(r: str) -> str:
    if r in _T6_ROW:
        return _T6_ROW[r]
    info = P.paper_tables()["tables"]["6"]["row_info"][r]
    return f"{info['param']}{info['area']} {info['variation']:+d} % ({info['value']} s)"


def table_markdown(k: str, cells: list[T.Cell]) -> str:
    """Markdown of one compared table (title, legend, wide table, misprint notes)."""
    t = P.paper_tables()["tables"][k]
    title = f"### Table {k}: {t['caption']}"
    if k == "4":
        body = T.cells_to_markdown(cells, col_label=T.table4_col_label, tuned=False)
        unit = "Δf in Hz, ΔPtie in pu, ts in s, IAE in 10⁻³ Hz·s (pu·s); window 0–30 s."
    elif k == "5":
        body = T.cells_to_markdown(cells)
        unit = (
            "J = Σ over Δf1, Δf2 (eqs. 30–33), SI units (Hz² s, Hz s …). Case 2 over "
            "0–50 s; Cases 3–5 use load profiles of our choice and are reported, not "
            "judged."
        )
    elif k == "6":
        body = T.cells_to_markdown(cells, row_label=_row6)
        unit = "ISE, ITSE in 10⁻⁶, ITAE, IAE in 10⁻³ (J over Δf1 + Δf2, 0–50 s)."
    else:
        body = T.cells_to_markdown(cells)
        unit = (
            "Final J of each run (ΣIAE(Δf) of the tuning problem); reported, not judged "
            "(a stochastic search on our reading of the tuning problem)."
        )
    s = T.summarize(cells)
    score = ""
    if s["n"]:
        score = (
            f"\n\nJudged cells: {s['ok']} of {s['n']} within 1 %; median deviation "
            f"{_pct(s['median_dev'])}, largest {_pct(s['max_dev'])}; {s['misprint']} "
            f"listed misprint(s), {s['candidate']} automatic candidate(s)."
        )
    notes = [
        f"- `{c.row} / {c.col}` printed `{c.printed}`: {c.note}"
        for c in cells
        if c.status in ("misprint", "candidate") or (c.note and c.status != "n/a")
    ]
    extra = ("\n\nNotes:\n" + "\n".join(notes)) if notes else ""
    return f"{title}\n\n{unit} {LEGEND}\n\n{body}{score}{extra}"


def _pct(v: float | None) -> str:
    return "—" if v is None else f"{100 * v:.2f} %"


def _g(v: float | None, d: int = 4) -> str:
    if v is None:
        return "—"
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    return f"{v:.{d}g}"


ASSUMPTIONS = [
    (
        "GDB model and width",
        "A dead zone on the governor input, total width 0.001 pu (±0.0005 pu): the paper's "
        "'GDB as 0.05' read as 0.05 %. Backlash and describing-function models exist in lfckit "
        "(`paper_two_area(gdb=...)`) but are not used.",
    ),
    (
        "GRC placement and whether it binds",
        "A rate limit on dPm/dt (turbine output) of ±0.1 pu/s: '10 % per minute' read per "
        "second. It never binds in Case 2 (see the channel activity table). The literal "
        "0.1/60 pu/s is reported separately (Literal reading).",
    ),
    (
        "Step time",
        "Every step load is applied at t = 1 s (Case 1 condition 1; the paper's "
        "ITAE/IAE ratios agree); indices integrate from t = 0, as eqs. 29–33 with t from 0.",
    ),
    (
        "Index windows",
        "Table 4: 0–30 s (its '30>' entries); Tables 5 and 6: 0–50 s for "
        "Case 2/6; Cases 3, 4: 0–50 s; Case 5: 0–100 s.",
    ),
    (
        "Settling band",
        "Absolute band 1e-5 (Hz for Δf, pu for ΔPtie), settling time = last "
        "time outside the band minus the step time; 'N.O' (no overshoot) = positive peak below "
        "the same band.",
    ),
    (
        "OS/US sign convention",
        "The paper's Table 4 'OS' column holds the negative peak and "
        "'US' the positive swing after the dip; we compare its OS with our undershoot (minimum) "
        "and its US with our overshoot (maximum).",
    ),
    (
        "'PI' = integral controller",
        "Tables 4 and 5 label the Table B.1 integral controller "
        "(Ki = 0.3, 0.2) 'PI'; our I controller reproduces that column.",
    ),
    (
        "Fuzzy operators and derivative",
        "Mamdani min (AND) / min (implication) / max "
        "(aggregation) / centroid defuzzification, 7 triangular MFs on [−1, 1] with 50 % "
        "overlap, Table A.1 rules; e = Ke·(−ACE), ė = Kde·(−dACE/dt) with the exact (ideal) "
        "derivative, both saturated to [−1, 1]; ΔPc = K_PI ∫u_f + K_PD u_f.",
    ),
    (
        "PID filter",
        "PID with a first-order derivative filter Kd·n·s/(s + n), n = 100 rad/s "
        "(Simulink's default).",
    ),
    (
        "CDM-OPT Ac/Bc from (τ, γ, K_B0)",
        "Ac = a2 s² + a1 s, Bc = b2 s² + b1 s + b0; Ac·D + Bc·N = P_target (degree 6) has 7 "
        "equations for 5 unknowns. The paper-faithful reading solves exactly the rows s⁰, s¹, "
        "s³, s⁵, s⁶ (drops s², s⁴): it reproduces Table 2 (a2 to its two printed digits, the "
        "rest within 0.2 %). The achieved P is therefore not the printed P_target (which is not "
        "even Hurwitz; see the coefficient diagram). The simulations use Table 2's printed Ac, "
        "Bc. Written as a filtered PID, the paper's CDM-OPT is Kp ≈ 6.11, Ki ≈ 10.10, "
        "Kd ≈ 3.40 s with a derivative-filter pole near −1450 rad/s (area 1).",
    ),
    (
        "Case 3–5 load profiles",
        "Our choice (the paper prints no numbers): "
        + " ".join(f"Case {k}: {v}" for k, v in P.ASSUMED_PROFILES.items()),
    ),
    (
        "Case 5 parameters",
        "Tg1 = Tg2 = 0.105 s, Tt1 = 0.785 s, Tt2 = 0.6 s as printed (the "
        "printed percentages, 31 %/66 %/95 %/38 %, do not all match Table 1; the absolute "
        "values are used).",
    ),
    (
        "Case 6 variations",
        "Table 6: one parameter of one area scaled by 1 ± 0.25, 1 ± 0.5 "
        "(the printed 'Value' column is that product). Figs. 9/10: Tg and Tt of both areas "
        "scaled together, all 5 × 5 combinations of 0, ±25 %, ±50 %.",
    ),
    (
        "Case 1 tuning problem",
        "As in `paper-tune-cdm-opt.toml` (and the PID/fuzzy files): "
        "two successive 1 % steps in both areas at 1 s and 30 s, horizon 60 s, J = IAE(Δf1) + "
        "IAE(Δf2) summed over the nominal system and Tg, Tt × 1.5; γ_i ∈ [0.01, 30], "
        "τ ∈ [0.1, 3] s, K_B0 ∈ [1, 60]; dt = 5 ms while tuning; study seed 2024 (run k of "
        "every optimizer starts from the same random stream). **Our addition, not the paper's:** "
        "a candidate whose controller high-frequency gain |Bc/Ac(j∞)| exceeds 1e4 (about twice "
        "the paper optimum's 4947) counts as failed (`max_hf_gain`); without it the optimizers "
        "drive Ac towards zero (gain ~3e7, a pole near −13 500 rad/s) and exploit the 5 ms "
        "integration error (J 0.0083 at 5 ms, 0.0104 at 1 ms). In the paper's design mode Ac and "
        "Bc both scale with K_B0, so J does not depend on K_B0 at all: two of the eight tuned "
        "variables are idle.",
    ),
    (
        "Integration",
        "Exact-linear-part exponential integrator (ETD2) of lfckit, dt = 2 ms "
        "for Cases 2–6 (the paper used MATLAB/Simulink).",
    ),
]


def _summary_md(rep: Any) -> str:
    lines = ["## Summary", ""]
    c = rep.cells
    if "5" in c:
        c2 = [x for x in c["5"] if x.row.startswith("case2")]
        s = T.summarize(c2)
        per = {}
        for x in c2:
            if x.ratio is not None:
                per.setdefault(x.col, []).append(abs(x.ratio - 1))
        lines.append(
            f"- **Case 2 / Table 5 reproduces**: {s['ok']} of {s['n']} J cells within 1 % "
            f"(largest deviation per controller: "
            + ", ".join(f"{k} {_pct(max(v))}" for k, v in per.items())
            + ")."
        )
    if "4" in c:
        s = T.summarize(c["4"])
        iae = [x for x in c["4"] if x.col.endswith("IAE") and x.counted]
        iae_ok = sum(x.status == "ok" for x in iae)
        lines.append(
            f"- **Table 4** (settling times, peaks, IAE, 0–30 s): {s['ok']} of {s['n']} "
            f"judged cells within 1 % (IAE columns {iae_ok} of {len(iae)}); "
            f"{s['misprint']} listed misprints and {s['candidate']} automatic candidates "
            "excluded. Deviations: "
            + (
                ", ".join(
                    f"{x.row} {x.col} ({_g(x.ours)} vs {x.printed})"
                    for x in c["4"]
                    if x.status == "dev"
                )
                or "none"
            )
            + "."
        )
    if "6" in c:
        s = T.summarize(c["6"])
        by: dict[str, list[float]] = {}
        big_rows = list(
            dict.fromkeys(
                _row6(x.row)
                for x in c["6"]
                if x.counted and x.ratio is not None and abs(x.ratio - 1) > 0.02
            )
        )
        for x in c["6"]:
            if x.counted and x.ratio is not None:
                by.setdefault(x.col.split(".")[0], []).append(abs(x.ratio - 1))
        lines.append(
            f"- **Table 6** (sensitivity, 17 rows × 3 controllers × 4 indices): {s['ok']} of "
            f"{s['n']} judged cells within 1 %, median deviation {_pct(s['median_dev'])}, "
            f"largest {_pct(s['max_dev'])} ("
            + ", ".join(f"{k}: max {_pct(max(v))}" for k, v in by.items())
            + "). Rows with cells "
            "off by more than 2 % (not reproduced): "
            + (", ".join(big_rows) or "none")
            + "; the fuzzy ISE/ITSE are ~1–1.3 % high in most rows."
        )
    if rep.case1 is not None:
        ours = rep.case1.table3()
        pj = rep.case1.paper_optimum_J
        if ours:
            pmin = {"GA": 0.03323, "PSO": 0.03184, "WCA": 0.03120}
            verdict = []
            for k, v in pmin.items():
                m = ours.get(k, {}).get("min")
                if m is not None:
                    verdict.append(f"{k} {_g(m)} vs {v} ({m / v:.2f}×)")
            better = [k for k, v in pmin.items() if ours.get(k, {}).get("min", math.inf) < v]
            wca_best = min(ours, key=lambda k: ours[k]["min"]) if ours else ""
            lines.append(
                "- **Case 1 / Table 3** is *not* reproduced number by number (a stochastic "
                "search on our reading of the tuning problem): our minima are "
                + ", ".join(verdict)
                + f". The paper's own CDM-OPT scores J = {_g(pj)} on our "
                "problem (inside the paper's Table 3 range, so the problem is plausibly the "
                "paper's). "
                + (
                    f"Ours beat the paper's minimum for {', '.join(better)}; "
                    if better
                    else "None of ours beats the paper's minimum; "
                )
                + f"the best optimizer here is {wca_best} (paper: WCA)."
                + (" **Quick mode**: a tiny budget, not a result." if rep.quick else "")
            )
    rel = _relative_rows(rep)
    if rel:
        lines.append(
            "- **Cases 3–5** (load profiles of our choice) do not match the paper's absolute "
            "numbers: ours/paper ranges "
            + "; ".join(f"Case {k} {lo:.2f}–{hi:.2f}" for k, (lo, hi) in _ratio_ranges(rep).items())
            + ". The ranking of the controllers is compared amplitude-free below."
        )
    lit = _literal_summary(rep)
    if lit:
        lines.append(f"- **Literal reading** (GRC 0.1/60 pu/s): {lit}")
    lines.append(
        f"- Misprints: {len(P.paper_tables()['misprints'])} listed with evidence "
        "(see Misprints); the paper's own numbers also fail "
        f"{len(T.paper_consistency())} internal consistency checks."
    )
    return "\n".join(lines)


def _ratio_ranges(rep: Any) -> dict[int, tuple[float, float]]:
    out: dict[int, list[float]] = {}
    for x in rep.cells.get("5", []):
        k = int(x.row.split(".")[0].removeprefix("case"))
        pv = _paper_value(x)
        if k != 2 and x.ours is not None and pv:
            out.setdefault(k, []).append(x.ours / pv)
    return {k: (min(v), max(v)) for k, v in out.items()}


def _paper_value(x: T.Cell) -> float | None:
    """The paper's number of a cell, the likely intended one for a listed misprint."""
    if x.status == "misprint":
        v = P.parse_cell(x.intended) if x.intended and x.ratio_intended is not None else None
        return None if v is None else v * x.scale
    return x.paper


def _relative_rows(rep: Any) -> list[str]:
    """Amplitude-free comparison: each controller's J relative to CDM-OPT's, ours vs paper."""
    rows = []
    cells = rep.cells.get("5", [])
    for k in (3, 4, 5):
        for idx in ("ISE", "IAE"):
            d = {x.col: x for x in cells if x.row == f"case{k}.{idx}"}
            if not d or d["CDM-OPT"].ours is None:
                continue
            base_o, base_p = d["CDM-OPT"].ours, d["CDM-OPT"].paper
            parts = []
            for col in ("PID", "Fuzzy", "CDM", "PI"):
                x = d[col]
                pv = _paper_value(x)
                parts.append(f"{x.ours / base_o:.2f} / " + (f"{pv / base_p:.2f}" if pv else "—"))
            order_o = sorted(d, key=lambda c: d[c].ours)
            order_p = sorted(d, key=lambda c: _paper_value(d[c]) or math.inf)
            rows.append(
                f"| Case {k} | {idx} | "
                + " | ".join(parts)
                + f" | {' < '.join(order_o)} | {' < '.join(order_p)} |"
            )
    return rows


def _literal_summary(rep: Any) -> str:
    from lfckit.experiments.reproduce import literal_rows

    rows = [r for r in literal_rows(rep) if r["case"] == 2]
    if not rows:
        return ""
    parts = []
    for r in rows:
        osc = (
            f"Δf1 swings ±{_g(r.get('amp_df1_200s'), 3)} Hz at 200 s, growing"
            if r.get("growing_200s")
            else f"Δf1 amplitude {_g(r.get('amp_df1_200s'), 3)} Hz at 200 s, not growing"
        )
        parts.append(
            f"{r['controller']} J {_g(r['J_IAE_literal'], 3)} vs {_g(r['J_IAE_paper'], 3)} ({osc})"
        )
    return (
        "the GRC binds almost the whole run and Case 2 turns into a slow, growing "
        "oscillation for every controller with integral windup: "
        + "; ".join(parts)
        + ". The paper's responses (settling in 4–10 s) cannot come from this reading."
    )


def _case1_md(rep: Any, figs: dict[str, str]) -> str:
    out = ["## Case 1: convergence of the optimization techniques (Table 3, Fig. 4)", ""]
    c1 = rep.case1
    if c1 is None:
        return ""
    from lfckit.experiments.case1 import FULL, QUICK

    b = QUICK if rep.quick else FULL
    out.append(
        f"Study: GA, PSO, WCA × {b['runs']} runs, population {b['pop']}, {b['iters']} "
        f"iterations{' (**--quick**: a smoke-test budget)' if rep.quick else ''}; executor "
        f"{rep.executor}; wall time {rep.timings.get('case1', math.nan):.1f} s. J of the "
        f"paper's Table 2 CDM-OPT on the same problem: **{_g(c1.paper_optimum_J)}**."
    )
    out.append("")
    if "3" in rep.cells:
        out.append(table_markdown("3", rep.cells["3"]))
        out.append("")
        t3 = c1.table3()
        out.append(
            "Mean wall time per run: "
            + ", ".join(f"{k} {v['mean_time_s']:.1f} s" for k, v in t3.items())
            + "."
        )
        out.append("")
        from lfckit.experiments.case1 import penalty_stats

        ps = penalty_stats(c1.studies["cdm-opt"])
        out.append(
            "Failed candidates (CDM design impossible, gain above the cap, or closed loop "
            "diverging) get a finite penalty graded by how badly they fail (4.8e5 … 9.6e5: "
            "later divergence and a smaller gain excess cost less), so a population with no "
            "stable member still has a direction; a run that never finds a stable candidate "
            "would end there and dominate max, mean and std (with a constant penalty the GA "
            "lost 2 of 10 runs so). Runs ending at a penalty / share of penalised "
            "evaluations: "
            + ", ".join(
                f"{k} {int(v['runs_at_penalty'])} of {int(v['runs'])} / "
                f"{100 * v['penalized_share']:.0f} %"
                for k, v in ps.items()
            )
            + ". The min column is the meaningful comparison."
        )
        out.append("")
    out += _fig(figs, "fig4_convergence.png")
    if rep.tuned_info:
        out += [
            "### Our tuning (best WCA run of each study)",
            "",
            "| controller | J (tuning problem) | run | parameters |",
            "|---|---|---|---|",
        ]
        for k, v in rep.tuned_info.items():
            params = ", ".join(f"{n} = {x:.4g}" for n, x in v["x"].items())
            out.append(f"| {k} | {v['J']:.5g} | {v['run']} | {params} |")
        out.append("")
        cdm = rep.tuned_info.get("CDM-OPT")
        if cdm is not None:
            from lfckit.cdm import as_filtered_pid

            tc = cdm["controller"]
            fp = [as_filtered_pid(tc.ac[i], tc.bc[i]) for i in range(2)]
            out.append(
                "lfckit's CDM-OPT as a filtered PID: "
                + "; ".join(
                    f"area {i + 1}: Kp {f.Kp:.3g}, Ki {f.Ki:.3g}, Kd {f.Kd:.3g} s, pole "
                    f"{f.pole:.4g} rad/s"
                    for i, f in enumerate(fp)
                )
                + "."
            )
            out.append("")
    return "\n".join(out)


def _fig(figs: dict[str, str], name: str) -> list[str]:
    if name not in figs:
        return []
    return [f"![{figs[name]}]({name})", "", f"*{figs[name]}*", ""]


def _tuned_table5(rep: Any) -> str:
    cells = [x for x in rep.cells.get("5", []) if x.tuned is not None]
    if not cells:
        return ""
    lines = [
        "### Our tuning on Table 5",
        "",
        "J of lfckit's WCA-tuned controllers (same cases, same windows) beside the "
        "paper's printed controller simulated by lfckit.",
        "",
        "| row | controller | paper's controller (lfckit) | lfckit-tuned | paper |",
        "|---|---|---|---|---|",
    ]
    for x in cells:
        lines.append(f"| {x.row} | {x.col} | {_g(x.ours)} | {_g(x.tuned)} | {x.printed} |")
    return "\n".join(lines)


def _channel_md(rep: Any) -> str:
    lines = [
        "## GRC and GDB activity",
        "",
        "Seconds each nonlinear channel was active (GRC: rate limit binding; GDB: input "
        "inside the dead band), per case and controller. Every run (Table 6 rows, Fig. 9 "
        "grid, tuned controllers) is in `channel_activity.csv`.",
        "",
        "| reading | case | controller | GRC1 | GRC2 | GDB1 | GDB2 | horizon |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for group in (rep.paper, rep.literal):
        for c, cr in group.items():
            for name, r in cr.results.items():
                a = r.channel_activity()

                def g(prefix: str, a: dict[str, float] = a) -> str:
                    v = [s for k, s in a.items() if k.startswith(prefix)]
                    return f"{v[0]:.2f}" if v else "—"

                lines.append(
                    f"| {cr.reading} | {c} | {name} | {g('grc1')} | {g('grc2')} | "
                    f"{g('gdb1')} | {g('gdb2')} | {r.t_end:g} s |"
                )
    return "\n".join(lines)


def _literal_md(rep: Any, figs: dict[str, str]) -> str:
    from lfckit.experiments.reproduce import literal_rows

    rows = literal_rows(rep)
    if not rows:
        return ""
    out = [
        "## Literal reading",
        "",
        "The paper states 'GRC … 10 % per minute'. Read literally (0.1/60 pu/s on dPm/dt) "
        "the turbines can ramp only 0.00167 pu/s: a 0.01 pu step needs 6 s of ramping, the "
        "integral actions wind up and Case 2 becomes a slow oscillation whose half-period "
        "and amplitude grow from swing to swing (not a stationary limit cycle). The "
        "oscillation columns are measured on Δf1: amplitude = half the peak-to-peak over "
        "the last 20 s (50 s run) or the last 50 s (200 s run), period = time between the "
        "last two upward zero crossings, growing = last complete half-swing > 1.05 × the "
        "one before. The 'paper' reading J is shown beside it.",
        "",
        "| case | controller | J IAE paper reading | J IAE literal | GRC s, both areas "
        "(paper) | GRC s (literal) | GDB s, both areas (literal) | Δf1 ampl. last 20 s "
        "(Hz) | period (s) | Δf1 "
        "ampl. at 200 s (Hz) | period 200 s (s) | growing | half-periods 200 s (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        out.append(
            f"| {r['case']} | {r['controller']} | {_g(r['J_IAE_paper'])} | "
            f"{_g(r['J_IAE_literal'])} | {r['grc_s_paper']:.2f} | {r['grc_s_literal']:.2f} | "
            f"{r['gdb_s_literal']:.2f} | {_g(r.get('amp_df1_last20s'), 3)} | "
            f"{_g(r.get('period_df1_s'), 3)} | {_g(r.get('amp_df1_200s'), 3)} | "
            f"{_g(r.get('period_df1_200s'), 3)} | {r.get('growing_200s', '')} | "
            f"{r.get('half_periods_200s', '')} |"
        )
    out.append("")
    out += _fig(figs, "fig_literal_case2.png")
    return "\n".join(out)


def _misprints_md() -> str:
    lines = [
        "## Misprints",
        "",
        "Listed once in `lfckit/experiments/data/paper_tables.json` (`misprints`), kept "
        "as printed in the transcription, flagged in the tables (†), never counted as a "
        "failure of the reproduction.",
        "",
        "| table | cell | printed | likely | kind | evidence |",
        "|---|---|---|---|---|---|",
    ]
    for m in P.paper_tables()["misprints"]:
        lines.append(
            f"| {m['table']} | {m['row']} / {m['col']} | `{m['printed']}` | "
            f"`{m['likely']}` | {m['kind']} | {m['evidence']} |"
        )
    cons = T.paper_consistency()
    lines += [
        "",
        "Internal consistency checks of the paper's numbers (no simulation): "
        "ITAE ≥ 1 s × IAE and ITSE ≥ 1 s × ISE when the error starts with the step at "
        "1 s; Table 6's nominal row equals Table 5's Case 2.",
        "",
    ]
    lines += [
        f"- Table {c['table']}, {c['row']} / {c['col']}: {c['check']} fails ({c['detail']})"
        for c in cons
    ] or ["- all pass"]
    return "\n".join(lines)


def _cases_md(rep: Any, figs: dict[str, str]) -> str:
    out = []
    pc = P.paper_cases()
    if 2 in rep.paper:
        out += [
            "## Case 2: step load demand change in area 1 (Tables 4, 5, Fig. 5)",
            "",
            f"Profile: {pc[2].profile}. Five controllers of the paper (Tables 2, A.2, "
            "B.1), simulated in one batch.",
            "",
        ]
        if "4" in rep.cells:
            out += [table_markdown("4", rep.cells["4"]), ""]
        out += _fig(figs, "fig5_case2.png")
    if "5" in rep.cells:
        out += ["## Table 5: Cases 2–5", "", table_markdown("5", rep.cells["5"]), ""]
        rel = _relative_rows(rep)
        if rel:
            out += [
                "### Cases 3–5 without the amplitude of our profile",
                "",
                "Each controller's J divided by CDM-OPT's J in the same case (ours / "
                "paper's), and the ranking, best first. These ratios do not depend on "
                "the load amplitude (ISE scales with its square for every controller "
                "alike), so they test the relative performance the paper claims.",
                "",
                "| case | index | PID | Fuzzy | CDM | I ('PI') | ranking lfckit | ranking paper |",
                "|---|---|---|---|---|---|---|---|",
                *rel,
                "",
            ]
        t5 = _tuned_table5(rep)
        if t5:
            out += [t5, ""]
    for c, n in ((3, 6), (4, 7), (5, 8)):
        if c in rep.paper:
            out += [
                f"## Case {c}: {pc[c].title} (Fig. {n})",
                "",
                f"Load profile (**our choice**, the paper gives no numbers): {pc[c].profile}",
                "",
            ]
            out += _fig(figs, f"fig{n}_case{c}.png")
    if "6" in rep.cells:
        out += [
            "## Case 6: sensitivity analysis (Table 6, Figs. 9, 10)",
            "",
            table_markdown("6", rep.cells["6"]),
            "",
        ]
        out += _fig(figs, "fig9_sensitivity.png")
        out += _fig(figs, "fig10_robustness.png")
    return "\n".join(out)


def _cdm_md(figs: dict[str, str]) -> str:
    from lfckit.cdm import as_filtered_pid

    c = P.paper_controllers()["CDM-OPT"]
    fp = [as_filtered_pid(c.ac[i], c.bc[i]) for i in range(2)]
    lines = [
        "## The CDM-OPT controller and the fuzzy surface",
        "",
        "The paper's CDM-OPT written as a filtered PID (Kp + Ki/s + Kd s/(1 + s/|p|)): "
        + "; ".join(
            f"area {i + 1}: Kp {f.Kp:.3g}, Ki {f.Ki:.3g}, Kd {f.Kd:.3g} s, pole {f.pole:.4g} rad/s"
            for i, f in enumerate(fp)
        )
        + ".",
        "",
    ]
    lines += _fig(figs, "fig_cdm_coefficient_diagram.png")
    lines += _fig(figs, "fig_fuzzy_surface.png")
    return "\n".join(lines)


def _fuzzy_options_md() -> str:
    from lfckit.experiments.fuzzy_options import fuzzy_options

    opts = fuzzy_options()
    keys = list(opts[0].deviations)
    lines = [
        "## Fuzzy inference options against the paper's fuzzy rows",
        "",
        "The paper names no operators and no derivative. Every option set lfckit offers, "
        "simulated with the Table A.2 gains on Case 2, deviation from the paper "
        "(ours/paper − 1), best first; nothing is fitted. The default (Mamdani min/min/"
        "max/centroid, ideal derivative) is the one used everywhere else.",
        "",
        "| AND | implication | aggregation | defuzzification | derivative | "
        + " | ".join(keys)
        + " | worst |",
        "|" + "---|" * (6 + len(keys)),
    ]
    for o in opts:
        cells = " | ".join(
            "diverges" if o.worst == float("inf") else f"{o.deviations[k]:+.1%}" for k in keys
        )
        worst = "—" if o.worst == float("inf") else f"{o.worst:.1%}"
        lines.append(
            f"| {o.and_op} | {o.implication} | {o.aggregation} | {o.defuzz} | "
            f"{o.derivative} | {cells} | {worst} |"
        )
    return "\n".join(lines)


def _timing_md(rep: Any) -> str:
    la = rep.load_average
    load = f"load average at start {la[0]:.2f}, {la[1]:.2f}, {la[2]:.2f}" if la else ""
    parts = ", ".join(f"{k} {v:.1f} s" for k, v in rep.timings.items())
    return "\n".join(
        [
            "## Run",
            "",
            f"Cases {list(rep.cases)}, quick = {rep.quick}; {load}.",
            f"Wall times: {parts} (Case 1 runs in worker processes while Cases 2–6 "
            "run in the main process).",
            *[f"- {n}" for n in rep.notes],
        ]
    )


def build_markdown(rep: Any) -> str:
    """The whole report as Markdown (figures referenced by file name)."""
    figs = rep.figures
    parts = [
        "# lfckit reproduction of Heidary & Rastegar (CDM-OPT load frequency control)",
        "",
        "Paper: " + P.paper_tables()["source"] + ".",
        "",
        _summary_md(rep),
        "",
    ]
    if rep.case1 is not None:
        parts += [_case1_md(rep, figs), ""]
    parts += [_cases_md(rep, figs), "", _cdm_md(figs), ""]
    if 2 in rep.cases:
        parts += [_fuzzy_options_md(), ""]
    parts += [
        _misprints_md(),
        "",
        _channel_md(rep),
        "",
        _literal_md(rep, figs),
        "",
        "## Assumptions",
        "",
        "Every reading the paper leaves open, and the one used:",
        "",
    ]
    parts += [f"- **{k}**: {v}" for k, v in ASSUMPTIONS]
    parts += ["", _timing_md(rep), ""]
    return "\n".join(parts)


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1250px;
margin:2em auto;padding:0 1em;line-height:1.45;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:12px}
th,td{border:1px solid #ccc;padding:3px 6px;text-align:left;vertical-align:top}
th{background:#f0f0f0}tr:nth-child(even) td{background:#fafafa}
img{max-width:100%;border:1px solid #ddd}code{background:#f4f4f4;padding:0 3px}
h1{border-bottom:2px solid #444}h2{border-bottom:1px solid #bbb;margin-top:2em}
"""


def markdown_to_html(md: str, base: Path, *, title: str = "lfckit reproduction") -> str:
    """Render Markdown to one self-contained HTML page: every ``<img src=file.png>`` becomes a
    ``data:image/png;base64,…`` URI read from ``base / file``."""
    from markdown_it import MarkdownIt

    body = MarkdownIt("commonmark", {"html": True}).enable("table").render(md)

    def embed(m: re.Match[str]) -> str:
        src = html.unescape(m.group(1))
        data = base64.b64encode((base / src).read_bytes()).decode("ascii")
        return f'src="data:image/png;base64,{data}"'

    body = re.sub(r'src="([^"]+\.png)"', embed, body)
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head>\n<body>\n"
        f"{body}</body></html>\n"
    )


def write_report(rep: Any) -> None:
    """Write ``report.md`` and ``report.html`` into ``rep.out``."""
    md = build_markdown(rep)
    atomic_write_text(rep.out / "report.md", md)
    atomic_write_text(rep.out / "report.html", markdown_to_html(md, rep.out))
