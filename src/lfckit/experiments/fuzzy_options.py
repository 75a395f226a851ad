"""Which fuzzy inference options come closest to the paper's fuzzy rows (Case 2)?

The paper does not say which operators or which derivative its fuzzy PI-PD uses. We simulate
every combination lfckit offers — AND (min, product) × implication (min, product) ×
aggregation (max, sum) × defuzzification (centroid, centre-average) × derivative (ideal,
filtered n = 100) — with the gains of Table A.2, in one batch, and compare each with Table 5
(J over 0–50 s) and the Δf IAE cells of Table 4 (0–30 s). Nothing is fitted: every option set
is reported, sorted by its worst deviation.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from lfckit.experiments.paper import cell_value, paper_cases, paper_controllers, paper_system
from lfckit.sim.simulate import Member, simulate_members

__all__ = ["FuzzyOption", "fuzzy_options", "options_table", "paper_targets"]

_INDICES = ("ISE", "ITSE", "ITAE", "IAE")
_SIGNALS = ("df1", "df2")


def paper_targets() -> tuple[dict[str, float], dict[str, float]]:
    """The paper's fuzzy numbers compared with: Table 5 Case 2 J per index and Table 4 IAE of
    Δf1 and Δf2 (SI units, read from ``data/paper_tables.json``)."""
    j = {k: cell_value("5", f"case2.{k}", "Fuzzy") for k in _INDICES}
    t4 = {s: cell_value("4", "Fuzzy", f"{s}.IAE") for s in _SIGNALS}
    return j, t4


@dataclass(frozen=True)
class FuzzyOption:
    """One option set and its relative deviations from the paper (ours/paper − 1)."""

    and_op: str
    implication: str
    aggregation: str
    defuzz: str
    derivative: str
    deviations: dict[str, float]
    worst: float


def fuzzy_options() -> list[FuzzyOption]:
    """Every option set, best first (smallest worst deviation); unstable sets last."""
    grid = list(
        itertools.product(
            ["min", "prod"],
            ["min", "prod"],
            ["max", "sum"],
            ["centroid", "centre-average"],
            ["ideal", "filtered"],
        )
    )
    case2 = paper_cases()[2]
    sc = case2.scenario
    j_window = case2.windows[case2.table_window]  # Table 5
    t4_window = case2.windows[0]  # Table 4
    system = paper_system()
    base = paper_controllers()["Fuzzy"]
    paper_j, paper_t4 = paper_targets()
    ctrls = [
        type(base).model_validate(
            base.model_dump() | dict(and_op=a, implication=i, aggregation=g, defuzz=d, derivative=r)
        )
        for a, i, g, d, r in grid
    ]
    res = simulate_members(
        [Member(system, c, sc) for c in ctrls],
        windows=[j_window, t4_window],
        store=False,
        signals=list(_SIGNALS),
    )
    out = []
    for (a, i, g, d, r), rr in zip(grid, res, strict=True):
        if not rr.success:
            dev = {k: float("inf") for k in (*paper_j, *(f"T4 {s} IAE" for s in paper_t4))}
        else:
            j = rr.J(0)
            dev = {k: j[k] / v - 1 for k, v in paper_j.items()}
            dev |= {f"T4 {s} IAE": rr.indices(s, 1)["IAE"] / v - 1 for s, v in paper_t4.items()}
        out.append(FuzzyOption(a, i, g, d, r, dev, max(abs(x) for x in dev.values())))
    return sorted(out, key=lambda o: o.worst)


def options_table(opts: list[FuzzyOption]) -> list[str]:
    """Markdown table lines: the options and their deviations (``diverges`` when unstable)."""
    keys = list(opts[0].deviations)
    lines = [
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
    return lines
