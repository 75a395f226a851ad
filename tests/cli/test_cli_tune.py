"""`lfckit tune`: a tiny run writes every file, its best.toml simulates; bad input exits 2."""

from __future__ import annotations

import json
import tomllib

import pytest
import tomli_w

from lfckit.cli import main

CASE = {
    "name": "tiny",
    "system": {"preset": "paper-two-area"},
    "controller": {"type": "pid", "kp": [1.0, 1.0], "ki": [2.0, 2.0], "kd": [0.5, 0.5]},
    "scenario": {
        "t_end": 5.0,
        "dt": 0.005,
        "loads": [{"type": "step", "area": 1, "size": 0.01, "at": 1.0}],
    },
    "tune": {
        "parameters": ["kp", "ki", "kd"],
        "lower": [0.0, 0.0, 0.0],
        "upper": [5.0, 5.0, 5.0],
        "dt": 0.01,
        "scenarios": [{"name": "nominal"}, {"name": "slow", "scale": {"Tg": 1.5}}],
    },
}


def write_case(tmp_path, **tune_over):
    data = json.loads(json.dumps(CASE))
    data["tune"].update(tune_over)
    path = tmp_path / "case.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def test_tiny_tune_run_writes_everything(tmp_path, capsys):
    case = write_case(tmp_path)
    out = tmp_path / "out"
    rc = main(
        [
            "tune",
            str(case),
            "--optimizer",
            "wca",
            "--seed",
            "2",
            "--pop",
            "8",
            "--iters",
            "2",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert rc == 0
    for name in ("best.toml", "history.csv", "history.json", "result.json", "convergence.png"):
        assert (out / name).stat().st_size > 0, name
    res = json.loads((out / "result.json").read_text())
    assert res["optimizer"] == "wca" and res["seed"] == 2 and res["pop"] == 8
    assert set(res["x"]) == {"kp1", "kp2", "ki1", "ki2", "kd1", "kd2"}
    assert res["versions"]["lfckit"]
    rows = (out / "history.csv").read_text().splitlines()
    assert rows[0] == "iteration,best,mean,nfev,time" and len(rows) == 4
    best = tomllib.loads((out / "best.toml").read_text())
    assert "tune" not in best and best["controller"]["type"] == "pid"
    assert best["controller"]["kp"] == pytest.approx([res["x"]["kp1"], res["x"]["kp2"]])
    assert "best J" in capsys.readouterr().out
    # the written case is ready for `lfckit simulate` (its dt is the case's, 5 ms)
    rc = main(["simulate", str(out / "best.toml"), "--json"])
    assert rc == 0
    sim = json.loads(capsys.readouterr().out)
    assert sim["J"]["IAE"] == pytest.approx(res["scenario_J"]["nominal"], rel=0.05)


@pytest.mark.parametrize(
    ("over", "args", "field"),
    [
        ({"parameters": ["kp", "zeta"]}, [], "tune.parameters[2]"),
        ({"lower": [0.0, 0.0]}, [], "tune.lower"),
        ({"lower": [0.0, 6.0, 0.0]}, [], "tune.lower"),
        ({}, ["--optimizer", "annealing"], "--optimizer"),
        ({}, ["--pop", "0"], "--pop"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, over, args, field):
    case = write_case(tmp_path, **over)
    rc = main(["tune", str(case), "--out", str(tmp_path / "o"), "--no-progress", *args])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and err.startswith("lfckit: error:")
    assert field in err


def test_unwritable_out_is_checked_before_tuning(tmp_path, capsys):
    case = write_case(tmp_path)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    rc = main(["tune", str(case), "--out", str(blocker / "sub"), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "--out" in err and "cannot write" in err


def test_case_without_tune_table(tmp_path, capsys):
    data = {k: v for k, v in CASE.items() if k != "tune"}
    path = tmp_path / "c.toml"
    path.write_text(tomli_w.dumps(data))
    rc = main(["tune", str(path), "--out", str(tmp_path / "o")])
    assert rc == 2 and "tune" in capsys.readouterr().err
