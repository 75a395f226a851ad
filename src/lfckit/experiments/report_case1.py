"""The report's Case 1: its summary line, the Table 3 section, the optimizer comparison and the
tuned controllers (with the parameters that ended on a search bound).

The optimizers are judged by :func:`lfckit.experiments.verdict.compare_optimizers` (median,
mean, rank tests), the bounds by :func:`lfckit.experiments.verdict.on_bounds`; this module only
words their outcome. Every number is formatted from them, none is typed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from lfckit.experiments import paper as P
from lfckit.experiments import tables as T
from lfckit.experiments.case1 import FULL, QUICK, penalty_stats
from lfckit.experiments.markdown import facts_of, fig_md
from lfckit.experiments.model import Reproduction
from lfckit.experiments.prose import g as _g
from lfckit.experiments.prose import sci
from lfckit.experiments.table3 import optimizer_label
from lfckit.experiments.verdict import (
    BOUND_RTOL,
    Bound,
    OptimizerComparison,
    compare_optimizers,
    on_bounds,
)

__all__ = [
    "bounds_of",
    "case1_md",
    "case1_summary",
    "comparison_text",
    "final_values",
]


def final_values(study: Any) -> dict[str, list[float]]:
    """Final J of every finished run of ``study``, per optimizer (paper labels, spec order)."""
    out: dict[str, list[float]] = {}
    for rec in study.records:
        out.setdefault(optimizer_label(rec.optimizer), []).append(float(rec.fun))
    return out


def _p(v: float) -> str:
    return _g(v, 2) if v >= 0.01 else sci(v)


def _stats(c: OptimizerComparison) -> str:
    return (
        "medians "
        + ", ".join(f"{k} {_g(v)}" for k, v in c.median.items())
        + "; means "
        + ", ".join(f"{k} {_g(v)}" for k, v in c.mean.items())
    )


def comparison_text(c: OptimizerComparison) -> str:
    """The verdict on the optimizers in words: the winner, or that there is no significant
    difference, with the tests, their p-values and the significance level.

    Parameters
    ----------
    c : OptimizerComparison

    Returns
    -------
    str
        One sentence (ending with a full stop).
    """
    a = f"α = {c.alpha:g}"
    runs = sorted(set(c.runs.values()))
    n = f"{runs[0]}" if len(runs) == 1 else "–".join(str(r) for r in (runs[0], runs[-1]))
    test = "Kruskal–Wallis over the final J of all runs"
    if len(c.runs) < 2:
        return f"only {c.best} ran, so there is nothing to compare ({_stats(c)})."
    if math.isnan(c.kruskal_p):
        return (
            f"no optimizer is better: the final J of all runs are equal ({_stats(c)}; "
            f"{n} runs each)."
        )
    if c.winner is not None:
        pair = ", ".join(f"{k} p = {_p(v)}" for k, v in c.pairwise_p.items())
        return (
            f"judged by the distribution of the final J over the runs ({n} each), {c.winner} "
            f"is significantly best ({_stats(c)}; {test} p = {_p(c.kruskal_p)}, two-sided "
            f"Mann–Whitney U of {c.winner} against {pair}, Holm-corrected, {a})."
        )
    if c.kruskal_p >= c.alpha:
        why = f"{test} p = {_p(c.kruskal_p)} ≥ {a}"
    else:
        weak = ", ".join(f"{k} p = {_p(v)}" for k, v in c.pairwise_p.items() if v >= c.alpha)
        why = (
            f"{test} p = {_p(c.kruskal_p)} < {a}, but two-sided Mann–Whitney U of {c.best} "
            f"against {weak} (Holm-corrected) is not below {a}"
        )
    return (
        f"the difference between the optimizers is not significant ({why}; {_stats(c)}; {n} "
        f"runs each): no optimizer is named best, the lowest median is {c.best}'s."
    )


def bounds_of(rep: Reproduction) -> dict[str, list[Bound]]:
    """The tuned parameters of each lfckit-tuned controller that sit on a search bound."""
    sb = facts_of(rep).search_bounds
    out = {}
    for k, v in rep.tuned_info.items():
        hit = on_bounds(v["x"], sb.get(k, {}))
        if hit:
            out[k] = hit
    return out


def _bound_list(hits: Sequence[Bound]) -> str:
    return ", ".join(
        f"{b.name} = {_g(b.value)} ({b.side} bound of [{_g(b.lower)}, {_g(b.upper)}])" for b in hits
    )


def bounds_summary(rep: Reproduction) -> str:
    """The summary line on tuned optima at their search bounds ('' when there is none)."""
    hits = bounds_of(rep)
    if not hits:
        return ""
    return (
        "- **Tuned optima on a search bound** (within "
        f"{sci(BOUND_RTOL)} of the range): "
        + "; ".join(f"{k} {_bound_list(v)}" for k, v in hits.items())
        + ". The search range, not the tuning problem, stopped these parameters: a wider "
        "range may give a lower J."
    )


def case1_summary(rep: Reproduction) -> str:
    """The Case 1 line of the report's summary ('' without Case 1 results)."""
    if rep.case1 is None:
        return ""
    ours = rep.case1.table3()
    pj = rep.case1.paper_optimum_J
    if not ours:
        return ""
    t3 = P.paper_tables()["tables"]["3"]
    pmin = {k: P.cell_value("3", k, "min") for k in t3["rows"]}
    printed = [P.cell_value("3", k, col) for k in t3["rows"] for col in ("min", "max")]
    inside = min(printed) <= pj <= max(printed)
    paper_best = min(pmin, key=lambda k: pmin[k])
    verdict = []
    for k, v in pmin.items():
        m = ours.get(k, {}).get("min")
        if m is not None:
            verdict.append(f"{k} {_g(m)} vs {v} ({m / v:.2f}×)")
    better = [k for k, v in pmin.items() if ours.get(k, {}).get("min", math.inf) < v]
    cmp = compare_optimizers(final_values(rep.case1.studies["cdm-opt"]))
    return (
        "- **Case 1 / Table 3** is *not* reproduced number by number (a stochastic "
        "search on our reading of the tuning problem): our minima are "
        + ", ".join(verdict)
        + f". The paper's own CDM-OPT scores J = {_g(pj)} on our problem "
        + (
            "(inside the paper's Table 3 range, so the problem is plausibly the paper's). "
            if inside
            else "(outside the paper's Table 3 range: the problem is likely not the paper's). "
        )
        + (
            f"Ours beat the paper's minimum for {', '.join(better)}; "
            if better
            else "None of ours beats the paper's minimum; "
        )
        + comparison_text(cmp).removesuffix(".")
        + f" (the paper's lowest minimum: {paper_best})."
        + (" **Quick mode**: a tiny budget, not a result." if rep.quick else "")
    )


def _tuned_md(rep: Reproduction) -> list[str]:
    if not rep.tuned_info:
        return []
    hits = bounds_of(rep)
    out = [
        "### Our tuning (best WCA run of each study)",
        "",
        "Parameters within "
        f"{sci(BOUND_RTOL)} × (upper − lower) of a bound of their search range are listed "
        "as on the bound: the range, not the problem, stopped them.",
        "",
        "| controller | J (tuning problem) | run | parameters | on a search bound |",
        "|---|---|---|---|---|",
    ]
    for k, v in rep.tuned_info.items():
        params = ", ".join(f"{n} = {_g(x)}" for n, x in v["x"].items())
        out.append(
            f"| {k} | {_g(v['J'])} | {v['run']} | {params} | "
            f"{_bound_list(hits.get(k, [])) or 'none'} |"
        )
    out.append("")
    cdm = rep.tuned_info.get("CDM-OPT")
    if cdm is not None and cdm.get("filtered_pid"):
        fp = cdm["filtered_pid"]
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
    return out


def case1_md(rep: Reproduction, figs: Mapping[str, str], executor: str = "") -> str:
    """The Case 1 section: study budget, Table 3, the optimizer comparison, Fig. 4 and the
    tuned controllers ('' without Case 1 results)."""
    c1 = rep.case1
    if c1 is None:
        return ""
    out = ["## Case 1: convergence of the optimization techniques (Table 3, Fig. 4)", ""]
    b = QUICK if rep.quick else FULL
    optimizers = ", ".join(c1.table3()) or "—"
    seed = facts_of(rep).tuning
    seed_text = "" if seed is None else f", root seed {seed.seed}"
    out.append(
        f"Study: {optimizers} × {b['runs']} runs, population {b['pop']}, {b['iters']} "
        f"iterations{seed_text}{' (**--quick**: a smoke-test budget)' if rep.quick else ''}; "
        f"executor {rep.executor}; wall time {rep.timings.get('case1', math.nan):.1f} s. J of "
        f"the paper's Table 2 CDM-OPT on the same problem: **{_g(c1.paper_optimum_J)}**."
    )
    out.append("")
    if "3" in rep.cells:
        out.append(T.table_markdown("3", rep.cells["3"]))
        out.append("")
        t3 = c1.table3()
        out.append(
            "Mean wall time per run: "
            + ", ".join(f"{k} {v['mean_time_s']:.1f} s" for k, v in t3.items())
            + "."
        )
        out.append("")
        ps = penalty_stats(c1.studies["cdm-opt"])
        tf = facts_of(rep).tuning
        rng = "" if tf is None else f"{sci(tf.penalty[0])} … {sci(tf.penalty[1])}: "
        out.append(
            "Failed candidates (CDM design impossible, gain above the cap, or closed loop "
            f"diverging) get a finite penalty graded by how badly they fail ({rng}"
            "later divergence and a smaller gain excess cost less), so a population with no "
            "stable member still has a direction; a run that never finds a stable candidate "
            "would end there and dominate max, mean and std (with a constant penalty a "
            "population without a stable member has no direction at all). Runs ending at a "
            "penalty / share of penalised evaluations: "
            + ", ".join(
                f"{k} {int(v['runs_at_penalty'])} of {int(v['runs'])} / "
                f"{100 * v['penalized_share']:.0f} %"
                for k, v in ps.items()
            )
            + ". Neither the min (one lucky run) nor the mean (one run at a penalty) alone "
            "ranks the optimizers."
        )
        out.append("")
        cmp = compare_optimizers(final_values(c1.studies["cdm-opt"]))
        text = comparison_text(cmp)
        out += [f"**Which optimizer is better**: {text}", ""]
    out += fig_md(dict(figs), "fig4_convergence.png")
    out += _tuned_md(rep)
    return "\n".join(out)
