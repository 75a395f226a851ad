"""The literal-reading table says "settled" below the noise floor instead of measuring noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfckit.experiments import report as R
from lfckit.experiments.runs import NOISE_FLOOR, is_settled, oscillation_metrics


def _settled_signal():
    """A decaying swing that settles by t ≈ 60 s, then rounding noise of ~3e-16 Hz around 0."""
    t = np.arange(0.0, 200.0, 0.01)
    y = -0.01 * np.exp(-0.5 * (t - 1.0)) * np.sin(0.8 * (t - 1.0)) * (t > 1.0)
    y[t > 60.0] = 3e-16 * np.sin(2 * np.pi * t[t > 60.0] / 11.0)  # a fake 11 s "period"
    return t, y


def test_noise_after_settling_is_settled_not_an_oscillation():
    t, y = _settled_signal()
    osc = oscillation_metrics(t, y, t_from=1.0, tail=50.0)
    assert osc.settled and osc.amplitude < NOISE_FLOOR
    assert math.isnan(osc.period) and math.isnan(osc.frequency) and not osc.growing
    # crossings within the floor are noise: only the decaying swing's crossings count
    assert all(h > 1.0 for h in osc.half_periods)


def test_a_real_oscillation_is_measured_as_before():
    t = np.arange(0, 60, 0.01)
    y = 0.3 * np.sin(2 * np.pi * 0.2 * (t - 1.0)) * (t > 1.0)
    osc = oscillation_metrics(t, y, t_from=1.0)
    assert not osc.settled
    assert osc.period == pytest.approx(5.0, rel=1e-3)


def test_is_settled():
    assert is_settled(3.17e-16) and not is_settled(NOISE_FLOOR) and not is_settled(0.0179)
    assert not is_settled(None) and not is_settled(math.nan)


def test_the_literal_table_says_settled_below_the_floor():
    row = {
        "amp_df1_200s": 3.17e-16,
        "period_df1_200s": 11.0,
        "growing_200s": False,
        "half_periods_200s": "7.90;6.96",
    }
    cells = R._oscillation_cells(
        row, "amp_df1_200s", "period_df1_200s", "growing_200s", "half_periods_200s"
    ).split(" | ")
    assert cells[:3] == ["settled", "—", "settled"]
    assert "3.17e-16" not in " ".join(cells) and "11" not in cells[1]
    moving = dict(row, amp_df1_200s=2.602, period_df1_200s=116.6, growing_200s=True)
    cells = R._oscillation_cells(
        moving, "amp_df1_200s", "period_df1_200s", "growing_200s", "half_periods_200s"
    ).split(" | ")
    assert cells == ["2.602", "116.6", "True", "7.9;6.96"]
