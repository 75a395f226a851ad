"""The worked example of "Extending lfckit": a battery storage device from one plugin file.

``examples/extending/storage.py`` defines and registers the device (one file, one
registration line, ΔPd = −K/(1 + sT)·Δf); ``examples/extending/storage.toml`` names it in
``plugins``. The case must simulate, linearise (``lfckit analyze``), tune and sweep with no
other change in lfckit. The references are written out here from the documented equations
(the area model of :mod:`lfckit.system.spec` and the device law), not taken from lfckit.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import lfckit
from lfckit.cli.main import main
from lfckit.config.case import case_from_dict, load_case
from lfckit.errors import ConfigError

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "extending"
CASE = EXAMPLE / "storage.toml"
K, T = 0.3, 0.1  # the case's [[system.devices]]
KI = (0.3, 0.2)  # its [controller]


def _closed_loop_a(case, k=(K, K), t=(T, T), ki=KI) -> np.ndarray:
    """The linear closed loop written from the equations, GRC and GDB removed.

    Per area i the states (df, pg, pm, pd, xi) with
    M df' = pm + pd − D df − ptie_i,  Tg pg' = −Ki xi − df/R − pg,  Tt pm' = pg − pm,
    T pd' = −K df − pd,  xi' = ACE = B df + ptie_i;  ptie' = 2π T12 (df1 − df2).
    """
    s = case.system
    a = np.zeros((11, 11))
    tie = 10
    for i, ar in enumerate(s.areas):
        df, pg, pm, pd, xi = (5 * i + q for q in range(5))
        sgn = 1.0 if i == 0 else -1.0  # ptie_1 = ptie, ptie_2 = −ptie
        a[df, [pm, pd, df, tie]] = [1 / ar.M, 1 / ar.M, -ar.D / ar.M, -sgn / ar.M]
        a[pg, [xi, df, pg]] = [-ki[i] / ar.Tg, -1 / (ar.R * ar.Tg), -1 / ar.Tg]
        a[pm, [pg, pm]] = [1 / ar.Tt, -1 / ar.Tt]
        a[pd, [df, pd]] = [-k[i] / t[i], -1 / t[i]]
        a[xi, [df, tie]] = [ar.B, sgn]
    ks = 2 * math.pi * s.tie_lines[0].T
    a[tie, [0, 5]] = [ks, -ks]
    return a


def _eigs(out: dict) -> np.ndarray:
    return np.array(
        [complex(*e) if isinstance(e, list) else complex(e) for e in out["eigenvalues"]]
    )


def test_device_state_space_equals_its_transfer_function():
    dev = load_case(CASE).system.devices[0]
    assert type(dev).__name__ == "StorageDevice" and (dev.type, dev.area) == ("storage", 1)
    a, b, c, d = dev.state_space()
    for w in (1e-3, 0.1, 2.0, 30.0, 1e4):
        s = 1j * w
        got = c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d
        want = -K / (1 + s * T)  # ΔPd/Δf of the documented law
        assert abs(got - want) <= 1e-12 * abs(want)
    assert dev.static_gain == K


def test_simulate(capsys):
    assert main(["simulate", str(CASE), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    sig = out["signals"]
    assert 1e-4 < abs(sig["df1"]["undershoot"]) < 0.05  # it responds to the 1 % step ...
    assert abs(sig["df1"]["final"]) < 1e-3  # ... and integral control brings Δf back
    assert sig["dpd1"]["overshoot"] > 1e-4  # the battery discharges while Δf is low


def test_analyze_sees_the_device(capsys):
    assert main(["analyze", str(CASE), "--json"]) == 0
    lam = _eigs(json.loads(capsys.readouterr().out))
    ref = np.linalg.eigvals(_closed_loop_a(load_case(CASE)))
    assert lam.size == ref.size == 11
    for r in ref:
        assert np.min(np.abs(lam - r)) <= 1e-9 * max(1.0, abs(r))
    # the batteries damp the tie-line mode (the claim of storage.toml's header)
    zeta = -ref.real / np.abs(ref)
    without = np.linalg.eigvals(_closed_loop_a(load_case(CASE), k=(0.0, 0.0)))
    assert min(zeta) > 0.15 and min(-without.real / np.abs(without)) < 0.05


def test_primary_control_steady_state_is_the_analytic_one():
    """One area, primary control only: Δf_ss = −ΔPL/(D + 1/R + K) (no GRC, GDB)."""
    area = {"D": 0.015, "M": 0.1667, "R": 3.0, "Tg": 0.08, "Tt": 0.4}
    k, size = 0.25, 0.01
    case = case_from_dict(
        {
            "plugins": [str(EXAMPLE / "storage.py")],
            "system": {
                "areas": [area],
                "devices": [{"type": "storage", "area": 1, "K": k, "T": 0.5}],
            },
            "scenario": {
                "t_end": 120.0,
                "dt": 0.01,
                "loads": [{"type": "step", "area": 1, "size": size}],
            },
        }
    )
    res = lfckit.simulate(case, store=False)
    want = -size / (area["D"] + 1 / area["R"] + k)
    got = res.final[0, res.signal_names.index("df1")]
    assert got == pytest.approx(want, rel=1e-6)
    dpd = res.final[0, res.signal_names.index("dpd1")]
    assert dpd == pytest.approx(-k * want, rel=1e-6)  # the battery carries K·|Δf|


def test_tune_the_device_with_a_controller_gain(tmp_path, capsys):
    out = tmp_path / "tuned"
    args = ["--optimizer", "de", "--pop", "6", "--iters", "2", "--seed", "1", "--no-progress"]
    rc = main(["tune", str(CASE), *args, "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    result = json.loads((out / "result.json").read_text())
    assert list(result["x"]) == ["K1", "K2", "ki1", "ki2"]
    best = load_case(out / "best.toml")  # a ready case file, from its own folder
    assert [d.K for d in best.system.devices] == [result["x"]["K1"], result["x"]["K2"]]
    assert best.controller.ki == [result["x"]["ki1"], result["x"]["ki2"]]
    assert best.tune is None


def test_sweep_a_device_column(tmp_path, capsys):
    csv = tmp_path / "sweep.csv"
    csv.write_text(f"K1,T[2]\n{K},{T}\n0.8,0.3\n")
    assert main(["simulate", str(CASE), "--sweep", str(csv), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 2 and rows[1]["parameters"] == {"K1": 0.8, "T[2]": 0.3}
    assert main(["simulate", str(CASE), "--json"]) == 0
    base = json.loads(capsys.readouterr().out)
    assert rows[0]["signals"]["df1"]["IAE"] == pytest.approx(
        base["signals"]["df1"]["IAE"], rel=1e-12
    )
    assert rows[1]["signals"]["df1"]["IAE"] != rows[0]["signals"]["df1"]["IAE"]


def test_device_errors_name_the_entry():
    base = {"plugins": [str(EXAMPLE / "storage.py")], "system": {"preset": "paper-two-area"}}
    with pytest.raises(
        ConfigError, match=r"unknown device type 'flywheel'; valid types: .*storage"
    ):
        case_from_dict({**base, "system": {**base["system"], "devices": [{"type": "flywheel"}]}})
    with pytest.raises(ConfigError) as exc:
        dev = {"type": "storage", "area": 1, "K": 0.1, "T": -1.0}
        case_from_dict({**base, "system": {**base["system"], "devices": [dev]}})
    assert exc.value.field == "system.devices[1].T"
    with pytest.raises(ConfigError, match="refers to area 3, but the system has 2"):
        dev = {"type": "storage", "area": 3, "K": 0.1, "T": 1.0}
        case_from_dict({**base, "system": {**base["system"], "devices": [dev]}})


def test_devices_enter_the_batch_structure():
    from lfckit.api import simulate_batch
    from lfckit.config.sweep import apply_parameters
    from lfckit.sim.assemble import structure_key

    case = load_case(CASE)
    other = apply_parameters(case, {"K1": 0.8, "T2": 0.3})
    bare = replace(case, system=case.system.model_copy(update={"devices": []}))
    key = structure_key(case.system, case.controller)
    assert structure_key(other.system, other.controller) == key
    assert structure_key(bare.system, bare.controller) != key
    batch = simulate_batch([case, other, bare], store=True)
    for c, r in zip((case, other, bare), batch, strict=True):
        alone = lfckit.simulate(c)
        assert np.array_equal(r.y, alone.y) and r.signal_names == alone.signal_names
    assert "dpd1" not in batch[2].signal_names
