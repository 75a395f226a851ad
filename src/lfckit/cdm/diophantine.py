r"""The Diophantine (Sylvester) system of a CDM design and its solution.

Matching :math:`P(s) = A_c(s) D(s) + B_c(s) N(s)` with a target polynomial coefficient by
coefficient is a linear system in the free controller coefficients: one column per free
coefficient of Ac and Bc, one row per power of s. This module builds it
(:func:`build_system`), says which controller structures make it square
(:func:`square_structures`), and solves it exactly, in the least-squares sense or on a chosen
subset of the coefficient equations (:func:`solve_system`), explaining a system that is not
square or is singular. :func:`lfckit.cdm.cdm_design` is the user-facing design on top of it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfckit.cdm._poly import as_poly
from lfckit.errors import DesignError

__all__ = ["DiophantineSystem", "build_system", "solve_system", "square_structures"]

FloatArray = NDArray[np.float64]

_RANK_RTOL = 1e-10
_CONSISTENT_RTOL = 1e-9


@dataclass(frozen=True, eq=False)
class DiophantineSystem:
    """The linear system of Ac·D + Bc·N = P_target, rows ascending in the power of s."""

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


def build_system(
    num: FloatArray,
    den: FloatArray,
    deg_ac: int,
    deg_bc: int,
    integral: bool,
    kb0: float | None,
    target: FloatArray,
) -> DiophantineSystem:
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
    return DiophantineSystem(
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


def empty_rows(sys_: DiophantineSystem) -> NDArray[np.bool_]:
    return ~np.any(sys_.matrix != 0.0, axis=1)


def _check_consistent(sys_: DiophantineSystem, powers: Iterable[int]) -> None:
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
    sys_ = build_system(
        num, den, deg_ac, deg_bc, integral, 1.0 if kb0_fixed else None, np.ones(n_target)
    )
    live = ~empty_rows(sys_)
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


def solve_system(
    sys_: DiophantineSystem,
    *,
    num: FloatArray,
    den: FloatArray,
    deg_ac: int,
    deg_bc: int,
    integral: bool,
    kb0: float | None,
    mode: str,
    rows: Sequence[int] | None,
    lstsq_weighting: str,
) -> tuple[FloatArray, tuple[int, ...], float]:
    """Solve the system: ``(x, rows solved exactly, condition number)``.

    ``mode`` "exact" solves every equation (the system must be square and nonsingular),
    "rows" only those of the powers of s in ``rows``, "lstsq" minimises the weighted residual
    of all of them (see :func:`lfckit.cdm.cdm_design` for the arguments).

    Raises
    ------
    DesignError
        Rows outside the system, a non-square or singular system in "exact"/"rows" mode, or an
        equation without unknowns that does not hold.
    """
    n, d, p, q = num, den, deg_ac, deg_bc
    n_eq, n_unk = sys_.matrix.shape
    empty = empty_rows(sys_)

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
    return x, exact_rows, cond


def _not_square_message(
    num: FloatArray,
    den: FloatArray,
    p: int,
    q: int,
    integral: bool,
    kb0: float | None,
    sys_: DiophantineSystem,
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
