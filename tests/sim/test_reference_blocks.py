"""CDM, fuzzy, multi-unit, delayed and partitioned systems against the independent reference.

The reference (tests/reference_model.py) builds its own equations from the specs' numbers
(generic SISO blocks of its own realisation, unit transfer functions from the textbook formulas,
its own Mamdani inference, an exact delay by the method of steps) and integrates them with
``solve_ivp`` (LSODA, rtol 1e-10, max_step 2 ms). Tolerances as in test_accuracy.py: 1e-4
relative on ISE, ITSE, IAE, ITAE of every Δf and ΔPtie for linear cases, 1e-3 with GRC, GDB or
a fuzzy controller, at the default dt = 2 ms.

Two cases miss the linear tolerance at 2 ms (marked xfail, strict, with the numbers) and are
shown to converge to the reference as O(dt²): a PI controller behind a 50 ms delay, and the
partitioned integration of a four-area system with a reheat + hydro + gas area.

The last tests show the reference's own accuracy: tighter rtol and max_step, or a narrower
engagement zone of its backlash, move its indices by far less than the tolerances.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import lfckit
from lfckit import Area, System, TieLine
from lfckit.cdm import table2_cdm_opt
from lfckit.control import CDMController, IController, PIController
from lfckit.sim import LoadStep, Member, Scenario, simulate_members
from reference_model import reference

LINEAR, NONLINEAR = 1e-4, 1e-3
BOTH_AREAS = [LoadStep(area=a, size=0.01, at=t) for t in (1.0, 30.0) for a in (1, 2)]


def _without_delay(system: System) -> System:
    return system.model_copy(
        update={"areas": [a.model_copy(update={"delay": None}) for a in system.areas]}
    )


def _with_delay(system: System, delay: float) -> System:
    return system.model_copy(
        update={"areas": [a.model_copy(update={"delay": delay}) for a in system.areas]}
    )


def _without_grc(system: System) -> System:
    areas = []
    for a in system.areas:
        units = [u.model_copy(update={"grc": None}) for u in a.units]
        areas.append(a.model_copy(update={"units": units}))
    return system.model_copy(update={"areas": areas})


def _cdm_opt() -> CDMController:
    t2 = table2_cdm_opt()["areas"]
    return CDMController(ac=[a["ac"] for a in t2], bc=[a["bc"] for a in t2])


def _four_area(nonlinear: bool) -> System:
    """Three thermal areas and a reheat + hydro + gas area (Parmar et al. 2012) in a ring."""
    g = {"grc": {"rate": 0.002}, "gdb": {"model": "deadzone", "width": 0.001}} if nonlinear else {}
    units = [
        {"type": "reheat", "alpha": 0.543478, "R": 2.4, "Tg": 0.08, "Tt": 0.3, "Kr": 0.3,
         "Tr": 10.0},
        {"type": "hydro", "alpha": 0.326084, "R": 2.4, "Rt": 13.8, "Tr": 5.0, "Tg": 0.2,
         "Tw": 1.0},
        {"type": "gas", "alpha": 0.130438, "R": 2.4, "X": 0.6, "Y": 1.0, "b": 0.05, "c": 1.0,
         "T_F": 0.23, "T_CR": 0.01, "T_CD": 0.2},
    ]  # fmt: skip
    areas = [
        Area(D=0.015, M=0.1667, R=3.0, Tg=0.08, Tt=0.4, **g),
        Area(D=0.016, M=0.2017, R=2.73, Tg=0.06, Tt=0.44, **g),
        Area(D=0.0083, M=0.1667, R=2.4, Tg=0.08, Tt=0.3, **g),
        Area(Kps=68.9566, Tps=11.49, B=0.4312, units=units),
    ]
    ties = [((1, 2), 0.2), ((2, 3), 0.12), ((3, 4), 0.1), ((1, 4), 0.15)]
    return System(areas=areas, tie_lines=[TieLine(between=b, T=t) for b, t in ties])


def _ring5() -> System:
    rng = np.random.default_rng(3)
    areas = [
        Area(
            D=float(rng.uniform(0.01, 0.03)),
            M=float(rng.uniform(0.15, 0.25)),
            R=float(rng.uniform(2.0, 3.0)),
            Tg=float(rng.uniform(0.05, 0.1)),
            Tt=float(rng.uniform(0.3, 0.5)),
        )
        for _ in range(5)
    ]
    ties = [TieLine(between=(i + 1, (i + 1) % 5 + 1), T=0.15) for i in range(5)]
    return System(areas=areas, tie_lines=ties)


MANY = [LoadStep(area=1, size=0.01, at=1.0), LoadStep(area=4, size=-0.005, at=5.0)]
PI4 = PIController(kp=[0.05] * 4, ki=[0.2, 0.2, 0.25, 0.2])


def _thgr():
    case = lfckit.load_case("thermal-hydro-gas-renewables")  # wind and PV left out
    return case.system, case.controller


@cache
def case(name: str):
    """(system, controller, scenario) of a named case."""
    if name == "cdm-linear":
        return (
            lfckit.paper_two_area(grc=None, gdb=None),
            _cdm_opt(),
            Scenario(t_end=60.0, loads=BOTH_AREAS),
        )
    if name == "cdm-paper":  # GRC 0.1 pu/s on the turbine, dead zone 0.001 pu
        return lfckit.paper_two_area(), _cdm_opt(), Scenario(t_end=60.0, loads=BOTH_AREAS)
    if name in ("fuzzy-paper", "fuzzy-filtered"):
        c = lfckit.load_case("paper-tune-fuzzy")
        ctrl = c.controller
        if name == "fuzzy-filtered":
            ctrl = ctrl.model_copy(update={"derivative": "filtered"})
        return c.system, ctrl, Scenario(t_end=40.0, loads=BOTH_AREAS)
    if name in ("units-grc", "units-linear", "units-delay"):
        sysm, ctrl = _thgr()
        sysm = {
            "units-grc": _without_delay(sysm),
            "units-linear": _without_grc(_without_delay(sysm)),
            "units-delay": sysm,
        }[name]
        return sysm, ctrl, Scenario(t_end=60.0, loads=[LoadStep(area=1, size=0.01, at=1.0)])
    if name in ("delay-i", "delay-pi"):
        ctrl = (
            IController(ki=[0.3, 0.2])
            if name == "delay-i"
            else PIController(kp=[0.5, 0.4], ki=[0.3, 0.2])
        )
        sysm = _with_delay(lfckit.paper_two_area(grc=None, gdb=None), 0.05)
        return sysm, ctrl, Scenario(t_end=30.0, loads=[LoadStep(area=1, size=0.01, at=1.0)])
    if name == "limits":  # output limit that binds
        ctrl = PIController(kp=[0.5, 0.4], ki=[0.3, 0.2], u_min=-0.004, u_max=0.004)
        return (
            lfckit.paper_two_area(grc=None, gdb=None),
            ctrl,
            Scenario(t_end=30.0, loads=BOTH_AREAS[:2]),
        )
    if name == "backlash":
        sysm = lfckit.paper_two_area(grc=None, gdb="backlash", gdb_width=0.001)
        return sysm, IController(ki=[0.3, 0.2]), Scenario(t_end=30.0, loads=BOTH_AREAS[:1])
    if name == "ring5":
        return _ring5(), PIController(kp=[0.05] * 5, ki=[0.2] * 5), Scenario(t_end=40.0, loads=MANY)
    if name == "four-area-linear":
        return _four_area(False), PI4, Scenario(t_end=40.0, loads=MANY)
    if name == "four-area-grc-gdb":
        return _four_area(True), PI4, Scenario(t_end=40.0, loads=MANY)
    raise KeyError(name)


@cache
def ref(name: str, rtol: float = 1e-10, max_step: float = 2e-3, eps_bl: float = 1e-3):
    sysm, ctrl, sc = case(name)
    return reference(sysm, ctrl, sc, rtol=rtol, max_step=max_step, eps_bl=eps_bl)[0]


def _errors(res, r) -> dict[tuple[str, str], float]:
    # an accuracy check: the run must not diverge; several of these loops are unstable
    # (res.status 'unstable', lfckit.sim.verdict), which integration accuracy ignores
    assert res.diverged_at is None
    return {(s, k): res.indices(s)[k] / v - 1 for s, idx in r.items() for k, v in idx.items()}


def _check(name: str, tol: float, dt: float | None = None):
    """lfckit.simulate against the reference; return the worst relative error."""
    sysm, ctrl, sc = case(name)
    if dt is not None:
        sc = sc.model_copy(update={"dt": dt})
    res = lfckit.simulate(sysm, ctrl, sc, store=False)
    err = _errors(res, ref(name))
    for key, e in err.items():
        assert abs(e) <= tol, (name, key, e)
    return max(abs(e) for e in err.values())


def test_default_dt_is_2_ms():
    assert Scenario().dt == 0.002


# --- CDM ---------------------------------------------------------------------------------------
def test_cdm_opt_linear():
    assert case("cdm-linear")[1].ac[0] == [0.0014, 2.0318, 0.0]  # the paper's Table 2
    _check("cdm-linear", LINEAR)


def test_cdm_opt_paper_system():
    _check("cdm-paper", NONLINEAR)


# --- fuzzy PI-PD -------------------------------------------------------------------------------
def test_fuzzy_pipd_paper_gains():
    ctrl = case("fuzzy-paper")[1]
    assert (ctrl.ke, ctrl.kpd, ctrl.derivative) == ([0.7514, 0.4311], [2.1726, 7.9261], "ideal")
    _check("fuzzy-paper", NONLINEAR)


@pytest.mark.slow
def test_fuzzy_pipd_filtered_derivative():
    _check("fuzzy-filtered", NONLINEAR)


# --- multi-unit areas --------------------------------------------------------------------------
def test_reheat_hydro_gas_linear():
    _check("units-linear", LINEAR)


def test_reheat_hydro_gas_with_grc():
    sysm, ctrl, sc = case("units-grc")
    act = lfckit.simulate(sysm, ctrl, sc, store=False).channel_activity()
    assert (
        max(v for k, v in act.items() if k.startswith("grc1.1")) > 30.0
    )  # the reheat unit's GRC binds most of the time
    _check("units-grc", NONLINEAR)


# --- communication delay -----------------------------------------------------------------------
def test_delay_integral_control():
    _check("delay-i", LINEAR)


@pytest.mark.xfail(
    raises=AssertionError,
    strict=True,
    reason="PI behind a 50 ms delay: max rel. error 1.2e-4 at dt = 2 ms (ITSE of ΔPtie), "
    "O(dt²): 7.6e-4 at 5 ms, 3.0e-5 at 1 ms, 7.6e-6 at 0.5 ms (reported to the lead)",
)
def test_delay_pi_control_default_dt():
    _check("delay-pi", LINEAR)


def test_delay_pi_control_converges_to_reference():
    err = {dt: _check("delay-pi", LINEAR if dt < 0.002 else 1e-2, dt) for dt in (0.002, 0.001)}
    assert 3.5 < err[0.002] / err[0.001] < 4.5  # second order


@pytest.mark.slow
def test_delay_with_reheat_hydro_gas_units():
    assert case("units-delay")[0].areas[0].delay == 0.05
    _check("units-delay", NONLINEAR)


# --- output limits --------------------------------------------------------------------------
def test_controller_output_limits():
    sysm, ctrl, sc = case("limits")
    act = lfckit.simulate(sysm, ctrl, sc, store=False).channel_activity()
    assert max(v for k, v in act.items() if k.startswith("ulim")) > 1.0
    _check("limits", NONLINEAR)


# --- partitioned integration -------------------------------------------------------------------
def _partitioned(name: str) -> bool:
    """True when lfckit's "auto" rule partitioned the run: its indices are bit-identical to a
    forced partition and differ from the dense exact part."""
    sysm, ctrl, sc = case(name)
    auto = lfckit.simulate(sysm, ctrl, sc, store=False).integrals
    forced = {
        p: simulate_members([Member(sysm, ctrl, sc)], partition=p, store=False)[0].integrals
        for p in (True, False)
    }
    return np.array_equal(auto, forced[True]) and not np.array_equal(auto, forced[False])


def test_partitioned_five_area_ring():
    assert _partitioned("ring5")
    _check("ring5", LINEAR)


def test_partitioned_four_area_with_units_grc_gdb():
    assert _partitioned("four-area-grc-gdb")
    _check("four-area-grc-gdb", NONLINEAR)


@pytest.mark.xfail(
    raises=AssertionError,
    strict=True,
    reason="partitioned 4-area ring with a reheat + hydro + gas area: max rel. error 1.8e-4 at "
    "dt = 2 ms (ITSE of ΔPtie3; dense exact part 7.7e-6), O(dt²): 1.2e-3 at 5 ms, 4.4e-5 at "
    "1 ms, 1.1e-5 at 0.5 ms (reported to the lead)",
)
def test_partitioned_four_area_linear_default_dt():
    assert _partitioned("four-area-linear")
    _check("four-area-linear", LINEAR)


def test_four_area_linear_dense_and_fine_partitioned():
    sysm, ctrl, sc = case("four-area-linear")
    dense = simulate_members([Member(sysm, ctrl, sc)], partition=False, store=False)[0]
    assert max(abs(e) for e in _errors(dense, ref("four-area-linear")).values()) <= LINEAR
    assert _check("four-area-linear", LINEAR, dt=0.001) > 0.0  # partitioned at 1 ms


# --- the reference's own accuracy --------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize(
    "name", ["cdm-paper", "fuzzy-paper", "units-grc", "delay-pi", "four-area-grc-gdb"]
)
def test_reference_converged(name):
    """rtol 1e-10 → 1e-11 and max_step 2 ms → 1 ms change the indices by < 1e-6 relative
    (dead-zone and rate-limit kinks, the fuzzy surface, the delayed history included)."""
    a, b = ref(name), ref(name, rtol=1e-11, max_step=1e-3)
    worst = max(abs(b[s][k] / v - 1) for s, idx in a.items() for k, v in idx.items())
    assert worst < 1e-6


@pytest.mark.slow
def test_reference_backlash_converged():
    """The reference's play operator engages an edge over the last 1e-3 of the half band (a
    continuous right-hand side); 1e-4, or rtol 1e-11 and max_step 1 ms, change its indices by
    < 1e-6. (lfckit against it: test_accuracy.py::test_backlash_against_reference.)"""
    base = ref("backlash")
    for other in (ref("backlash", eps_bl=1e-4), ref("backlash", rtol=1e-11, max_step=1e-3)):
        worst = max(abs(other[s][k] / v - 1) for s, idx in base.items() for k, v in idx.items())
        assert worst < 1e-6
