"""Area plant polynomials against closed forms, python-control and the paper's printed N, D."""

from __future__ import annotations

import math

import numpy as np
import pytest

import control
from lfckit.cdm import area_plant_polynomials, paper_printed_polynomials
from lfckit.errors import ConfigError

# Table 1 of the paper; B = D + 1/R, one tie-line T12 = 0.2 pu/Hz
AREA1 = dict(D=0.015, M=0.1667, R=3.0, Tg=0.08, Tt=0.4, sum_T=0.2)
AREA2 = dict(D=0.016, M=0.2017, R=2.73, Tg=0.06, Tt=0.44, sum_T=0.2)


def _plant(p):
    return area_plant_polynomials(B=p["D"] + 1.0 / p["R"], **p)


def _expanded(D, M, R, Tg, Tt, sum_T):
    """Hand expansion of s[(M s + D)(Tg s + 1)(Tt s + 1) + 1/R] and B s + 2π ΣT."""
    den = [
        M * Tg * Tt,
        M * (Tg + Tt) + D * Tg * Tt,
        M + D * (Tg + Tt),
        D + 1.0 / R,
        0.0,
    ]
    num = [D + 1.0 / R, 2.0 * math.pi * sum_T]
    return num, den


@pytest.mark.parametrize("params", [AREA1, AREA2], ids=["area1", "area2"])
def test_matches_hand_expansion(params):
    num, den = _plant(params)
    ref_num, ref_den = _expanded(**params)
    np.testing.assert_allclose(num, ref_num, rtol=1e-14)
    np.testing.assert_allclose(den, ref_den, rtol=1e-14)


@pytest.mark.parametrize("params", [AREA1, AREA2], ids=["area1", "area2"])
def test_is_the_block_diagram_transfer_pc_to_ace(params):
    """ΔPc → Δf through governor, turbine, swing with droop feedback; ACE = (B + 2πT/s) Δf."""
    p = params
    swing = control.tf([1.0], [p["M"], p["D"]])
    gov = control.tf([1.0], [p["Tg"], 1.0])
    turb = control.tf([1.0], [p["Tt"], 1.0])
    pc_to_f = control.feedback(gov * turb * swing, 1.0 / p["R"])
    ace = control.tf([p["D"] + 1.0 / p["R"], 2.0 * math.pi * p["sum_T"]], [1.0, 0.0])
    ref = ace * pc_to_f
    num, den = _plant(p)
    s = 1j * np.logspace(-2, 3, 11)
    ours = np.polyval(num, s) / np.polyval(den, s)
    np.testing.assert_allclose(ours, ref(s), rtol=1e-10)


def test_paper_printed_values_and_misprints():
    printed = paper_printed_polynomials()["areas"]
    n1, d1 = _plant(AREA1)
    n2, d2 = _plant(AREA2)
    p1, p2 = printed[0], printed[1]
    # Printed to 4 significant digits, truncated: agreement within 0.1 % ...
    np.testing.assert_allclose(p1["N"], n1, rtol=1e-3)
    np.testing.assert_allclose(np.delete(p1["D"], [1, 4]), np.delete(d1, [1, 4]), rtol=1e-3)
    np.testing.assert_allclose(np.delete(p2["D"], 4), np.delete(d2, 4), rtol=1e-3)
    assert p2["N"][1] == pytest.approx(n2[1], rel=1e-3)
    # ... except: area-1 s^3 printed 0.805, computed 0.0805 (a dropped zero) ...
    assert d1[1] == pytest.approx(0.080496, rel=1e-6)
    assert p1["D"][1] == pytest.approx(10 * d1[1], rel=1e-3)
    # ... area-2 s^3 printed 0.10127 is right ...
    assert d2[1] == pytest.approx(0.10127, rel=1e-4)
    # ... and area-2 N printed 0.3827 s, computed D + 1/R = 0.3823 (0.1 % digit slip).
    assert n2[0] == pytest.approx(0.38230, rel=1e-4)
    assert p2["N"][0] - n2[0] == pytest.approx(4.0e-4, abs=1e-5)


def test_isolated_area_has_no_constant_term():
    num, _ = area_plant_polynomials(B=0.35, **{**AREA1, "sum_T": 0.0})
    assert num[-1] == 0.0


@pytest.mark.parametrize(
    "field,value",
    [("M", 0.0), ("Tg", -0.1), ("R", np.nan), ("D", -0.01), ("B", 0.0), ("sum_T", -1.0)],
)
def test_bad_parameters_raise_config_error(field, value):
    kwargs = {**AREA1, "B": 0.35, field: value}
    with pytest.raises(ConfigError, match="expected") as info:
        area_plant_polynomials(**kwargs)
    assert info.value.field == field
    assert isinstance(info.value, ValueError)


def test_keyword_only_and_unknown_keywords():
    with pytest.raises(TypeError):
        area_plant_polynomials(0.015, 0.1667, 3.0, 0.35, 0.08, 0.4, 0.2)  # type: ignore[misc]
    with pytest.raises(TypeError):
        area_plant_polynomials(B=0.35, H=0.1, **AREA1)  # type: ignore[call-arg]


# ---------------------------------------------------------------------------------------
# area_plant: any units
# ---------------------------------------------------------------------------------------


def _freq(num, den, s):
    return np.polyval(num, s) / np.polyval(den, s)


def _thg_units():
    from lfckit.system.presets import thermal_hydro_gas_two_area

    return thermal_hydro_gas_two_area().areas[0].units


@pytest.mark.parametrize("seed", range(5))
def test_area_plant_of_one_thermal_unit_is_the_paper_formula(seed):
    from lfckit.cdm import area_plant
    from lfckit.system import Area, System, TieLine

    rng = np.random.default_rng(seed)
    kw = dict(
        D=rng.uniform(0.005, 0.05),
        M=rng.uniform(0.05, 0.5),
        R=rng.uniform(1.5, 4),
        Tg=rng.uniform(0.05, 0.3),
        Tt=rng.uniform(0.2, 0.6),
    )
    s = System(areas=[Area(**kw), Area(**kw)], tie_lines=[TieLine(between=(1, 2), T=0.2)])
    got = area_plant(s, 1)
    ref = area_plant_polynomials(**kw, B=s.areas[0].B, sum_T=0.2)
    np.testing.assert_allclose(got.num, ref.num, rtol=1e-14)
    np.testing.assert_allclose(got.den, ref.den, rtol=1e-14, atol=1e-17)


def test_area_plant_of_an_isolated_multi_unit_area_equals_the_linearised_model():
    """With no tie-line the paper's neglect is vacuous: N/D must be the exact transfer
    ΔPc → ACE of the assembled model (an independent path: state space, not polynomials)."""
    from lfckit.analysis import plant
    from lfckit.cdm import area_plant
    from lfckit.system import Area, System

    s = System(areas=[Area(Kps=68.9566, Tps=11.49, B=0.4312, units=_thg_units())], tie_lines=[])
    pp = area_plant(s, 1)
    m = plant(s).select(inputs=["pc1"], outputs=["ace1"])
    for w in (1e-3, 0.05, 0.3, 1.0, 4.0, 30.0):
        jw = 1j * w
        ss = (m.C @ np.linalg.solve(jw * np.eye(m.n_states) - m.A, m.B) + m.D)[0, 0]
        assert _freq(pp.num, pp.den, jw) == pytest.approx(ss, rel=1e-9), w


def test_area_plant_of_an_interconnected_area_from_the_unit_blocks():
    """Evaluate (B + 2πΣT/s)·Σα_j G_j/(Ms + D + Σ G_j/R_j) in complex arithmetic, block by
    block, and compare with N/D; the shared 0.2 s lag of the hydro servomotor and the gas
    compressor discharge must cancel (N, D coprime, deg D = 11 not 12)."""
    from lfckit.cdm import area_plant
    from lfckit.system.presets import thermal_hydro_gas_two_area

    s = thermal_hydro_gas_two_area()
    a = s.areas[0]
    pp = area_plant(s, 1)
    assert pp.den.size - 1 == 11 and pp.num.size - 1 == 9
    rn, rd = np.roots(pp.num), np.roots(pp.den)
    assert min(abs(x - y) for x in rn for y in rd) > 1e-3

    def g(u, sv):
        out = 1.0
        for _, n1, n0, d1, d0 in u.blocks():
            out *= (n1 * sv + n0) / (d1 * sv + d0)
        return out

    for w in (1e-3, 0.05, 0.3, 1.0, 4.0, 30.0):
        sv = 1j * w
        gen = sum(u.alpha * g(u, sv) for u in a.units)
        fb = sum(g(u, sv) / u.R for u in a.units)
        ref = (a.B + 2 * np.pi * s.sum_T(1) / sv) * gen / (a.M * sv + a.D + fb)
        assert _freq(pp.num, pp.den, sv) == pytest.approx(ref, rel=1e-9), w


def test_area_plant_rejects_an_unknown_area():
    from lfckit.cdm import area_plant
    from lfckit.errors import ConfigError
    from lfckit.system.presets import paper_two_area

    with pytest.raises(ConfigError, match="area 3"):
        area_plant(paper_two_area(), 3)
