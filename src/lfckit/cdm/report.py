"""The report of one CDM design: :class:`CdmDesign` (controller, target and achieved P, indices,
roots, residuals, Lipatov verdicts) and its table, dict and DataFrame views."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from lfckit.cdm._poly import format_poly
from lfckit.cdm.indices import LipatovVerdict, equivalent_time_constant, stability_indices

__all__ = ["CdmDesign", "design_indices"]

FloatArray = NDArray[np.float64]


def _fmt_list(x: FloatArray | None, digits: int = 4) -> str:
    if x is None:
        return "n/a"
    return "[" + ", ".join(f"{v:.{digits}g}" for v in x) + "]"


def design_indices(p: FloatArray) -> tuple[FloatArray | None, float | None]:
    """Stability indices and equivalent time constant (s) of ``p``; ``(None, None)`` unless
    every coefficient (leading zeros trimmed) is positive."""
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
