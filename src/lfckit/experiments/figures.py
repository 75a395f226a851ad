"""Figures of the reproduction (matplotlib imported inside the functions, no pyplot state).

Every function returns a :class:`matplotlib.figure.Figure`; :func:`save_png` writes one
atomically.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lfckit._io import atomic_write_bytes
from lfckit.sim import SimulationResult
from lfckit.sim.scenario import load_grid

__all__ = [
    "FIG9_SCALE",
    "WIDE",
    "ZOOM_MARGIN",
    "fig_case",
    "fig_coefficient_diagram",
    "fig_fig9",
    "fig_fig10",
    "fig_fuzzy_surface",
    "fig_literal",
    "save_png",
    "zoom_limits",
]

_YLABEL = {"df1": "Δf1 (Hz)", "df2": "Δf2 (Hz)", "dptie1": "ΔPtie (pu)"}
_STYLE = {
    "CDM-OPT": dict(color="C3", lw=1.8),
    "PID": dict(color="C0", lw=1.2),
    "Fuzzy": dict(color="C2", lw=1.2),
    "CDM": dict(color="C1", lw=1.2),
    "I": dict(color="C7", lw=1.2),
}


def _figure(w: float, h: float) -> Any:
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), layout="constrained")


def save_png(fig: Any, path: str | Path, dpi: int = 110) -> Path:
    """Render ``fig`` as PNG and write it atomically."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    atomic_write_bytes(path, buf.getvalue())
    return Path(path)


def _label(name: str) -> str:
    return "I (paper's 'PI')" if name == "I" else name


#: the paper's classical baselines: their swings set the y-scale of Figs. 5–8, so each signal
#: also gets a zoomed panel without them
WIDE = ("CDM", "I")
#: margin of a zoomed panel's y-range, relative to the range of its curves
ZOOM_MARGIN = 0.05


def zoom_limits(
    curves: Sequence[tuple[np.ndarray, np.ndarray]], t_max: float | None = None
) -> tuple[float, float] | None:
    """y-limits that show ``curves`` (``(t, y)`` pairs) over ``0 ≤ t ≤ t_max`` and nothing else.

    The range of the curves' values, widened by :data:`ZOOM_MARGIN` of it on each side (None
    when there is no finite value; a flat range gets a margin of ``ZOOM_MARGIN`` × its size or
    of one unit in the last place).
    """
    vals = []
    for t, y in curves:
        m = np.isfinite(y) if t_max is None else np.isfinite(y) & (t <= t_max)
        vals.append(y[m])
    v = np.concatenate(vals) if vals else np.array([])
    if v.size == 0:
        return None
    lo, hi = float(v.min()), float(v.max())
    pad = ZOOM_MARGIN * (hi - lo) or ZOOM_MARGIN * max(abs(lo), abs(hi)) or 1e-12
    return lo - pad, hi + pad


def fig_case(
    results: Mapping[str, SimulationResult],
    scenario: Any,
    *,
    title: str,
    tuned: Mapping[str, SimulationResult] | None = None,
    t_max: float | None = None,
    wide: Sequence[str] = WIDE,
) -> Any:
    """Figs. 5–8: load profile(s), Δf1, Δf2 and ΔPtie of every controller.

    Left column: every controller; right column (axes labelled ``"zoom:<signal>"``): the same
    signal without the controllers ``wide`` (the classical baselines, whose swings flatten the
    others), its y-limits set by the curves it shows (:func:`zoom_limits`). Dashed lines are
    lfckit's own tuned controllers (when given).
    """
    wp, _ = load_grid(scenario, 2)
    t_load = np.arange(wp.shape[0]) * scenario.dt
    areas = [a for a in range(2) if np.any(wp[:, a] != 0)]
    sig = ["df1", "df2", "dptie1"]
    n = len(sig) + 1
    fig = _figure(13.0, 2.2 * n)
    gs = fig.add_gridspec(n, 2)
    ax = fig.add_subplot(gs[0, :])
    for a in areas:
        ax.plot(t_load, wp[:, a], lw=1.2, label=f"ΔPL{a + 1}")
    ax.set_ylabel("load ΔPL (pu)")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"(a) load profile — {title}")
    axes = [ax]
    shown = [k for k in results if k not in wide]
    hidden = ", ".join(_label(k) for k in results if k in wide)
    letters = "bcdefg"
    for k, s in enumerate(sig):
        full = fig.add_subplot(gs[k + 1, 0], sharex=ax)
        zoom = fig.add_subplot(gs[k + 1, 1], sharex=ax, label=f"zoom:{s}")
        curves = []
        for name, r in results.items():
            q = r.signal_names.index(s)
            st = _STYLE.get(name, {})
            full.plot(r.t, r.y[:, q], label=_label(name), **st)
            if name in shown:
                zoom.plot(r.t, r.y[:, q], label=_label(name), **st)
                curves.append((r.t, r.y[:, q]))
        for name, r in (tuned or {}).items():
            q = r.signal_names.index(s)
            st = dict(_STYLE.get(name, {}))
            st["lw"] = 1.0
            for a in (full, zoom):
                a.plot(r.t, r.y[:, q], ls="--", label=f"{name} (lfckit-tuned)", **st)
            curves.append((r.t, r.y[:, q]))
        lim = zoom_limits(curves, t_max)
        if lim is not None:
            zoom.set_ylim(*lim)
        full.set_ylabel(_YLABEL[s])
        head = _YLABEL[s].split(" ")[0]
        full.set_title(f"({letters[k]}) {head}", fontsize=9, loc="left")
        zoom.set_title(
            f"({letters[k]}′) {head}, zoomed" + (f" (without {hidden})" if hidden else ""),
            fontsize=9,
            loc="left",
        )
        for a in (full, zoom):
            a.axhline(0, color="k", lw=0.5)
        axes += [full, zoom]
    for a in axes:
        a.grid(alpha=0.3)
    for a in axes[-2:]:
        a.set_xlabel("time t (s)")
    if t_max is not None:
        ax.set_xlim(0, t_max)
    axes[1].legend(loc="lower right", fontsize=7, ncol=3)
    axes[2].legend(loc="lower right", fontsize=7, ncol=2)
    return fig


#: Fig. 9 shows J in units of FIG9_SCALE Hz·s (×10⁻³)
_FIG9_FACTOR = 1e3
FIG9_SCALE = 1 / _FIG9_FACTOR


def fig_fig9(
    fig9: Mapping[tuple[str, tuple[float, float]], SimulationResult],
    controllers: Sequence[str],
    scales: Sequence[float],
    *,
    window: int = 1,
) -> Any:
    """Fig. 9: J = IAE(Δf1) + IAE(Δf2) over 0–50 s for Tg and Tt of both areas scaled."""
    nc = len(controllers)
    fig = _figure(4.2 * nc, 4.0)
    axes = np.atleast_1d(fig.subplots(1, nc))
    pct = [f"{(s - 1) * 100:+.0f} %" for s in scales]
    vals = {
        c: np.array([[fig9[(c, (sg, st))].J(window)["IAE"] for st in scales] for sg in scales])
        for c in controllers
    }
    vmax = max(np.nanmax(v) for v in vals.values())
    vmin = min(np.nanmin(v) for v in vals.values())
    im = None
    for ax, c in zip(axes, controllers, strict=True):
        v = vals[c] * _FIG9_FACTOR
        im = ax.imshow(
            v, origin="lower", cmap="viridis", vmin=vmin * _FIG9_FACTOR, vmax=vmax * _FIG9_FACTOR
        )
        for i in range(len(scales)):
            for j in range(len(scales)):
                ax.text(
                    j,
                    i,
                    f"{v[i, j]:.2f}",
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="w" if v[i, j] < (vmin + vmax) / 2 * _FIG9_FACTOR else "k",
                )
        ax.set_xticks(range(len(scales)), pct)
        ax.set_yticks(range(len(scales)), pct)
        ax.set_xlabel("change of Tt1, Tt2")
        ax.set_ylabel("change of Tg1, Tg2")
        ax.set_title(f"{c}: J = ΣIAE(Δf) (×10⁻³ Hz·s)", fontsize=9)
    if im is not None:
        fig.colorbar(im, ax=list(axes), shrink=0.8, label="J (×10⁻³ Hz·s)")
    return fig


def fig_fig10(
    fig9: Mapping[tuple[str, tuple[float, float]], SimulationResult],
    controller: str,
    scales: Sequence[float],
    *,
    t_max: float = 30.0,
) -> Any:
    """Fig. 10: Δf1, Δf2 of ``controller`` for every (Tg, Tt) change of Fig. 9."""
    import matplotlib as mpl

    fig = _figure(9.0, 6.0)
    axes = fig.subplots(2, 1, sharex=True)
    cmap = mpl.colormaps["coolwarm"]
    combos = [(sg, st) for sg in scales for st in scales]
    for ax, s in zip(axes, ("df1", "df2"), strict=True):
        for sg, st in combos:
            r = fig9[(controller, (sg, st))]
            q = r.signal_names.index(s)
            nominal = sg == 1.0 and st == 1.0
            x = (sg * st - min(scales) ** 2) / (max(scales) ** 2 - min(scales) ** 2)
            ax.plot(
                r.t,
                r.y[:, q],
                color="k" if nominal else cmap(x),
                lw=2.0 if nominal else 0.8,
                alpha=1.0 if nominal else 0.8,
                label="nominal" if nominal else None,
            )
        ax.set_ylabel(_YLABEL[s])
        ax.grid(alpha=0.3)
        ax.axhline(0, color="k", lw=0.5)
    axes[0].set_title(
        f"{controller}: Tg and Tt of both areas changed by 0, ±25 %, ±50 % "
        "(25 combinations; colour: blue = faster, red = slower)",
        fontsize=9,
    )
    axes[0].legend(loc="lower right", fontsize=8)
    axes[-1].set_xlabel("time t (s)")
    axes[-1].set_xlim(0, t_max)
    return fig


def fig_coefficient_diagram(polys: Mapping[str, Sequence[np.ndarray]]) -> Any:
    """Coefficient diagrams (Manabe): a_i and γ_i against i, one column per area.

    ``polys[label] = [P_area1, P_area2]`` (descending coefficient arrays, all > 0).
    """
    from lfckit.cdm import stability_indices, stability_limits

    fig = _figure(11.0, 7.0)
    axes = fig.subplots(2, 2)
    marks = "osd^v<>"
    for a in range(2):
        ax_a, ax_g = axes[0, a], axes[1, a]
        for k, (label, ps) in enumerate(polys.items()):
            p = np.asarray(ps[a], dtype=float)
            n = p.size - 1
            i = np.arange(n, -1, -1)
            ax_a.semilogy(i, np.abs(p), marker=marks[k % 7], label=label)
            if np.all(p > 0):
                g = stability_indices(p)
                ax_g.semilogy(np.arange(1, n), g, marker=marks[k % 7], label=f"γ_i {label}")
                if label.startswith("achieved P, paper"):
                    gs = stability_limits(g)
                    gs = np.where(gs > 0, gs, np.nan)
                    ax_g.semilogy(
                        np.arange(1, n), gs, ls="--", color="k", lw=0.8, label=f"γ*_i {label}"
                    )
        for ax in (ax_a, ax_g):
            ax.set_xlim(ax.get_xlim()[::-1])
            ax.xaxis.get_major_locator().set_params(integer=True)
            ax.grid(True, which="both", alpha=0.3)
            ax.set_xlabel("i (power of s)")
        ax_a.set_ylabel("coefficient a_i of P(s)")
        ax_g.set_ylabel("stability index γ_i (–)")
        ax_g.axhline(1.0, color="gray", lw=0.6)
        ax_a.set_title(f"area {a + 1}: coefficients", fontsize=10)
        ax_g.set_title(f"area {a + 1}: stability indices", fontsize=10)
        ax_a.legend(fontsize=7)
        ax_g.legend(fontsize=7)
    return fig


def fig_fuzzy_surface() -> Any:
    """The control surface of the paper's fuzzy PI-PD rule base (Table A.1)."""
    from lfckit.control import FuzzyInference, plot_surface

    return plot_surface(
        FuzzyInference.paper(),
        title="Fuzzy PI-PD surface u_f(e, ė), Table A.1, Mamdani min/min/max/centroid",
    )


def fig_literal(
    paper: Mapping[str, SimulationResult],
    literal: Mapping[str, SimulationResult],
    long: Mapping[str, SimulationResult],
    *,
    grc: float,
    literal_grc: float,
) -> Any:
    """Literal reading: Δf1 of Case 2 beside the paper reading, and the literal run extended.

    Parameters
    ----------
    paper, literal, long : mapping of str to SimulationResult
        Case 2 under the paper reading, the literal reading, and the literal reading extended.
    grc, literal_grc : float, pu/s
        The GRC rate of the paper reading and of the literal one (titles).
    """
    fig = _figure(10.0, 7.5)
    axes = fig.subplots(3, 1)
    for name, r in paper.items():
        q = r.signal_names.index("df1")
        axes[0].plot(r.t, r.y[:, q], label=_label(name), **_STYLE.get(name, {}))
    for name, r in literal.items():
        q = r.signal_names.index("df1")
        axes[1].plot(r.t, r.y[:, q], label=_label(name), **_STYLE.get(name, {}))
    for name, r in long.items():
        q = r.signal_names.index("df1")
        axes[2].plot(r.t, r.y[:, q], label=_label(name), **_STYLE.get(name, {}))
    t_lit = max(r.t_end for r in literal.values())
    t_long = max(r.t_end for r in long.values())
    axes[0].set_title(f"(a) paper reading (GRC {grc:g} pu/s): Case 2", fontsize=9)
    axes[1].set_title(
        f"(b) literal reading, GRC {literal_grc * 60:.6g}/60 pu/s: Case 2, 0–{t_lit:g} s",
        fontsize=9,
    )
    axes[2].set_title(f"(c) literal reading, the same run extended to {t_long:g} s", fontsize=9)
    for ax in axes:
        ax.set_ylabel("Δf1 (Hz)")
        ax.set_xlabel("time t (s)")
        ax.grid(alpha=0.3)
        ax.axhline(0, color="k", lw=0.5)
        ax.legend(fontsize=7, ncol=5, loc="lower right")
    return fig
