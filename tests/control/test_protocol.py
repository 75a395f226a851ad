"""Every built-in controller's protocol methods against its transfer function, written here.

The references are the controllers' documented laws ``ΔPc(s) = −C(s) ACE(s)``, evaluated at
``s = jω`` directly from the formulas below; nothing is taken from lfckit's realisations.
"""

from __future__ import annotations

import numpy as np
import pytest

import lfckit
from lfckit.control import (
    CDMController,
    FuzzyPIPDController,
    IController,
    NoController,
    PIController,
    PIDController,
    surface,
)
from lfckit.control.fuzzy_pipd import fuzzy_inference
from lfckit.errors import DesignError

W = np.array([1e-3, 0.05, 0.7, 3.0, 41.0, 900.0, 2.5e4])  # rad/s
SYSTEM = lfckit.paper_two_area()

AC = [[0.0014, 2.0318, 0.0], [0.0027, 3.9521, 0.0]]  # the paper's Table 2 (CDM-OPT)
BC = [[6.9261, 12.4314, 20.5126], [11.917, 23.1225, 39.9347]]


def _poly(c, s):
    """Σ c_k s^(m−k), descending powers, written out."""
    m = len(c) - 1
    return sum(ck * s ** (m - k) for k, ck in enumerate(c))


# (controller, per area: the transfer function ΔPc/ACE as a function of s)
CASES = {
    "none": (NoController(), [lambda s: 0.0 * s] * 2),
    "i": (IController(ki=[0.3, 0.2]), [lambda s: -0.3 / s, lambda s: -0.2 / s]),
    "pi": (
        PIController(kp=[1.5, 0.7], ki=[0.3, 0.2]),
        [lambda s: -(1.5 + 0.3 / s), lambda s: -(0.7 + 0.2 / s)],
    ),
    "pid": (
        PIDController(kp=[3.883, 4.442], ki=[8.9908, 8.1478], kd=[2.9089, 1.0651], n=57.0),
        [
            lambda s: -(3.883 + 8.9908 / s + 2.9089 * 57.0 * s / (s + 57.0)),
            lambda s: -(4.442 + 8.1478 / s + 1.0651 * 57.0 * s / (s + 57.0)),
        ],
    ),
    "pid-scalar": (
        PIDController(kp=1.0, ki=2.0, kd=0.5),
        [lambda s: -(1.0 + 2.0 / s + 0.5 * 100.0 * s / (s + 100.0))] * 2,
    ),
    "cdm": (
        CDMController(ac=AC, bc=BC),
        [lambda s, i=i: -_poly(BC[i], s) / _poly(AC[i], s) for i in range(2)],
    ),
    "cdm-strictly-proper": (
        CDMController(ac=[[1.0, 10.0, 0.0]] * 2, bc=[[0.0, 3.0, 5.0], [3.0, 5.0]]),
        [lambda s: -(3.0 * s + 5.0) / (s**2 + 10.0 * s)] * 2,
    ),
}


def _ss_response(a, b, c, d, s):
    a = np.asarray(a, float)
    n = a.shape[0]
    if n == 0:
        return complex(d)
    x = np.linalg.solve(s * np.eye(n) - a, np.asarray(b, float))
    return complex(np.asarray(c, float) @ x + d)


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("area", [1, 2])
def test_state_space_equals_transfer_function(name, area):
    ctrl, tfs = CASES[name]
    a, b, c, d = ctrl.state_space(SYSTEM, area)
    for w in W:
        s = 1j * w
        want = complex(tfs[area - 1](s))
        got = _ss_response(a, b, c, d, s)
        assert abs(got - want) <= 1e-12 * max(abs(want), 1e-300), (name, area, w, got, want)


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("area", [1, 2])
def test_transfer_function_polynomials_equal_the_law(name, area):
    ctrl, tfs = CASES[name]
    num, den = ctrl.transfer_function(SYSTEM, area)
    for w in W:
        s = 1j * w
        want = complex(tfs[area - 1](s))
        got = complex(np.polyval(num, s) / np.polyval(den, s))
        assert abs(got - want) <= 1e-10 * max(abs(want), 1e-300), (name, area, w)


def test_pid_state_order_and_coefficients():
    """The documented realisation: states [integrator, filter]."""
    a, b, c, d = PIDController(kp=1.0, ki=2.0, kd=3.0, n=40.0).state_space(SYSTEM, 1)
    np.testing.assert_array_equal(a, [[0.0, 0.0], [0.0, -40.0]])
    np.testing.assert_array_equal(b, [1.0, 40.0])
    np.testing.assert_array_equal(c, [-2.0, 3.0 * 40.0])
    assert d == -(1.0 + 3.0 * 40.0)


def test_state_space_without_a_system_uses_the_lists():
    ctrl = PIController(kp=[1.5, 0.7], ki=[0.3, 0.2])
    for area in (1, 2):
        for x, y in zip(ctrl.state_space(None, area), ctrl.state_space(SYSTEM, area), strict=True):
            np.testing.assert_array_equal(x, y)


def test_designed_cdm_state_space_is_that_of_its_design():
    spec = CDMController(tau=1.0, gamma=[2.5, 2.0, 2.0, 2.0, 2.0], kb0=[0.5, 0.6])
    designed = spec.for_simulation(SYSTEM)
    assert designed.ac is not None and spec.for_simulation(SYSTEM) == designed
    for area in (1, 2):
        for x, y in zip(
            spec.state_space(SYSTEM, area), designed.state_space(None, area), strict=True
        ):
            np.testing.assert_array_equal(x, y)
    with pytest.raises(DesignError, match="needs a system"):
        spec.state_space(None, 1)


@pytest.mark.parametrize(
    ("ctrl", "want"),
    [
        (NoController(), 0.0),
        (IController(ki=[0.3, 0.2]), 0.0),
        (PIController(kp=[1.5, -2.5], ki=1.0), 2.5),
        (PIDController(kp=[1.0, 2.0], ki=1.0, kd=[0.5, 0.1], n=50.0), 1.0 + 0.5 * 50.0),
        (CDMController(ac=AC, bc=BC), max(BC[0][0] / AC[0][0], BC[1][0] / AC[1][0])),
        (CDMController(ac=[[1.0, 10.0, 0.0]], bc=[[3.0, 5.0]]), 0.0),
    ],
)
def test_hf_gain_is_the_direct_term(ctrl, want):
    assert ctrl.hf_gain() == pytest.approx(want, rel=1e-15)
    assert ctrl.hf_gain(SYSTEM if ctrl.n_areas_given() != 1 else None) == pytest.approx(
        want, rel=1e-15
    )


def test_hf_gain_of_nonlinear_and_undesigned_controllers():
    fz = FuzzyPIPDController(ke=1.0, kde=1.0, kpi=1.0, kpd=1.0)
    assert not fz.linear and fz.hf_gain() is None
    spec = CDMController(tau=1.0, gamma=[2.5, 2.0, 2.0, 2.0, 2.0], kb0=0.5)
    assert spec.hf_gain() is None
    assert spec.hf_gain(SYSTEM) == spec.for_simulation(SYSTEM).hf_gain()


@pytest.mark.parametrize("derivative", ["ideal", "filtered"])
def test_fuzzy_linearisation_at_the_origin(derivative):
    ctrl = FuzzyPIPDController(
        ke=[0.75, 0.43], kde=[0.30, 0.31], kpi=[3.4, 6.0], kpd=[2.2, 7.9], derivative=derivative
    )
    # gradient of the surface at the origin, from the vectorised engine (not the kernel)
    h = 1e-5
    inf = fuzzy_inference(ctrl)
    g1 = float(surface(inf, h, 0.0) - surface(inf, -h, 0.0)) / (2 * h)
    g2 = float(surface(inf, 0.0, h) - surface(inf, 0.0, -h)) / (2 * h)
    for area, (ke, kde, kpi, kpd) in enumerate([(0.75, 0.30, 3.4, 2.2), (0.43, 0.31, 6.0, 7.9)]):
        num, den = ctrl.transfer_function(SYSTEM, area + 1)
        for w in W:
            s = 1j * w
            dd = s if derivative == "ideal" else 100.0 * s / (s + 100.0)
            want = (kpi / s + kpd) * (g1 * (-ke) + g2 * (-kde) * dd)
            got = np.polyval(num, s) / np.polyval(den, s)
            assert abs(got - want) <= 1e-9 * abs(want)


def test_check_tunable_and_realisable():
    with pytest.raises(ValueError, match="no tunable parameters"):
        NoController().check_tunable()
    with pytest.raises(ValueError, match="tuned through 'tau', 'gamma' and 'kb0'"):
        CDMController(ac=AC, bc=BC).check_tunable()
    CDMController(tau=1.0, gamma=[2.0] * 5, kb0=1.0).check_tunable()
    PIDController(kp=1.0, ki=1.0, kd=1.0).check_tunable()
    CDMController(ac=AC, bc=BC).check_realisable()
    with pytest.raises(DesignError, match="area 2"):
        CDMController(ac=[[1.0, 0.0], [0.0, 1.0, 0.0]], bc=[[1.0], [1.0]]).check_realisable()
    with pytest.raises(DesignError, match="area 1"):
        CDMController(ac=[[1.0, 0.0]], bc=[[1.0, 2.0, 3.0]]).check_realisable()


def test_tunable_parameters_are_declared():
    assert PIDController.per_area == ("kp", "ki", "kd") and PIDController.shared == ("n",)
    assert CDMController.per_area == ("kb0",) and CDMController.shared == ("tau",)
    assert CDMController.vectors == {"gamma": 5}
    spec = CDMController(tau=1.0, gamma=[2.0] * 7, kb0=1.0)
    assert spec.vector_length("gamma") == 7
    assert CDMController(ac=AC, bc=BC).vector_length("gamma") == 5


def test_structure_keys_separate_what_changes_the_states():
    a = CDMController(ac=AC, bc=BC).structure_key()
    b = CDMController(ac=[[1.0, 2.0, 0.0, 0.0]] * 2, bc=BC).structure_key()
    assert a != b
    assert (
        PIDController(kp=1, ki=1, kd=1).structure_key()
        == PIDController(kp=2, ki=3, kd=4, n=7).structure_key()
    )
    f1 = FuzzyPIPDController(ke=1, kde=1, kpi=1, kpd=1)
    f2 = FuzzyPIPDController(ke=1, kde=1, kpi=1, kpd=1, derivative="filtered")
    assert f1.structure_key() != f2.structure_key()
