"""The independent reference's own building blocks (tests/reference_model.py), checked alone.

The reference must share no code with lfckit's assembly; its realisation, unit transfer
functions and fuzzy inference are checked here against polynomials evaluated directly,
closed forms and scikit-fuzzy.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import reference_model as rm


def test_reference_imports_nothing_of_lfckit():
    tree = ast.parse(Path(rm.__file__).read_text(encoding="utf-8"))
    mods = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    mods += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert mods and not [m for m in mods if m.split(".")[0] == "lfckit"]


@pytest.mark.parametrize(
    ("num", "den"),
    [
        ([1.0], [0.08, 1.0]),
        ([-0.3, -0.2], [1.0, 0.0]),
        ([-6.9261, -12.4314, -20.5126], [0.0014, 2.0318, 0.0]),  # the paper's CDM area 1
        ([3.0, -1.0, 2.0, 0.5], [2.0, 1.0, 4.0, 3.0]),  # proper, D != 0
        ([0.0, 0.0, 1.0, 1.0], [0.2, 1.1, 1.3, 1.0]),  # leading zeros of num
        ([2.5], [4.0]),  # a static gain
    ],
)
def test_phase_variable_realises_the_transfer_function(num, den):
    blk = rm.Siso.tf(num, den)
    assert blk.n == len(np.trim_zeros(np.asarray(den), "f")) - 1
    for s in (0.37j, 1.0 + 2.0j, 10.0j, -0.5 + 30.0j):
        want = np.polyval(num, s) / np.polyval(den, s)
        assert blk.response(s) == pytest.approx(want, rel=1e-12)


def test_unit_factors_have_the_textbook_static_gains_and_zeros():
    p = SimpleNamespace(
        R=2.4, Tg=0.2, Tt=0.3, Kr=0.3, Tr=5.0, Rt=13.8, Tw=1.0, X=0.6, Y=1.0, b=0.05, c=2.0,
        T_F=0.23, T_CR=0.01, T_CD=0.2, gdb=None,
    )  # fmt: skip
    gains = {"thermal": 1.0, "reheat": 1.0, "hydro": 1.0, "gas": 1 / p.c}
    for kind, g0 in gains.items():
        fs, _ = rm.unit_factors(kind, p)
        num = rm._polymul(*(f.num for f in fs))
        den = rm._polymul(*(f.den for f in fs))
        assert np.polyval(num, 0.0) / np.polyval(den, 0.0) == pytest.approx(g0, rel=1e-15)
        assert len(num) < len(den)  # strictly proper: no feedthrough from e to ΔPm
    # non-minimum-phase zeros of the penstock (1/Tw) and of the combustor (1/T_CR)
    z = {k: np.roots(rm._polymul(*(f.num for f in rm.unit_factors(k, p)[0]))) for k in gains}
    assert np.any(np.isclose(z["hydro"], 1 / p.Tw))
    assert np.any(np.isclose(z["gas"], 1 / p.T_CR))
    # the describing-function governor of a steam unit: (0.8 − (0.2/π) s)/(Tg s + 1)
    p.gdb = SimpleNamespace(model="describing-function")
    gov = rm.unit_factors("thermal", p)[0][0]
    assert gov.num == [-0.2 / math.pi, 0.8] and gov.den == [p.Tg, 1.0]


def _skfuzzy_inference(fuzz, e: float, de: float, n: int = 7, n_univ: int = 40001) -> float:
    """Min/max Mamdani with scikit-fuzzy's functions on a fine universe."""
    x = np.linspace(-1.0, 1.0, n_univ)
    h = 2.0 / (n - 1)
    mfs = [fuzz.trimf(x, [c - h, c, c + h]) for c in np.linspace(-1.0, 1.0, n)]
    e, de = min(max(e, -1.0), 1.0), min(max(de, -1.0), 1.0)
    me = [fuzz.interp_membership(x, mf, e) for mf in mfs]
    md = [fuzz.interp_membership(x, mf, de) for mf in mfs]
    agg = np.zeros_like(x)
    c = (n - 1) // 2
    for i in range(n):
        for j in range(n):
            w = min(me[i], md[j])
            if w > 0:
                agg = np.fmax(agg, np.fmin(w, mfs[min(max(i + j - c, 0), n - 1)]))
    return float(fuzz.defuzz(x, agg, "centroid"))


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_mamdani_matches_scikit_fuzzy():
    fuzz = pytest.importorskip("skfuzzy")
    flc = rm.Mamdani(7, rm._default_rules(7))
    rng = np.random.default_rng(0)
    pts = [(0.0, 0.0), (1.0, 1.0), (-1.3, 0.2), (0.5, 0.5), *rng.uniform(-1.2, 1.2, (40, 2))]
    # scikit-fuzzy's centroid of the sampled set errs by O(dy²) ≈ 1e-9 at 40001 points
    err = max(abs(flc(e, de) - _skfuzzy_inference(fuzz, e, de)) for e, de in pts)
    assert err < 2e-8


def test_mamdani_centroid_does_not_depend_on_the_grid():
    """Every breakpoint is in the universe, so the uniform part of the grid adds nothing."""
    coarse = rm.Mamdani(7, rm._default_rules(7), n_grid=3)
    fine = rm.Mamdani(7, rm._default_rules(7), n_grid=20001)
    rng = np.random.default_rng(1)
    for e, de in rng.uniform(-1.1, 1.1, (200, 2)):
        assert coarse(e, de) == pytest.approx(fine(e, de), abs=1e-14)
    assert fine(1.0, 1.0) == pytest.approx(1 - (1 / 3) / 3, abs=1e-14)  # PL alone: 1 − h/3
    assert math.isnan(fine(math.nan, 0.0))
