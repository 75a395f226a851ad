"""CDM polynomials against the dynamics they describe."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal as sg

import lfckit
from lfckit.cdm import area_plant_polynomials, manabe_standard_form, target_polynomial
from lfckit.cdm.presets import table2_cdm_opt
from lfckit.control import CDMController, cdm_state_space
from lfckit.sim.assemble import assemble


def _decoupled_area_loop(a, sum_T, ac, bc):
    """Closed loop of one area as the paper designs it, written out by hand.

    Power balance without the tie-line, M Δf' = ΔPm − D Δf; ACE = B Δf + 2π ΣT ∫Δf;
    governor, turbine, and ΔPc = −Bc/Ac · ACE.
    """
    Ac_, Bc_, Cc, Dc = cdm_state_space(ac, bc)
    nc = Ac_.shape[0]
    # states: Δf, ΔPg, ΔPm, ξ = ∫Δf, controller
    n = 4 + nc
    A = np.zeros((n, n))
    ks = 2 * math.pi * sum_T
    ace = np.zeros(n)
    ace[0], ace[3] = a.B, ks
    u = Dc[0, 0] * ace
    u[4:] += Cc[0]
    A[0, 0], A[0, 2] = -a.D / a.M, 1 / a.M
    A[1] = u / a.Tg
    A[1, 0] -= 1 / (a.R * a.Tg)
    A[1, 1] -= 1 / a.Tg
    A[2, 1], A[2, 2] = 1 / a.Tt, -1 / a.Tt
    A[3, 0] = 1.0
    A[4:, 4:] = Ac_
    A[4:] += np.outer(Bc_[:, 0], ace)
    return A


@pytest.mark.parametrize("area", [1, 2])
def test_roots_of_ac_d_plus_bc_n_are_the_decoupled_loop_eigenvalues(area):
    sysm = lfckit.paper_two_area()
    a = sysm.areas[area - 1]
    pp = area_plant_polynomials(
        D=a.D, M=a.M, R=a.R, B=a.B, Tg=a.Tg, Tt=a.Tt, sum_T=sysm.sum_T(area)
    )
    t2 = table2_cdm_opt()["areas"][area - 1]
    p = np.polyadd(np.polymul(t2["ac"], pp.den), np.polymul(t2["bc"], pp.num))
    roots = np.sort_complex(np.roots(p))
    eig = np.linalg.eigvals(_decoupled_area_loop(a, sysm.sum_T(area), t2["ac"], t2["bc"]))
    eig = np.sort_complex(eig)
    np.testing.assert_allclose(eig, roots, rtol=1e-8)


def test_coupled_two_area_loop_differs_but_is_stable():
    """The paper's decoupled design is not the coupled loop; lfckit shows both."""
    t2 = table2_cdm_opt()
    ctrl = CDMController(ac=[x["ac"] for x in t2["areas"]], bc=[x["bc"] for x in t2["areas"]])
    core = assemble([lfckit.paper_two_area(grc=None, gdb=None)], [ctrl])
    coupled = np.linalg.eigvals(core.A[0])
    assert coupled.real.max() < 0
    sysm = lfckit.paper_two_area()
    a = sysm.areas[0]
    pp = area_plant_polynomials(D=a.D, M=a.M, R=a.R, B=a.B, Tg=a.Tg, Tt=a.Tt, sum_T=0.2)
    slow_design = np.roots(
        np.polyadd(
            np.polymul(t2["areas"][0]["ac"], pp.den), np.polymul(t2["areas"][0]["bc"], pp.num)
        )
    )
    # slowest pair: −0.869 ± 1.451j decoupled; the coupled loop's slowest pair differs
    assert min(abs(slow_design.real)) == pytest.approx(0.869, abs=2e-3)
    assert abs(min(abs(coupled.real[abs(coupled) > 1e-9])) - 0.869) > 0.01


@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_standard_form_step_response(n):
    p = target_polynomial(1.0, 1.0, manabe_standard_form(n))
    t, y = sg.step(sg.lti([1.0], p), T=np.linspace(0, 20, 20001))
    overshoot = y.max() - 1.0
    assert overshoot < (0.0097 if n == 3 else 2e-4)
    ts = t[np.flatnonzero(np.abs(y - 1) > 0.02)[-1]]
    assert 1.9 < ts < 2.2  # in units of τ
