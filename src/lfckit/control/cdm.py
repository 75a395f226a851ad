r"""CDM controller: the spec, its realisation as a state space, its on-the-fly design.

In the paper's two-parameter CDM loop (Fig. 2) the controller output is
u = F r − (Bc/Ac) y. For load frequency control r = 0 and y is the area control error, so the
block is negative feedback of the ACE:

.. math:: \Delta P_{c,i}(s) = -\frac{B_c(s)}{A_c(s)}\, ACE_i(s).

The realisation is a proper state space in controllable canonical form (no signal is
differentiated, whatever Bc). See :func:`cdm_state_space`. A spec given as (τ, γ, K_B0) is
designed into Ac, Bc on the nominal system by :meth:`CDMController.for_simulation`
(:func:`lfckit.control.cdm_design.design_cdm_controller`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar, Literal, Self

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import model_validator

from lfckit.cdm._poly import as_poly, format_received
from lfckit.config.types import PositiveReal
from lfckit.control.base import Controller, FiniteFloat, Gains, StateSpace, per_area_list
from lfckit.control.cdm_design import design_cdm_controller
from lfckit.control.registry import register_controller
from lfckit.errors import DesignError

if TYPE_CHECKING:
    from lfckit.sim.assemble import Expr, _Builder
    from lfckit.system.spec import System

__all__ = ["CDMController", "cdm_blocks", "cdm_feedforward_gain", "cdm_state_space"]


class CDMController(Controller):
    """Coefficient-diagram-method two-parameter controller with r = 0.

    ``ΔPc(s) = −Bc(s)/Ac(s) · ACE(s)``, realised as a proper state space (no signal is
    differentiated; :func:`cdm_state_space`).

    Parameters
    ----------
    ac, bc : list of list of float
        Per area, the coefficients of Ac(s) and Bc(s) in descending powers of s (area 1 of the
        paper's Table 2: ``ac = [0.0014, 2.0318, 0.0]``, ``bc = [6.9261, 12.4314, 20.5126]``).
        Alternatively give ``tau``, ``gamma`` and ``kb0`` to design the controller on the fly.
    tau : float, s
        Equivalent time constant (shared by all areas).
    gamma : list of float
        Stability indices γ1 … γ_{n−1} (shared by all areas).
    kb0 : float or list of float
        Bc(0) per area.
    design : {"paper", "exact"}
        How (τ, γ, K_B0) become Ac, Bc on each area's plant (:func:`lfckit.cdm.area_plant`):
        ``paper`` solves the rows s⁰, s¹, s³, s⁵, s⁶ of Ac·D + Bc·N = P_target (the reading
        that recovers the paper's Table 2; one non-reheat unit per area, 5 γ); ``exact``
        places every coefficient with deg Ac = deg Bc = m, the smallest square structure
        (m = 4 and 7 γ for the paper's plant). See
        :func:`lfckit.control.cdm_design.design_cdm_controller`.
    """

    type: Literal["cdm"] = "cdm"
    ac: list[list[FiniteFloat]] | None = None
    bc: list[list[FiniteFloat]] | None = None
    tau: PositiveReal | None = None
    gamma: list[PositiveReal] | None = None
    kb0: Gains | None = None
    design: Literal["paper", "exact"] = "paper"
    per_area: ClassVar[tuple[str, ...]] = ("kb0",)
    shared: ClassVar[tuple[str, ...]] = ("tau",)
    vectors: ClassVar[dict[str, int]] = {"gamma": 5}
    positive: ClassVar[tuple[str, ...]] = ("tau", "gamma", "kb0")

    @model_validator(mode="after")
    def _check(self) -> Self:
        direct = self.ac is not None or self.bc is not None
        designed = self.tau is not None or self.gamma is not None or self.kb0 is not None
        if direct and designed:
            raise ValueError("give either 'ac' and 'bc', or 'tau', 'gamma' and 'kb0', not both")
        if direct and (self.ac is None or self.bc is None):
            raise ValueError("'ac' and 'bc' must be given together")
        if designed and (self.tau is None or self.gamma is None or self.kb0 is None):
            raise ValueError("'tau', 'gamma' and 'kb0' must be given together")
        if not direct and not designed:
            raise ValueError("a cdm controller needs 'ac' and 'bc', or 'tau', 'gamma' and 'kb0'")
        return self

    def check_areas(self, n_areas: int) -> None:
        super().check_areas(n_areas)
        if self.ac is not None and (len(self.ac) != n_areas or len(self.bc or []) != n_areas):
            raise ValueError(
                f"'ac' and 'bc' need one coefficient list per area ({n_areas}), got "
                f"{len(self.ac)} and {len(self.bc or [])}"
            )
        if self.kb0 is not None:
            per_area_list(self.kb0, n_areas, "kb0")

    def n_areas_given(self) -> int:
        return len(self.ac) if self.ac is not None else super().n_areas_given()

    def check_tunable(self) -> None:
        if self.ac is not None:
            raise ValueError(
                "a cdm controller is tuned through 'tau', 'gamma' and 'kb0'; give those in "
                "[controller] (as a start or reference), not 'ac'/'bc'"
            )

    def for_simulation(self, system: System) -> CDMController:
        """Itself when given as Ac, Bc; else designed on ``system`` (raises DesignError)."""
        if self.ac is not None:
            return self
        return design_cdm_controller(system, self)

    def check_realisable(self) -> None:
        """DesignError unless every area's Ac has a non-zero leading coefficient, deg Bc <=
        deg Ac and Bc/a_m is finite (a (τ, γ, K_B0) spec is checked by its design)."""
        for i, (ac, bc) in enumerate(zip(self.ac or [], self.bc or [], strict=True)):
            a = np.asarray(ac, float)
            if a.size == 0 or a[0] == 0.0 or len(bc) > a.size:
                raise DesignError(f"area {i + 1}: Ac, Bc have no proper realisation")
            with np.errstate(all="ignore"):
                if not np.all(np.isfinite(np.asarray(bc, float) / a[0])):
                    raise DesignError(f"area {i + 1}: Bc/Ac overflows")

    def hf_gain(self, system: System | None = None) -> float | None:
        """``max_i |b_m / a_m|`` when deg Bc = deg Ac = m (else 0 for that area).

        A (τ, γ, K_B0) spec is designed on ``system`` first; without a system it has no gain
        (``None``).
        """
        ctrl = self
        if self.ac is None:
            if system is None:
                return None
            ctrl = self.for_simulation(system)
        out = 0.0
        for ac, bc in zip(ctrl.ac, ctrl.bc or [], strict=True):  # type: ignore[arg-type]
            if len(bc) == len(ac):
                out = max(out, abs(bc[0] / ac[0]))
        return out

    def state_space(self, system: System | None, area: int) -> StateSpace:
        """The canonical form of :func:`cdm_blocks` (a (τ, γ, K_B0) spec is designed first)."""
        ctrl = self
        if self.ac is None:
            if system is None:
                raise DesignError("a cdm controller given as (tau, gamma, kb0) needs a system")
            ctrl = self.for_simulation(system)
        a, b, c, d = cdm_blocks([ctrl], len(ctrl.ac))[area - 1]  # type: ignore[arg-type]
        return a[0], b[0], c[0], float(d[0])

    def transfer_function(self, system: System | None, area: int) -> tuple[np.ndarray, np.ndarray]:
        """``(−Bc, Ac)`` of ``area`` (from 1)."""
        ctrl = self if self.ac is not None or system is None else self.for_simulation(system)
        if ctrl.ac is None:
            raise DesignError("a cdm controller given as (tau, gamma, kb0) needs a system")
        return -np.asarray(ctrl.bc[area - 1], float), np.asarray(ctrl.ac[area - 1], float)  # type: ignore[index]

    def structure_key(self) -> tuple:
        return (
            type(self).__name__,
            tuple(len(a) for a in (self.ac or [])),
            tuple(len(b) for b in (self.bc or [])),
        )

    @classmethod
    def build(
        cls,
        bld: _Builder,
        members: Sequence[Controller],
        systems: Sequence[System],
        ace: list[Expr],
    ) -> list[Expr]:
        """One controllable-canonical block ``ctrl<i>`` per area (:func:`cdm_blocks`)."""
        blocks = cdm_blocks(members, len(ace))  # type: ignore[arg-type]
        out = []
        for i, (a, b, c, d) in enumerate(blocks):
            out.append(bld.ss_block(f"ctrl{i + 1}", a, b, c, d, ace[i]))
        return out


register_controller(CDMController)

FloatArray = NDArray[np.float64]

_COMMON_ROOT_RTOL = 1e-8


def _controller_polys(ac: ArrayLike, bc: ArrayLike) -> tuple[FloatArray, FloatArray]:
    a = as_poly(ac, "ac", min_len=1, leading_nonzero=True)
    b = as_poly(bc, "bc", min_len=1, leading_nonzero=False)
    b = np.trim_zeros(b, "f") if np.any(b != 0.0) else np.zeros(1)
    if b.size > a.size:
        raise DesignError(
            f"received Bc = {format_received(b)} (degree {b.size - 1}) and Ac = "
            f"{format_received(a)} (degree {a.size - 1}), expected deg Bc <= deg Ac for a "
            f"proper controller; hint: raise the degree of Ac (a derivative-filter pole)"
        )
    return a, b


def cdm_state_space(
    ac: ArrayLike, bc: ArrayLike
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    r"""Minimal state space of the CDM feedback block u = −Bc(s)/Ac(s) · y.

    Parameters
    ----------
    ac : array_like, shape (m + 1,)
        Ac(s), highest power first, leading coefficient != 0 (e.g. ``[a2, a1, 0]``).
    bc : array_like, shape (<= m + 1,)
        Bc(s), highest power first, deg Bc <= deg Ac (leading zeros are ignored).

    Returns
    -------
    A : ndarray, shape (m, m), 1/s
    B : ndarray, shape (m, 1)
    C : ndarray, shape (1, m)
    D : ndarray, shape (1, 1)
        With input y (the area's ACE, pu) and output u (ΔPc, pu):
        :math:`\dot x = A x + B y,\ u = C x + D y` and
        :math:`C (sI - A)^{-1} B + D = -B_c(s)/A_c(s)`.

    Raises
    ------
    DesignError
        deg Bc > deg Ac, a zero leading coefficient of Ac, non-finite coefficients, or
        Ac and Bc with a common root (the realisation would not be minimal).

    Notes
    -----
    Controllable canonical form of the monic :math:`\tilde a = A_c/a_m`,
    :math:`\tilde b = B_c/a_m` (Bc zero-padded to degree m):

    .. math::
        A = \begin{bmatrix} -\tilde a_{m-1} & -\tilde a_{m-2} & \cdots & -\tilde a_0 \\
                             1 & 0 & \cdots & 0 \\ & \ddots & & \vdots \\
                             0 & \cdots & 1 & 0 \end{bmatrix},\quad
        B = \begin{bmatrix} 1 \\ 0 \\ \vdots \\ 0 \end{bmatrix},\quad
        C = -\bigl[\tilde b_{m-1} - \tilde b_m \tilde a_{m-1},\ \dots,\
                   \tilde b_0 - \tilde b_m \tilde a_0\bigr],\quad
        D = -\tilde b_m = -b_m / a_m .

    No state is a derivative of the input, so the block can be integrated as it is. For the
    paper's Ac = a2 s² + a1 s, A = [[−a1/a2, 0], [1, 0]] is lower triangular: its
    eigenvalues are exactly −a1/a2 (≈ −1451 rad/s for area 1, the derivative-filter pole,
    which sets the stiffness of the closed loop) and 0 (the integrator). The first state is
    y filtered by 1/(s + a1/a2), the second its integral. The direct term D = −b2/a2 is
    large (≈ −4947 for area 1): the controller's high-frequency gain.

    Examples
    --------
    >>> A, B, C, D = cdm_state_space([0.0014, 2.0318, 0.0], [6.9261, 12.4314, 20.5126])
    >>> round(float(A[0, 0]), 3), round(float(D[0, 0]), 3)
    (-1451.286, -4947.214)
    """
    a, b = _controller_polys(ac, bc)
    m = a.size - 1
    if m > 0 and b.size > 1 and np.any(b != 0.0):
        ra, rb = np.roots(a), np.roots(b)
        common = [
            complex(r)
            for r in ra
            if rb.size and np.min(np.abs(rb - r)) <= _COMMON_ROOT_RTOL * max(1.0, abs(r))
        ]
        if common:
            txt = ", ".join(f"{r:.6g}" for r in common)
            raise DesignError(
                f"received Ac = {format_received(a)} and Bc = {format_received(b)} with the "
                f"common root(s) {txt}, expected coprime polynomials for a minimal "
                f"realisation; hint: cancel the common factor from both"
            )
    lead = a[0]
    at = a / lead
    bt = np.concatenate((np.zeros(a.size - b.size), b)) / lead
    d = np.array([[-bt[0]]])
    if m == 0:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), d
    big_a = np.zeros((m, m))
    big_a[0, :] = -at[1:] + 0.0  # + 0.0 turns -0.0 into 0.0
    big_a[np.arange(1, m), np.arange(0, m - 1)] = 1.0
    big_b = np.zeros((m, 1))
    big_b[0, 0] = 1.0
    big_c = -(bt[1:] - bt[0] * at[1:]).reshape(1, m)
    return big_a, big_b, big_c, d


def cdm_feedforward_gain(ac: ArrayLike, bc: ArrayLike, num: ArrayLike, den: ArrayLike) -> float:
    r"""Reference numerator F = P(0)/N(0) of the closed loop, P = Ac·D + Bc·N (eq. 14).

    Parameters
    ----------
    ac, bc : array_like
        Controller polynomials, highest power first.
    num, den : array_like
        Plant N(s), D(s), highest power first, N(0) != 0.

    Returns
    -------
    F : float
        The constant prefilter of u = F r − (Bc/Ac) y that gives y → r in steady state.
        When Ac(0)·D(0) = 0 (integral controller, or the LFC plant whose D(0) = 0),
        F = Bc(0) = K_B0. For LFC r = 0, so F does not enter the simulation.
    """
    a, b = _controller_polys(ac, bc)
    n = as_poly(num, "num", min_len=1, leading_nonzero=False)
    d = as_poly(den, "den", min_len=1, leading_nonzero=False)
    if n[-1] == 0.0:
        raise DesignError(
            f"num: received N(s) = {format_received(n)} with N(0) = 0, expected N(0) != 0; "
            f"hint: an isolated area (no tie-line) has N(s) = B s, F is undefined"
        )
    p0 = a[-1] * d[-1] + b[-1] * n[-1]
    return float(p0 / n[-1])


def _lead_trim(p: np.ndarray) -> np.ndarray:
    nz = np.flatnonzero(p)
    return p[nz[0] :] if nz.size else p[:0]


def cdm_blocks(
    controllers: Sequence[CDMController], n_areas: int
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Per area, the stacked (A, B, C, D) of ``ΔPc = −Bc/Ac · ACE`` over the members.

    The controllable canonical form of :func:`cdm_state_space`, vectorised over the members
    (a test checks that they agree); shapes ``(M, m, m)``, ``(M, m)``, ``(M, m)``, ``(M,)``.
    Unlike that function it does not reject Ac and Bc with a common root: the realisation is
    then not minimal, and an unstable cancelled mode shows as a diverging simulation.
    """
    na = n_areas
    out = []
    for i in range(na):
        a_raw = [_lead_trim(np.asarray(c.ac[i], float)) for c in controllers]
        deg = a_raw[0].size - 1
        if any(a.size - 1 != deg for a in a_raw) or deg < 0:
            raise DesignError(f"area {i + 1}: every member needs Ac of the same degree")
        A_ = np.stack(a_raw)
        bcs = []
        for c in controllers:
            b = _lead_trim(np.asarray(c.bc[i], float))
            if b.size > deg + 1:
                raise DesignError(
                    f"area {i + 1}: deg Bc = {b.size - 1} > deg Ac = {deg}; "
                    "the controller would not be proper"
                )
            bcs.append(np.concatenate([np.zeros(deg + 1 - b.size), b]))
        B_ = np.stack(bcs)
        lead = A_[:, :1]
        at, bt = A_ / lead, B_ / lead
        m = len(controllers)
        a = np.zeros((m, deg, deg))
        if deg:
            a[:, 0, :] = -at[:, 1:] + 0.0
            a[:, np.arange(1, deg), np.arange(0, deg - 1)] = 1.0
        b = np.zeros((m, deg))
        if deg:
            b[:, 0] = 1.0
        c = -(bt[:, 1:] - bt[:, :1] * at[:, 1:])
        d = -bt[:, 0]
        out.append((a, b, c, d))
    return out
