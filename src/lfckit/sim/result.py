"""Typed simulation results: indices per signal and window, trajectories, provenance."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["INDEX_NAMES", "INDEX_UNITS", "SimulationResult", "signal_unit"]

#: integral indices, in the kernel's order
INDEX_NAMES = ("ISE", "ITSE", "IAE", "ITAE")

#: unit of each index, ``y`` standing for the unit of its signal (:func:`signal_unit`)
INDEX_UNITS = {
    "ISE": "y²·s",
    "ITSE": "y²·s²",
    "IAE": "y·s",
    "ITAE": "y·s²",
    "settling_time": "s",
    "overshoot": "y",
    "undershoot": "y",
    "final": "y",
}


def signal_unit(name: str) -> str:
    """Unit of a signal: ``Hz`` for a frequency deviation ``df…``, else ``pu`` (powers, ACE).

    >>> signal_unit("df2"), signal_unit("dptie1"), signal_unit("u1")
    ('Hz', 'pu', 'pu')
    """
    return "Hz" if name.startswith("df") else "pu"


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
    #: the outcome (:mod:`lfckit.sim.verdict`): "settled", "not_settled", "unstable" or
    #: "diverged"
    status: str = ""
    #: one human line naming the unstable mode, the unsettled signal or the divergence time
    verdict: str = ""
    #: for an unstable member, Re λ of its linearised mode or its envelope's growth rate, 1/s
    growth_rate: float | None = None

    def __post_init__(self) -> None:
        from lfckit.sim.verdict import STATUSES

        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {', '.join(STATUSES)}, got {self.status!r}")

    @property
    def success(self) -> bool:
        """True when the simulation is trustworthy and the loop is stable: ``status`` is
        "settled" or "not_settled" (False for "unstable", even when the states stayed
        bounded, and for "diverged")."""
        return self.status in ("settled", "not_settled")

    @property
    def message(self) -> str:
        """A human-readable status: "ok" when :attr:`success` (settled or not settled: see
        :attr:`verdict` for which), else the :attr:`verdict` line (the mode or the time)."""
        return "ok" if self.success else self.verdict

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
        if self.diverged_at is not None:  # an unstable, bounded run keeps its numbers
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
        """Sum of each integral index over ``signals`` (default: Δf of every area).

        ``inf`` when the simulation diverged. An unstable loop that stayed bounded keeps the
        numbers of its horizon (as :meth:`indices`): check :attr:`status` (tuning penalises
        it, :mod:`lfckit.tuning.problem`).
        """
        if signals is None:
            signals = tuple(f"df{i + 1}" for i in range(self.n_areas))
        if self.diverged_at is not None:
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
            "status": self.status,
            "verdict": self.verdict,
            "message": self.message,
            "channel_active_time": self.channel_activity(),
            "windows": [
                {
                    "window": list(self.windows[w]),
                    "J": clean(self.J(w)),
                    "signals": {n: clean(self.indices(n, w)) for n in self.signal_names},
                }
                for w in range(len(self.windows))
            ],
            "units": {
                "t": "s",
                "signals": {n: signal_unit(n) for n in self.signal_names},
                "indices": dict(INDEX_UNITS),
                "J": {k: INDEX_UNITS[k].replace("y", "Hz") for k in INDEX_NAMES},
            },
        }

    def to_pandas(self):
        """Stored trajectories as a DataFrame indexed by time (s)."""
        import pandas as pd

        if self.y is None:
            raise ValueError("this result has no stored trajectories (simulate with store=True)")
        return pd.DataFrame(self.y, index=pd.Index(self.t, name="t"), columns=self.signal_names)

    def plot(self, signals: tuple[str, ...] | None = None, *, title: str | None = None) -> Any:
        """Plot the stored trajectories, one panel per signal (matplotlib imported here).

        Parameters
        ----------
        signals : tuple of str, optional
            Default: every Δf and the first tie-line power.
        title : str, optional
            Figure title.

        Returns
        -------
        matplotlib.figure.Figure
            Save it with ``fig.savefig(...)`` or :func:`lfckit.plotting.save_figure`.
        """
        from lfckit.plotting import plot_responses

        return plot_responses([self], [self.label or "response"], signals, title=title)
