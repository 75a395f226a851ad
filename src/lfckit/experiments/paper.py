"""The paper as data: its printed tables, its controllers and Cases 1–6.

Source: Heidary & Rastegar, "A novel computational technique using coefficient diagram method
for load frequency control in an interconnected power system" (Section 6, Tables 1–6,
Appendix A/B). The printed tables are transcribed once in ``data/paper_tables.json``, cell by
cell as printed (misprints kept, listed under ``misprints`` with evidence and the likely
intended value); :func:`paper_tables` reads them and :func:`parse_cell` turns a printed cell
into a number. The controllers are built from those transcribed cells, so there is one source
of truth.

The cases are frozen data (:class:`PaperCase`): system reading, scenario, index windows and
settling band. Cases 3–5 give no numbers for their load profiles; the profiles here are our
choice, stated in :data:`ASSUMED_PROFILES` and in the report.
"""

from __future__ import annotations

import copy
import json
import math
import re
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from typing import Any

from lfckit.control import CDMController, FuzzyPIPDController, IController, PIDController
from lfckit.errors import ConfigError
from lfckit.sim import LoadRandom, LoadSine, LoadStep, ParameterChange, Scenario
from lfckit.system import System, paper_two_area

__all__ = [
    "ASSUMED_PROFILES",
    "CONTROLLER_ORDER",
    "FIG9_SCALES",
    "LITERAL_GRC",
    "PAPER_LABEL",
    "PaperCase",
    "cell_value",
    "fig9_scenarios",
    "literal_system",
    "paper_cases",
    "paper_controllers",
    "paper_system",
    "paper_tables",
    "parse_cell",
    "parse_polynomial",
    "table6_rows",
]

#: controllers in the order of the paper's tables (our names; "I" is the paper's "PI" column)
CONTROLLER_ORDER = ("CDM-OPT", "PID", "Fuzzy", "CDM", "I")
#: our controller name -> the label the paper's Tables 4 and 5 print
PAPER_LABEL = {"CDM-OPT": "CDM-OPT", "PID": "PID", "Fuzzy": "Fuzzy", "CDM": "CDM", "I": "PI"}
#: the literal reading of "GRC 10 % per minute", pu/s
LITERAL_GRC = 0.1 / 60.0
#: Fig. 9 grid: scale factors of Tg and Tt (both areas together)
FIG9_SCALES = (0.5, 0.75, 1.0, 1.25, 1.5)
#: step time of every step case, s
STEP_TIME = 1.0
#: integration step of the reproduction, s
DT = 0.002
#: absolute settling band of Table 4 (Hz for Δf, pu for ΔPtie)
SETTLING_BAND = 1e-5


@lru_cache(maxsize=1)
def _tables_text() -> str:
    return (
        resources.files("lfckit.experiments")
        .joinpath("data/paper_tables.json")
        .read_text(encoding="utf-8")
    )


def paper_tables() -> dict[str, Any]:
    """The transcribed tables (a fresh deep copy of ``data/paper_tables.json``).

    Returns
    -------
    dict
        ``{"format", "source", "notes", "tables": {"1", "2", "3", "4", "5", "6", "A.2",
        "B.1"}, "misprints": [...]}``; cells are the printed strings.
    """
    return copy.deepcopy(json.loads(_tables_text()))


_NUM = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_MISSING_E = re.compile(r"^([+-]?\d+\.?\d*)([+-]\d{2})$")


def parse_cell(text: str) -> float | None:
    """Number of a printed cell (before the column scale).

    Parameters
    ----------
    text : str
        The printed cell: ``"6.71"``, ``"2.907e-04"``, ``"30>"`` (not settled within 30 s),
        ``"N.O"`` (not observed), or the misprinted ``"6.394-04"`` (an exponent without its
        ``e``; read as ``6.394e-04``).

    Returns
    -------
    float or None
        ``math.inf`` for ``"30>"``; None for ``"N.O"`` and empty cells.

    Raises
    ------
    ConfigError
        For a string that is none of these.
    """
    s = text.strip()
    if s in ("", "N.O", "-"):
        return None
    if s.endswith(">"):
        return math.inf
    if _NUM.match(s):
        return float(s)
    m = _MISSING_E.match(s)
    if m:
        return float(f"{m.group(1)}e{m.group(2)}")
    raise ConfigError(f"cannot read the printed cell {text!r} as a number", field="cell")


def cell_value(table: str, row: str, col: str) -> float | None:
    """Number of one cell of Table 3, 4, 5 or 6 in SI units (Hz, pu, s), column scale applied.

    Parameters
    ----------
    table : {"3", "4", "5", "6"}
    row : str
        Row key (``"PID"``, ``"case3.IAE"``, ``"Tg1+25"`` …).
    col : str
        Column key (``"min"``, ``"df1.OS"``, ``"CDM-OPT"``, ``"PID.ITSE"`` …).
    """
    t = paper_tables()["tables"][table]
    try:
        printed = t["rows"][row][t["columns"].index(col)]
    except (KeyError, ValueError):
        raise ConfigError(f"Table {table} has no cell ({row!r}, {col!r})", field="cell") from None
    v = parse_cell(printed)
    if v is None or math.isinf(v):
        return v
    scale = t.get("scale", 1.0)
    if isinstance(scale, dict):
        scale = scale[col.split(".")[-1]]
    return v * scale


_TERM = re.compile(r"([+-]?\d*\.?\d+)\s*(S(\^(\d+))?)?", re.IGNORECASE)


def parse_polynomial(text: str) -> list[float]:
    """Coefficients (descending powers) of a printed polynomial like ``"2.0318S+0.0014S^2"``."""
    coeffs: dict[int, float] = {}
    pos = 0
    s = text.replace(" ", "")
    while pos < len(s):
        m = _TERM.match(s, pos)
        if not m or m.end() == pos:
            raise ConfigError(f"cannot read the polynomial {text!r}", field="polynomial")
        power = 0 if m.group(2) is None else int(m.group(4) or 1)
        coeffs[power] = coeffs.get(power, 0.0) + float(m.group(1))
        pos = m.end()
    n = max(coeffs)
    return [coeffs.get(k, 0.0) for k in range(n, -1, -1)]


def paper_controllers() -> dict[str, Any]:
    """The five controllers of Section 6.2, built from the transcribed Tables 2, A.2 and B.1.

    Returns
    -------
    dict of str to controller spec
        ``CDM-OPT`` (Table 2 Ac, Bc), ``PID`` (Table B.1, derivative filter n = 100 rad/s),
        ``Fuzzy`` (Table A.2, Mamdani min/min/max/centroid, ideal derivative), ``CDM``
        (Table 2, Ref. [26]) and ``I`` (Table B.1 "Integral"), in :data:`CONTROLLER_ORDER`.
    """
    t = paper_tables()["tables"]
    t2 = t["2"]["rows"]

    def cdm(name: str) -> CDMController:
        ac = [parse_polynomial(t2[f"{name}.area{a}"]["A"]) for a in (1, 2)]
        bc = [parse_polynomial(t2[f"{name}.area{a}"]["B"]) for a in (1, 2)]
        return CDMController(ac=ac, bc=bc)

    b1 = {k: [float(v) for v in vs] for k, vs in t["B.1"]["rows"].items()}
    a2 = {k: [float(v) for v in vs] for k, vs in t["A.2"]["rows"].items()}
    return {
        "CDM-OPT": cdm("CDM-OPT"),
        "PID": PIDController(kp=b1["KP"], ki=b1["KI"], kd=b1["KD"], n=100.0),
        "Fuzzy": FuzzyPIPDController(ke=a2["Ke"], kde=a2["Kde"], kpi=a2["KPI"], kpd=a2["KPD"]),
        "CDM": cdm("CDM"),
        "I": IController(ki=b1["Integral"]),
    }


def paper_system() -> System:
    """Table 1 system under the reading that reproduces the paper (see :func:`paper_two_area`).

    GDB: dead zone of total width 0.001 pu (±0.0005 pu, "0.05" read as 0.05 %) on the governor
    input; GRC: ±0.1 pu/s on dPm/dt ("10 %" read per second; it never binds in Case 2).
    """
    return paper_two_area()


def literal_system() -> System:
    """Table 1 system with the literal GRC of "10 % per minute" (0.1/60 pu/s on dPm/dt)."""
    return paper_two_area(grc=LITERAL_GRC)


@dataclass(frozen=True)
class PaperCase:
    """One case of Section 6 as data.

    Attributes
    ----------
    number : int
    title : str
    scenario : Scenario
        Loads, parameter changes, horizon and dt.
    windows : tuple of (t0, t1), s
        Index windows; ``windows[table_window]`` is the Table 5 (J) window.
    table_window : int
    settling_band : float
        Absolute band of the settling time (Hz, pu).
    profile : str
        Human-readable load profile, with the words "our choice" when the paper gives no
        numbers.
    assumed : bool
        The load profile is our choice (Cases 3–5).
    """

    number: int
    title: str
    scenario: Scenario
    windows: tuple[tuple[float, float], ...]
    table_window: int
    settling_band: float = SETTLING_BAND
    profile: str = ""
    assumed: bool = False
    extra: dict[str, Any] = field(default_factory=dict)


#: Cases 3–5: the load profiles we chose (the paper prints no numbers for them)
ASSUMED_PROFILES: dict[int, str] = {
    3: (
        "ΔPL1(t) = 0.01·sin(2π·0.1 Hz·(t − 1 s)) pu for 1 s ≤ t < 21 s (two periods, amplitude "
        "equal to the 1 % step of Case 2), zero afterwards; ΔPL2 = 0; horizon 50 s. Our choice: "
        "the paper says only 'a sinusoidal load disturbance is applied to area-1' and that the "
        "controllers 'dampen oscillations to zero', i.e. the load stops; its ITAE/IAE ≈ 9.7 s "
        "(CDM-OPT) puts the error mass in the first ~20 s."
    ),
    4: (
        "ΔPL1, ΔPL2 piecewise constant, a new value from U(−0.01, 0.01) pu every 5 s from "
        "t = 0 (numpy default_rng seeds 4001 and 4002); horizon 50 s. Our choice: the paper "
        "says only 'uniformly distributed random load … applied to both area-1 and area-2'; "
        "its ITAE/IAE ≈ 24.5 s (CDM-OPT) says the error is spread over a ~50 s run."
    ),
    5: (
        "ΔPL1, ΔPL2 piecewise constant, a new value from U(−0.01, 0.01) pu every 10 s from "
        "t = 0 (seeds 5001 and 5002); Tg1 = Tg2 = 0.105 s, Tt1 = 0.785 s, Tt2 = 0.6 s "
        "(as printed); horizon 100 s. Our choice of profile: the paper's ITAE/IAE ≈ 54 s "
        "(CDM-OPT) and ≈ 61 s (PI) imply a run of about 100 s."
    ),
}


def _case2_scenario(t_end: float = 50.0, changes: list[ParameterChange] | None = None) -> Scenario:
    return Scenario(
        t_end=t_end, dt=DT, loads=[LoadStep(area=1, size=0.01, at=STEP_TIME)], changes=changes or []
    )


CASE5_CHANGES = (("Tg", 1, 0.105), ("Tg", 2, 0.105), ("Tt", 1, 0.785), ("Tt", 2, 0.6))


def paper_cases() -> dict[int, PaperCase]:
    """Cases 2–6 of Section 6 (Case 1, the tuning study, is in :mod:`lfckit.experiments.case1`).

    Returns
    -------
    dict of int to PaperCase
        Case 2: 1 % step in area 1 at t = 1 s, 50 s, windows 0–30 s (Table 4) and 0–50 s
        (Tables 5/6). Cases 3–5: :data:`ASSUMED_PROFILES`, one window over the horizon.
        Case 6: the Case 2 scenario (its parameter variations are :func:`table6_rows` and
        :data:`FIG9_SCALES`).
    """
    c3 = Scenario(
        t_end=50.0,
        dt=DT,
        loads=[LoadSine(area=1, amplitude=0.01, frequency=0.1, at=STEP_TIME, until=21.0)],
    )
    c4 = Scenario(
        t_end=50.0,
        dt=DT,
        loads=[
            LoadRandom(area=1, low=-0.01, high=0.01, hold=5.0, seed=4001, at=0.0),
            LoadRandom(area=2, low=-0.01, high=0.01, hold=5.0, seed=4002, at=0.0),
        ],
    )
    c5 = Scenario(
        t_end=100.0,
        dt=DT,
        loads=[
            LoadRandom(area=1, low=-0.01, high=0.01, hold=10.0, seed=5001, at=0.0),
            LoadRandom(area=2, low=-0.01, high=0.01, hold=10.0, seed=5002, at=0.0),
        ],
        changes=[ParameterChange(param=p, area=a, set=v) for p, a, v in CASE5_CHANGES],
    )
    return {
        2: PaperCase(
            2,
            "Step load demand change in area 1",
            _case2_scenario(),
            ((0.0, 30.0), (0.0, 50.0)),
            1,
            profile="ΔPL1 = 0.01 pu step at t = 1 s (as printed: 1 % step in area 1)",
        ),
        3: PaperCase(
            3,
            "Sinusoidal load change",
            c3,
            ((0.0, 50.0),),
            0,
            profile=ASSUMED_PROFILES[3],
            assumed=True,
        ),
        4: PaperCase(
            4,
            "Uniformly distributed random load",
            c4,
            ((0.0, 50.0),),
            0,
            profile=ASSUMED_PROFILES[4],
            assumed=True,
        ),
        5: PaperCase(
            5,
            "Random loads with changed system parameters",
            c5,
            ((0.0, 100.0),),
            0,
            profile=ASSUMED_PROFILES[5],
            assumed=True,
        ),
        6: PaperCase(
            6,
            "Sensitivity analysis",
            _case2_scenario(),
            ((0.0, 30.0), (0.0, 50.0)),
            1,
            profile="Case 2 step with Tg, Tt of one area changed by ±25 %, ±50 % "
            "(Table 6), or of both areas together (Figs. 9, 10)",
        ),
    }


def table6_rows() -> dict[str, Scenario]:
    """Scenario of every Table 6 row (the nominal row and 16 one-at-a-time variations).

    The row's parameter is scaled by ``1 + variation/100`` (the printed "Value" column is
    that product: Tg1 +25 % = 0.1 s).
    """
    info = paper_tables()["tables"]["6"]["row_info"]
    out = {}
    for key, r in info.items():
        if r["param"] is None:
            out[key] = _case2_scenario()
        else:
            ch = ParameterChange(param=r["param"], area=r["area"], scale=1 + r["variation"] / 100)
            out[key] = _case2_scenario(changes=[ch])
    return out


def fig9_scenarios() -> dict[tuple[float, float], Scenario]:
    """Scenario per (Tg scale, Tt scale) of Fig. 9: both areas changed together."""
    out = {}
    for sg in FIG9_SCALES:
        for st in FIG9_SCALES:
            ch = []
            if sg != 1.0:
                ch.append(ParameterChange(param="Tg", scale=sg))
            if st != 1.0:
                ch.append(ParameterChange(param="Tt", scale=st))
            out[(sg, st)] = _case2_scenario(changes=ch)
    return out
