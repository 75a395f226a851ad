r"""CDM controller design: solve Ac·D + Bc·N = P_target for Ac(s), Bc(s), :func:`cdm_design`.

The two-parameter CDM loop (paper Fig. 2) has the plant N(s)/D(s) and the controller
polynomials Ac(s) (forward denominator) and Bc(s) (feedback numerator); its characteristic
polynomial is (eq. 6)

.. math:: P(s) = A_c(s) D(s) + B_c(s) N(s).

:func:`cdm_design` checks the inputs, builds the target (given, or from τ, γ and a_0), solves
the linear system of :mod:`lfckit.cdm.diophantine` exactly, in the least-squares sense, or on
a chosen subset of the coefficient equations, and returns the :class:`~lfckit.cdm.report.
CdmDesign` report. The paper's CDM-OPT reading is :func:`lfckit.cdm.paper_cdm_opt_design`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfckit.cdm._poly import as_poly, format_received
from lfckit.cdm.diophantine import build_system, solve_system
from lfckit.cdm.indices import lipatov_check, reference_numerator, target_polynomial
from lfckit.cdm.report import CdmDesign, design_indices
from lfckit.errors import DesignError

__all__ = ["Mode", "cdm_design"]

FloatArray = NDArray[np.float64]
Mode = Literal["exact", "lstsq", "rows"]


def _check_degree(name: str, value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise DesignError(
            f"{name}: received {value!r}, expected a non-negative integer degree; hint: the "
            f"paper's CDM-OPT controller has deg_ac = 2, deg_bc = 2"
        )
    return int(value)


def _resolve_target(
    num: FloatArray,
    target: ArrayLike | None,
    tau: float | None,
    gamma: ArrayLike | None,
    a0: float | None,
    kb0: float | None,
) -> FloatArray:
    if target is not None:
        if tau is not None or gamma is not None or a0 is not None:
            raise DesignError(
                "received both target and (tau, gamma, a0), expected one of them; hint: pass "
                "target=P or tau=..., gamma=..., a0=..."
            )
        return as_poly(target, "target", min_len=2)
    if tau is None or gamma is None:
        raise DesignError(
            f"received tau={tau!r}, gamma={gamma!r} and no target, expected a target "
            f"polynomial or both tau and gamma; hint: gamma=manabe_standard_form(n)"
        )
    if a0 is None:
        if kb0 is None:
            raise DesignError(
                "received tau and gamma but neither a0 nor kb0, expected one of them to fix "
                "the scale of P; hint: a0 = kb0·N(0) for an integral controller"
            )
        a0 = float(kb0) * float(num[-1])
    return target_polynomial(a0, tau, gamma)


def cdm_design(
    num: ArrayLike,
    den: ArrayLike,
    *,
    deg_ac: int,
    deg_bc: int,
    integral: bool = True,
    kb0: float | None = None,
    target: ArrayLike | None = None,
    tau: float | None = None,
    gamma: ArrayLike | None = None,
    a0: float | None = None,
    mode: Mode = "exact",
    rows: Sequence[int] | None = None,
    lstsq_weighting: Literal["relative", "absolute"] = "relative",
) -> CdmDesign:
    r"""Design Ac(s), Bc(s) from Ac·D + Bc·N = P_target.

    Parameters
    ----------
    num, den : array_like
        Plant N(s), D(s), highest power first (see
        :func:`lfckit.cdm.area_plant_polynomials`).
    deg_ac, deg_bc : int
        Degrees of Ac and Bc.
    integral : bool, default True
        Integral action, Ac(0) = 0 (the s^0 coefficient of Ac is fixed to zero).
    kb0 : float, optional
        Fix Bc(0) = K_B0 instead of solving for it.
    target : array_like, optional
        Target P(s), highest power first. Give this *or* ``tau`` and ``gamma``.
    tau : float, s, optional
        Equivalent time constant of the target (eq. 8).
    gamma : array_like, optional
        Stability indices γ_1 ... γ_{n-1} of the target (eq. 7).
    a0 : float, optional
        Constant coefficient of the target; default ``kb0 * N(0)`` when ``kb0`` is given.
    mode : {"exact", "lstsq", "rows"}, default "exact"
        ``"exact"``: the system must be square and nonsingular, else :class:`DesignError`
        (naming unknowns vs equations, the rank, and the square structures for this plant).
        ``"lstsq"``: minimise the weighted residual over all coefficient equations.
        ``"rows"``: solve exactly the equations of the powers of s in ``rows``, ignore the
        others; the subset must be square and nonsingular.
    rows : sequence of int, optional
        Powers of s for ``mode="rows"``, e.g. ``(0, 1, 3, 5, 6)``.
    lstsq_weighting : {"relative", "absolute"}, default "relative"
        For ``"lstsq"``: ``"relative"`` minimises :math:`\sum_k ((P_k - T_k)/|T_k|)^2`
        (a zero target coefficient is weighted by 1/max|T|), so that coefficients spanning
        many decades count alike; ``"absolute"`` minimises :math:`\sum_k (P_k - T_k)^2`.

    Returns
    -------
    CdmDesign

    Raises
    ------
    DesignError
        Bad input, a non-square or singular system in "exact"/"rows" mode, or an equation
        with no unknown that does not hold (e.g. a0 != kb0·N(0) with integral action).

    Notes
    -----
    With :math:`A_c = \sum_k \alpha_k s^k` and :math:`B_c = \sum_k \beta_k s^k`, the
    coefficient of :math:`s^m` in :math:`A_c D + B_c N` is
    :math:`\sum_k \alpha_k d_{m-k} + \sum_k \beta_k n_{m-k}`, linear in the unknowns: a
    Sylvester matrix with one column per free coefficient and one row per power of s,
    :math:`m = 0 \dots \max(\deg A_c + \deg D, \deg B_c + \deg N, \deg P_{target})`.
    Rows without any free coefficient (P(0) = kb0·N(0) when Ac(0) = 0 and D(0) = 0) are
    checked for consistency and not counted as equations. Rank and solution use a
    row/column-equilibrated matrix because the coefficients span many decades.

    Examples
    --------
    Classical CDM for a plant 1/(s (s + 1)) with a PI-like controller (deg Ac = deg Bc = 1):

    >>> d = cdm_design([1.0], [1.0, 1.0, 0.0], deg_ac=1, deg_bc=1, integral=False,
    ...                target=[1.0, 3.0, 3.0, 1.0])
    >>> d.ac, d.bc
    (array([1., 2.]), array([1., 1.]))
    """
    n = as_poly(num, "num", min_len=1)
    d = as_poly(den, "den", min_len=1)
    p = _check_degree("deg_ac", deg_ac)
    q = _check_degree("deg_bc", deg_bc)
    if mode not in ("exact", "lstsq", "rows"):
        raise DesignError(
            f"mode: received {mode!r}, expected 'exact', 'lstsq' or 'rows'; hint: 'rows' needs "
            f"rows=[powers of s] as well"
        )
    if lstsq_weighting not in ("relative", "absolute"):
        raise DesignError(
            f"lstsq_weighting: received {lstsq_weighting!r}, expected 'relative' or 'absolute'"
        )
    if (rows is not None) != (mode == "rows"):
        raise DesignError(
            f"received mode={mode!r} with rows={rows!r}, expected rows exactly when "
            f"mode='rows'; hint: cdm_design(..., mode='rows', rows=[0, 1, 3, 5, 6])"
        )
    if kb0 is not None:
        try:
            kb0 = float(kb0)
        except (TypeError, ValueError) as exc:
            raise DesignError(f"kb0: received {kb0!r}, expected a finite number") from exc
        if not np.isfinite(kb0):
            raise DesignError(f"kb0: received {kb0!r}, expected a finite number")
    if integral and p == 0:
        raise DesignError(
            "received deg_ac = 0 with integral=True, expected deg_ac >= 1 (Ac(0) = 0 leaves no "
            "coefficient in a constant Ac); hint: use deg_ac >= 1 or integral=False"
        )
    tgt = _resolve_target(n, target, tau, gamma, a0, kb0)
    deg_p = max(p + d.size - 1, q + n.size - 1)
    if mode == "exact" and tgt.size - 1 < deg_p:
        need = f"; {deg_p - 1} stability indices" if target is None else ""
        raise DesignError(
            f"received a target of degree {tgt.size - 1} for deg Ac = {p}, deg Bc = {q} and "
            f"deg D = {d.size - 1}, expected degree {deg_p} = deg(Ac·D + Bc·N) (a shorter "
            f"target forces the leading coefficients of Ac to zero: an improper controller)"
            f"; hint: a target of degree {deg_p}{need}, or lower deg_ac"
        )
    sys_ = build_system(n, d, p, q, integral, None if kb0 is None else float(kb0), tgt)
    x, exact_rows, cond = solve_system(
        sys_,
        num=n,
        den=d,
        deg_ac=p,
        deg_bc=q,
        integral=integral,
        kb0=kb0,
        mode=mode,
        rows=rows,
        lstsq_weighting=lstsq_weighting,
    )
    n_eq = sys_.matrix.shape[0]

    ac = np.zeros(p + 1)
    for k, slot in enumerate(sys_.ac_slots):
        if slot is not None:
            ac[p - k] = x[slot]
    bc = np.zeros(q + 1)
    for k, slot in enumerate(sys_.bc_slots):
        if slot is not None:
            bc[q - k] = x[slot]
    if kb0 is not None:
        bc[q] = float(kb0)

    achieved_asc = sys_.matrix @ x + sys_.fixed
    achieved = np.ascontiguousarray(achieved_asc[::-1])
    target_full = np.ascontiguousarray(sys_.target[::-1])
    denom = np.abs(target_full).copy()
    top = float(np.max(denom))
    denom[denom == 0.0] = top if top > 0 else 1.0
    residual = (target_full - achieved) / denom

    ach_trim = np.trim_zeros(achieved, "f")
    if ach_trim.size < 2:
        raise DesignError(
            f"the achieved P(s) = {format_received(achieved)} has degree < 1, expected a "
            f"closed-loop polynomial; hint: check the plant and the controller degrees"
        )
    g, t = design_indices(achieved)
    tg, tt = design_indices(target_full)
    try:
        f_gain: float | None = reference_numerator(achieved, n)
    except DesignError:
        f_gain = None
    return CdmDesign(
        num=n,
        den=d,
        ac=ac,
        bc=bc,
        F=f_gain,
        target=target_full,
        achieved=achieved,
        gamma=g,
        tau=t,
        target_gamma=tg,
        target_tau=tt,
        roots=np.roots(ach_trim).astype(np.complex128),
        residual=residual,
        lipatov=lipatov_check(ach_trim),
        target_lipatov=lipatov_check(np.trim_zeros(target_full, "f")),
        mode=mode,
        rows=tuple(int(k) for k in exact_rows),
        deg_ac=p,
        deg_bc=q,
        integral=bool(integral),
        kb0=None if kb0 is None else float(kb0),
        unknowns=sys_.names,
        n_equations=n_eq,
        condition=cond,
    )
