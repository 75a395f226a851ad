"""Static checks of every preset, by simulation: primary control settles at the droop
frequency and each unit takes its droop share; integral control brings Δf and ΔPtie to zero.
Also the stability statements of the preset docstrings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfckit.analysis import linearize
from lfckit.control import IController, NoController
from lfckit.sim.scenario import LoadStep, Scenario
from lfckit.sim.simulate import Member, simulate_members
from lfckit.system.presets import PRESETS, classic_two_area, thermal_hydro_gas_two_area

STATIC = [
    "paper-two-area-linear",
    "classic-two-area",
    "thermal-hydro-gas-two-area",
    "thermal-hydro-gas-two-area-grc",
    "three-area",
]
KI = {
    "paper-two-area-linear": 0.2,
    "classic-two-area": 0.3,
    "thermal-hydro-gas-two-area": 0.25,
    "thermal-hydro-gas-two-area-grc": 0.25,
    "three-area": 0.1,
}
DPL = 0.01


def _final(name, ctrl):
    sysm = PRESETS[name]()
    sc = Scenario(t_end=800.0, dt=0.01, loads=[LoadStep(area=1, size=DPL, at=1.0)])
    r = simulate_members([Member(sysm, ctrl, sc)], store=False)[0]
    assert r.diverged_at is None
    return sysm, dict(zip(r.signal_names, r.final[0], strict=True))


@pytest.mark.parametrize("name", STATIC)
def test_primary_control_droop_share(name):
    sysm, f = _final(name, NoController())
    beta = sum(a.beta for a in sysm.areas)
    df = -DPL / beta
    for i, a in enumerate(sysm.areas, start=1):
        assert math.isclose(f[f"df{i}"], df, rel_tol=1e-6), (i, f[f"df{i}"], df)
        units = a.unit_list
        for j, u in enumerate(units, start=1):
            got = f[f"dpm{i}.{j}"] if a.units is not None else f[f"dpm{i}"]
            assert math.isclose(got, -df / u.R * u.static_gain, rel_tol=1e-6)
    # the tie-lines import the other areas' droop response into area 1 (ΔPtie1 < 0)
    assert math.isclose(f["dptie1"], sum(a.beta for a in sysm.areas[1:]) * df, rel_tol=1e-6)


@pytest.mark.parametrize("name", STATIC)
def test_integral_control_zero_frequency_and_tie_errors(name):
    sysm, f = _final(name, IController(ki=KI[name]))
    for i in range(1, sysm.n_areas + 1):
        assert abs(f[f"df{i}"]) < 1e-7 and abs(f[f"dptie{i}"]) < 1e-7
    # area 1 alone covers its load, shared among its units by the participation factors
    a1 = sysm.areas[0]
    assert math.isclose(f["dpm1"], DPL, rel_tol=1e-6)
    if a1.units is not None:
        for j, u in enumerate(a1.units, start=1):
            assert math.isclose(f[f"dpm1.{j}"], u.alpha * DPL * u.static_gain, rel_tol=1e-5)


def test_classic_two_area_stability_statement():
    lam = linearize(classic_two_area(), NoController()).poles()
    assert lam.real.max() < 0
    assert np.isclose(lam[np.argmax(lam.real)], -0.4973 + 3.5221j, atol=1e-3) or np.isclose(
        lam[np.argmax(lam.real)], -0.4973 - 3.5221j, atol=1e-3
    )
    bad = linearize(classic_two_area(Ks=3.424), NoController()).poles()
    assert 0 < bad.real.max() < 2e-3  # just unstable: the "2π applied twice" reading


def test_thermal_hydro_gas_tie_line_reading():
    assert linearize(thermal_hydro_gas_two_area(), NoController()).poles().real.max() < 0
    lam = linearize(thermal_hydro_gas_two_area(Ks=2 * math.pi * 0.0433), NoController()).poles()
    assert 0.05 < lam.real.max() < 0.1
