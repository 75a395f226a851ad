r"""CDM analysis of a characteristic polynomial: indices, limits, target and Lipatov test.

Every polynomial is a descending-power coefficient array, as in :func:`numpy.polyval`:
``p = [a_n, ..., a_1, a_0]`` stands for :math:`P(s) = a_n s^n + \dots + a_1 s + a_0`.
Formulas carry the equation numbers of Heidary & Rastegar (the CDM-OPT paper, section 3),
which follow Manabe's coefficient diagram method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from lfckit.cdm._poly import as_poly, format_received
from lfckit.errors import DesignError

__all__ = [
    "LIPATOV_FACTOR",
    "LipatovVerdict",
    "equivalent_time_constant",
    "lipatov_check",
    "manabe_standard_form",
    "pseudo_break_points",
    "reference_numerator",
    "stability_indices",
    "stability_limits",
    "target_polynomial",
]

FloatArray = NDArray[np.float64]

#: Margin of the Lipatov–Sokolov sufficient condition in Manabe's form, γ_i > 1.12 γ*_i.
LIPATOV_FACTOR = 1.12


def _ascending(p: FloatArray) -> FloatArray:
    """``a[i]`` is the coefficient of ``s**i``."""
    return p[::-1]


def stability_indices(p: ArrayLike) -> FloatArray:
    r"""Stability indices γ_i of a characteristic polynomial (eq. 7).

    Parameters
    ----------
    p : array_like, shape (n + 1,)
        Coefficients of :math:`P(s)`, highest power first, all strictly positive, n >= 1.

    Returns
    -------
    gamma : ndarray, shape (n - 1,), dimensionless
        ``gamma[k]`` is γ_{k+1}; empty for n = 1.

    Notes
    -----
    .. math:: \gamma_i = \frac{a_i^2}{a_{i+1}\,a_{i-1}}, \qquad i = 1, \dots, n-1,

    with γ_0 = γ_n = ∞ by convention (not returned). The indices are invariant under
    :math:`P(s) \to c P(ks)`, so they describe the *shape* of the response.

    Examples
    --------
    >>> stability_indices([1.0, 3.0, 3.0, 1.0])     # (s + 1)^3
    array([3., 3.])
    """
    a = _ascending(as_poly(p, "p", min_len=2, positive=True))
    return a[1:-1] ** 2 / (a[2:] * a[:-2])


def equivalent_time_constant(p: ArrayLike) -> float:
    r"""Equivalent time constant τ = a_1 / a_0 of a characteristic polynomial (eq. 8).

    Parameters
    ----------
    p : array_like, shape (n + 1,)
        Coefficients of :math:`P(s)`, highest power first, a_1 > 0 and a_0 > 0.

    Returns
    -------
    tau : float, s
        :math:`\tau = a_1 / a_0`; the settling time of a CDM design is roughly 2.5 τ to 3 τ.
    """
    arr = as_poly(p, "p", min_len=2)
    a1, a0 = float(arr[-2]), float(arr[-1])
    if a0 <= 0.0 or a1 <= 0.0:
        raise DesignError(
            f"p: received a_1 = {a1:.6g}, a_0 = {a0:.6g} (from {format_received(arr)}), "
            f"expected a_1 > 0 and a_0 > 0 for τ = a_1/a_0; hint: a_0 = 0 means a closed-loop "
            f"pole at s = 0, check the controller's integral action and the plant numerator"
        )
    return a1 / a0


def stability_limits(gamma: ArrayLike) -> FloatArray:
    r"""Stability limits γ*_i from the stability indices (eq. 9).

    Parameters
    ----------
    gamma : array_like, shape (n - 1,)
        Stability indices γ_1 ... γ_{n-1}, strictly positive (``inf`` allowed).

    Returns
    -------
    gamma_star : ndarray, shape (n - 1,), dimensionless

    Notes
    -----
    .. math:: \gamma_i^* = \frac{1}{\gamma_{i-1}} + \frac{1}{\gamma_{i+1}},
              \qquad \gamma_0 = \gamma_n = \infty .

    For n = 2 (one index) the limit is 0; for n = 3, γ*_1 = 1/γ_2 and γ*_2 = 1/γ_1.
    """
    g = _as_gamma(gamma, allow_empty=True)
    inv = np.concatenate(([0.0], 1.0 / g, [0.0]))
    return inv[:-2] + inv[2:]


def pseudo_break_points(p: ArrayLike) -> FloatArray:
    r"""Pseudo-break points ω_i = a_i / a_{i+1}, i = 0 ... n-1 (Manabe's definition).

    Parameters
    ----------
    p : array_like, shape (n + 1,)
        Coefficients of :math:`P(s)`, highest power first, all strictly positive.

    Returns
    -------
    omega : ndarray, shape (n,), rad/s
        ``omega[i]`` is ω_i.

    Notes
    -----
    Manabe defines

    .. math:: \omega_i = \frac{a_i}{a_{i+1}}, \quad i = 0, \dots, n-1, \qquad
              \tau = \frac{1}{\omega_0}, \qquad \gamma_i = \frac{\omega_i}{\omega_{i-1}} .

    For well-separated real roots, ω_i approximates the magnitude of the (i+1)-th slowest
    root. The CDM-OPT paper prints eq. (10) as ω_i = a_i / a_{i-1}; that is a misprint,
    because with it eq. (11), γ_i = ω_i/ω_{i-1}, would give 1/γ_{i-1} instead of γ_i.
    This function follows Manabe, for which eq. (11) and τ = 1/ω_0 hold.
    """
    a = _ascending(as_poly(p, "p", min_len=2, positive=True))
    return a[:-1] / a[1:]


def _as_gamma(gamma: ArrayLike, *, allow_empty: bool) -> FloatArray:
    try:
        g = np.array(gamma, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DesignError(
            f"gamma: received {gamma!r}, expected a 1-D sequence of positive stability indices "
            f"[γ_1, ..., γ_(n-1)]; hint: e.g. manabe_standard_form(n)"
        ) from exc
    if g.ndim != 1 or (g.size == 0 and not allow_empty):
        raise DesignError(
            f"gamma: received shape {g.shape}, expected a non-empty 1-D sequence "
            f"[γ_1, ..., γ_(n-1)]; hint: e.g. manabe_standard_form(n)"
        )
    if np.any(np.isnan(g)) or np.any(g <= 0.0):
        raise DesignError(
            f"gamma: received {format_received(g)}, expected every γ_i > 0 and not NaN; "
            f"hint: Manabe's standard form is [2.5, 2, 2, ...]"
        )
    return g


#: largest decade |log10 a_i| of a target coefficient (floats reach about 1e±308; the design
#: multiplies the target by the plant's coefficients)
TARGET_MAX_DECADES = 300.0


def _check_target_range(a0: float, tau: float, g: FloatArray) -> None:
    """DesignError, naming a0, τ or γ, when a target coefficient would leave the float range.

    ``log10 a_i = log10 a0 + i log10 τ − Σ_{j=1}^{i−1} j log10 γ_{i−j}`` is evaluated in
    logarithms, so ``tau = 1e308`` or ``γ = 1e-300`` is refused instead of overflowing.
    """
    n = g.size + 1
    lg = [math.log10(v) for v in g.tolist()]
    lt, la = math.log10(tau), math.log10(a0)
    for i in range(n + 1):
        from_tau = i * lt
        from_gamma = -sum(j * lg[i - j - 1] for j in range(1, i))
        dec = la + from_tau + from_gamma
        if abs(dec) > TARGET_MAX_DECADES:
            parts = {"a0": abs(la), "tau": abs(from_tau), "gamma": abs(from_gamma)}
            name = max(parts, key=parts.__getitem__)  # the largest contribution
            raise DesignError(
                f"{name}: a0 = {a0:g}, tau = {tau:g} s and gamma = {format_received(g)} give a "
                f"target coefficient a_{i} ≈ 1e{dec:+.0f}, outside the float range (1e±"
                f"{TARGET_MAX_DECADES:.0f}); hint: tau is in seconds (the paper's 0.88 s) and "
                f"the stability indices γ_i are of order 1 to 30 (a0 = K_B0·N(0))"
            )


def target_polynomial(a0: float, tau: float, gamma: ArrayLike) -> FloatArray:
    r"""Target characteristic polynomial from a_0, τ and the stability indices (eqs. 12–13).

    Parameters
    ----------
    a0 : float
        Constant coefficient a_0 > 0 (for an integral CDM controller a_0 = K_B0 · N(0)).
    tau : float, s
        Equivalent time constant τ > 0.
    gamma : array_like, shape (n - 1,)
        Stability indices γ_1 ... γ_{n-1} > 0 (finite); the degree is n = len(gamma) + 1.

    Returns
    -------
    p : ndarray, shape (n + 1,)
        Coefficients, highest power first.

    Notes
    -----
    .. math::
        a_i = \frac{a_0\,\tau^i}{\gamma_{i-1}\,\gamma_{i-2}^2 \cdots \gamma_1^{i-1}}
            = a_0 \tau^i \prod_{j=1}^{i-1} \gamma_{i-j}^{-j},
        \qquad
        P(s) = a_0\Bigl[\sum_{i=2}^{n}\Bigl(\prod_{j=1}^{i-1}\gamma_{i-j}^{-j}\Bigr)(\tau s)^i
               + \tau s + 1\Bigr].

    By construction ``stability_indices(p) == gamma`` and
    ``equivalent_time_constant(p) == tau``.

    Examples
    --------
    >>> target_polynomial(1.0, 1.0, [2.5, 2.0])
    array([0.08, 0.4 , 1.  , 1.  ])
    """
    g = _as_gamma(gamma, allow_empty=True)
    if not np.all(np.isfinite(g)):
        raise DesignError(
            f"gamma: received {format_received(g)}, expected finite indices for a target "
            f"polynomial; hint: a very large γ_i is fine, inf is not"
        )
    for name, val in (("a0", a0), ("tau", tau)):
        if not (np.isfinite(val) and val > 0.0):
            raise DesignError(
                f"{name}: received {val!r}, expected a finite value > 0; hint: a0 = K_B0·N(0) "
                f"(a CDM controller's kb0 must be > 0) and tau is in seconds"
            )
    _check_target_range(float(a0), float(tau), g)
    n = g.size + 1
    a = np.empty(n + 1)  # ascending: a[i] is the coefficient of s**i
    a[0] = a0
    a[1] = a0 * tau
    for i in range(2, n + 1):
        den = 1.0
        for j in range(1, i):
            den *= g[i - j - 1] ** j  # g[k] is γ_{k+1}
        a[i] = a0 * tau**i / den
    return np.ascontiguousarray(a[::-1])


def reference_numerator(p: ArrayLike, num: ArrayLike) -> float:
    r"""Reference numerator F = P(0)/N(0) (eq. 14), the constant prefilter for zero offset.

    Parameters
    ----------
    p : array_like
        Closed-loop characteristic polynomial P(s), highest power first.
    num : array_like
        Plant numerator N(s), highest power first, N(0) != 0.

    Returns
    -------
    F : float
        With :math:`y = N F / P \cdot r` (eq. 5) the steady-state gain from r to y is 1.
    """
    parr = as_poly(p, "p", min_len=1, leading_nonzero=False)
    narr = as_poly(num, "num", min_len=1, leading_nonzero=False)
    if narr[-1] == 0.0:
        raise DesignError(
            f"num: received N(s) = {format_received(narr)} with N(0) = 0, expected N(0) != 0 "
            f"for F = P(0)/N(0); hint: an isolated area (no tie-line) has N(s) = B s"
        )
    return float(parr[-1] / narr[-1])


def manabe_standard_form(n: int) -> FloatArray:
    """Manabe's standard stability indices for a degree-n polynomial: [2.5, 2, 2, ..., 2].

    Parameters
    ----------
    n : int
        Degree of the characteristic polynomial, n >= 2.

    Returns
    -------
    gamma : ndarray, shape (n - 1,)
        γ_1 = 2.5 and γ_i = 2 for i = 2 ... n-1. The step response of a_0/P(s) has a small
        overshoot (0.96 % for n = 3, below 0.02 % for n >= 4) and a 2 % settling time of
        about 2.1 τ (Manabe quotes 2.5 τ to 3 τ); ``tests/cdm/test_cdm_loop.py`` checks both.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
        raise DesignError(
            f"n: received {n!r}, expected an integer degree >= 2; hint: a degree-n polynomial "
            f"has n - 1 stability indices"
        )
    g = np.full(int(n) - 1, 2.0)
    g[0] = 2.5
    return g


@dataclass(frozen=True, eq=False)
class LipatovVerdict:
    r"""Lipatov sufficient condition beside the true roots of a polynomial.

    Attributes
    ----------
    coefficients : ndarray
        The polynomial tested, highest power first.
    gamma, gamma_star : ndarray or None
        Stability indices and limits (None when a coefficient is not positive).
    margin : ndarray or None
        :math:`\gamma_i / (1.12\,\gamma_i^*)`; the sufficient condition holds where > 1.
    violated : tuple of int
        The indices i (1-based, as γ_i) where γ_i <= 1.12 γ*_i.
    sufficient : bool
        True when γ_i > 1.12 γ*_i for every i (then P is Hurwitz, Lipatov/Manabe).
    roots : ndarray of complex
        ``numpy.roots`` of the polynomial.
    hurwitz : bool
        True when every root has a strictly negative real part.
    max_real_part : float, rad/s
        Largest real part among the roots (the decay rate of the slowest mode when < 0).
    message : str
        Which of the two holds, e.g. "fails the sufficient condition ... but is stable".
    """

    coefficients: FloatArray
    gamma: FloatArray | None
    gamma_star: FloatArray | None
    margin: FloatArray | None
    violated: tuple[int, ...]
    sufficient: bool
    roots: NDArray[np.complex128]
    hurwitz: bool
    max_real_part: float
    message: str

    def __post_init__(self) -> None:
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False

    def __str__(self) -> str:
        return self.message

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (complex roots as ``[re, im]`` pairs)."""

        def lst(x: FloatArray | None) -> list[float] | None:
            return None if x is None else [float(v) for v in x]

        return {
            "coefficients": lst(self.coefficients),
            "gamma": lst(self.gamma),
            "gamma_star": lst(self.gamma_star),
            "margin": lst(self.margin),
            "violated": list(self.violated),
            "sufficient": self.sufficient,
            "roots": [[float(r.real), float(r.imag)] for r in self.roots],
            "hurwitz": self.hurwitz,
            "max_real_part": self.max_real_part,
            "message": self.message,
        }


def lipatov_check(p: ArrayLike) -> LipatovVerdict:
    r"""Test the Lipatov sufficient condition and report it beside the true roots.

    Parameters
    ----------
    p : array_like, shape (n + 1,)
        Characteristic polynomial, highest power first, finite, leading coefficient != 0.

    Returns
    -------
    LipatovVerdict

    Notes
    -----
    Manabe's form of the Lipatov–Sokolov theorem: P(s) with positive coefficients is
    Hurwitz if

    .. math:: \gamma_i > 1.12\,\gamma_i^* \quad \text{for all } i = 1, \dots, n-1 .

    (For n >= 4 the conditions at i = 1 and i = n-1 follow from those at i = 2 and
    i = n-2, so this is Manabe's "i = 2 ... n-2".) It is *sufficient, not necessary*: a
    polynomial may fail it and still be stable, which the verdict states by comparing with
    the roots from :func:`numpy.roots`. A polynomial whose coefficients are not all of one
    strict sign is never Hurwitz; the sufficient condition is then reported as failed with
    no indices. An all-negative polynomial is tested as -P (same roots).

    Examples
    --------
    >>> lipatov_check([1.0, 3.0, 3.0, 1.0]).message        # (s + 1)^3
    'satisfies the Lipatov sufficient condition (γ_i > 1.12 γ*_i for all i) and is stable (all roots in the open LHP)'
    """  # noqa: E501
    arr = as_poly(p, "p", min_len=2)
    work = -arr if np.all(arr < 0.0) else arr
    roots = np.roots(arr).astype(np.complex128)
    max_re = float(np.max(roots.real)) if roots.size else float("-inf")
    hurwitz = bool(roots.size > 0 and max_re < 0.0)
    n_rhp = int(np.sum(roots.real >= 0.0))
    if np.all(work > 0.0):
        gamma = stability_indices(work)
        gstar = stability_limits(gamma)
        with np.errstate(divide="ignore"):
            margin = np.where(gstar > 0.0, gamma / (LIPATOV_FACTOR * gstar), np.inf)
        violated = tuple(int(k + 1) for k in np.flatnonzero(margin <= 1.0))
        sufficient = not violated
        why = ", ".join(str(i) for i in violated)
        cond = (
            "satisfies the Lipatov sufficient condition (γ_i > 1.12 γ*_i for all i)"
            if sufficient
            else f"fails the Lipatov sufficient condition (γ_i > 1.12 γ*_i) at i = {why}"
        )
    else:
        gamma = gstar = margin = None
        violated = ()
        sufficient = False
        cond = "has coefficients not all positive (so the Lipatov condition does not apply)"
    if hurwitz:
        verdict = "is stable (all roots in the open LHP)"
    else:
        verdict = (
            f"is not stable ({n_rhp} of {roots.size} roots with Re >= 0, "
            f"max Re = {max_re:.4g} rad/s)"
        )
    joiner = " but " if (not sufficient and hurwitz) else " and "
    message = cond + joiner + verdict
    if sufficient and not hurwitz:
        message += " (contradiction: check numerical conditioning of the roots)"
    return LipatovVerdict(
        coefficients=arr,
        gamma=gamma,
        gamma_star=gstar,
        margin=margin,
        violated=violated,
        sufficient=sufficient,
        roots=roots,
        hurwitz=hurwitz,
        max_real_part=max_re,
        message=message,
    )
