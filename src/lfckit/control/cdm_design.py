"""Design a CDM controller from (τ, γ, K_B0) on a system: Ac, Bc per area.

:meth:`lfckit.control.CDMController.for_simulation` calls :func:`design_cdm_controller` so
that a case may give the CDM controller by its design parameters; tuning designs ~10⁵ of them
on one nominal system, hence the fast path :func:`paper_rows_design` and the plant cache.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np

from lfckit.cdm import (
    PAPER_CDM_OPT_ROWS,
    PlantPolynomials,
    area_plant,
    cdm_design,
    square_structures,
    target_polynomial,
)
from lfckit.errors import DesignError

if TYPE_CHECKING:
    from lfckit.control.cdm import CDMController
    from lfckit.system.spec import System

__all__ = ["EXACT_RTOL", "design_cdm_controller", "paper_rows_design"]


def paper_rows_design(
    num: np.ndarray, den: np.ndarray, tau: float, gamma: list[float], kb0: float
) -> tuple[list[float], list[float]]:
    """Ac, Bc of the paper's CDM-OPT design, without the design report (fast path for tuning).

    Solves exactly the rows s⁰, s¹, s³, s⁵, s⁶ of Ac·D + Bc·N = P_target(a0 = K_B0·N(0), τ, γ)
    with Ac = a2 s² + a1 s, Bc = b2 s² + b1 s + b0 — the same equations as
    :func:`lfckit.cdm.paper_cdm_opt_design` (a test checks that they agree), but only the
    5 × 5 solve.
    """
    n = np.asarray(num, float)
    d = np.asarray(den, float)
    if n.size > 5 or d.size != 5 or n[-1] == 0.0 or d[0] == 0.0:
        raise DesignError("the paper's CDM-OPT design needs deg D = 4, deg N <= 4, N(0) != 0")
    target = target_polynomial(float(kb0) * float(n[-1]), float(tau), gamma)[::-1]  # ascending
    if target.size != 7:
        raise DesignError(f"the paper's CDM-OPT design needs 5 stability indices, got {len(gamma)}")
    da, na = d[::-1], n[::-1]

    def shifted(p: np.ndarray, k: int) -> np.ndarray:
        out = np.zeros(7)
        out[k : k + p.size] = p[: 7 - k]
        return out

    # columns: a2, a1, b2, b1, b0 (ascending powers of s)
    M = np.stack(
        [shifted(da, 2), shifted(da, 1), shifted(na, 2), shifted(na, 1), shifted(na, 0)], axis=1
    )
    rows = list(PAPER_CDM_OPT_ROWS)
    try:
        a2, a1, b2, b1, b0 = np.linalg.solve(M[rows], target[rows])
    except np.linalg.LinAlgError:
        raise DesignError("the paper's CDM-OPT equations are singular for this plant") from None
    return [float(a2), float(a1), 0.0], [float(b2), float(b1), float(b0)]


#: largest relative coefficient error of an exact design before it is refused
EXACT_RTOL = 1e-6


def design_cdm_controller(system: System, ctrl: CDMController) -> CDMController:
    """Turn a (τ, γ, K_B0) CDM spec into explicit Ac, Bc per area, designed on ``system``.

    The plant of each area is :func:`lfckit.cdm.area_plant` (any units). ``design =
    "paper"`` uses the paper's row selection (see :func:`lfckit.cdm.paper_cdm_opt_design`),
    defined for the paper's one-unit plant (deg D = 4) only. ``"exact"`` places every
    closed-loop coefficient: deg Ac = deg Bc = m, the smallest such square structure with
    integral action and Bc(0) = K_B0 (m = deg D for a plant with deg N = deg D − 2 or less,
    e.g. 4 for the paper's plant, 11 for a reheat + hydro + gas area), so the target
    P(s) has degree deg D + m and needs deg D + m − 1 stability indices; a DesignError names
    the count when ``gamma`` has another length, or the reason when the target is not
    reachable.
    """
    if ctrl.ac is not None:
        return ctrl
    n = system.n_areas
    kb0 = ctrl.kb0 if isinstance(ctrl.kb0, list) else [float(ctrl.kb0)] * n  # type: ignore[arg-type]
    acs, bcs = [], []
    for i in range(n):
        pp = _plant(system, i + 1)
        if ctrl.design == "paper":
            if pp.den.size != 5:
                units = ", ".join(u.type for u in system.areas[i].unit_list)
                raise DesignError(
                    f"area {i + 1} ({units}): the paper's CDM-OPT design (rows s⁰ s¹ s³ s⁵ s⁶, "
                    f"Ac = a2 s² + a1 s) is defined for the paper's one-unit plant of degree 4; "
                    f"this area's plant has degree {pp.den.size - 1}; hint: use design = "
                    f"'exact' ({_exact_gamma_count(pp)} stability indices) or give ac, bc"
                )
            ac, bc = paper_rows_design(pp.num, pp.den, ctrl.tau, list(ctrl.gamma), kb0[i])
        else:
            m = _exact_degree(pp)
            need = pp.den.size - 1 + m - 1
            if len(ctrl.gamma) != need:
                raise DesignError(
                    f"area {i + 1}: the exact CDM design for this plant (deg D = "
                    f"{pp.den.size - 1}) has deg Ac = deg Bc = {m}, a target of degree "
                    f"{need + 1} and needs {need} stability indices gamma, got "
                    f"{len(ctrl.gamma)}; hint: the standard choice is γ1 = 2.5, the others 2"
                )
            a0 = kb0[i] * float(pp.num[-1])
            d = cdm_design(
                pp.num,
                pp.den,
                deg_ac=m,
                deg_bc=m,
                integral=True,
                kb0=kb0[i],
                tau=ctrl.tau,
                gamma=ctrl.gamma,
                a0=a0,
            )
            ac, bc = [float(v) for v in d.ac], [float(v) for v in d.bc]
            # a high-order target spans hundreds of decades (a_k ~ τ^k / Π γ^(k−i)): the
            # square solve then returns noise, so the achieved polynomial is checked
            target = target_polynomial(a0, ctrl.tau, list(ctrl.gamma))
            got = np.polyadd(np.polymul(ac, pp.den), np.polymul(bc, pp.num))[-target.size :]
            err = float(np.max(np.abs(got - target) / np.abs(target)))
            if not err <= EXACT_RTOL:
                span = np.log10(np.max(np.abs(target)) / np.min(np.abs(target)))
                raise DesignError(
                    f"area {i + 1}: the exact CDM design is numerically out of reach: the "
                    f"target's coefficients span {span:.0f} decades and the solved Ac, Bc "
                    f"miss them by up to {err:.1e} (relative); hint: a plant of degree "
                    f"{pp.den.size - 1} needs a reduced-order model or explicit ac, bc "
                    f"(`lfckit cdm design --mode lstsq` on this case)"
                )
        if not (np.all(np.isfinite(ac)) and np.all(np.isfinite(bc))):
            raise DesignError(f"area {i + 1}: the design gave non-finite coefficients")
        acs.append(ac)
        bcs.append(bc)
    return type(ctrl)(ac=acs, bc=bcs, u_min=ctrl.u_min, u_max=ctrl.u_max)


@functools.lru_cache(maxsize=256)
def _exact_degree_of(num: tuple[float, ...], den: tuple[float, ...]) -> int:
    sq = [
        p
        for p, q in square_structures(np.array(num), np.array(den), integral=True, kb0_fixed=True)
        if p == q
    ]
    if not sq:
        raise DesignError(
            "no square CDM structure deg Ac = deg Bc exists for this plant "
            "(N and D with a common factor?); give ac and bc, or use "
            "lfckit.cdm.cdm_design with mode='lstsq'"
        )
    return sq[0]


def _exact_degree(pp: PlantPolynomials) -> int:
    return _exact_degree_of(tuple(pp.num.tolist()), tuple(pp.den.tolist()))


def _exact_gamma_count(pp: PlantPolynomials) -> int:
    try:
        return pp.den.size - 1 + _exact_degree(pp) - 1
    except DesignError:
        return 0


_PLANT_CACHE: dict[int, tuple[System, dict[int, PlantPolynomials]]] = {}


def _plant(system: System, area: int) -> PlantPolynomials:
    """:func:`area_plant`, cached per (immutable) system object: tuning designs ~10⁵
    controllers on one nominal system. The entry keeps the system alive, so its id is not
    reused while cached."""
    hit = _PLANT_CACHE.get(id(system))
    if hit is None or hit[0] is not system:
        if len(_PLANT_CACHE) >= 64:
            _PLANT_CACHE.clear()
        hit = _PLANT_CACHE[id(system)] = (system, {})
    pp = hit[1].get(area)
    if pp is None:
        pp = hit[1][area] = area_plant(system, area)
    return pp
