"""`lfckit simulate`: output contract and bad input (exit 2, one line naming field and reason)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from lfckit.cli import main

GOOD = """
[system]
preset = "paper-two-area"
[controller]
type = "pid"
kp = [3.883, 4.442]
ki = [8.9908, 8.1478]
kd = [2.9089, 1.0651]
[scenario]
t_end = 10.0
dt = 0.005
[[scenario.loads]]
area = 1
type = "step"
size = 0.01
at = 1.0
"""

AREAS = """
[system]
[[system.areas]]
D = 0.015
M = 0.1667
R = 3.0
Tg = {tg}
Tt = 0.4
[[system.areas]]
D = 0.016
M = 0.2017
R = 2.73
Tg = 0.06
Tt = 0.44
[[system.tie_lines]]
between = [1, {other}]
T = 0.2
[controller]
type = "i"
ki = [0.3, 0.2]
[scenario]
t_end = 5.0
"""


def _run(tmp_path, text, *extra, capsys):
    p = tmp_path / "case.toml"
    p.write_text(text, encoding="utf-8")
    code = main(["simulate", str(p), *extra])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_json_contract(tmp_path, capsys):
    code, out, err = _run(tmp_path, GOOD, "--json", capsys=capsys)
    assert code == 0, err
    d = json.loads(out)
    assert set(d["J"]) == {"ISE", "ITSE", "IAE", "ITAE"}
    for sig in ("df1", "df2", "dptie1", "dpm1", "u1", "u2"):
        assert set(d["signals"][sig]) == {
            "ISE",
            "ITSE",
            "IAE",
            "ITAE",
            "settling_time",
            "overshoot",
            "undershoot",
            "final",
        }
    assert d["J"]["IAE"] == pytest.approx(d["signals"]["df1"]["IAE"] + d["signals"]["df2"]["IAE"])


def test_plot_and_csv(tmp_path, capsys):
    png, csv = tmp_path / "r.png", tmp_path / "r.csv"
    code, _, err = _run(tmp_path, GOOD, "--plot", str(png), "--csv", str(csv), capsys=capsys)
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    head = csv.read_text(encoding="utf-8").splitlines()[0]
    assert head.startswith("t,df1")


def test_sweep_rows_as_batch(tmp_path, capsys):
    sw = tmp_path / "sw.csv"
    sw.write_text("kp1,ki2\n3.883,8.1478\n1.0,2.0\n", encoding="utf-8")
    code, out, err = _run(tmp_path, GOOD, "--sweep", str(sw), capsys=capsys)
    assert code == 0, err
    rows = json.loads(out)
    assert len(rows) == 2 and rows[0]["parameters"] == {"kp1": 3.883, "ki2": 8.1478}
    assert rows[0]["J"]["IAE"] != rows[1]["J"]["IAE"]
    # the first row is the case itself
    code, out1, _ = _run(tmp_path, GOOD, "--json", capsys=capsys)
    assert rows[0]["J"]["IAE"] == pytest.approx(json.loads(out1)["J"]["IAE"], rel=1e-12)


BAD = {
    "missing key": (GOOD.replace("kp = [3.883, 4.442]\n", ""), "controller.kp", "missing"),
    "unknown key": (
        GOOD.replace("[scenario]", "[scenario]\nhorizon = 3"),
        "scenario.horizon",
        "unknown key",
    ),
    "negative time constant": (
        AREAS.format(tg="-0.08", other=2),
        "system.areas[1].Tg",
        "greater than 0",
    ),
    "zero time constant": (AREAS.format(tg="0.0", other=2), "Tg", "greater than 0"),
    "nan": (AREAS.format(tg="nan", other=2), "Tg", "finite"),
    "tie-line to missing area": (AREAS.format(tg="0.08", other=3), "tie_lines", "area 3"),
    "per-area list length": (
        GOOD.replace("kp = [3.883, 4.442]", "kp = [3.883]"),
        "controller",
        "kp",
    ),
    "unknown controller type": (GOOD.replace('type = "pid"', 'type = "lqr"'), "controller", "type"),
    "not toml": ("[system\npreset=", "", "invalid TOML"),
}


@pytest.mark.parametrize("name", list(BAD))
def test_bad_input_exit_2_one_line(tmp_path, capsys, name):
    text, field, reason = BAD[name]
    code, _out, err = _run(tmp_path, text, capsys=capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("lfckit: error: ")
    assert field in lines[0] and reason in lines[0], lines[0]
    assert "Traceback" not in err


def test_bad_sweep_column(tmp_path, capsys):
    sw = tmp_path / "sw.csv"
    sw.write_text("kq1\n1.0\n", encoding="utf-8")
    code, _, err = _run(tmp_path, GOOD, "--sweep", str(sw), capsys=capsys)
    assert code == 2
    assert "kq1" in err and "names no parameter" in err and len(err.strip().splitlines()) == 1


def test_missing_file_and_directory(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "nope.toml")]) == 2
    assert "file not found" in capsys.readouterr().err
    assert main(["simulate", str(tmp_path)]) == 2
    assert "directory" in capsys.readouterr().err


def test_console_script_no_traceback(tmp_path):
    p = tmp_path / "case.toml"
    p.write_text(AREAS.format(tg="-1", other=2), encoding="utf-8")
    r = subprocess.run(
        [sys.executable, "-m", "lfckit.cli", "simulate", str(p)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "Tg" in r.stderr
