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


def test_cdm_check_poly_prints_gamma_and_roots(capsys):
    # (s + 1)(s + 2)(s + 3) = s³ + 6 s² + 11 s + 6: γ1 = 11²/(6·6), γ2 = 6²/(11·1)
    assert main(["cdm", "check", "--poly", "1 6 11 6"]) == 0
    out = capsys.readouterr().out
    assert "γ_i" in out and "roots" in out
    assert f"{121 / 36:.4f}" in out and f"{36 / 11:.4f}" in out
    for r in ("-1 +0j", "-2 +0j", "-3 +0j"):
        assert r in out


def test_cdm_check_poly_unstable_exits_nonzero(capsys):
    # before: exit 0 on an unstable polynomial. (s − 1)(s + 2)(s + 3) = s³ + 4 s² + s − 6
    assert main(["cdm", "check", "--poly", "1 4 1 -6"]) == 3
    out = capsys.readouterr().out
    assert "+1 +0j" in out and "not stable" in out
    # all coefficients positive, yet unstable: s³ + s² + s + 2 (a1 a2 = 1 < a0 a3 = 2)
    assert main(["cdm", "check", "--poly", "1 1 1 2", "--json"]) == 3
    d = json.loads(capsys.readouterr().out)
    assert d["hurwitz"] is False and d["max_real_part"] > 0


def test_cdm_design_mode_choices_match_the_hints():
    # every mode a hint of the library suggests is a --mode choice of `lfckit cdm design`
    import re
    from pathlib import Path

    import lfckit
    from lfckit.cli.cdm import MODES

    src = Path(lfckit.__file__).parent
    named = set()
    for f in src.rglob("*.py"):
        text = f.read_text(encoding="utf-8")
        named |= set(re.findall(r"--mode (\w+)", text))
        for hint in re.findall(r"hint:[^\n]*", text):
            named |= set(re.findall(r"mode='(\w+)'", hint))
    assert {"lstsq", "rows"} <= named  # the hints exist (else this test checks nothing)
    assert named <= set(MODES)


def test_cdm_design_rows_mode_equals_paper_mode(capsys):
    common = ["cdm", "design", "--tau", "2", "--gamma", "2.5 2 2 2 2", "--kb0", "0.5", "--json"]
    assert main(common) == 0
    paper = json.loads(capsys.readouterr().out)
    assert main([*common, "--mode", "rows", "--rows", "0 1 3 5 6"]) == 0
    rows = json.loads(capsys.readouterr().out)
    for a, b in zip(paper, rows, strict=True):
        np.testing.assert_allclose(b["ac"], a["ac"], rtol=1e-10)
        np.testing.assert_allclose(b["bc"], a["bc"], rtol=1e-10)
    assert main([*common, "--mode", "rows"]) == 2
    assert "--mode rows needs --rows" in capsys.readouterr().err
    assert main([*common, "--rows", "0 1"]) == 2
    assert "--rows is for --mode rows" in capsys.readouterr().err
