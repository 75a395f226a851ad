"""CDM controller realisation u = −Bc/Ac · y against python-control, scipy and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

import control
from lfckit.cdm import (
    area_plant_polynomials,
    as_filtered_pid,
    reference_numerator,
    table2_cdm_opt,
    table2_cdm_ref26,
)
from lfckit.control.cdm import cdm_feedforward_gain, cdm_state_space
from lfckit.errors import DesignError

OPT = table2_cdm_opt()["areas"]
REF26 = table2_cdm_ref26()["areas"]
CONTROLLERS = {
    "cdm_opt_area1": (OPT[0]["ac"], OPT[0]["bc"]),
    "cdm_opt_area2": (OPT[1]["ac"], OPT[1]["bc"]),
    "ref26_area1": (REF26[0]["ac"], REF26[0]["bc"]),
    "third_order_complex": ([2.0, 3.0, 5.0, 0.0], [1.0, -2.0, 4.0, 7.0]),
    "strictly_proper": ([1.0, 10.0, 0.0], [3.0, 5.0]),
    "leading_zero_bc": ([1.0, 4.0, 0.0], [0.0, 3.0, 5.0]),
    "first_order": ([0.5, 2.0], [1.5, 1.0]),
}
W = np.logspace(-2, 5, 15)  # rad/s, from the slow integrator to beyond the 1450 rad/s pole


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_frequency_response_equals_minus_bc_over_ac(name):
    ac, bc = CONTROLLERS[name]
    A, B, C, D = cdm_state_space(ac, bc)
    assert A.shape == (len(ac) - 1, len(ac) - 1) and D.shape == (1, 1)
    s = 1j * W
    ours = np.array([(C @ np.linalg.solve(si * np.eye(A.shape[0]) - A, B) + D)[0, 0] for si in s])
    ref = -np.polyval(bc, s) / np.polyval(ac, s)
    np.testing.assert_allclose(ours, ref, rtol=1e-10)


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_python_control_round_trip_and_minimality(name):
    ac, bc = CONTROLLERS[name]
    sys_ss = control.ss(*cdm_state_space(ac, bc))
    tf = control.ss2tf(sys_ss)
    num = np.trim_zeros(np.atleast_1d(np.squeeze(tf.num[0][0])), "f")
    den = np.atleast_1d(np.squeeze(tf.den[0][0]))
    ref = control.tf(np.negative(bc), ac)
    ref_num = np.trim_zeros(np.atleast_1d(np.squeeze(ref.num[0][0])), "f")
    ref_den = np.atleast_1d(np.squeeze(ref.den[0][0]))
    np.testing.assert_allclose(num / den[0], ref_num / ref_den[0], rtol=1e-9)
    np.testing.assert_allclose(den / den[0], ref_den / ref_den[0], rtol=1e-12)
    # minimal: controllable and observable (Kalman rank tests)
    n = len(ac) - 1
    assert np.linalg.matrix_rank(control.ctrb(sys_ss.A, sys_ss.B)) == n
    assert np.linalg.matrix_rank(control.obsv(sys_ss.A, sys_ss.C)) == n


@pytest.mark.parametrize("area", [0, 1])
def test_paper_pole_is_exact_and_direct_term(area):
    ac, bc = OPT[area]["ac"], OPT[area]["bc"]
    A, _, _, D = cdm_state_space(ac, bc)
    assert A[0, 0] == -ac[1] / ac[0]  # the derivative-filter pole, bit for bit
    np.testing.assert_array_equal(np.sort(np.linalg.eigvals(A).real), [-ac[1] / ac[0], 0.0])
    assert D[0, 0] == -bc[0] / ac[0]  # D = −b_n/a_n for equal degrees
    assert A[0, 0] == pytest.approx([-1451.2857, -1463.7407][area], abs=1e-4)


def test_strictly_proper_has_no_direct_term():
    _, _, _, D = cdm_state_space([1.0, 10.0, 0.0], [3.0, 5.0])
    assert D[0, 0] == 0.0


@pytest.mark.parametrize("area", [0, 1])
def test_step_response_closed_form_and_scipy(area):
    """u(t) for y = unit step: −(Kp + Ki t + (Kd/T) e^{−t/T}), T = a2/a1 (filtered PID)."""
    ac, bc = OPT[area]["ac"], OPT[area]["bc"]
    pid = as_filtered_pid(ac, bc)
    T = -1.0 / pid.pole
    t = np.linspace(0.0, 2.0, 4001)  # dt = 0.5 ms < T ≈ 0.69 ms
    exact = -(pid.Kp + pid.Ki * t + pid.Kd / T * np.exp(-t / T))
    _, u_ss = scipy.signal.step(cdm_state_space(ac, bc), T=t)
    _, u_tf = scipy.signal.step((np.negative(bc), ac), T=t)
    scale = np.max(np.abs(exact))
    np.testing.assert_allclose(u_ss, exact, rtol=1e-8, atol=1e-9 * scale)
    np.testing.assert_allclose(u_ss, u_tf, rtol=1e-8, atol=1e-9 * scale)


def test_feedforward_gain_is_kb0_for_the_area_plant():
    num, den = area_plant_polynomials(
        D=0.015, M=0.1667, R=3.0, B=0.015 + 1 / 3, Tg=0.08, Tt=0.4, sum_T=0.2
    )
    ac, bc = OPT[0]["ac"], OPT[0]["bc"]
    f = cdm_feedforward_gain(ac, bc, num, den)
    assert f == pytest.approx(OPT[0]["kb0"], rel=1e-12)
    p = np.polyadd(np.polymul(ac, den), np.polymul(bc, num))
    assert f == pytest.approx(reference_numerator(p, num), rel=1e-12)
    with pytest.raises(DesignError, match="N\\(0\\) = 0"):
        cdm_feedforward_gain(ac, bc, [0.35, 0.0], den)


@pytest.mark.parametrize(
    "ac,bc,match",
    [
        ([1.0, 2.0], [1.0, 2.0, 3.0], "deg Bc <= deg Ac"),
        ([0.0, 1.0, 0.0], [1.0, 1.0], "leading coefficient"),
        ([1.0, np.nan, 0.0], [1.0, 1.0], "finite"),
        ([1.0, 3.0, 2.0], [1.0, 1.0], "common root"),  # (s+1)(s+2) and (s+1)
        ([], [1.0], "at least 1"),
    ],
)
def test_bad_controllers(ac, bc, match):
    with pytest.raises(DesignError, match=match):
        cdm_state_space(ac, bc)


def test_static_gain_controller():
    A, B, C, D = cdm_state_space([2.0], [3.0])
    assert A.shape == (0, 0) and B.shape == (0, 1) and C.shape == (1, 0)
    assert D[0, 0] == -1.5
