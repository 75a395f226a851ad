r"""Plant polynomials N(s), D(s) of one control area, as the CDM design of the paper uses them.

Misprints in the paper (Heidary & Rastegar, section 5, the polynomials beside Table 2),
checked against the Table 1 parameters by ``tests/cdm/test_plant.py``:

* Area 1, D_1(s): printed ``0.805 s^3``; the s^3 coefficient is
  M (Tg + Tt) + D Tg Tt = 0.1667·0.48 + 0.015·0.032 = 0.080496, i.e. **0.0805**.
* Area 2, D_2(s): printed ``0.10127 s^3`` is **right** (0.2017·0.5 + 0.016·0.0264 = 0.101272);
  its ``0.00532 s^4`` is 0.0053249 truncated and ``0.382 s`` is D + 1/R = 0.38230.
* Area 2, N_2(s): printed ``0.3827 s``; with B = D + 1/R the s coefficient is
  0.016 + 1/2.73 = **0.3823** (a digit slip, 0.1 %).
* Both areas print N(0) = 1.256 for 2π T12 = 1.2566 (truncated, not rounded).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from lfckit.errors import ConfigError

if TYPE_CHECKING:
    from lfckit.system.spec import System

__all__ = ["PlantPolynomials", "area_plant", "area_plant_polynomials"]

FloatArray = NDArray[np.float64]


class PlantPolynomials(NamedTuple):
    """Numerator and denominator of the area plant ΔPc → ACE, highest power first."""

    num: FloatArray
    den: FloatArray


def _check(name: str, value: float, *, allow_zero: bool) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ConfigError(
            f"received {value!r}, expected a real number; hint: see the docstring for units",
            field=name,
        ) from exc
    ok = math.isfinite(v) and (v >= 0.0 if allow_zero else v > 0.0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise ConfigError(
            f"received {v!r}, expected a finite value {bound}; hint: the paper's Table 1 uses "
            f"D = 0.015 pu/Hz, 2H = 0.1667 pu·s/Hz, R = 3 Hz/pu, Tg = 0.08 s, Tt = 0.4 s, "
            f"T12 = 0.2 pu/Hz",
            field=name,
        )
    return v


def area_plant_polynomials(
    *, D: float, M: float, R: float, B: float, Tg: float, Tt: float, sum_T: float
) -> PlantPolynomials:
    r"""Plant polynomials N(s), D(s) of one area for the CDM design (paper section 5).

    Parameters
    ----------
    D : float, pu/Hz
        Load damping, >= 0.
    M : float, pu·s/Hz
        Inertia 2H, > 0.
    R : float, Hz/pu
        Droop, > 0.
    B : float, pu/Hz
        Frequency bias of the ACE, > 0 (the paper uses B = D + 1/R).
    Tg : float, s
        Governor time constant, > 0.
    Tt : float, s
        Turbine time constant, > 0.
    sum_T : float, pu/Hz
        Sum of the synchronising coefficients Σ_j T_ij of the area's tie-lines, >= 0.

    Returns
    -------
    PlantPolynomials
        ``num`` (degree 1) and ``den`` (degree 4), descending powers.

    Notes
    -----
    .. math::
        N(s) = B s + 2\pi \textstyle\sum_j T_{ij}, \qquad
        D(s) = s\,\bigl[(M s + D)(T_g s + 1)(T_t s + 1) + 1/R\bigr] .

    N/D is the transfer from the control input ΔPc to ACE = B Δf + ΔPtie when the tie-line
    power is counted in the ACE, ΔPtie = (2π ΣT/s) Δf (neighbours at Δf_j = 0), but its
    feedback into the area's swing equation is neglected, as in the paper and its Ref. [26].
    (Keeping that feedback would add 2π ΣT (Tg s + 1)(Tt s + 1) to D(s).) D(0) = 0, so an
    integral controller (Ac(0) = 0) makes P(0) = Bc(0)·N(0) = K_B0 · 2π ΣT.

    Examples
    --------
    >>> n, d = area_plant_polynomials(D=0.015, M=0.1667, R=3.0, B=0.015 + 1 / 3,
    ...                               Tg=0.08, Tt=0.4, sum_T=0.2)
    >>> n.round(4), d.round(6)
    (array([0.3483, 1.2566]), array([0.005334, 0.080496, 0.1739  , 0.348333, 0.      ]))
    """
    d = _check("D", D, allow_zero=True)
    m = _check("M", M, allow_zero=False)
    r = _check("R", R, allow_zero=False)
    b = _check("B", B, allow_zero=False)
    tg = _check("Tg", Tg, allow_zero=False)
    tt = _check("Tt", Tt, allow_zero=False)
    t = _check("sum_T", sum_T, allow_zero=True)
    num = np.array([b, 2.0 * math.pi * t])
    inner = np.polymul(np.polymul([m, d], [tg, 1.0]), [tt, 1.0])
    inner = np.polyadd(inner, [1.0 / r])
    den = np.append(inner, 0.0)
    return PlantPolynomials(np.ascontiguousarray(num), np.ascontiguousarray(den, dtype=float))


def area_plant(system: System, area: int) -> PlantPolynomials:
    r"""Plant polynomials N(s), D(s) of one area of a system, any units (generalises
    :func:`area_plant_polynomials` to several units of any type).

    Parameters
    ----------
    system : System
        The (nominal) system.
    area : int
        The area, numbered from 1.

    Returns
    -------
    PlantPolynomials
        ``num``, ``den`` in descending powers; deg D = 2 + deg lcm(d_j).

    Notes
    -----
    With the units' governor-to-ΔPm transfer functions :math:`G_j = n_j/d_j` (GDB and GRC
    removed, :meth:`~lfckit.system.units.ThermalUnit.transfer_function`), participation
    factors :math:`\alpha_j` and droops :math:`R_j`, and under the paper's assumption (the
    tie-line power is counted in the ACE but its feedback into the swing equation is
    neglected):

    .. math::
        \frac{ACE}{\Delta P_c} = \frac{B s + 2\pi \sum T}{s}\,
        \frac{\sum_j \alpha_j G_j}{M s + D + \sum_j G_j / R_j}
        = \frac{N(s)}{D(s)},

    .. math::
        N = (B s + 2\pi \textstyle\sum T) \sum_j \alpha_j n_j \frac{L}{d_j}, \qquad
        D = s \Bigl[(M s + D) L + \sum_j \frac{n_j}{R_j} \frac{L}{d_j}\Bigr],

    with :math:`L` the least common multiple of the :math:`d_j` (each a product of
    first-order lags :math:`T s + 1`), so that a time constant shared by two units cancels
    and N, D stay coprime.

    For one non-reheat thermal unit this is exactly :func:`area_plant_polynomials`. A
    communication delay of the area's control signal is not part of N/D (the design is on the
    delay-free plant; :func:`lfckit.analysis.plant` has its Padé form).
    """
    if not 1 <= area <= system.n_areas:
        raise ConfigError(f"received area {area}, expected 1 … {system.n_areas}", field="area")
    a = system.areas[area - 1]
    units = a.unit_list
    # each unit's denominator as first-order factors (T s + 1) with its gain; the common
    # denominator is their least common multiple, so that units sharing a time constant
    # (e.g. a hydro servomotor and a gas compressor-discharge lag of 0.2 s) leave no
    # cancelling pole-zero pair in N/D
    facs: list[list[float]] = []
    nums: list[FloatArray] = []
    for u in units:
        n = np.ones(1)
        taus = []
        for _, n1, n0, d1, d0 in u.blocks():
            n = np.polymul(n, [n1 / d0, n0 / d0])
            taus.append(d1 / d0)
        facs.append(taus)
        nums.append(n)
    lcm: list[float] = []
    for taus in facs:
        pool = list(lcm)
        for t in taus:
            if t in pool:
                pool.remove(t)
            else:
                lcm.append(t)

    def poly_of(taus: list[float]) -> FloatArray:
        out = np.ones(1)
        for t in taus:
            out = np.polymul(out, [t, 1.0])
        return out

    def rest(j: int) -> FloatArray:  # lcm / d_j
        left = list(lcm)
        for t in facs[j]:
            left.remove(t)
        return poly_of(left)

    gen = np.zeros(1)
    droop = np.zeros(1)
    for j, u in enumerate(units):
        nr = np.polymul(nums[j], rest(j))
        gen = np.polyadd(gen, u.alpha * nr)
        droop = np.polyadd(droop, nr / u.R)
    num = np.polymul([a.B, 2.0 * math.pi * system.sum_T(area)], gen)
    inner = np.polyadd(np.polymul([a.M, a.D], poly_of(lcm)), droop)
    den = np.append(inner, 0.0)
    num = np.trim_zeros(num, "f") if np.any(num != 0.0) else np.zeros(1)
    return PlantPolynomials(
        np.ascontiguousarray(num, dtype=float), np.ascontiguousarray(den, dtype=float)
    )
