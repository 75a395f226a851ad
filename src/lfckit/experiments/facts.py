"""The numbers the report states that come from the specs and the data, not from a simulation.

The report's prose (its Assumptions above all) quotes the readings of the paper: the GDB
width, the GRC rates, the controllers' fixed parameters, the CDM-OPT design, the Case 1 tuning
problem. Each number is computed here from the object that implements the reading — the
system preset, the controllers built from the transcribed tables, the shipped case file, the
CDM design — so that the prose cannot drift from the code. :func:`paper_facts` collects them;
``reproduce`` stores them in :attr:`~lfckit.experiments.model.Reproduction.facts` and the
report only formats them.

A number that needs a run ``reproduce`` does not do is a constant here, recomputed and
asserted by a test: :data:`UNCAPPED_SEARCH` (``tests/experiments/test_facts.py``).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lfckit.cdm import (
    FilteredPid,
    area_plant,
    as_filtered_pid,
    paper_cdm_opt_design,
    table2_cdm_opt,
)
from lfckit.errors import ConfigError
from lfckit.experiments import paper as P
from lfckit.experiments.case1 import SEED

__all__ = [
    "UNCAPPED_SEARCH",
    "CdmOptFacts",
    "Facts",
    "TuningFacts",
    "UncappedSearch",
    "paper_facts",
    "search_bounds",
]

#: the case file of the Case 1 CDM-OPT tuning problem
TUNING_CASE = "paper-tune-cdm-opt"
#: the case file of each tuned controller of the report ("our tuning")
TUNED_CASES = {"CDM-OPT": TUNING_CASE, "PID": "paper-tune-pid", "Fuzzy": "paper-tune-fuzzy"}


@dataclass(frozen=True)
class UncappedSearch:
    """One tuning run of the Case 1 CDM-OPT problem without its ``max_hf_gain``.

    Attributes
    ----------
    optimizer : str
    seed, pop, iters : int
        The run (``lfckit.tuning.tune.tune``).
    hf_gain : float, pu/pu
        Largest high-frequency gain b2/a2 of the best candidate over the areas.
    pole : float, rad/s
        Its fastest controller pole, −a1/a2.
    J_tune, J_check : float
        Its J at the tuning dt and at the case's own dt.
    dt_tune, dt_check : float, s
    """

    optimizer: str
    seed: int
    pop: int
    iters: int
    hf_gain: float
    pole: float
    J_tune: float
    J_check: float
    dt_tune: float
    dt_check: float


#: The uncapped search the report quotes, at the precision it prints; the numbers are those of
#: ``tests/experiments/test_facts.py::test_uncapped_search_exploits_the_tuning_step``, which
#: reruns it and asserts them.
UNCAPPED_SEARCH = UncappedSearch(
    optimizer="wca",
    seed=2024,
    pop=20,
    iters=20,
    hf_gain=1.47e8,
    pole=-4.25e4,
    J_tune=0.000918,
    J_check=0.0108,
    dt_tune=0.005,
    dt_check=0.001,
)


@dataclass(frozen=True)
class CdmOptFacts:
    """The paper's CDM-OPT design (rows mode) beside its Table 2 controllers.

    Attributes
    ----------
    degree : int
        Degree of the target P(s).
    n_equations : int
        Coefficient equations of Ac·D + Bc·N = P_target.
    unknowns : tuple of str
        The solved coefficients (a2, a1, b2, b1, b0).
    rows, dropped : tuple of int
        Powers of s whose equations are solved exactly / dropped.
    a2_design : tuple of float
        a2 of the design per area.
    a2_digits : int
        Significant digits of the printed a2.
    a2_rounds : bool
        The designed a2 of every area rounds to the printed one.
    other_max_dev : float
        Largest relative deviation of the other coefficients (a1, b2, b1, b0) from Table 2.
    filtered_pid : tuple of FilteredPid
        Table 2's Ac, Bc per area as a filtered PID.
    hf_gain : tuple of float, pu/pu
        Table 2's high-frequency gain b2/a2 per area.
    """

    degree: int
    n_equations: int
    unknowns: tuple[str, ...]
    rows: tuple[int, ...]
    dropped: tuple[int, ...]
    a2_design: tuple[float, ...]
    a2_digits: int
    a2_rounds: bool
    other_max_dev: float
    filtered_pid: tuple[FilteredPid, ...]
    hf_gain: tuple[float, ...]


@dataclass(frozen=True)
class TuningFacts:
    """The Case 1 CDM-OPT tuning problem as its case file states it.

    Attributes
    ----------
    file : str
        The case file name.
    steps : tuple of (int, float, float)
        Step loads (area, size pu, time s).
    t_end : float, s
    objective : str
    signals : tuple of str
    combine : str
    scenarios : tuple of (str, dict)
        Name and parameter scale factors of each tuning scenario.
    bounds : tuple of (str, float, float)
        Tuned parameter, lower and upper bound.
    dt : float, s
        Integration step while tuning.
    max_hf_gain : float or None, pu/pu
    penalty : (float, float)
        Cost of a failed candidate: lowest and highest (graded) value.
    n_var : int
        Tuned variables.
    idle : tuple of str
        Variables J does not depend on (K_B0 per area in the paper's design mode).
    seed : int
        Root seed of the Case 1 studies.
    """

    file: str
    steps: tuple[tuple[int, float, float], ...]
    t_end: float
    objective: str
    signals: tuple[str, ...]
    combine: str
    scenarios: tuple[tuple[str, dict[str, float]], ...]
    bounds: tuple[tuple[str, float, float], ...]
    dt: float
    max_hf_gain: float | None
    penalty: tuple[float, float]
    n_var: int
    idle: tuple[str, ...]
    seed: int


@dataclass(frozen=True)
class Facts:
    """Every number of the report's prose that comes from a spec (see the module notes).

    Attributes
    ----------
    gdb_model : str
    gdb_width : float, pu
        Total width of the dead band.
    gdb_printed, grc_printed : str
        The paper's words (``paper_tables.json`` ``text.sec6``).
    grc_rate : float, pu/s
    grc_on : str
    literal_grc : float, pu/s
    integral_ki : tuple of float
        Ki of the paper's integral controller per area.
    pid_n : float, rad/s
        Derivative-filter coefficient of the paper's PID.
    fuzzy : dict of str to Any
        The fuzzy controller's inference options and ``n_mf``.
    cdm_opt : CdmOptFacts
    case5 : tuple of (str, float, float, float)
        Case 5 parameter, printed value (s), printed change and change against Table 1 (%).
    tuning : TuningFacts or None
        None when the case file is not shipped.
    uncapped : UncappedSearch
    search_bounds : dict of str to dict of str to (float, float)
        Per tuned controller (``CDM-OPT``, ``PID``, ``Fuzzy``, those whose case file is
        shipped): the search range ``(lower, upper)`` of every tuned variable by name.
    """

    gdb_model: str
    gdb_width: float
    gdb_printed: str
    grc_rate: float
    grc_on: str
    grc_printed: str
    literal_grc: float
    integral_ki: tuple[float, ...]
    pid_n: float
    fuzzy: dict[str, Any]
    cdm_opt: CdmOptFacts
    case5: tuple[tuple[str, float, float, float], ...]
    tuning: TuningFacts | None
    uncapped: UncappedSearch = UNCAPPED_SEARCH
    search_bounds: dict[str, dict[str, tuple[float, float]]] = field(default_factory=dict)


def _sig_digits(x: float) -> int:
    return len(f"{x:e}".split("e")[0].replace(".", "").replace("-", "").rstrip("0"))


def cdm_opt_facts() -> CdmOptFacts:
    """Design the paper's CDM-OPT (rows mode) on the Table 1 areas and compare with Table 2."""
    t2 = table2_cdm_opt()
    system = P.paper_system()
    designs = []
    for a in t2["areas"]:
        pl = area_plant(system, a["area"])
        designs.append(paper_cdm_opt_design(pl.num, pl.den, t2["tau"], t2["gamma"], a["kb0"]))
    d0 = designs[0]
    rows = tuple(d0.rows)
    digits = min(_sig_digits(a["ac"][0]) for a in t2["areas"])
    rounds = all(
        float(f"{d.ac[0]:.{digits}g}") == a["ac"][0]
        for d, a in zip(designs, t2["areas"], strict=True)
    )
    dev = 0.0
    for d, a in zip(designs, t2["areas"], strict=True):
        pairs = [(d.ac[1], a["ac"][1]), *zip(d.bc, a["bc"], strict=True)]
        dev = max(dev, *(abs(x / p - 1) for x, p in pairs))
    return CdmOptFacts(
        degree=d0.target.size - 1,
        n_equations=d0.n_equations,
        unknowns=tuple(d0.unknowns),
        rows=rows,
        dropped=tuple(k for k in range(d0.n_equations) if k not in rows),
        a2_design=tuple(float(d.ac[0]) for d in designs),
        a2_digits=digits,
        a2_rounds=rounds,
        other_max_dev=float(dev),
        filtered_pid=tuple(as_filtered_pid(a["ac"], a["bc"]) for a in t2["areas"]),
        hf_gain=tuple(abs(a["bc"][0] / a["ac"][0]) for a in t2["areas"]),
    )


def tuning_facts() -> TuningFacts | None:
    """The Case 1 CDM-OPT tuning problem from its case file (None if it is not shipped)."""
    from lfckit import load_case
    from lfckit.examples import example_path
    from lfckit.tuning.problem import TuningProblem

    try:
        path = example_path(TUNING_CASE)
    except ConfigError:
        return None
    with path.open("rb") as f:
        doc = tomllib.load(f)
    sc, tune = doc["scenario"], doc["tune"]
    prob = TuningProblem.from_case(load_case(path))
    n_s = len(prob.scenario_names)
    lo, hi = prob.combine_costs(np.full((2, n_s), np.inf), np.array([0.0, math.inf]))
    return TuningFacts(
        file=path.name,
        steps=tuple(
            (int(ld["area"]), float(ld["size"]), float(ld.get("at", 0.0)))
            for ld in sc.get("loads", [])
            if ld.get("type") == "step"
        ),
        t_end=float(sc["t_end"]),
        objective=str(tune["objective"]),
        signals=tuple(tune["signals"]),
        combine=str(tune.get("combine", "sum")),
        scenarios=tuple(
            (str(s.get("name", "")), {k: float(v) for k, v in s.get("scale", {}).items()})
            for s in tune.get("scenarios", [])
        ),
        bounds=tuple(
            (str(p), float(a), float(b))
            for p, a, b in zip(tune["parameters"], tune["lower"], tune["upper"], strict=True)
        ),
        dt=float(tune.get("dt", sc["dt"])),
        max_hf_gain=None if tune.get("max_hf_gain") is None else float(tune["max_hf_gain"]),
        penalty=(float(lo), float(hi)),
        n_var=int(prob.dim),
        idle=tuple(n for n in prob.names if n.startswith("kb0")),
        seed=int(SEED),
    )


def search_bounds() -> dict[str, dict[str, tuple[float, float]]]:
    """The search range of every tuned variable of each tuned controller's case file.

    Returns
    -------
    dict
        ``{controller label: {variable name: (lower, upper)}}`` (the names of
        :attr:`lfckit.tuning.problem.TuningProblem.names`); controllers whose case file is not
        shipped are absent.
    """
    from lfckit import load_case
    from lfckit.examples import example_path
    from lfckit.tuning.problem import TuningProblem

    out = {}
    for label, name in TUNED_CASES.items():
        try:
            path = example_path(name)
        except ConfigError:
            continue
        prob = TuningProblem.from_case(load_case(path))
        out[label] = {
            n: (float(lo), float(hi))
            for n, lo, hi in zip(prob.names, prob.lower, prob.upper, strict=True)
        }
    return out


def _case5() -> tuple[tuple[str, float, float, float], ...]:
    data = P.paper_tables()
    t1 = data["tables"]["1"]
    col = {k: i for i, k in enumerate(t1["keys"])}
    out = []
    for name, (value, change) in data["text"]["case5"]["rows"].items():
        param, area = name[:2], name[2:]
        nominal = float(t1["rows"][area][col[param]])
        v = float(value)
        out.append((name, v, float(change.rstrip("%")), 100 * (v / nominal - 1)))
    return tuple(out)


def paper_facts() -> Facts:
    """Collect the facts (no simulation; the tuning problem is built, not evaluated).

    Returns
    -------
    Facts
    """
    system = P.paper_system()
    area = system.areas[0]
    ctrls = P.paper_controllers()
    fz = ctrls["Fuzzy"]
    text = P.paper_tables()["text"]["sec6"]
    return Facts(
        gdb_model=area.gdb.model,
        gdb_width=float(area.gdb.width),
        gdb_printed=text["gdb"],
        grc_rate=float(area.grc.rate),
        grc_on=area.grc.on,
        grc_printed=text["grc"],
        literal_grc=P.LITERAL_GRC,
        integral_ki=tuple(float(v) for v in ctrls["I"].ki),
        pid_n=float(ctrls["PID"].n),
        fuzzy={
            k: getattr(fz, k)
            for k in ("and_op", "implication", "aggregation", "defuzz", "derivative", "n_mf")
        },
        cdm_opt=cdm_opt_facts(),
        case5=_case5(),
        tuning=tuning_facts(),
        search_bounds=search_bounds(),
    )
