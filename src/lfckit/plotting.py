"""Figures of simulation results (matplotlib is imported only here, and lazily)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lfckit.sim.result import SimulationResult

__all__ = ["plot_responses", "save_figure"]

_UNITS = {
    "df": "Δf (Hz)",
    "dptie": "ΔPtie (pu)",
    "dpm": "ΔPm (pu)",
    "u": "ΔPc (pu)",
    "ace": "ACE (pu)",
    "pg": "ΔPg (pu)",
}


def _mpl():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_responses(
    results: Sequence[SimulationResult],
    labels: Sequence[str] | None = None,
    signals: Sequence[str] | None = None,
    *,
    title: str | None = None,
    t_max: float | None = None,
) -> Any:
    """Plot stored trajectories of one or several results, one panel per signal.

    Parameters
    ----------
    results : sequence of SimulationResult
        Simulated with ``store=True``.
    labels : sequence of str, optional
        Legend entries.
    signals : sequence of str, optional
        Default: every Δf and the first tie-line power.
    """
    plt = _mpl()
    r0 = results[0]
    if signals is None:
        signals = [f"df{i + 1}" for i in range(r0.n_areas)] + ["dptie1"]
    labels = (
        list(labels)
        if labels is not None
        else [r.label or f"run {k + 1}" for k, r in enumerate(results)]
    )
    fig, axes = plt.subplots(
        len(signals), 1, figsize=(8, 2.3 * len(signals)), sharex=True, squeeze=False
    )
    for ax, sig in zip(axes[:, 0], signals, strict=True):
        for r, lab in zip(results, labels, strict=True):
            if r.y is None:
                raise ValueError("plot_responses needs results simulated with store=True")
            q = r.signal_names.index(sig)
            ax.plot(r.t, r.y[:, q], lw=1.2, label=lab)
        kind = sig.rstrip("0123456789")
        area = sig[len(kind) :]
        ax.set_ylabel(f"{_UNITS.get(kind, sig)}\narea {area}" if area else _UNITS.get(kind, sig))
        ax.grid(alpha=0.3)
        ax.axhline(0, color="k", lw=0.5)
    axes[-1, 0].set_xlabel("t (s)")
    if t_max is not None:
        axes[-1, 0].set_xlim(0, t_max)
    axes[0, 0].legend(loc="best", fontsize=8, ncol=min(len(results), 5))
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def save_figure(fig: Any, path: str | Path, dpi: int = 120) -> None:
    """Save a figure atomically (PNG by the file's suffix) and close it."""
    from lfckit._io import atomic_open

    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format=fmt, dpi=dpi)
    _mpl().close(fig)
