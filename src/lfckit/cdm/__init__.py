"""Coefficient diagram method (CDM): polynomial analysis and controller design, no simulation.

Polynomials are descending-power coefficient arrays, as in :func:`numpy.polyval`.

* :mod:`~lfckit.cdm.indices` — stability indices, equivalent time constant, stability limits,
  pseudo-break points, target polynomial, reference numerator, Manabe's standard form and the
  Lipatov sufficient condition beside the true roots.
* :mod:`~lfckit.cdm.diophantine` — the linear (Sylvester) system of Ac·D + Bc·N = P_target,
  the square controller structures, exact / least-squares / chosen-rows solves.
* :mod:`~lfckit.cdm.design` — :func:`cdm_design`, the design on top of it ("exact", "lstsq"
  or "rows"), returning the report :class:`~lfckit.cdm.report.CdmDesign`.
* :mod:`~lfckit.cdm.paper_design` — the paper's CDM-OPT design (rows s⁰, s¹, s³, s⁵, s⁶).
* :mod:`~lfckit.cdm.filtered_pid` — Bc/Ac read as a filtered PID.
* :mod:`~lfckit.cdm.plant` — N(s), D(s) of a control area.
* :mod:`~lfckit.cdm.presets` — the paper's Table 2 controllers and printed polynomials (read
  from the paper's transcribed tables, ``lfckit/experiments/data/paper_tables.json``).
* :mod:`~lfckit.cdm.diagram` — the coefficient diagram (matplotlib imported on call only).

The state-space realisation of the controller is :func:`lfckit.control.cdm.cdm_state_space`.
"""

from lfckit.cdm.design import cdm_design
from lfckit.cdm.diagram import plot_coefficient_diagram
from lfckit.cdm.diophantine import square_structures
from lfckit.cdm.filtered_pid import FilteredPid, as_filtered_pid
from lfckit.cdm.indices import (
    LIPATOV_FACTOR,
    LipatovVerdict,
    equivalent_time_constant,
    lipatov_check,
    manabe_standard_form,
    pseudo_break_points,
    reference_numerator,
    stability_indices,
    stability_limits,
    target_polynomial,
)
from lfckit.cdm.paper_design import PAPER_CDM_OPT_ROWS, paper_cdm_opt_design
from lfckit.cdm.plant import PlantPolynomials, area_plant, area_plant_polynomials
from lfckit.cdm.presets import paper_printed_polynomials, table2_cdm_opt, table2_cdm_ref26
from lfckit.cdm.report import CdmDesign

__all__ = [
    "LIPATOV_FACTOR",
    "PAPER_CDM_OPT_ROWS",
    "CdmDesign",
    "FilteredPid",
    "LipatovVerdict",
    "PlantPolynomials",
    "area_plant",
    "area_plant_polynomials",
    "as_filtered_pid",
    "cdm_design",
    "equivalent_time_constant",
    "lipatov_check",
    "manabe_standard_form",
    "paper_cdm_opt_design",
    "paper_printed_polynomials",
    "plot_coefficient_diagram",
    "pseudo_break_points",
    "reference_numerator",
    "square_structures",
    "stability_indices",
    "stability_limits",
    "table2_cdm_opt",
    "table2_cdm_ref26",
    "target_polynomial",
]
