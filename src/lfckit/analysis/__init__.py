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
from typing import Any

import numpy as np

from lfckit.control import NoController
from lfckit.sim.assemble import assemble
from lfckit.sim.channels import pade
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

from lfckit.sim.linear import LinearModel, ModalAnalysis, Nonlinear, linear_model_of, modal_analysis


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
