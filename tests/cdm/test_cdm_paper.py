"""The paper's CDM-OPT design (Table 2) and the facts checked about its printed numbers.

Each test states what the paper prints, what we compute, and the tolerance, which follows the
number of digits printed.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import control
from lfckit.cdm import (
    PAPER_CDM_OPT_ROWS,
    area_plant_polynomials,
    as_filtered_pid,
    cdm_design,
    equivalent_time_constant,
    lipatov_check,
    paper_cdm_opt_design,
    paper_printed_polynomials,
    stability_indices,
    stability_limits,
    table2_cdm_opt,
    table2_cdm_ref26,
    target_polynomial,
)
from lfckit.errors import DesignError

TABLE1 = [
    dict(D=0.015, M=0.1667, R=3.0, Tg=0.08, Tt=0.4, sum_T=0.2),
    dict(D=0.016, M=0.2017, R=2.73, Tg=0.06, Tt=0.44, sum_T=0.2),
]
OPT = table2_cdm_opt()
TAU, GAMMA = OPT["tau"], OPT["gamma"]


def _plant(area):
    p = TABLE1[area - 1]
    return area_plant_polynomials(B=p["D"] + 1.0 / p["R"], **p)


def _achieved(area, preset):
    num, den = _plant(area)
    a = preset["areas"][area - 1]
    return np.polyadd(np.polymul(a["ac"], den), np.polymul(a["bc"], num))


@pytest.mark.parametrize("area", [1, 2])
def test_rows_design_recovers_table2(area):
    """Rows s^0, s^1, s^3, s^5, s^6 give Table 2's Ac, Bc.

    a1, b2, b1 agree within 0.5 % (in fact 0.2 %) and b0 = K_B0 exactly. a2 is printed with
    two significant figures (0.0014, 0.0027); we get 0.001374 and 0.002680, which round to
    the printed values but differ by 1.9 % and 0.76 %: the reported "within 0.4 %" does not
    hold for a2, only within its print resolution (half a unit of the last digit, 5e-5).
    """
    num, den = _plant(area)
    ref = OPT["areas"][area - 1]
    d = paper_cdm_opt_design(num, den, TAU, GAMMA, ref["kb0"])
    assert d.mode == "rows" and d.rows == PAPER_CDM_OPT_ROWS
    a2, a1, a0 = d.ac
    b2, b1, b0 = d.bc
    assert a0 == 0.0
    assert b0 == pytest.approx(ref["kb0"], rel=1e-12)
    for ours, printed in ((a1, ref["ac"][1]), (b2, ref["bc"][0]), (b1, ref["bc"][1])):
        assert ours == pytest.approx(printed, rel=5e-3)
    assert abs(a2 - ref["ac"][0]) <= 5e-5  # print resolution of 0.0014 / 0.0027
    rel_a2 = (a2 - ref["ac"][0]) / ref["ac"][0]
    assert rel_a2 == pytest.approx({1: -0.0186, 2: -0.0076}[area], abs=5e-4)
    # the five chosen equations hold exactly, the s^2 and s^4 ones do not
    np.testing.assert_allclose(d.residual[[6, 5, 3, 1, 0]], 0.0, atol=1e-12)
    assert abs(d.residual[4]) > 0.1 and abs(d.residual[2]) > 0.1


def test_no_other_row_subset_reproduces_table2():
    """Of the 21 ways to keep 5 of the 7 equations only (0, 1, 3, 5, 6) comes within 2 %;
    every other subset misses some coefficient by more than 100 % (or is singular)."""
    num, den = _plant(1)
    ref = OPT["areas"][0]
    printed = np.array(ref["ac"][:2] + ref["bc"])
    a0 = ref["kb0"] * num[-1]
    for rows in itertools.combinations(range(7), 5):
        try:
            d = cdm_design(
                num, den, deg_ac=2, deg_bc=2, tau=TAU, gamma=GAMMA, a0=a0, mode="rows", rows=rows
            )
        except DesignError:
            continue
        err = np.max(np.abs(np.concatenate((d.ac[:2], d.bc)) / printed - 1.0))
        if rows == PAPER_CDM_OPT_ROWS:
            assert err < 0.02
        else:
            assert err > 1.0, rows


def test_printed_target_a0_is_a_tenth_of_the_real_one():
    """Achieved a0 = K_B0·2π·T12 = 25.78 (area 1), printed P_target a0 = 2.57."""
    p_ach = _achieved(1, OPT)
    assert p_ach[-1] == pytest.approx(20.5126 * 2 * math.pi * 0.2, rel=1e-12)
    assert p_ach[-1] == pytest.approx(25.78, abs=5e-3)
    printed = paper_printed_polynomials()["areas"]
    assert printed[0]["P_target"][-1] == 2.57
    # coefficient by coefficient the printed targets are eq. (13) targets scaled by about
    # 1/10 (area 1) and 1/8 (area 2); 10 % tolerance for the 1–3 digit truncated printing
    for area, factor in ((1, 10.0), (2, 8.0)):
        num, _ = _plant(area)
        exact = target_polynomial(OPT["areas"][area - 1]["kb0"] * num[-1], TAU, GAMMA)
        np.testing.assert_allclose(exact / printed[area - 1]["P_target"], factor, rtol=0.1)


@pytest.mark.parametrize("area", [1, 2])
def test_printed_target_is_not_hurwitz(area):
    """Printed P_target roots include ≈ 0.923 ± 2.631j (area 1), 0.927 ± 2.625j (area 2)."""
    p = paper_printed_polynomials()["areas"][area - 1]["P_target"]
    v = lipatov_check(p)
    assert not v.hurwitz
    rhp = np.sort_complex(v.roots[v.roots.real > 0])
    np.testing.assert_allclose(rhp.real, 0.923 if area == 1 else 0.927, atol=1e-3)
    np.testing.assert_allclose(np.abs(rhp.imag), 2.631 if area == 1 else 2.625, atol=1e-3)
    # the exact eq. (13) target of the printed τ, γ is not Hurwitz either
    num, _ = _plant(area)
    exact = target_polynomial(OPT["areas"][area - 1]["kb0"] * num[-1], TAU, GAMMA)
    assert not lipatov_check(exact).hurwitz


def test_printed_gamma_violates_lipatov():
    g = np.array(GAMMA)
    assert g[1] < 1.12 * (1 / g[0] + 1 / g[2])  # γ2 = 0.01 against 1.12 γ*_2 = 0.108
    np.testing.assert_allclose(stability_limits(g)[1], 1 / 25.33 + 1 / 17.62, rtol=1e-12)
    v = lipatov_check(target_polynomial(1.0, TAU, g))
    assert not v.sufficient and 2 in v.violated and not v.hurwitz


def test_achieved_polynomial_of_table2_controller_area1():
    """γ ≈ [1.46, 3.00, 3.40, 0.886, 98.0], τ = 0.8832 s, stable, slowest −0.87 ± 1.45j."""
    p = _achieved(1, OPT)
    np.testing.assert_allclose(
        stability_indices(p), [1.463, 2.998, 3.400, 0.8856, 98.04], rtol=2e-3
    )
    assert equivalent_time_constant(p) == pytest.approx(0.8832, abs=5e-5)
    v = lipatov_check(p)
    assert v.hurwitz and v.sufficient  # it even satisfies the Lipatov condition
    roots = v.roots[np.argsort(-v.roots.real)]
    np.testing.assert_allclose(roots[0].real, -0.869, atol=1e-3)
    np.testing.assert_allclose(abs(roots[0].imag), 1.451, atol=1e-3)
    # independent: poles of the python-control feedback loop
    num, den = _plant(1)
    a = OPT["areas"][0]
    loop = control.feedback(control.tf(num, den), control.tf(a["bc"], a["ac"]))
    np.testing.assert_allclose(np.sort_complex(loop.poles()), np.sort_complex(v.roots), rtol=1e-8)


def test_achieved_polynomial_of_table2_controller_area2():
    p = _achieved(2, OPT)
    assert equivalent_time_constant(p) == pytest.approx(0.8832, abs=5e-5)
    np.testing.assert_allclose(stability_indices(p), [1.546, 2.687, 2.857, 1.399, 78.86], rtol=2e-3)
    v = lipatov_check(p)
    assert v.hurwitz and v.sufficient
    slow = v.roots[np.argmax(v.roots.real)]
    assert slow.real == pytest.approx(-0.951, abs=1e-3)


@pytest.mark.parametrize(
    "area,expected",
    [(1, (6.111, 10.096, 3.405, -1451.3)), (2, (5.844, 10.105, 3.011, -1463.7))],
)
def test_table2_controller_is_a_filtered_pid(area, expected):
    a = OPT["areas"][area - 1]
    pid = as_filtered_pid(a["ac"], a["bc"])
    np.testing.assert_allclose(pid, expected, rtol=2e-4)
    # independent: Kp + Ki/s + Kd s/(1 + T s) equals Bc/Ac at several frequencies
    t = -1.0 / pid.pole
    s = 1j * np.logspace(-2, 5, 9)
    pid_tf = pid.Kp + pid.Ki / s + pid.Kd * s / (1 + t * s)
    np.testing.assert_allclose(pid_tf, np.polyval(a["bc"], s) / np.polyval(a["ac"], s), rtol=1e-12)


def test_filtered_pid_rejects_other_structures():
    with pytest.raises(DesignError, match="a2 s\\^2 \\+ a1 s"):
        as_filtered_pid([1.0, 2.0, 3.0], [1.0, 1.0, 1.0])
    with pytest.raises(DesignError, match="degree <= 2"):
        as_filtered_pid([1.0, 2.0, 0.0], [1.0, 1.0, 1.0, 1.0])


def test_ref26_classical_cdm():
    """τ ≈ 2 s and K_B0 = Bc(0) as printed; area-1 γ_1..γ_4 close to the printed
    [1, 6.5, 1.5, 2.7], but γ_5 ≈ 6.97 against the printed 72 (a misprint of about 7)."""
    ref = table2_cdm_ref26()
    for area in (1, 2):
        p = _achieved(area, ref)
        a = ref["areas"][area - 1]
        assert a["bc"][-1] == a["kb0"]
        assert equivalent_time_constant(p) == pytest.approx(ref["tau"], rel=1e-2)
        assert lipatov_check(p).hurwitz
    g1 = stability_indices(_achieved(1, ref))
    np.testing.assert_allclose(g1[:4], ref["areas"][0]["gamma"][:4], rtol=0.04)
    assert g1[4] == pytest.approx(6.97, abs=0.01)
    assert ref["areas"][0]["gamma"][4] == pytest.approx(10 * g1[4], rel=0.04)


def test_presets_read_from_the_data_are_the_printed_numbers():
    """The presets now come from paper_tables.json; the reference here is typed from the
    paper (Table 2 and the polynomials above it), independent of that file."""
    assert table2_cdm_opt() == {
        "method": "CDM-OPT",
        "source": "Heidary & Rastegar, Table 2 (WCA optimum)",
        "tau": 0.8832,
        "gamma": [25.33, 0.01, 17.62, 9.88, 29.98],
        "areas": [
            {
                "area": 1,
                "kb0": 20.5126,
                "ac": [0.0014, 2.0318, 0.0],
                "bc": [6.9261, 12.4314, 20.5126],
            },
            {
                "area": 2,
                "kb0": 39.9347,
                "ac": [0.0027, 3.9521, 0.0],
                "bc": [11.917, 23.1225, 39.9347],
            },
        ],
    }
    ref = table2_cdm_ref26()
    assert ref["tau"] == 2.0
    assert [(a["kb0"], a["gamma"], a["ac"], a["bc"]) for a in ref["areas"]] == [
        (40.0, [1.0, 6.5, 1.5, 2.7, 72.0], [2.0, 150.0, 0.0], [100.0, 69.0, 40.0]),
        (32.0, [1.0, 6.4, 2.3, 1.53, 3.5], [3.0, 60.0, 0.0], [100.0, 54.0, 32.0]),
    ]
    printed = paper_printed_polynomials()["areas"]
    assert [(p["N"], p["D"], p["P_target"]) for p in printed] == [
        (
            [0.3483, 1.256],
            [0.005334, 0.805, 0.1739, 0.348, 0.0],
            [0.000000732, 0.001, 0.054, 0.276, 0.0793, 2.276, 2.57],
        ),
        (
            [0.3827, 1.256],
            [0.00532, 0.10127, 0.2097, 0.382, 0.0],
            [0.000001789, 0.0026, 0.133, 0.673, 0.193, 5.540, 6.27],
        ),
    ]


def test_presets_are_fresh_copies():
    a = table2_cdm_opt()
    a["areas"][0]["ac"][0] = 99.0
    assert table2_cdm_opt()["areas"][0]["ac"][0] == 0.0014
    for preset in (table2_cdm_opt(), table2_cdm_ref26()):
        for area in preset["areas"]:
            assert area["ac"][-1] == 0.0 and area["bc"][-1] == area["kb0"]


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(gamma=[1.0, 2.0]), "5 stability"),
        (dict(kb0=0.0), "K_B0 > 0"),
        (dict(den=[1.0, 1.0, 0.0]), "deg D = 4"),
        (dict(num=[0.35, 0.0]), "N\\(0\\) = 0"),
    ],
)
def test_paper_design_validation(kwargs, match):
    num, den = _plant(1)
    args = dict(num=num, den=den, tau=TAU, gamma=GAMMA, kb0=20.5126)
    args.update(kwargs)
    with pytest.raises(DesignError, match=match):
        paper_cdm_opt_design(**args)
