"""Renewable injections (wind, PV) of lfckit.sim.scenario: reproducible, dt-independent,
entering as negative loads, with the documented statistics and shapes."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from lfckit.config.case import case_from_dict
from lfckit.sim.scenario import Scenario, SolarPower, WindPower, load_grid, renewable_profile


def test_wind_reproducible_dt_independent_and_negative_load():
    w = WindPower(
        area=1,
        mean=0.01,
        turbulence=0.003,
        T=5.0,
        gust_rate=0.05,
        gust_amplitude=0.01,
        gust_duration=6.0,
        seed=4,
    )
    a = load_grid(Scenario(t_end=200.0, dt=0.01, loads=[w]), 1)[0][:, 0]
    b = load_grid(Scenario(t_end=200.0, dt=0.002, loads=[w]), 1)[0][::5, 0]
    assert np.abs(a[:-1] - b[:-1]).max() < 1e-12
    t = np.arange(a.size) * 0.01
    assert np.allclose(-a[:-1], renewable_profile(w, t, 200.0)[:-1], atol=1e-12, rtol=0)
    c = load_grid(Scenario(t_end=200.0, dt=0.01, loads=[w.model_copy(update={"seed": 5})]), 1)
    assert np.abs(c[0][:, 0] - a).max() > 1e-3


def test_wind_turbulence_statistics():
    """Unit-variance OU noise scaled by σ: sample std and lag-T correlation e^{-1}."""
    w = WindPower(area=1, turbulence=0.002, T=2.0, sample=0.1, seed=1)
    t = np.arange(0, 20000.0, 0.1)
    p = renewable_profile(w, t, 20000.0)
    assert abs(p.std() / 0.002 - 1) < 0.05
    lag = 20  # 2 s = T
    r = np.corrcoef(p[:-lag], p[lag:])[0, 1]
    assert abs(r - np.exp(-1)) < 0.05


def test_wind_gust_shape():
    w = WindPower(
        area=1, turbulence=0.0, gust_rate=0.01, gust_amplitude=0.02, gust_duration=10.0, seed=3
    )
    t = np.arange(0, 1000.0, 0.01)
    p = renewable_profile(w, t, 1000.0)
    assert p.min() >= 0 and p.max() <= 0.02 * 2  # at most two overlapping 1 − cos gusts
    on = p > 0
    edges = np.flatnonzero(np.diff(on.astype(int)) == 1)
    assert edges.size >= 3  # about rate × span = 10 gusts


def test_pv_clear_sky_and_clouds():
    pv = SolarPower(
        area=2,
        level=0.05,
        cloud_rate=0.02,
        depth_min=0.5,
        depth_max=0.5,
        duration_min=20.0,
        duration_max=20.0,
        edge=2.0,
        offset=0,
        seed=2,
    )
    t = np.arange(0, 600.0, 0.01)
    p = renewable_profile(pv, t, 600.0)
    assert p.max() == pytest.approx(0.05) and p.min() >= 0.0
    assert np.any(np.isclose(p, 0.025))  # a full 50 % dip
    assert np.abs(np.diff(p)).max() <= 0.05 * 0.5 / 2.0 * 0.01 * (1 + 1e-9) * 2  # ramps
    dev = renewable_profile(pv.model_copy(update={"offset": 1}), t, 600.0)
    assert np.allclose(dev, p - 0.05)


def test_renewables_in_a_case_file():
    case = case_from_dict(
        {
            "system": {"preset": "paper-two-area"},
            "scenario": {
                "t_end": 10.0,
                "loads": [
                    {"type": "wind", "area": 1, "turbulence": 0.001, "seed": 1},
                    {"type": "pv", "area": 2, "level": 0.01, "seed": 2},
                ],
            },
        }
    )
    assert [ld.type for ld in case.scenario.loads] == ["wind", "pv"]
    with pytest.raises(ValidationError, match="depth_min"):
        SolarPower(area=1, level=0.1, depth_min=0.9, depth_max=0.2)
