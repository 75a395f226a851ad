"""The worked example of "Extending lfckit": a lead-lag controller from one plugin file.

``examples/extending/leadlag.py`` defines and registers the controller (one file, one
registration line); ``examples/extending/leadlag.toml`` names it in ``plugins``. The case must
simulate, linearise (``lfckit analyze``), tune and sweep with no other change in lfckit.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lfckit.cli.main import main
from lfckit.config.case import case_from_dict, load_case
from lfckit.errors import ConfigError

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "extending"
CASE = EXAMPLE / "leadlag.toml"
K, T_LEAD, T_LAG = 0.5, 0.2, 0.5  # the case's [controller]


def _leadlag(s: complex, k: float = K, t1: float = T_LEAD, t2: float = T_LAG) -> complex:
    """ΔPc/ACE of the documented law, −K (T1 s + 1)/(s (T2 s + 1))."""
    return -k * (t1 * s + 1.0) / (s * (t2 * s + 1.0))


def test_plugin_controller_state_space_equals_its_transfer_function():
    ctrl = load_case(CASE).controller
    assert type(ctrl).__name__ == "LeadLagController" and ctrl.type == "lead-lag"
    for area in (1, 2):
        a, b, c, d = ctrl.state_space(None, area)
        for w in (1e-3, 0.1, 2.0, 30.0, 1e4):
            s = 1j * w
            got = c @ np.linalg.solve(s * np.eye(2) - a, b) + d
            assert abs(got - _leadlag(s)) <= 1e-12 * abs(_leadlag(s))
    assert ctrl.hf_gain() == 0.0


def test_simulate(capsys):
    assert main(["simulate", str(CASE), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    df1 = out["signals"]["df1"]
    assert 1e-4 < abs(df1["undershoot"]) < 0.05  # it responds to the 1 % step ...
    assert abs(df1["final"]) < 1e-4  # ... and the integral action brings Δf back


def test_analyze_closed_loop_poles_equal_python_control(capsys):
    control = pytest.importorskip("control")
    from lfckit.analysis import plant

    assert main(["analyze", str(CASE), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    lam = np.array([complex(*e) if isinstance(e, list) else complex(e) for e in _eig(out)])
    # the same loop closed by python-control: the plant and the law written above
    case = load_case(CASE)
    p = plant(case).select(inputs=["pc1", "pc2"], outputs=["ace1", "ace2"]).to_control()
    s = control.tf("s")
    k = control.append(*[control.ss(-K * (T_LEAD * s + 1) / (s * (T_LAG * s + 1)))] * 2)
    ref = np.linalg.eigvals(control.feedback(p, k, sign=+1).A)
    assert lam.size == ref.size
    for r in ref:
        assert np.min(np.abs(lam - r)) <= 1e-8 * max(1.0, abs(r))


def _eig(out: dict) -> list:
    e = out["eigenvalues"]
    if isinstance(e, dict):  # {"real": [...], "imag": [...]}
        return [complex(a, b) for a, b in zip(e["real"], e["imag"], strict=True)]
    return e


def test_tune(tmp_path, capsys):
    out = tmp_path / "tuned"
    args = ["--optimizer", "de", "--pop", "6", "--iters", "2", "--seed", "1", "--no-progress"]
    rc = main(["tune", str(CASE), *args, "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    result = json.loads((out / "result.json").read_text())
    assert "k1" in json.dumps(result) and "t_lag2" in json.dumps(result)
    best = load_case(out / "best.toml")  # a ready case file, from its own folder
    assert best.controller.type == "lead-lag"
    assert best.controller.k != [K, K]


def test_sweep(tmp_path, capsys):
    csv = tmp_path / "sweep.csv"
    csv.write_text("k[1],t_lag2\n0.5,0.5\n0.8,0.3\n")
    assert main(["simulate", str(CASE), "--sweep", str(csv), "--json"]) == 0
    text = capsys.readouterr().out
    rows = json.loads(text)
    rows = rows if isinstance(rows, list) else rows.get("rows", rows.get("variants"))
    assert len(rows) == 2
    # the first row is the case itself
    assert main(["simulate", str(CASE), "--json"]) == 0
    base = json.loads(capsys.readouterr().out)
    assert base["signals"]["df1"]["IAE"] == pytest.approx(_find(rows[0], "df1", "IAE"), rel=1e-12)
    assert _find(rows[1], "df1", "IAE") != _find(rows[0], "df1", "IAE")


def _find(row: dict, signal: str, index: str) -> float:
    if "signals" in row:
        return row["signals"][signal][index]
    return row[f"{signal}.{index}"] if f"{signal}.{index}" in row else row["indices"][signal][index]


def test_plugin_errors_name_the_entry(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("raise RuntimeError('boom')\n")
    base = {"system": {"preset": "paper-two-area"}}
    with pytest.raises(ConfigError, match=r"missing\.py") as exc:
        case_from_dict({**base, "plugins": ["missing.py"]}, base_dir=tmp_path, source="c.toml")
    assert exc.value.field == "plugins[1]"
    with pytest.raises(ConfigError, match="RuntimeError: boom") as exc:
        case_from_dict(
            {**base, "plugins": [str(EXAMPLE / "leadlag.py"), "bad.py"]}, base_dir=tmp_path
        )
    assert exc.value.field == "plugins[2]"
    with pytest.raises(ConfigError, match="list of file names"):
        case_from_dict({**base, "plugins": "leadlag.py"}, base_dir=tmp_path)


def test_plugin_is_imported_once():
    from lfckit.config.plugins import load_plugin

    m1 = load_plugin(EXAMPLE / "leadlag.py")
    m2 = load_plugin(EXAMPLE / "." / "leadlag.py")
    assert m1 is m2
    assert load_case(CASE).controller.__class__ is m1.LeadLagController
