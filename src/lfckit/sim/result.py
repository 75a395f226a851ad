"""Typed simulation results: indices per signal and window, trajectories, provenance."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["INDEX_NAMES", "SimulationResult"]

#: integral indices, in the kernel's order
INDEX_NAMES = ("ISE", "ITSE", "IAE", "ITAE")


@dataclass(frozen=True)
class SimulationResult:
    """Result of one simulated member.

    Integral indices (window [t0, t1], t the absolute simulation time, as the paper's
    eqs. 29–33 with t measured from 0)::

        ISE  = ∫ y² dt        ITSE = ∫ t y² dt
        IAE  = ∫ |y| dt       ITAE = ∫ t |y| dt

    computed exactly for the piecewise-linear interpolant of the samples.

    Peak indices: ``overshoot`` is the most positive value of the signal in the window and
    ``undershoot`` the most negative (the paper's Table 4 swaps the labels: its "OS" column
    holds the negative peak and its "US" column the positive overshoot after the dip).
    ``settling_time`` is the last time |y| is outside the absolute band, counted from the
    disturbance (first load event); ``inf`` when still outside at the window's end.
    ``final`` is the value at the window's end.

    The paper's objective J (eq. 30) and its companions sum an index over the Δf of all areas:
    see :meth:`J`.
    """

    signal_names: tuple[str, ...]
    windows: tuple[tuple[float, float], ...]
    integrals: np.ndarray  # (n_win, ny, 4)
    peak_max: np.ndarray  # (n_win, ny)
    peak_min: np.ndarray
    t_last_outside: np.ndarray
    final: np.ndarray
    settling_band: np.ndarray  # (ny,)
    disturbance_time: float
    t: np.ndarray
    y: np.ndarray | None  # (n_store, ny)
    channel_names: tuple[str, ...]
    channel_active_time: np.ndarray
    diverged_at: float | None
    n_areas: int
    dt: float
    t_end: float
    label: str = ""
    wall_time: float = 0.0

    @property
    def success(self) -> bool:
        """False when the simulation diverged (unstable closed loop or exploding states)."""
        return self.diverged_at is None

    @property
    def message(self) -> str:
        """A human-readable status."""
        if self.diverged_at is None:
            return "ok"
        return f"unstable/diverged at t = {self.diverged_at:.3f} s"

    def _sig(self, name: str) -> int:
        try:
            return self.signal_names.index(name)
        except ValueError:
            raise KeyError(
                f"no signal {name!r}; signals are {', '.join(self.signal_names)}"
            ) from None

    def indices(self, signal: str, window: int = 0) -> dict[str, float]:
        """All indices of one signal (``df1``, ``dptie1``, ``dpm1``, ``u1``, ``ace1`` …)."""
        q = self._sig(signal)
        if not self.success:
            nan = math.inf
            return {
                k: nan for k in (*INDEX_NAMES, "settling_time", "overshoot", "undershoot", "final")
            }
        out = {k: float(self.integrals[window, q, i]) for i, k in enumerate(INDEX_NAMES)}
        t_end = self.windows[window][1]
        tl = float(self.t_last_outside[window, q])
        if tl < 0:
            ts = 0.0
        elif tl >= t_end - 1e-12:
            ts = math.inf
        else:
            ts = max(0.0, tl - self.disturbance_time)
        out["settling_time"] = ts
        out["overshoot"] = float(self.peak_max[window, q])
        out["undershoot"] = float(self.peak_min[window, q])
        out["final"] = float(self.final[window, q])
        return out

    def J(self, window: int = 0, signals: tuple[str, ...] | None = None) -> dict[str, float]:
        """Sum of each integral index over ``signals`` (default: Δf of every area)."""
        if signals is None:
            signals = tuple(f"df{i + 1}" for i in range(self.n_areas))
        if not self.success:
            return {k: math.inf for k in INDEX_NAMES}
        qs = [self._sig(s) for s in signals]
        return {k: float(self.integrals[window, qs, i].sum()) for i, k in enumerate(INDEX_NAMES)}

    def channel_activity(self) -> dict[str, float]:
        """Seconds each nonlinear channel was active (rate limit binding, inside a dead band)."""
        return {n: float(t) for n, t in zip(self.channel_names, self.channel_active_time)}

    def to_dict(self, window: int = 0) -> dict[str, Any]:
        """The ``--json`` object: ``{"signals": {name: indices}, "J": {...}, ...}``."""

        def clean(d: dict[str, float]) -> dict[str, float | None]:
            return {k: (v if math.isfinite(v) else None) for k, v in d.items()}

        return {
            "signals": {n: clean(self.indices(n, window)) for n in self.signal_names},
            "J": clean(self.J(window)),
            "window": list(self.windows[window]),
            "success": self.success,
            "message": self.message,
            "channel_active_time": self.channel_activity(),
        }

    def to_pandas(self):
        """Stored trajectories as a DataFrame indexed by time (s)."""
        import pandas as pd

        if self.y is None:
            raise ValueError("this result has no stored trajectories (simulate with store=True)")
        return pd.DataFrame(self.y, index=pd.Index(self.t, name="t"), columns=self.signal_names)
