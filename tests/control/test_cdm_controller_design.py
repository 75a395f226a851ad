"""The CDM controller's fast paths (design, batched realisation) equal the CDM toolkit's."""

from __future__ import annotations

import numpy as np
import pytest

import lfckit
from lfckit.cdm import area_plant_polynomials, paper_cdm_opt_design
from lfckit.control import CDMController, cdm_state_space
from lfckit.control.cdm import cdm_blocks
from lfckit.control.cdm_design import paper_rows_design


@pytest.mark.parametrize("seed", range(5))
def test_paper_rows_design_equals_toolkit(seed):
    rng = np.random.default_rng(seed)
    sysm = lfckit.paper_two_area()
    a = sysm.areas[seed % 2]
    pp = area_plant_polynomials(D=a.D, M=a.M, R=a.R, B=a.B, Tg=a.Tg, Tt=a.Tt, sum_T=0.2)
    gamma = list(rng.uniform(0.5, 20.0, 5))
    tau, kb0 = float(rng.uniform(0.3, 3.0)), float(rng.uniform(1.0, 60.0))
    ac, bc = paper_rows_design(pp.num, pp.den, tau, gamma, kb0)
    ref = paper_cdm_opt_design(pp.num, pp.den, tau, gamma, kb0)
    np.testing.assert_allclose(ac, ref.ac, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(bc, ref.bc, rtol=1e-10, atol=1e-14)


def test_cdm_blocks_equal_cdm_state_space():
    ctrls = [
        CDMController(
            ac=[[0.0014, 2.0318, 0.0], [3.0, 60.0, 0.0]],
            bc=[[6.9261, 12.4314, 20.5126], [54.0, 32.0]],
        ),
        CDMController(
            ac=[[2.0, 150.0, 0.0], [0.0027, 3.9521, 0.0]],
            bc=[[100.0, 69.0, 40.0], [11.917, 23.1225, 39.9347]],
        ),
    ]
    sysm = lfckit.paper_two_area()
    blocks = cdm_blocks(ctrls, sysm.n_areas)
    for i in range(2):
        for k, c in enumerate(ctrls):
            A, B, C, D = cdm_state_space(c.ac[i], c.bc[i])
            a, b, cc, d = (blk[k] for blk in blocks[i])
            np.testing.assert_allclose(a, A, rtol=1e-15)
            np.testing.assert_allclose(b, B[:, 0], rtol=1e-15)
            np.testing.assert_allclose(cc, C[0], rtol=1e-15)
            assert d == pytest.approx(D[0, 0], rel=1e-15)


def test_exact_design_places_every_coefficient_of_the_target():
    from lfckit import simulate
    from lfckit.cdm import area_plant, target_polynomial
    from lfckit.control import CDMController
    from lfckit.control.cdm_design import design_cdm_controller
    from lfckit.sim import LoadStep, Scenario
    from lfckit.system.presets import paper_two_area

    s = paper_two_area(grc=None)
    gamma = [2.5, 2, 2, 2, 2, 2, 2]  # deg Ac = deg Bc = 4, P of degree 8
    c = design_cdm_controller(s, CDMController(tau=2.0, gamma=gamma, kb0=0.5, design="exact"))
    for i in (1, 2):
        pp = area_plant(s, i)
        assert len(c.ac[i - 1]) == len(c.bc[i - 1]) == 5 and c.ac[i - 1][-1] == 0.0
        got = np.polyadd(np.polymul(c.ac[i - 1], pp.den), np.polymul(c.bc[i - 1], pp.num))
        want = target_polynomial(0.5 * pp.num[-1], 2.0, gamma)
        np.testing.assert_allclose(got, want, rtol=1e-9)
    # integral action in a stable loop (the design neglects the tie-line feedback; at τ = 2 s
    # the two-area loop stays stable): Δf and ΔPtie return to zero
    r = simulate(s, c, Scenario(t_end=120.0, dt=0.002, loads=[LoadStep(area=1, size=0.01)]))
    y = r.to_pandas()
    for sig in ("df1", "df2", "dptie1"):
        assert abs(y[sig].iloc[-1]) < 1e-5, sig
        assert abs(y[sig]).max() > 1e-4, sig  # it did respond


@pytest.mark.parametrize(
    ("design", "gamma", "match"),
    [
        ("exact", [2.5, 2, 2, 2, 2], "needs 7 stability indices gamma, got 5"),
    ],
)
def test_design_errors_on_the_paper_plant(design, gamma, match):
    from lfckit.control import CDMController
    from lfckit.control.cdm_design import design_cdm_controller
    from lfckit.errors import DesignError
    from lfckit.system.presets import paper_two_area

    with pytest.raises(DesignError, match=match):
        design_cdm_controller(
            paper_two_area(), CDMController(tau=1.0, gamma=gamma, kb0=0.5, design=design)
        )


def test_multi_unit_areas_get_a_clear_design_error():
    from lfckit.control import CDMController
    from lfckit.control.cdm_design import design_cdm_controller
    from lfckit.errors import DesignError
    from lfckit.system.presets import thermal_hydro_gas_two_area

    s = thermal_hydro_gas_two_area()
    with pytest.raises(DesignError, match=r"reheat, hydro, gas.*degree 11.*21 stability"):
        design_cdm_controller(s, CDMController(tau=1.0, gamma=[2.5, 2, 2, 2, 2], kb0=0.5))
    with pytest.raises(DesignError, match=r"numerically out of reach.*span \d+ decades"):
        design_cdm_controller(
            s, CDMController(tau=1.0, gamma=[2.5] + [2.0] * 20, kb0=0.5, design="exact")
        )


def test_exact_toolkit_design_refuses_a_short_target():
    from lfckit.cdm import area_plant_polynomials, cdm_design
    from lfckit.errors import DesignError

    pp = area_plant_polynomials(
        D=0.015, M=0.1667, R=3.0, B=0.015 + 1 / 3, Tg=0.08, Tt=0.4, sum_T=0.2
    )
    with pytest.raises(DesignError, match=r"degree 6.*expected degree 8.*7 stability"):
        cdm_design(
            pp.num,
            pp.den,
            deg_ac=4,
            deg_bc=4,
            integral=True,
            kb0=0.5,
            tau=1.0,
            gamma=[2.5, 2, 2, 2, 2],
        )
