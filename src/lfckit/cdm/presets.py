"""The paper's CDM controllers and printed polynomials, as plain data.

Source: Heidary & Rastegar, "A novel computational technique using coefficient diagram method
for load frequency control in an interconnected power system", section 5, **Table 2**
("CDM controller with and without WCA optimum values for two-area power system") and the
polynomials printed above it. The numbers are read from the one transcription of the paper,
``lfckit/experiments/data/paper_tables.json`` (tables ``"2"`` and ``"sec5"``, through
:mod:`lfckit._paper_data`); nothing is typed here. Polynomials are descending-power lists
(``[a_n, ..., a_0]``), i.e. the paper's ``A_1(s) = 2.0318 S + 0.0014 S^2`` is
``[0.0014, 2.0318, 0.0]``.

Each function returns a fresh dict of lists, so callers may modify what they get.
Values are exactly as printed, misprints included; the misprints and the facts checked
against them are listed in the docstrings and tested in ``tests/cdm/test_cdm_paper.py``.
"""

from __future__ import annotations

from typing import Any

from lfckit._paper_data import paper_tables, parse_polynomial, parse_vector

__all__ = ["paper_printed_polynomials", "table2_cdm_opt", "table2_cdm_ref26"]

_SOURCE = "Heidary & Rastegar"


def _table2_area(row: dict[str, str], area: int) -> dict[str, Any]:
    return {
        "area": area,
        "kb0": float(row["KB0"]),
        "ac": parse_polynomial(row["A"]),
        "bc": parse_polynomial(row["B"]),
    }


def table2_cdm_opt() -> dict[str, Any]:
    """The paper's CDM-OPT controllers (Table 2): one τ and γ for both areas, K_B0 per area.

    Returns
    -------
    dict
        ``{"method", "source", "tau" (s), "gamma" (γ_1..γ_5), "areas": [{"area", "kb0",
        "ac", "bc"}, ...]}`` with ``ac``, ``bc`` descending (u = −Bc/Ac · ACE).

    Notes
    -----
    Ac is printed with two significant figures only (0.0014, 0.0027), and it sets the
    derivative-filter pole −a1/a2 (−1451 and −1464 rad/s). The rows-mode design
    (:func:`lfckit.cdm.paper_cdm_opt_design`) gives a2 = 0.001374 and 0.002680, which round
    to the printed values; the other coefficients it reproduces within 0.2 %.
    """
    rows = paper_tables()["tables"]["2"]["rows"]
    first = rows["CDM-OPT.area1"]  # τ and γ are printed once, in the area-1 row
    return {
        "method": "CDM-OPT",
        "source": f"{_SOURCE}, Table 2 (WCA optimum)",
        "tau": float(first["tau"]),
        "gamma": parse_vector(first["gamma"]),
        "areas": [_table2_area(rows[f"CDM-OPT.area{a}"], a) for a in (1, 2)],
    }


def table2_cdm_ref26() -> dict[str, Any]:
    """The classical CDM controllers of Ref. [26] as quoted in the paper's Table 2.

    Returns
    -------
    dict
        ``{"method", "source", "tau" (s), "areas": [{"area", "kb0", "gamma", "ac", "bc"}]}``:
        area 1 Ac = 2 s² + 150 s, Bc = 100 s² + 69 s + 40; area 2 Ac = 3 s² + 60 s,
        Bc = 100 s² + 54 s + 32; τ = 2 s.

    Notes
    -----
    The γ are as printed. With the Table 1 plants the achieved P of these controllers has
    τ ≈ 2.00 s and γ ≈ [1.00, 6.58, 1.51, 2.61, 6.97] (area 1) and
    [0.94, 6.88, 2.38, 1.39, 3.63] (area 2): the printed area-1 γ_5 = 72 reads as a misprint
    of about 7.
    """
    rows = paper_tables()["tables"]["2"]["rows"]
    areas = []
    for a in (1, 2):
        row = rows[f"CDM.area{a}"]
        areas.append(
            {
                "area": a,
                "kb0": float(row["KB0"]),
                "gamma": parse_vector(row["gamma"]),
                "ac": parse_polynomial(row["A"]),
                "bc": parse_polynomial(row["B"]),
            }
        )
    return {
        "method": "CDM",
        "source": f"{_SOURCE}, Table 2, classical CDM of their Ref. [26]",
        "tau": float(rows["CDM.area1"]["tau"]),
        "areas": areas,
    }


def paper_printed_polynomials() -> dict[str, Any]:
    """N(s), D(s) and P_target(s) of both areas exactly as printed, misprints included.

    Returns
    -------
    dict
        ``{"source", "areas": [{"area", "N", "D", "P_target"}, ...]}``, descending.

    Notes
    -----
    Misprints (see :mod:`lfckit.cdm.plant`): area-1 D has 0.805 s³ for 0.0805 s³; area-2 N
    has 0.3827 s for 0.3823 s. The printed P_target are not the eq. (13) targets of the
    printed τ, γ and K_B0: they are about 1/10 (area 1) and 1/8 (area 2) of them
    coefficient by coefficient (a_0 = 2.57 and 6.27 instead of K_B0·2π·T12 = 25.78 and
    50.18). Being nearly a scaled copy they keep γ_2 ≈ 0.01 and are not Hurwitz (a root
    pair ≈ 0.923 ± 2.63j).
    """
    rows = paper_tables()["tables"]["sec5"]["rows"]
    return {
        "source": f"{_SOURCE}, section 5, polynomials printed beside Table 2",
        "areas": [
            {
                "area": a,
                **{k: parse_polynomial(rows[f"area{a}"][k]) for k in ("N", "D", "P_target")},
            }
            for a in (1, 2)
        ],
    }
