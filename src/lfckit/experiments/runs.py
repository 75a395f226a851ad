"""Simulation runs of Cases 2–6: controllers × scenarios as one batch per case and reading.

Everything here returns plain containers of :class:`~lfckit.sim.SimulationResult`; the tables,
figures and report only read them.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lfckit.experiments.paper import (
    FIG9_SCALES,
    PaperCase,
    fig9_scenarios,
    table6_rows,
)
from lfckit.sim import Member, Scenario, SimulationResult, simulate_members
from lfckit.system import System

__all__ = [
    "GROWTH",
    "NOISE_FLOOR",
    "OSCILLATION_TAIL",
    "CaseRuns",
    "Oscillation",
    "SensitivityRuns",
    "is_settled",
    "oscillation_metrics",
    "run_case",
    "run_grid",
    "run_sensitivity",
]

#: default tail over which :func:`oscillation_metrics` measures the amplitude, s
OSCILLATION_TAIL = 20.0
#: a half-swing larger than GROWTH × the one before counts as a growing oscillation
GROWTH = 1.05
#: a signal whose amplitude over the tail is below NOISE_FLOOR (signal units: Hz for Δf) has
#: settled: what is left is the rounding noise of the integrator, with no amplitude, period or
#: growth to report; zero crossings between samples both within the floor are not counted
NOISE_FLOOR = 1e-9


def run_grid(
    system: System,
    controllers: Mapping[str, Any],
    scenarios: Mapping[Any, Scenario],
    *,
    windows: Sequence[tuple[float, float]],
    settling_band: float,
    store: bool = True,
    signals: Sequence[str] | None = None,
) -> dict[tuple[str, Any], SimulationResult]:
    """Simulate every controller on every scenario in one :func:`simulate_members` call.

    Members of equal structure (one controller type on all scenarios of one grid) run as one
    compiled batch.

    Returns
    -------
    dict
        ``{(controller name, scenario key): SimulationResult}``.
    """
    keys = [(c, s) for c in controllers for s in scenarios]
    members = [Member(system, controllers[c], scenarios[s], None, f"{c} | {s}") for c, s in keys]
    res = simulate_members(
        members, windows=list(windows), settling_band=settling_band, store=store, signals=signals
    )
    return dict(zip(keys, res, strict=True))


@dataclass(frozen=True)
class CaseRuns:
    """Results of one case under one system reading.

    Attributes
    ----------
    case : PaperCase
    reading : str
        ``"paper"`` or ``"literal"``.
    results : dict of str to SimulationResult
        One per controller name.
    """

    case: PaperCase
    reading: str
    results: dict[str, SimulationResult]


def run_case(
    case: PaperCase,
    system: System,
    controllers: Mapping[str, Any],
    *,
    reading: str = "paper",
    store: bool = True,
) -> CaseRuns:
    """Simulate all ``controllers`` on one case (one batch)."""
    grid = run_grid(
        system,
        controllers,
        {"case": case.scenario},
        windows=case.windows,
        settling_band=case.settling_band,
        store=store,
    )
    return CaseRuns(case, reading, {c: r for (c, _), r in grid.items()})


@dataclass(frozen=True)
class SensitivityRuns:
    """Case 6: Table 6 rows and the Fig. 9 grid.

    Attributes
    ----------
    table6 : dict
        ``{(controller, row key): SimulationResult}`` (windows 0–30, 0–50 s).
    fig9 : dict
        ``{(controller, (Tg scale, Tt scale)): SimulationResult}`` with stored Δf1, Δf2.
    """

    table6: dict[tuple[str, str], SimulationResult]
    fig9: dict[tuple[str, tuple[float, float]], SimulationResult]
    scales: tuple[float, ...] = FIG9_SCALES
    meta: dict[str, Any] = field(default_factory=dict)


def run_sensitivity(
    case: PaperCase, system: System, controllers: Mapping[str, Any]
) -> SensitivityRuns:
    """Simulate Table 6 (17 rows) and Fig. 9 (5 × 5 grid) for ``controllers``."""
    t6 = run_grid(
        system,
        controllers,
        table6_rows(),
        windows=case.windows,
        settling_band=case.settling_band,
        store=False,
        signals=["df1", "df2"],
    )
    f9 = run_grid(
        system,
        controllers,
        fig9_scenarios(),
        windows=case.windows,
        settling_band=case.settling_band,
        store=True,
        signals=["df1", "df2"],
    )
    return SensitivityRuns(t6, f9)


@dataclass(frozen=True)
class Oscillation:
    """Oscillation of a signal at the end of a run (the literal-GRC limit cycle).

    Attributes
    ----------
    amplitude : float
        Half the peak-to-peak value over the last ``tail`` seconds (signal units).
    peak : float
        Largest |y| over the last ``tail`` seconds.
    period : float, s
        Time between the last two upward zero crossings (``nan`` if fewer than two).
    frequency : float, Hz
        ``1/period``.
    half_periods : tuple of float, s
        Intervals between successive zero crossings after the disturbance (growing intervals
        mean a growing, not a stationary, oscillation).
    crossings : int
        Zero crossings after the disturbance.
    growing : bool
        The last complete half-swing (between two zero crossings) is larger than
        :data:`GROWTH` × the one before.
    tail : float, s
    settled : bool
        ``amplitude`` is below the noise floor (:data:`NOISE_FLOOR`): ``period`` and
        ``frequency`` are ``nan`` and ``growing`` is False.
    floor : float
        The noise floor used (signal units).
    """

    amplitude: float
    peak: float
    period: float
    frequency: float
    half_periods: tuple[float, ...]
    crossings: int
    growing: bool
    tail: float
    settled: bool = False
    floor: float = NOISE_FLOOR

    def to_dict(self) -> dict[str, Any]:
        return {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in self.__dict__.items()
        }


def is_settled(amplitude: float | None, floor: float = NOISE_FLOOR) -> bool:
    """``amplitude`` (signal units) is below the noise floor ``floor``: the signal has settled.

    Examples
    --------
    >>> is_settled(3.17e-16), is_settled(0.0179), is_settled(None)
    (True, False, False)
    """
    return amplitude is not None and math.isfinite(amplitude) and amplitude < floor


def oscillation_metrics(
    t: np.ndarray,
    y: np.ndarray,
    *,
    t_from: float = 1.0,
    tail: float = OSCILLATION_TAIL,
    floor: float = NOISE_FLOOR,
) -> Oscillation:
    """Amplitude, period and growth of the oscillation of ``y`` (see :class:`Oscillation`).

    Parameters
    ----------
    t, y : ndarray
        Time (s) and the signal.
    t_from : float, s
        Zero crossings are counted after this time (the disturbance).
    tail : float, s
        The amplitude is measured over the last ``tail`` seconds.
    floor : float
        Noise floor (signal units): below it the signal counts as settled, and a zero crossing
        between two samples that are both within it is noise, not a swing.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    m_tail = t >= t[-1] - tail
    yt = y[m_tail]
    amp = float((yt.max() - yt.min()) / 2) if yt.size else math.nan
    peak = float(np.abs(yt).max()) if yt.size else math.nan
    after = t > t_from + 1e-9
    ta, ya = t[after], y[after]
    s = np.sign(ya)
    above = np.abs(ya) > floor
    idx = np.nonzero((s[:-1] != 0) & (s[1:] != s[:-1]) & (above[:-1] | above[1:]))[0]
    # linear interpolation of the crossing time
    tc = ta[idx] - ya[idx] * (ta[idx + 1] - ta[idx]) / (ya[idx + 1] - ya[idx])
    up = tc[ya[idx + 1] > ya[idx]]
    period = float(up[-1] - up[-2]) if up.size >= 2 else math.nan
    halves = tuple(float(v) for v in np.diff(tc))
    swings = [
        float(np.abs(ya[(ta >= a) & (ta < b)]).max())
        for a, b in itertools.pairwise(tc)
        if np.any((ta >= a) & (ta < b))
    ]
    growing = len(swings) >= 2 and swings[-1] > GROWTH * swings[-2]
    settled = is_settled(amp, floor)
    if settled:
        period, growing = math.nan, False
    return Oscillation(
        amp,
        peak,
        period,
        1 / period if period > 0 else math.nan,
        halves,
        int(tc.size),
        bool(growing),
        float(tail),
        settled,
        float(floor),
    )
