from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from lfckit.errors import ConfigError
from lfckit.sim.scenario import (
    LoadRandom,
    LoadSeries,
    LoadSine,
    LoadStep,
    ParameterChange,
    Scenario,
    load_grid,
)


def test_step_left_and_right_limits():
    sc = Scenario(t_end=1.0, dt=0.05, loads=[LoadStep(area=1, size=0.01, at=0.5)])
    wp, wm = load_grid(sc, 2)
    assert wp[10, 0] == 0.01 and wm[10, 0] == 0.0
    assert wp[9, 0] == 0.0 and wm[11, 0] == 0.01
    assert np.all(wp[:, 1] == 0)


def test_sine_matches_formula():
    sc = Scenario(
        t_end=2.0, dt=0.01, loads=[LoadSine(area=1, amplitude=0.02, frequency=0.5, at=0.5)]
    )
    wp, _ = load_grid(sc, 1)
    t = np.arange(201) * 0.01
    want = np.where(t >= 0.5, 0.02 * np.sin(2 * np.pi * 0.5 * (t - 0.5)), 0.0)
    np.testing.assert_allclose(wp[:, 0], want, atol=1e-15)


def test_random_is_seeded_piecewise_constant_and_bounded():
    ld = LoadRandom(area=1, low=-0.01, high=0.02, hold=0.5, seed=3)
    sc = Scenario(t_end=5.0, dt=0.01, loads=[ld])
    wp1, _ = load_grid(sc, 1)
    assert wp1.shape == (501, 1)
    wp2, _ = load_grid(sc, 1)
    np.testing.assert_array_equal(wp1, wp2)
    v = wp1[:-1, 0].reshape(10, 50)
    assert np.all(v == v[:, :1])  # constant over each hold interval
    assert np.all((v >= -0.01) & (v <= 0.02))
    other = load_grid(Scenario(t_end=5.0, dt=0.01, loads=[ld.model_copy(update={"seed": 4})]), 1)
    assert not np.array_equal(other[0], wp1)


def test_series_csv(tmp_path):
    p = tmp_path / "load.csv"
    p.write_text("t,load\n0,0\n1,0.01\n2,0.01\n", encoding="utf-8")
    sc = Scenario(t_end=2.0, dt=0.05, loads=[LoadSeries(area=1, file=str(p))])
    wp, _ = load_grid(sc, 1)
    np.testing.assert_allclose(wp[::10, 0], [0, 0.005, 0.01, 0.01, 0.01])


def test_series_bad_csv(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("t,load\n0,abc\n", encoding="utf-8")
    sc = Scenario(t_end=1.0, dt=0.05, loads=[LoadSeries(area=1, file=str(p))])
    with pytest.raises(ConfigError, match="two finite numbers"):
        load_grid(sc, 1)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(t_end=1.0, dt=0.03),
        dict(t_end=-1.0),
        dict(t_end=1.0, dt=float("nan")),
        dict(t_end=10, dt=0.01, bogus=1),
        dict(t_end=10, dt=0.1),
    ],
)
def test_bad_scenarios(kwargs):
    with pytest.raises(ValidationError):
        Scenario(**kwargs)


def test_parameter_change_needs_one_of_scale_or_set():
    with pytest.raises(ValidationError, match="exactly one"):
        ParameterChange(param="Tg", scale=1.5, set=0.1)
