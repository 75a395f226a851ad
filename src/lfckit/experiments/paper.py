"""The paper as data: its printed tables, its controllers and Cases 1–6.

Source: Heidary & Rastegar, "A novel computational technique using coefficient diagram method
for load frequency control in an interconnected power system" (Section 6, Tables 1–6,
Appendix A/B). The printed tables are transcribed once in ``data/paper_tables.json``, cell by
cell as printed (misprints kept, listed under ``misprints`` with evidence and the likely
intended value); :func:`paper_tables` reads them and :func:`parse_cell` turns a printed cell
into a number (both from :mod:`lfckit._paper_data`, the one reader of that file, which
:mod:`lfckit.cdm.presets` uses too). The controllers, the Case 5 parameters and the literal
GRC are built from those transcribed cells, so there is one source of truth.

The cases are frozen data (:class:`PaperCase`): system reading, scenario, index windows and
settling band. Cases 3–5 give no numbers for their load profiles; the profiles here are our
choice, described by :func:`assumed_profiles` (text written from the scenarios themselves)
and in the report.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from lfckit._paper_data import cell_value, paper_tables, parse_cell, parse_polynomial, parse_vector
from lfckit.control import CDMController, FuzzyPIPDController, IController, PIDController
from lfckit.errors import ConfigError
from lfckit.sim import LoadRandom, LoadSine, LoadStep, ParameterChange, Scenario
from lfckit.system import System, paper_two_area

__all__ = [
    "CASE2_STEP",
    "CASE5_CHANGES",
    "CONTROLLER_ORDER",
    "FIG9_SCALES",
    "LITERAL_GRC",
    "PAPER_LABEL",
    "PaperCase",
    "assumed_profiles",
    "cell_value",
    "fig9_scenarios",
    "literal_system",
    "paper_cases",
    "paper_controllers",
    "paper_system",
    "paper_tables",
    "parameter_changes_text",
    "parse_cell",
    "parse_polynomial",
    "parse_vector",
    "table6_rows",
]

#: controllers in the order of the paper's tables (our names; "I" is the paper's "PI" column)
CONTROLLER_ORDER = ("CDM-OPT", "PID", "Fuzzy", "CDM", "I")
#: our controller name -> the label the paper's Tables 4 and 5 print
PAPER_LABEL = {"CDM-OPT": "CDM-OPT", "PID": "PID", "Fuzzy": "Fuzzy", "CDM": "CDM", "I": "PI"}
_PER_MINUTE = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*%\s*per minute\s*$")


def _literal_grc() -> float:
    """The printed GRC ("10% per minute") read literally, in pu/s."""
    printed = paper_tables()["text"]["sec6"]["grc"]
    m = _PER_MINUTE.match(printed)
    if m is None:
        raise ConfigError(f"cannot read the printed GRC {printed!r} as 'N% per minute'")
    return float(m.group(1)) / 100.0 / 60.0


#: the literal reading of the printed "GRC 10 % per minute" (paper_tables.json text.sec6), pu/s
LITERAL_GRC = _literal_grc()
#: Fig. 9 grid: scale factors of Tg and Tt (both areas together)
FIG9_SCALES = (0.5, 0.75, 1.0, 1.25, 1.5)


def _percent(printed: str) -> float:
    """``"1%"`` -> 0.01."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d+)?)\s*%\s*", printed)
    if m is None:
        raise ConfigError(f"cannot read {printed!r} as a percentage")
    return float(m.group(1)) / 100.0


_TEXT = paper_tables()["text"]
#: step time of every step case, s: the first step of Case 1 ("at t=1sec", text.case1)
STEP_TIME = float(_TEXT["case1"]["times"][0])
#: the Case 2 step ("a 1% step increase in load demand of the area-1", text.case2): area, pu
CASE2_STEP = (int(_TEXT["case2"]["area"]), _percent(_TEXT["case2"]["step"]))
#: integration step of the reproduction, s
DT = 0.002
#: absolute settling band of Table 4 (Hz for Δf, pu for ΔPtie)
SETTLING_BAND = 1e-5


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
    input; GRC: ±0.1 pu/s on dPm/dt ("10 %" read per second; in Case 2 it binds only for a few
    hundredths of a second, see the report's channel activity table).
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


def _case2_scenario(t_end: float = 50.0, changes: list[ParameterChange] | None = None) -> Scenario:
    area, size = CASE2_STEP
    return Scenario(
        t_end=t_end,
        dt=DT,
        loads=[LoadStep(area=area, size=size, at=STEP_TIME)],
        changes=changes or [],
    )


def _case5_changes() -> tuple[tuple[str, int, float], ...]:
    rows = paper_tables()["text"]["case5"]["rows"]
    return tuple((k[:2], int(k[2:]), float(v[0])) for k, v in rows.items())


#: Case 5 parameters as printed ("T_g1=0.105 …", paper_tables.json text.case5): (param, area, s)
CASE5_CHANGES = _case5_changes()


def _scenarios() -> dict[int, Scenario]:
    """The scenarios of Cases 3, 4 and 5 (load profiles of our choice)."""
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
    return {3: c3, 4: c4, 5: c5}


def _n(v: float) -> str:
    """A number as in running text: ``%g``, with a true minus sign."""
    return f"{v:g}".replace("-", "−")


_WORDS = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five"}


def _itae_per_iae(case: int, label: str) -> str:
    """The paper's ITAE/IAE of a Table 5 case and controller (the mean time of its error), s."""
    r = cell_value("5", f"case{case}.ITAE", label) / cell_value("5", f"case{case}.IAE", label)
    return f"{r:.3g}"


def _random_loads(sc: Scenario, seeds: str) -> str:
    lds = sc.loads
    areas = ", ".join(f"ΔPL{x.area}" for x in lds)
    x = lds[0]
    return (
        f"{areas} piecewise constant, a new value from U({_n(x.low)}, {_n(x.high)}) pu every "
        f"{_n(x.hold)} s from t = {_n(x.at)} ({seeds} "
        + " and ".join(str(v.seed) for v in lds)
        + ")"
    )


def parameter_changes_text(sc: Scenario) -> str:
    """The absolute parameter changes of a scenario in words: ``"Tg1 = Tg2 = 0.105 s, …"``."""
    by: dict[str, list[tuple[int, float]]] = {}
    for c in sc.changes:
        by.setdefault(c.param, []).append((c.area, c.set))
    parts = []
    for param, vals in by.items():
        if len({v for _, v in vals}) == 1:
            parts.append(" = ".join(f"{param}{a}" for a, _ in vals) + f" = {_n(vals[0][1])} s")
        else:
            parts.append(", ".join(f"{param}{a} = {_n(v)} s" for a, v in vals))
    return ", ".join(parts)


def assumed_profiles() -> dict[int, str]:
    """Cases 3–5: the load profiles we chose (the paper prints no numbers for them), in words.

    Every number in the text is read from the scenario of :func:`paper_cases` or from the
    paper's Table 5 (ITAE/IAE, the mean time of the error, which sizes the horizon).
    """
    sc = _scenarios()
    sine = sc[3].loads[0]
    step = _case2_scenario().loads[0]
    periods = (sine.until - sine.at) * sine.frequency
    same = (
        f", amplitude equal to the {_n(100 * step.size)} % step of Case 2"
        if sine.amplitude == step.size
        else ""
    )
    quiet = ", ".join(f"ΔPL{a} = 0" for a in (1, 2) if a != sine.area)
    return {
        3: (
            f"ΔPL{sine.area}(t) = {_n(sine.amplitude)}·sin(2π·{_n(sine.frequency)} Hz·(t − "
            f"{_n(sine.at)} s)) pu for {_n(sine.at)} s ≤ t < {_n(sine.until)} s "
            f"({_WORDS.get(round(periods), _n(periods))} periods{same}), zero afterwards; "
            f"{quiet}; horizon {_n(sc[3].t_end)} s. Our choice: the paper says only 'a "
            "sinusoidal load disturbance is applied to area-1' and that the controllers 'dampen "
            f"oscillations to zero', i.e. the load stops; its ITAE/IAE ≈ "
            f"{_itae_per_iae(3, 'CDM-OPT')} s (CDM-OPT) puts the error mass in the first "
            f"~{_n(sine.until - sine.at)} s."
        ),
        4: (
            f"{_random_loads(sc[4], 'numpy default_rng seeds')}; horizon {_n(sc[4].t_end)} s. "
            "Our choice: the paper says only 'uniformly distributed random load … applied to "
            f"both area-1 and area-2'; its ITAE/IAE ≈ {_itae_per_iae(4, 'CDM-OPT')} s (CDM-OPT) "
            f"says the error is spread over a ~{_n(sc[4].t_end)} s run."
        ),
        5: (
            f"{_random_loads(sc[5], 'seeds')}; {parameter_changes_text(sc[5])} (as printed); "
            f"horizon {_n(sc[5].t_end)} s. Our choice of profile: the paper's ITAE/IAE ≈ "
            f"{_itae_per_iae(5, 'CDM-OPT')} s (CDM-OPT) and ≈ {_itae_per_iae(5, 'PI')} s (PI) "
            f"imply a run of about {_n(sc[5].t_end)} s."
        ),
    }


def paper_cases() -> dict[int, PaperCase]:
    """Cases 2–6 of Section 6 (Case 1, the tuning study, is in :mod:`lfckit.experiments.case1`).

    Returns
    -------
    dict of int to PaperCase
        Case 2: 1 % step in area 1 at t = 1 s, 50 s, windows 0–30 s (Table 4) and 0–50 s
        (Tables 5/6). Cases 3–5: :func:`assumed_profiles`, one window over the horizon.
        Case 6: the Case 2 scenario (its parameter variations are :func:`table6_rows` and
        :data:`FIG9_SCALES`).
    """
    sc = _scenarios()
    prof = assumed_profiles()
    c2 = _case2_scenario()
    step = c2.loads[0]
    var = sorted(
        {
            abs(r["variation"])
            for r in paper_tables()["tables"]["6"]["row_info"].values()
            if r["param"] is not None
        }
    )
    return {
        2: PaperCase(
            2,
            "Step load demand change in area 1",
            c2,
            ((0.0, 30.0), (0.0, 50.0)),
            1,
            profile=f"ΔPL{step.area} = {_n(step.size)} pu step at t = {_n(step.at)} s (as "
            f"printed: {_n(100 * step.size)} % step in area {step.area})",
        ),
        3: PaperCase(
            3,
            "Sinusoidal load change",
            sc[3],
            ((0.0, 50.0),),
            0,
            profile=prof[3],
            assumed=True,
        ),
        4: PaperCase(
            4,
            "Uniformly distributed random load",
            sc[4],
            ((0.0, 50.0),),
            0,
            profile=prof[4],
            assumed=True,
        ),
        5: PaperCase(
            5,
            "Random loads with changed system parameters",
            sc[5],
            ((0.0, 100.0),),
            0,
            profile=prof[5],
            assumed=True,
        ),
        6: PaperCase(
            6,
            "Sensitivity analysis",
            _case2_scenario(),
            ((0.0, 30.0), (0.0, 50.0)),
            1,
            profile="Case 2 step with Tg, Tt of one area changed by "
            + ", ".join(f"±{v} %" for v in var)
            + " (Table 6), or of both areas together (Figs. 9, 10)",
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
