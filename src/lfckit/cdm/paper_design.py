r"""The paper's CDM-OPT design: the Diophantine rows s⁰, s¹, s³, s⁵, s⁶ that reproduce Table 2."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from lfckit.cdm._poly import as_poly, format_received
from lfckit.cdm.design import cdm_design
from lfckit.cdm.presets import table2_cdm_opt
from lfckit.cdm.report import CdmDesign
from lfckit.errors import DesignError

__all__ = ["PAPER_CDM_OPT_ROWS", "paper_cdm_opt_design"]

#: Powers of s whose coefficient equations the paper's CDM-OPT design satisfies exactly.
PAPER_CDM_OPT_ROWS: tuple[int, ...] = (0, 1, 3, 5, 6)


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
    100 % (``tests/cdm/test_cdm_paper.py``). The s⁰ row gives b0 = K_B0 exactly. The result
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
            f"{table2_cdm_opt()['gamma']}"
        )
    if not np.isfinite(kb0) or kb0 <= 0:
        raise DesignError(
            f"kb0: received {kb0!r}, expected a finite K_B0 > 0 (e.g. the paper's "
            f"{table2_cdm_opt()['areas'][0]['kb0']})"
        )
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
