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
    assert head.startswith("t [s],df1 [Hz],dptie1 [pu]")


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


# --- the CLI as documented (issue 15) ---

WINDOWS = (
    GOOD
    + """
[metrics]
window = [0.0, 10.0]
windows = [[0.0, 5.0], [2.0, 8.0]]
"""
)


def test_examples_show_descriptions(capsys):
    # before: only names and paths
    from lfckit.examples import example_names

    assert main(["examples"]) == 0
    out = capsys.readouterr().out
    for n in example_names():
        assert n in out
    assert "Heidary & Rastegar, Case 2: 1 % step in area 1, PID of Table B.1" in out
    # an example without a description key: the first sentence of its leading comment
    assert "A three-area ring with PI control and random loads in every area." in out
    assert all(len(line) <= 100 for line in out.splitlines())
    assert main(["examples", "--paths"]) == 0
    from lfckit.examples import example_path

    assert str(example_path("paper-case2-pid")) in capsys.readouterr().out


def test_json_has_every_window_and_units(tmp_path, capsys):
    # before: only the primary window reached --json, with no units
    code, out, err = _run(tmp_path, WINDOWS, "--json", capsys=capsys)
    assert code == 0, err
    d = json.loads(out)
    assert [w["window"] for w in d["windows"]] == [[0.0, 10.0], [0.0, 5.0], [2.0, 8.0]]
    assert d["windows"][0]["J"] == d["J"]
    # J over 0–5 s is below J over 0–10 s (the integrand is >= 0)
    assert 0 < d["windows"][1]["J"]["ISE"] < d["windows"][0]["J"]["ISE"]
    assert d["units"]["signals"]["df1"] == "Hz" and d["units"]["signals"]["dptie1"] == "pu"
    assert d["units"]["t"] == "s" and d["units"]["J"]["IAE"] == "Hz·s"
    assert d["units"]["indices"]["settling_time"] == "s"
    # the text output prints the same windows, with units
    code, text, _ = _run(tmp_path, WINDOWS, capsys=capsys)
    assert "df1 [Hz]" in text and "[y²·s]" in text and "J over 0–5 s" in text
    assert "J over 2–8 s" in text


def test_csv_states_what_it_wrote_and_decimate(tmp_path, capsys):
    # before: --csv wrote silently, every 10 ms, with no way to choose the sampling
    csv = tmp_path / "r.csv"
    code, out, err = _run(tmp_path, GOOD, "--csv", str(csv), "--decimate", "40", capsys=capsys)
    assert code == 0, err
    # dt = 0.005 s, every 40th step: one row per 0.2 s over 0..10 s
    assert f"csv written to {csv}: 51 rows × 12 signals, every 40 step(s)" in out
    assert "one row per 0.2 s" in out
    import pandas as pd

    df = pd.read_csv(csv, index_col=0)
    assert df.index.name == "t [s]" and len(df) == 51
    assert df.index[1] == pytest.approx(0.2)
    with pytest.raises(SystemExit) as exc:  # argparse: usage line and exit 2
        main(["simulate", "paper-case2-pid", "--decimate", "0"])
    assert exc.value.code == 2
    assert "--decimate: must be a positive integer, got '0'" in capsys.readouterr().err


def test_decimate_from_the_case_file(tmp_path, capsys):
    csv = tmp_path / "r.csv"
    text = GOOD + "[metrics]\ndecimate = 100\n"
    code, out, err = _run(tmp_path, text, "--csv", str(csv), capsys=capsys)
    assert code == 0, err
    assert "21 rows" in out  # 10 s / (100 × 0.005 s) + 1
    # the command line wins over the case file
    code, out, err = _run(tmp_path, text, "--csv", str(csv), "--decimate", "200", capsys=capsys)
    assert "11 rows" in out
    import lfckit

    r = lfckit.simulate(lfckit.load_case(tmp_path / "case.toml"))
    assert r.t[1] == pytest.approx(0.5)  # the library reads [metrics] decimate too


@pytest.mark.parametrize(
    ("value", "reason"),
    [("0", "greater than or equal to 1"), ("true", "valid integer"), ('"5"', "valid integer"),
     ("2.5", "valid integer")],
)  # fmt: skip
def test_decimate_validated(tmp_path, capsys, value, reason):
    code, _, err = _run(tmp_path, GOOD + f"[metrics]\ndecimate = {value}\n", capsys=capsys)
    assert code == 2
    assert "metrics.decimate" in err and reason in err


def test_to_pandas_stays_clean_and_plot_returns_a_figure():
    import lfckit

    r = lfckit.simulate("paper-case2-pid")
    df = r.to_pandas()
    assert df.index.name == "t" and list(df.columns[:2]) == ["df1", "dptie1"]
    fig = r.plot()
    try:
        axes = fig.get_axes()
        assert len(axes) == 3  # df1, df2, dptie1
        line = axes[0].get_lines()[0]
        assert line.get_ydata() == pytest.approx(df["df1"].to_numpy())
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)


def test_importing_lfckit_does_not_import_matplotlib():
    code = "import sys, lfckit; lfckit.SimulationResult.plot; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def _literals(annotation) -> set[str]:
    """Every string a field's type allows as a literal (through unions, Annotated, lists)."""
    import typing

    if typing.get_origin(annotation) is typing.Literal:
        return {a for a in typing.get_args(annotation) if isinstance(a, str)}
    out: set[str] = set()
    for a in typing.get_args(annotation):
        out |= _literals(a)
    return out


def _enumerated_values() -> dict[str, set[str]]:
    """Key → allowed values, from the registries and the validated models themselves."""
    import typing

    from lfckit.config.case import MetricsSpec, _SystemSection
    from lfckit.control.registry import controller_class, controller_tags
    from lfckit.optim.registry import OPTIMIZERS
    from lfckit.sim.scenario import LoadSpec
    from lfckit.system.devices.registry import device_class, device_tags
    from lfckit.system.presets import PRESETS
    from lfckit.system.spec import GDB, GRC
    from lfckit.system.units.registry import unit_class, unit_tags
    from lfckit.tuning.spec import TuneSpec

    def builtin(tags, cls_of):  # types registered by lfckit itself, not by plugins or tests
        return [t for t in tags() if cls_of(t).__module__.startswith("lfckit.")]

    loads = typing.get_args(typing.get_args(LoadSpec)[0])
    ctags = builtin(controller_tags, controller_class)
    utags = builtin(unit_tags, unit_class)
    dtags = builtin(device_tags, device_class)
    models = {
        **{f"controller {t}": controller_class(t) for t in ctags},
        **{f"unit {t}": unit_class(t) for t in utags},
        **{f"device {t}": device_class(t) for t in dtags},
        **{f"load {c.model_fields['type'].default}": c for c in loads},
        "grc": GRC,
        "gdb": GDB,
        "system": _SystemSection,
        "metrics": MetricsSpec,
        "tune": TuneSpec,
    }
    out = {
        "controller type": set(ctags),
        "unit type": set(utags),
        "device type": set(dtags),
        "load type": {c.model_fields["type"].default for c in loads},
        "preset": set(PRESETS),
        "optimizer": set(OPTIMIZERS),
    }
    for owner, model in models.items():
        for name, f in model.model_fields.items():
            vals = _literals(f.annotation)
            if name != "type" and vals:
                out[f"{owner}.{name}"] = vals
    return out


def test_readme_case_files_lists_every_enumerated_value():
    # before: grc.on, gdb.model, objective, combine … were not listed
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    start = text.index("### Case files")
    section = text[start : text.index("\n## ", start)]
    values = _enumerated_values()
    assert {"grc.on", "gdb.model", "tune.objective", "tune.combine"} <= set(values)
    assert values["grc.on"] == {"turbine", "governor"}
    missing = {k: sorted(v for v in vs if f"`{v}`" not in section) for k, vs in values.items()}
    missing = {k: v for k, v in missing.items() if v}
    assert not missing, f"README 'Case files' does not list: {missing}"
