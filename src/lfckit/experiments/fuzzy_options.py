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

from lfckit.control.spec import FuzzyPIPDController
from lfckit.sim.scenario import LoadStep, Scenario
from lfckit.sim.simulate import Member, simulate_members
from lfckit.system.presets import paper_two_area

__all__ = ["FuzzyOption", "fuzzy_options"]

#: Table 5 Case 2 (fuzzy) and Table 4 Δf1/Δf2 IAE (fuzzy)
PAPER_J = {"ISE": 23.37e-6, "ITSE": 32.06e-6, "ITAE": 12.97e-3, "IAE": 6.887e-3}
PAPER_T4 = {"df1": 3.631e-3, "df2": 3.246e-3}
GAINS = dict(ke=[0.7514, 0.4311], kde=[0.3033, 0.3074], kpi=[3.3655, 6.0457], kpd=[2.1726, 7.9261])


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
    sc = Scenario(t_end=50.0, dt=0.002, loads=[LoadStep(area=1, size=0.01, at=1.0)])
    system = paper_two_area()
    ctrls = [
        FuzzyPIPDController(**GAINS, and_op=a, implication=i, aggregation=g, defuzz=d, derivative=r)
        for a, i, g, d, r in grid
    ]
    res = simulate_members(
        [Member(system, c, sc) for c in ctrls],
        windows=[(0, 50), (0, 30)],
        store=False,
        signals=["df1", "df2"],
    )
    out = []
    for (a, i, g, d, r), rr in zip(grid, res, strict=True):
        if not rr.success:
            dev = {k: float("inf") for k in (*PAPER_J, *PAPER_T4)}
        else:
            j = rr.J(0)
            dev = {k: j[k] / v - 1 for k, v in PAPER_J.items()}
            dev |= {f"T4 {s} IAE": rr.indices(s, 1)["IAE"] / v - 1 for s, v in PAPER_T4.items()}
        out.append(FuzzyOption(a, i, g, d, r, dev, max(abs(x) for x in dev.values())))
    return sorted(out, key=lambda o: o.worst)
