from __future__ import annotations

import json

import numpy as np

from lfckit.cli import main


def test_cdm_check_paper_findings(capsys):
    assert main(["cdm", "check", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    a1 = d["areas"][0]
    assert a1["printed"]["hurwitz"] is False
    assert a1["achieved"]["hurwitz"] is True
    assert np.isclose(a1["achieved_P"][-1], 25.78, rtol=1e-3)  # a0 = K_B0·2πT12
    ev = np.array(d["coupled_eigenvalues"])
    assert ev[:, 0].max() < 0  # the coupled loop is stable too


def test_cdm_design_paper_mode_recovers_table2(capsys):
    code = main(
        [
            "cdm",
            "design",
            "--tau",
            "0.8832",
            "--gamma",
            "25.33 0.01 17.62 9.88 29.98",
            "--kb0",
            "20.5126 39.9347",
            "--json",
        ]
    )
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(d[0]["bc"], [6.9261, 12.4314, 20.5126], rtol=2e-3)
    np.testing.assert_allclose(d[1]["ac"][1], 3.9521, rtol=2e-3)


def test_cdm_design_bad_gamma(capsys):
    assert main(["cdm", "design", "--tau", "1", "--gamma", "a b", "--kb0", "1"]) == 2
    assert "--gamma" in capsys.readouterr().err


def test_cdm_design_on_a_multi_unit_case(capsys):
    """The area plant of a reheat + hydro + gas area (deg D = 11): the paper's row selection
    is refused with the reason, a least-squares design runs and reports its (here unstable)
    achieved poles rather than hiding them."""
    case = "thermal-hydro-gas-renewables"
    assert (
        main(["cdm", "design", case, "--tau", "1", "--gamma", "2.5 2 2 2 2", "--kb0", "0.5"]) == 2
    )
    err = capsys.readouterr().err
    assert "reheat, hydro, gas" in err and "deg D = 11" in err and "--mode exact" in err
    assert (
        main(
            [
                "cdm",
                "design",
                case,
                "--tau",
                "2",
                "--gamma",
                "2.5 2 2 2 2",
                "--kb0",
                "0.5",
                "--mode",
                "lstsq",
                "--deg-ac",
                "2",
                "--deg-bc",
                "2",
                "--area",
                "1",
                "--json",
            ]
        )
        == 0
    )
    (d,) = json.loads(capsys.readouterr().out)
    assert len(d["ac"]) == len(d["bc"]) == 3 and d["ac"][-1] == 0.0
    assert len(d["den"]) == 12 and len(d["num"]) == 10
