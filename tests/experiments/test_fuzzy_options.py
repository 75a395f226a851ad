from __future__ import annotations

from lfckit.experiments.fuzzy_options import fuzzy_options


def test_paper_default_operators_come_closest():
    opts = fuzzy_options()
    assert len(opts) == 32
    best = opts[0]
    assert (best.and_op, best.implication, best.aggregation, best.defuzz, best.derivative) == (
        "min",
        "min",
        "max",
        "centroid",
        "ideal",
    )
    assert best.worst < 0.02  # measured 1.3 % (ISE)
    assert opts[1].worst > 2 * best.worst  # the next best is clearly worse (7.5 %)
