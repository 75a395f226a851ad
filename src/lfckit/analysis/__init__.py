r"""Linear analysis of a case: state space, modes, damping, participation, python-control export.

The simulator's compiled form (:func:`lfckit.sim.assemble.assemble`) is a linear core with
nonlinear channels ``v_k = phi_k(z_k)``. Linearising replaces each channel by a linear map:

============  =======================================  ======================================
channel       ``nonlinear="removed"`` (default)        ``nonlinear="slope"`` (slope at 0)
============  =======================================  ======================================
GRC, limits   identity (v = z)                         identity (a rate limit is not active
                                                       at the origin)
dead zone     identity: the GDB is removed             0: inside the band nothing passes
backlash      identity                                 0 (inside the play)
fuzzy         its gradient at the origin (both modes: it is the controller)
delay         Padé approximation of order ``pade_order`` (both modes)
============  =======================================  ======================================

so "removed" is the linear system without GRC and GDB (what small-signal design assumes),
and "slope" is the linearisation about the operating point, where a dead-band governor gives
no primary response at all.

The result is

.. math:: \dot x = A x + B w, \qquad y = C x + D w

with ``w`` the area loads ΔPL_i (and, for :func:`plant`, the control signals ΔPc_i) and ``y``
the recorded signals (Δf_i, ΔPtie_i, ΔPm_i, ΔPg_i, ΔPc_i, ACE_i, …).

Modes: eigenvalues λ of A, damping ratio ζ = −Re λ/|λ|, damped frequency |Im λ|/2π (Hz),
and participation factors p_ki = φ_ki ψ_ik (right eigenvector φ_i, left eigenvector ψ_i with
ψ_i φ_i = 1; Kundur 1994, §12.2), reported as |p_ki| normalised to sum 1 over the states of
each mode.

python-control (optional dependency ``analysis``) is imported only by the export functions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from lfckit.control import NoController
from lfckit.errors import ConfigError
from lfckit.sim.assemble import LinearCore, assemble
from lfckit.sim.channels import KINDS, pade
from lfckit.system.spec import System

__all__ = [
    "LinearModel",
    "ModalAnalysis",
    "controller_transfer_functions",
    "linearize",
    "modal_analysis",
    "pade",
    "plant",
    "plot_pole_map",
]

Nonlinear = Literal["removed", "slope"]


@dataclass(frozen=True)
class LinearModel:
    """``x' = A x + B w``, ``y = C x + D w`` with names.

    Attributes
    ----------
    A, B, C, D : ndarray
    state_names, input_names, output_names : tuple of str
    nonlinear : str
        How the nonlinear channels were linearised.
    pade_order : int
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    nonlinear: str = "removed"
    pade_order: int = 3

    @property
    def n_states(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    def poles(self) -> np.ndarray:
        """Eigenvalues of A, 1/s."""
        return np.linalg.eigvals(self.A)

    def to_control(self) -> Any:
        """The model as a ``control.StateSpace`` with named inputs, outputs and states."""
        import control

        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            inputs=list(self.input_names),
            outputs=list(self.output_names),
            states=list(self.state_names),
        )

    def select(
        self, inputs: list[str] | None = None, outputs: list[str] | None = None
    ) -> LinearModel:
        """The model restricted to some inputs and outputs (by name)."""
        ii = [self._index(self.input_names, n, "input") for n in (inputs or self.input_names)]
        oo = [self._index(self.output_names, n, "output") for n in (outputs or self.output_names)]
        return LinearModel(
            self.A,
            self.B[:, ii],
            self.C[oo],
            self.D[np.ix_(oo, ii)],
            self.state_names,
            tuple(self.input_names[i] for i in ii),
            tuple(self.output_names[o] for o in oo),
            self.nonlinear,
            self.pade_order,
        )

    @staticmethod
    def _index(names: tuple[str, ...], n: str, what: str) -> int:
        try:
            return names.index(n)
        except ValueError:
            raise ConfigError(
                f"unknown {what} {n!r}; {what}s are {', '.join(names)}", field=what
            ) from None


def linear_model_of(
    core: LinearCore, *, nonlinear: Nonlinear = "removed", pade_order: int = 3, member: int = 0
) -> LinearModel:
    """Eliminate the channels of one member of a compiled batch (see the module docstring)."""
    if nonlinear not in ("removed", "slope"):
        raise ConfigError(
            f"nonlinear must be 'removed' or 'slope', got {nonlinear!r}", field="nonlinear"
        )
    A0, Bv, Bw = core.A[member], core.Bv[member], core.Bw[member]
    Sz, Sy, par = core.Sz[member], core.Sy[member], core.ch_par[member]
    nx, nw, nv = A0.shape[0], Bw.shape[1], Bv.shape[1]
    n_in = np.diff(np.append(core.ch_zrow, Sz.shape[0]))
    # each channel as a linear system z -> v (lfckit.sim.channels: the kind's linearisation)
    lins = {
        int(k): KINDS[core.ch_kind[k]].linearise(par[k], nonlinear, pade_order, core)
        for k in core.ch_order
    }
    n_p = sum(lin.a.shape[0] for lin in lins.values())
    na = nx + n_p
    # V[k] expresses v_k over [x_aug; w]
    V = np.zeros((nv, na + nw))
    Ap = np.zeros((n_p, na + nw))
    p_names: list[str] = []
    p0 = nx

    def lift(row: np.ndarray) -> np.ndarray:
        out = np.zeros(na + nw)
        out[:nx] = row[:nx]
        out[na:] = row[nx : nx + nw]
        return out + row[nx + nw :] @ V

    for k in core.ch_order:
        lin = lins[int(k)]
        r0 = core.ch_zrow[k]
        zs = [lift(Sz[r0 + q]) for q in range(n_in[k])]
        n = lin.a.shape[0]
        for r in range(n):  # internal states ξ' = a ξ + b z
            Ap[p0 - nx + r, p0 : p0 + n] = lin.a[r]
            for q in range(n_in[k]):
                Ap[p0 - nx + r] += lin.b[r, q] * zs[q]
        terms = [g * z for g, z in zip(lin.d, zs, strict=True) if g != 0.0]
        V[k] = sum(terms[1:], terms[0]) if terms else 0.0
        V[k, p0 : p0 + n] += lin.c
        p_names += [f"{core.ch_names[k]}.{lin.state}{r + 1}" for r in range(n)]
        p0 += n
    full = np.zeros((nx, na + nw))
    full[:, :nx] = A0
    full[:, na:] = Bw
    full += Bv @ V
    M = np.vstack([full, Ap])
    Y = np.zeros((Sy.shape[0], na + nw))
    for q in range(Sy.shape[0]):
        Y[q] = lift(Sy[q])
    return LinearModel(
        A=M[:, :na],
        B=M[:, na:],
        C=Y[:, :na],
        D=Y[:, na:],
        state_names=tuple(core.state_names) + tuple(p_names),
        input_names=tuple(core.w_names),
        output_names=tuple(core.output_names),
        nonlinear=nonlinear,
        pade_order=pade_order,
    )


def _system_and_controller(case: Any, controller: Any) -> tuple[System, Any]:
    if isinstance(case, System):
        system = case
        ctrl = NoController() if controller is None else controller
    else:
        from lfckit.sim.simulate import apply_changes

        system = apply_changes(case.system, case.scenario)
        ctrl = case.controller if controller is None else controller
        return system, ctrl.for_simulation(case.system)
    return system, ctrl.for_simulation(system)


def linearize(
    case: Any,
    controller: Any = None,
    *,
    nonlinear: Nonlinear = "removed",
    pade_order: int = 3,
    outputs: list[str] | None = None,
) -> LinearModel:
    """The closed loop of a case (or a system with a controller) as a linear state space.

    Parameters
    ----------
    case : Case or System
        A loaded case (its scenario's parameter changes are applied) or a system.
    controller : controller spec, optional
        Replaces the case's controller (default: the case's; for a bare system, none).
    nonlinear : {"removed", "slope"}
        How GRC, GDB and limits are linearised (module docstring).
    pade_order : int
        Order of the Padé approximation of communication delays.
    outputs : list of str, optional
        Signals (default: all the simulator records).

    Returns
    -------
    LinearModel
        Inputs: the area loads ``load1 …``; outputs: the signals.
    """
    system, ctrl = _system_and_controller(case, controller)
    core = assemble([system], [ctrl], outputs=outputs)
    return linear_model_of(core, nonlinear=nonlinear, pade_order=pade_order)


def plant(case: Any, *, nonlinear: Nonlinear = "removed", pade_order: int = 3) -> LinearModel:
    """The open-loop plant seen by the controllers: inputs loads and ΔPc_i (``pc1 …``).

    Delays of the control signals are part of the plant (Padé). Close the loop with
    :func:`controller_transfer_functions` (ACE_i → ΔPc_i) for margins and Bode plots.
    """
    system, _ = _system_and_controller(case, NoController())
    core = assemble([system], [NoController()], open_loop=True)
    return linear_model_of(core, nonlinear=nonlinear, pade_order=pade_order)


def controller_transfer_functions(case: Any, controller: Any = None) -> list[Any]:
    """Per area, the controller ``ACE_i → ΔPc_i`` as a ``control.TransferFunction``.

    The sign is included (negative feedback): PID ``−(Kp + Ki/s + Kd n s/(s + n))``, CDM
    ``−Bc/Ac``; the fuzzy PI-PD controller is linearised at the origin of its surface,
    ``(K_PI/s + K_PD)(g_e (−Ke) + g_ė (−Kde) D(s))`` with D(s) = s (ideal, improper) or
    n s/(s + n). Each comes from the controller's
    :meth:`~lfckit.control.Controller.transfer_function`.
    """
    import control

    system, ctrl = _system_and_controller(case, controller)
    return [control.tf(*ctrl.transfer_function(system, i + 1)) for i in range(system.n_areas)]


@dataclass(frozen=True)
class ModalAnalysis:
    """Modes of a linear model.

    Attributes
    ----------
    eigenvalues : ndarray (n,), complex, 1/s
        Sorted by decreasing real part (the least damped first).
    damping : ndarray (n,)
        ζ = −Re λ / |λ| (NaN for λ = 0).
    frequency_hz : ndarray (n,)
        Damped frequency |Im λ| / 2π.
    participation : ndarray (n_modes, n_states)
        Normalised participation factors |p_ki| (each row sums to 1).
    state_names : tuple of str
    """

    eigenvalues: np.ndarray
    damping: np.ndarray
    frequency_hz: np.ndarray
    participation: np.ndarray
    state_names: tuple[str, ...]
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def stable(self) -> bool:
        """All eigenvalues in the open left half plane (a zero eigenvalue counts as stable
        only when it is a conserved tie-line loop flow: check ``eigenvalues``)."""
        return bool(np.all(self.eigenvalues.real < 1e-9))

    def dominant_states(self, mode: int, n: int = 3) -> list[tuple[str, float]]:
        """The ``n`` states with the largest participation in a mode."""
        p = self.participation[mode]
        idx = np.argsort(-p)[:n]
        return [(self.state_names[i], float(p[i])) for i in idx]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: eigenvalues as [re, im] pairs, NaN as None."""

        def clean(x: float) -> float | None:
            return None if not math.isfinite(x) else float(x)

        return {
            "eigenvalues": [[float(e.real), float(e.imag)] for e in self.eigenvalues],
            "damping": [clean(z) for z in self.damping],
            "frequency_hz": [float(f) for f in self.frequency_hz],
            "participation": {
                "states": list(self.state_names),
                "factors": [[round(float(v), 6) for v in row] for row in self.participation],
            },
            **self.meta,
        }

    def to_pandas(self) -> Any:
        """The modes table as a DataFrame."""
        import pandas as pd

        return pd.DataFrame(
            {
                "re": self.eigenvalues.real,
                "im": self.eigenvalues.imag,
                "damping": self.damping,
                "frequency_hz": self.frequency_hz,
                "dominant": [
                    ", ".join(n for n, _ in self.dominant_states(i, 2))
                    for i in range(len(self.eigenvalues))
                ],
            }
        )


def modal_analysis(model: LinearModel) -> ModalAnalysis:
    """Eigenvalues, damping ratios, frequencies and participation factors of ``model.A``."""
    lam, phi = np.linalg.eig(model.A)
    # a repeated real eigenvalue (two units sharing a time constant) comes back as a pair
    # with a rounding-level imaginary part: report it as real
    tiny = np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam))
    lam = np.where(tiny, lam.real + 0j, lam)
    order = np.lexsort((-np.abs(lam.imag), -lam.real))
    lam, phi = lam[order], phi[:, order]
    psi = np.linalg.inv(phi)  # rows: left eigenvectors with psi_i phi_i = 1
    p = np.abs(phi * psi.T).T  # (modes, states): p[i, k] = |phi[k, i] psi[i, k]|
    p = p / np.maximum(p.sum(axis=1, keepdims=True), 1e-300)
    mag = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(mag > 1e-12, -lam.real / mag, np.nan)
    return ModalAnalysis(
        eigenvalues=lam,
        damping=zeta,
        frequency_hz=np.abs(lam.imag) / (2 * np.pi),
        participation=p,
        state_names=model.state_names,
        meta={"nonlinear": model.nonlinear, "pade_order": model.pade_order},
    )


def plot_pole_map(
    modes: ModalAnalysis,
    *,
    title: str | None = None,
    zeta_lines: tuple[float, ...] = (0.05, 0.1, 0.2),
) -> Any:
    """A pole map (Re, Im) with constant-damping rays; returns a matplotlib figure."""
    from lfckit.plotting import _mpl

    plt = _mpl()
    fig, (ax, axz) = plt.subplots(1, 2, figsize=(10, 4.2))
    lam = modes.eigenvalues
    for a in (ax, axz):
        a.axvline(0.0, color="0.5", lw=0.8)
        a.axhline(0.0, color="0.5", lw=0.8)
        a.plot(lam.real, lam.imag, "x", ms=7, mew=1.6)
        a.set_xlabel("Re λ (1/s)")
        a.set_ylabel("Im λ (rad/s)")
        a.grid(alpha=0.3)
    slow = lam[np.abs(lam) <= 20.0]  # the electromechanical and control modes
    r = max(1.0, float(np.abs(slow).max()) * 1.1) if slow.size else 1.0
    axz.set_xlim(-r, max(0.2 * r, float(lam.real.max()) * 1.2 + 0.05))
    axz.set_ylim(-r, r)
    for z in zeta_lines:
        th = math.acos(z)
        for sgn in (1, -1):
            axz.plot(
                [0, -r * math.cos(th) * 2],
                [0, sgn * r * math.sin(th) * 2],
                ":",
                color="0.4",
                lw=0.8,
            )
        axz.annotate(
            f"ζ={z:g}", (-r * 0.95 * math.cos(th), r * 0.95 * math.sin(th)), fontsize=7, color="0.3"
        )
    ax.set_title("all poles")
    axz.set_title("slow poles (zoom)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
