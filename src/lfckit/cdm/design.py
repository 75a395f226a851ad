r"""CDM controller design: the Diophantine (Sylvester) equation Ac·D + Bc·N = P_target.

The two-parameter CDM loop (paper Fig. 2) has the plant N(s)/D(s) and the controller
polynomials Ac(s) (forward denominator) and Bc(s) (feedback numerator); its characteristic
polynomial is (eq. 6)

.. math:: P(s) = A_c(s) D(s) + B_c(s) N(s).

Matching P(s) coefficient by coefficient with a target polynomial is a linear system in the
controller coefficients. :func:`cdm_design` builds it, says when it is not square or is
singular (and which controller structures would be square), and solves it exactly, in the
least-squares sense, or on a chosen subset of the coefficient equations (the paper's CDM-OPT
reading, :func:`paper_cdm_opt_design`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfckit.cdm._poly import as_poly, format_poly, format_received
from lfckit.cdm.indices import (
    LipatovVerdict,
    equivalent_time_constant,
    lipatov_check,
    reference_numerator,
    stability_indices,
    target_polynomial,
)
from lfckit.errors import DesignError

__all__ = [
    "PAPER_CDM_OPT_ROWS",
    "CdmDesign",
    "FilteredPid",
    "as_filtered_pid",
    "cdm_design",
    "paper_cdm_opt_design",
    "square_structures",
]

FloatArray = NDArray[np.float64]
Mode = Literal["exact", "lstsq", "rows"]

#: Powers of s whose coefficient equations the paper's CDM-OPT design satisfies exactly.
PAPER_CDM_OPT_ROWS: tuple[int, ...] = (0, 1, 3, 5, 6)

_RANK_RTOL = 1e-10
_CONSISTENT_RTOL = 1e-9


# --------------------------------------------------------------------------------------
# the linear system
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _System:
    matrix: FloatArray  # (n_eq, n_unknowns); row k is the coefficient of s**k
    rhs: FloatArray  # (n_eq,) target minus fixed contributions
    fixed: FloatArray  # (n_eq,) contribution of the fixed coefficients (kb0)
    target: FloatArray  # (n_eq,) ascending, zero-padded
    names: tuple[str, ...]  # e.g. ("a2", "a1", "b2", "b1", "b0")
    ac_slots: tuple[int | None, ...]  # for each power of Ac (ascending) its unknown or None
    bc_slots: tuple[int | None, ...]


def _asc(p: FloatArray, length: int) -> FloatArray:
    out = np.zeros(length)
    out[: p.size] = p[::-1]
    return out


def _build_system(
    num: FloatArray,
    den: FloatArray,
    deg_ac: int,
    deg_bc: int,
    integral: bool,
    kb0: float | None,
    target: FloatArray,
) -> _System:
    n_eq = max(target.size, deg_ac + den.size, deg_bc + num.size)
    cols: list[FloatArray] = []
    names: list[str] = []
    ac_slots: list[int | None] = [None] * (deg_ac + 1)
    bc_slots: list[int | None] = [None] * (deg_bc + 1)
    for k in range(deg_ac, -1, -1):
        if integral and k == 0:
            continue
        ac_slots[k] = len(cols)
        cols.append(_asc(np.concatenate((den, np.zeros(k))), n_eq))
        names.append(f"a{k}")
    for k in range(deg_bc, -1, -1):
        if kb0 is not None and k == 0:
            continue
        bc_slots[k] = len(cols)
        cols.append(_asc(np.concatenate((num, np.zeros(k))), n_eq))
        names.append(f"b{k}")
    matrix = np.column_stack(cols) if cols else np.zeros((n_eq, 0))
    fixed = _asc(num, n_eq) * (kb0 if kb0 is not None else 0.0)
    tgt = _asc(target, n_eq)
    return _System(
        matrix=matrix,
        rhs=tgt - fixed,
        fixed=fixed,
        target=tgt,
        names=tuple(names),
        ac_slots=tuple(ac_slots),
        bc_slots=tuple(bc_slots),
    )


def _equilibrated_rank(m: FloatArray) -> tuple[int, float]:
    """Rank and condition number of ``m`` after scaling rows and columns to unit norm."""
    if m.size == 0:
        return 0, 1.0
    a = m.copy()
    rn = np.linalg.norm(a, axis=1)
    a[rn > 0] /= rn[rn > 0, None]
    cn = np.linalg.norm(a, axis=0)
    a[:, cn > 0] /= cn[cn > 0]
    sv = np.linalg.svd(a, compute_uv=False)
    if sv.size == 0 or sv[0] == 0.0:
        return 0, float("inf")
    rank = int(np.sum(sv > _RANK_RTOL * sv[0]))
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    return rank, cond


def _solve_square(m: FloatArray, b: FloatArray) -> FloatArray:
    """Solve a square nonsingular system with row and column equilibration."""
    rs = np.linalg.norm(m, axis=1)
    rs[rs == 0] = 1.0
    a = m / rs[:, None]
    cs = np.linalg.norm(a, axis=0)
    cs[cs == 0] = 1.0
    a = a / cs
    y = np.linalg.solve(a, b / rs)
    return y / cs


def _empty_rows(sys_: _System) -> NDArray[np.bool_]:
    return ~np.any(sys_.matrix != 0.0, axis=1)


def _check_consistent(sys_: _System, powers: Iterable[int]) -> None:
    """Equations with no unknowns must already hold (e.g. P(0) = kb0·N(0))."""
    for k in powers:
        scale = max(abs(sys_.target[k]), abs(sys_.fixed[k]), np.finfo(float).tiny)
        if abs(sys_.rhs[k]) > _CONSISTENT_RTOL * scale:
            raise DesignError(
                f"the s^{k} coefficient equation has no free controller coefficient and does "
                f"not hold: target {sys_.target[k]:.6g} vs fixed {sys_.fixed[k]:.6g}; expected "
                f"them equal; hint: for an integral controller on a plant with D(0) = 0 use "
                f"a0 = kb0·N(0) = {sys_.fixed[0]:.6g}, or leave kb0 free"
            )


def _structure_counts(
    num: FloatArray, den: FloatArray, deg_ac: int, deg_bc: int, integral: bool, kb0_fixed: bool
) -> tuple[int, int, int]:
    """(unknowns, effective equations, rank) of a structure for a generic target."""
    n_target = max(deg_ac + den.size, deg_bc + num.size)
    sys_ = _build_system(
        num, den, deg_ac, deg_bc, integral, 1.0 if kb0_fixed else None, np.ones(n_target)
    )
    live = ~_empty_rows(sys_)
    m = sys_.matrix[live]
    rank, _ = _equilibrated_rank(m)
    return m.shape[1], m.shape[0], rank


def square_structures(
    num: ArrayLike,
    den: ArrayLike,
    *,
    integral: bool = True,
    kb0_fixed: bool = False,
    max_degree: int | None = None,
) -> list[tuple[int, int]]:
    """Proper controller structures (deg Ac, deg Bc) whose Diophantine system is square.

    Parameters
    ----------
    num, den : array_like
        Plant N(s), D(s), highest power first.
    integral : bool
        Ac(0) = 0 (integral action).
    kb0_fixed : bool
        Bc(0) is given, not solved for.
    max_degree : int, optional
        Largest deg Ac tried; default deg D + 2.

    Returns
    -------
    list of (int, int)
        Pairs with deg Bc <= deg Ac (a proper controller) for which unknowns = equations
        (equations with no unknown, such as P(0) = kb0·N(0), are not counted) and the
        matrix has full rank, in increasing deg Ac.
    """
    n = as_poly(num, "num", min_len=1)
    d = as_poly(den, "den", min_len=1)
    top = d.size + 1 if max_degree is None else int(max_degree)
    out: list[tuple[int, int]] = []
    for p in range(0, top + 1):
        for q in range(0, p + 1):
            unknowns, equations, rank = _structure_counts(n, d, p, q, integral, kb0_fixed)
            if unknowns == equations == rank and unknowns > 0:
                out.append((p, q))
    return out


# --------------------------------------------------------------------------------------
# the report
# --------------------------------------------------------------------------------------


def _fmt_list(x: FloatArray | None, digits: int = 4) -> str:
    if x is None:
        return "n/a"
    return "[" + ", ".join(f"{v:.{digits}g}" for v in x) + "]"


def _safe_indices(p: FloatArray) -> tuple[FloatArray | None, float | None]:
    q = np.trim_zeros(p, "f")
    if q.size >= 2 and np.all(q > 0.0):
        return stability_indices(q), equivalent_time_constant(q)
    return None, None


def _floats(x: FloatArray | None) -> list[float] | None:
    return None if x is None else [float(v) for v in x]


@dataclass(frozen=True, eq=False)
class CdmDesign:
    r"""Report of one CDM design, Ac·D + Bc·N = P.

    Attributes
    ----------
    num, den : ndarray
        Plant N(s), D(s), highest power first.
    ac, bc : ndarray
        Controller Ac(s) (length deg Ac + 1) and Bc(s) (length deg Bc + 1), highest power
        first. The control law is u = F r - Bc/Ac · y (paper Fig. 2).
    F : float or None
        Reference numerator P(0)/N(0) of the *achieved* P (eq. 14); None if N(0) = 0.
    target, achieved : ndarray
        Target and achieved characteristic polynomials, same length, highest power first.
    gamma, tau : ndarray or None, float or None
        Stability indices and equivalent time constant (s) of the achieved P (None when a
        coefficient is not positive).
    target_gamma, target_tau : ndarray or None, float or None
        The same for the target.
    roots : ndarray of complex
        Roots of the achieved P (closed-loop poles), rad/s.
    residual : ndarray
        (target − achieved) / |target| per coefficient, highest power first; where the target
        coefficient is 0 the divisor is max |target|.
    lipatov, target_lipatov : LipatovVerdict
        Lipatov condition and root verdict of the achieved and of the target polynomial.
    mode : {"exact", "lstsq", "rows"}
        How the system was solved.
    rows : tuple of int
        Powers of s whose equations hold exactly (all of them in "exact" mode; empty in
        "lstsq" mode).
    deg_ac, deg_bc, integral, kb0 :
        The controller structure asked for.
    unknowns : tuple of str
        Names of the solved coefficients ("a2" is the s^2 coefficient of Ac, "b0" of Bc).
    n_equations : int
        Coefficient equations of the full system.
    condition : float
        Condition number of the (equilibrated) matrix actually solved.
    """

    num: FloatArray
    den: FloatArray
    ac: FloatArray
    bc: FloatArray
    F: float | None
    target: FloatArray
    achieved: FloatArray
    gamma: FloatArray | None
    tau: float | None
    target_gamma: FloatArray | None
    target_tau: float | None
    roots: NDArray[np.complex128]
    residual: FloatArray
    lipatov: LipatovVerdict
    target_lipatov: LipatovVerdict
    mode: str
    rows: tuple[int, ...]
    deg_ac: int
    deg_bc: int
    integral: bool
    kb0: float | None
    unknowns: tuple[str, ...]
    n_equations: int
    condition: float

    def __post_init__(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False

    @property
    def max_abs_residual(self) -> float:
        """Largest relative coefficient mismatch |target − achieved| / |target|."""
        return float(np.max(np.abs(self.residual)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (lists of floats, roots as ``[re, im]``, no NaN)."""
        return {
            "mode": self.mode,
            "rows": list(self.rows),
            "structure": {
                "deg_ac": self.deg_ac,
                "deg_bc": self.deg_bc,
                "integral": self.integral,
                "kb0": self.kb0,
                "unknowns": list(self.unknowns),
                "n_equations": self.n_equations,
            },
            "num": _floats(self.num),
            "den": _floats(self.den),
            "ac": _floats(self.ac),
            "bc": _floats(self.bc),
            "F": self.F,
            "target": _floats(self.target),
            "achieved": _floats(self.achieved),
            "residual": _floats(self.residual),
            "gamma": _floats(self.gamma),
            "tau": self.tau,
            "target_gamma": _floats(self.target_gamma),
            "target_tau": self.target_tau,
            "roots": [[float(r.real), float(r.imag)] for r in self.roots],
            "condition": self.condition if np.isfinite(self.condition) else None,
            "lipatov": self.lipatov.to_dict(),
            "target_lipatov": self.target_lipatov.to_dict(),
        }

    def to_pandas(self) -> Any:
        """Coefficient table as a :class:`pandas.DataFrame` indexed by the power of s.

        Columns: ``target``, ``achieved``, ``residual`` (relative), ``exact`` (bool).
        """
        import pandas as pd

        powers = np.arange(self.target.size - 1, -1, -1)
        return pd.DataFrame(
            {
                "target": self.target,
                "achieved": self.achieved,
                "residual": self.residual,
                "exact": [int(k) in set(self.rows) for k in powers],
            },
            index=pd.Index(powers, name="power"),
        )

    def to_table(self) -> str:
        """Plain-text report: controller, coefficient table, indices, roots, verdicts."""
        n = self.target.size - 1
        solved = set(self.rows)
        head = f"CDM design (mode: {self.mode}"
        if self.mode == "rows":
            head += ", equations solved exactly: " + ", ".join(f"s^{k}" for k in self.rows)
        head += ")"
        lines = [
            head,
            f"  plant   N(s) = {format_poly(self.num)}",
            f"          D(s) = {format_poly(self.den)}",
            f"  control Ac(s) = {format_poly(self.ac)}",
            f"          Bc(s) = {format_poly(self.bc)}",
            f"          F     = {'n/a' if self.F is None else f'{self.F:.6g}'}",
            "",
            f"  {'power':<6}{'target':>14}{'achieved':>14}{'rel. resid.':>13}  exact",
        ]
        for k in range(self.target.size):
            power = n - k
            mark = "yes" if power in solved else "-"
            lines.append(
                f"  s^{power:<4}{self.target[k]:>14.6g}{self.achieved[k]:>14.6g}"
                f"{self.residual[k]:>13.3g}  {mark}"
            )
        tau_a = "n/a" if self.tau is None else f"{self.tau:.6g} s"
        tau_t = "n/a" if self.target_tau is None else f"{self.target_tau:.6g} s"
        roots = sorted(self.roots, key=lambda r: (-r.real, abs(r.imag)))
        root_txt = ", ".join(
            f"{r.real:.4g}" if r.imag == 0 else f"{r.real:.4g}{r.imag:+.4g}j" for r in roots
        )
        lines += [
            "",
            f"  target   tau = {tau_t}, gamma = {_fmt_list(self.target_gamma)}",
            f"  achieved tau = {tau_a}, gamma = {_fmt_list(self.gamma)}",
            f"  closed-loop poles (slowest first): {root_txt}",
            f"  Lipatov, achieved: {self.lipatov.message}",
            f"  Lipatov, target:   {self.target_lipatov.message}",
        ]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.to_table()


# --------------------------------------------------------------------------------------
# design
# --------------------------------------------------------------------------------------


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
    sys_ = _build_system(n, d, p, q, integral, None if kb0 is None else float(kb0), tgt)
    n_eq, n_unk = sys_.matrix.shape
    empty = _empty_rows(sys_)

    chosen: list[int] = []
    if mode == "rows" and rows is not None:
        try:
            chosen = sorted({int(k) for k in rows})
        except (TypeError, ValueError) as exc:
            raise DesignError(
                f"rows: received {rows!r}, expected a sequence of integer powers of s"
            ) from exc
        bad = [k for k in chosen if not 0 <= k < n_eq]
        if bad:
            raise DesignError(
                f"rows: received powers {bad} outside 0..{n_eq - 1}, expected powers of s of "
                f"P (degree {n_eq - 1}); hint: rows name powers of s, not array positions"
            )
        _check_consistent(sys_, [k for k in chosen if empty[k]])
        live = [k for k in chosen if not empty[k]]
    else:
        if mode == "exact":
            _check_consistent(sys_, np.flatnonzero(empty))
        live = [int(k) for k in np.flatnonzero(~empty)]

    if mode in ("exact", "rows"):
        m = sys_.matrix[live]
        rank, cond = _equilibrated_rank(m)
        if m.shape[0] != n_unk or rank != n_unk:
            raise DesignError(
                _not_square_message(n, d, p, q, integral, kb0, sys_, live, rank, mode)
            )
        x = _solve_square(m, sys_.rhs[live])
        exact_rows = tuple(chosen) if mode == "rows" else tuple(range(n_eq))
    else:
        if lstsq_weighting == "relative":
            scale = np.abs(sys_.target).copy()
            top = float(np.max(scale)) if scale.size else 1.0
            scale[scale == 0.0] = top if top > 0 else 1.0
        else:
            scale = np.ones(n_eq)
        a = sys_.matrix / scale[:, None]
        cn = np.linalg.norm(a, axis=0)
        cn[cn == 0] = 1.0
        y, *_ = np.linalg.lstsq(a / cn, sys_.rhs / scale, rcond=None)
        x = y / cn
        _, cond = _equilibrated_rank(sys_.matrix)
        exact_rows = ()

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
    g, t = _safe_indices(achieved)
    tg, tt = _safe_indices(target_full)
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


def _not_square_message(
    num: FloatArray,
    den: FloatArray,
    p: int,
    q: int,
    integral: bool,
    kb0: float | None,
    sys_: _System,
    live: list[int],
    rank: int,
    mode: str,
) -> str:
    n_unk = sys_.matrix.shape[1]
    what = "the chosen rows give" if mode == "rows" else "the system has"
    msg = (
        f"deg_ac={p}, deg_bc={q}, integral={integral}, kb0 {'fixed' if kb0 is not None else 'free'}"
        f": {what} {n_unk} unknowns ({', '.join(sys_.names) or 'none'}) and {len(live)} "
        f"equations (powers s^{live}), rank {rank}"
    )
    if len(live) == n_unk:
        common = _common_roots(num, den)
        why = (
            f"; N(s) and D(s) share the root(s) {common}, so the Sylvester matrix is singular"
            if common
            else "; the matrix is singular"
        )
        msg += why
    else:
        msg += "; expected a square system (unknowns = equations)"
    square = square_structures(num, den, integral=integral, kb0_fixed=kb0 is not None)
    shown = ", ".join(f"(deg_ac={a}, deg_bc={b})" for a, b in square[:4]) or "none found"
    msg += (
        f". Square structures for this plant: {shown}; hint: or pass mode='lstsq', or "
        f"mode='rows' with rows=[{n_unk} powers of s]"
    )
    return msg


def _common_roots(num: FloatArray, den: FloatArray, rtol: float = 1e-6) -> list[str]:
    rn = np.roots(np.trim_zeros(num, "f")) if np.trim_zeros(num, "f").size > 1 else []
    rd = np.roots(np.trim_zeros(den, "f")) if np.trim_zeros(den, "f").size > 1 else []
    out = []
    for r in rn:
        for s in rd:
            if abs(r - s) <= rtol * max(1.0, abs(r)):
                out.append(f"{complex(r):.4g}")
                break
    return out


def paper_cdm_opt_design(
    num: ArrayLike, den: ArrayLike, tau: float, gamma: ArrayLike, kb0: float
) -> CdmDesign:
    r"""The paper's CDM-OPT design: Ac = a2 s² + a1 s, Bc = b2 s² + b1 s + b0.

    Parameters
    ----------
    num, den : array_like
        Plant N(s) (degree <= 4) and D(s) (degree 4) of the area, highest power first.
    tau : float, s
        Equivalent time constant (the paper's optimum: 0.8832 s, both areas).
    gamma : array_like, shape (5,)
        Stability indices γ_1 ... γ_5 (the paper's optimum: [25.33, 0.01, 17.62, 9.88, 29.98]).
    kb0 : float
        K_B0 = Bc(0) of the area (paper: 20.5126 and 39.9347).

    Returns
    -------
    CdmDesign
        ``mode == "rows"``, ``rows == (0, 1, 3, 5, 6)``.

    Notes
    -----
    The target is :math:`P_{target}(a_0 = K_{B0} N(0), \tau, \gamma)` of degree 6, so
    Ac·D + Bc·N = P_target has 7 coefficient equations in 5 unknowns (a2, a1, b2, b1, b0)
    and is not square. The paper does not say how it was solved. Solving exactly the
    equations of s⁰, s¹, s³, s⁵, s⁶ and dropping those of s² and s⁴ is the reading that
    reproduces its Table 2 controllers; every other 5-row subset misses them by more than
    100 % (``tests/cdm/test_paper.py``). The s⁰ row gives b0 = K_B0 exactly. The result
    does not reach the target's γ: P_target with γ_2 = 0.01 is not even Hurwitz, while the
    achieved P is stable, with γ ≈ [1.46, 3.00, 3.40, 0.886, 98.0] in area 1 and the same
    τ = a1/a0 as the target.
    """
    n = as_poly(num, "num", min_len=1)
    d = as_poly(den, "den", min_len=1)
    g = np.asarray(gamma, dtype=float)
    if d.size != 5 or n.size > 5:
        raise DesignError(
            f"received D(s) of degree {d.size - 1} and N(s) of degree {n.size - 1}, expected "
            f"deg D = 4 and deg N <= 4 (the paper's area model); hint: use cdm_design(..., "
            f"mode='rows', rows=...) for other plants"
        )
    if g.shape != (5,):
        raise DesignError(
            f"gamma: received {format_received(g)} (shape {g.shape}), expected 5 stability "
            f"indices γ_1..γ_5 of the degree-6 target; hint: the paper's optimum is "
            f"[25.33, 0.01, 17.62, 9.88, 29.98]"
        )
    if not np.isfinite(kb0) or kb0 <= 0:
        raise DesignError(f"kb0: received {kb0!r}, expected a finite K_B0 > 0 (e.g. 20.5126)")
    if n[-1] == 0.0:
        raise DesignError(
            f"num: received N(s) = {format_received(n)} with N(0) = 0, expected N(0) = "
            f"2π ΣT > 0 for a0 = K_B0·N(0); hint: an isolated area has no tie-line term"
        )
    return cdm_design(
        n,
        d,
        deg_ac=2,
        deg_bc=2,
        integral=True,
        tau=tau,
        gamma=g,
        a0=float(kb0) * float(n[-1]),
        mode="rows",
        rows=PAPER_CDM_OPT_ROWS,
    )


class FilteredPid(NamedTuple):
    r"""Parallel filtered PID equivalent of Bc/Ac: Kp + Ki/s + Kd s / (1 + s/|pole|).

    Attributes
    ----------
    Kp : float, pu/pu
    Ki : float, 1/s
    Kd : float, s
    pole : float, rad/s
        The derivative filter pole, −a1/a2 (negative).
    """

    Kp: float
    Ki: float
    Kd: float
    pole: float


def as_filtered_pid(ac: ArrayLike, bc: ArrayLike) -> FilteredPid:
    r"""Write Bc/Ac with Ac = a2 s² + a1 s as a filtered PID (Kp, Ki, Kd, pole).

    Parameters
    ----------
    ac : array_like, shape (3,)
        ``[a2, a1, 0]``, a2 != 0, a1 != 0.
    bc : array_like, shape (<= 3,)
        ``[b2, b1, b0]`` (shorter arrays are padded with leading zeros).

    Returns
    -------
    FilteredPid

    Notes
    -----
    With :math:`T = a_2/a_1`,

    .. math::
        \frac{b_2 s^2 + b_1 s + b_0}{a_1 s (1 + T s)}
        = K_p + \frac{K_i}{s} + \frac{K_d s}{1 + T s}, \quad
        K_i = \frac{b_0}{a_1},\;
        K_p = \frac{b_1 - b_0 T}{a_1},\;
        K_d = \frac{b_2 - b_1 T + b_0 T^2}{a_1},\;
        \text{pole} = -\frac{1}{T} = -\frac{a_1}{a_2}.

    The loop applies u = −(Kp + Ki/s + Kd s/(1 + Ts))·ACE. For the paper's area-1
    controller: Kp ≈ 6.11, Ki ≈ 10.10, Kd ≈ 3.40 s, pole ≈ −1451 rad/s.
    """
    a = as_poly(ac, "ac", min_len=3)
    b = as_poly(bc, "bc", min_len=1, leading_nonzero=False)
    if a.size != 3 or a[2] != 0.0 or a[1] == 0.0:
        raise DesignError(
            f"ac: received {format_received(a)}, expected [a2, a1, 0] with a2 != 0 and "
            f"a1 != 0 (Ac = a2 s^2 + a1 s); hint: only this structure is a filtered PID"
        )
    b = np.trim_zeros(b, "f") if np.any(b != 0.0) else np.zeros(1)
    if b.size > 3:
        raise DesignError(
            f"bc: received {format_received(b)} of degree {b.size - 1}, expected degree <= 2 "
            f"(deg Bc <= deg Ac for a proper controller)"
        )
    b = np.concatenate((np.zeros(3 - b.size), b))
    a2, a1 = float(a[0]), float(a[1])
    b2, b1, b0 = (float(v) for v in b)
    t = a2 / a1
    ki = b0 / a1
    kp = (b1 - b0 * t) / a1
    kd = (b2 - b1 * t + b0 * t * t) / a1
    return FilteredPid(Kp=kp, Ki=ki, Kd=kd, pole=-a1 / a2)
