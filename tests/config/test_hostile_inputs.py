"""Hostile input ends in one clean error naming the file and the field (issue 15).

Each test here failed before the fix it covers: a RecursionError, OverflowError, _csv.Error or
MemoryError traceback, a silently swallowed or ignored CSV row or column, or an error naming
no file or no field.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

import lfckit.config.limits as limits
from lfckit.cli import main
from lfckit.config.case import load_case
from lfckit.errors import ConfigError, SimulationError

CASE = """\
[system]
preset = "paper-two-area"

[controller]
{controller}

[scenario]
t_end = {t_end}
dt = {dt}
{loads}
"""
PID = 'type = "pid"\nkp = [3.9, 4.4]\nki = [9.0, 8.1]\nkd = [2.9, 1.1]\nn = 100.0'
STEP = '[[scenario.loads]]\narea = 1\ntype = "step"\nsize = 0.01\n'


def _case(tmp_path: Path, *, controller=PID, t_end="2.0", dt="0.01", loads=STEP, extra=""):
    p = tmp_path / "case.toml"
    text = CASE.format(controller=controller, t_end=t_end, dt=dt, loads=loads) + extra
    p.write_text(text, encoding="utf-8")
    return p


def _cdm(tau="0.8832", gamma="[25.33, 0.01, 17.62, 9.88, 29.98]", kb0="[20.5, 39.9]"):
    return f'type = "cdm"\ndesign = "paper"\ntau = {tau}\ngamma = {gamma}\nkb0 = {kb0}'


def _error(capsys, argv: list[str]) -> str:
    """Run the CLI; it must end in exit 2 and one line ``lfckit: error: …``, no warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an overflow RuntimeWarning fails the test
        code = main(argv)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("lfckit: error: "), err
    return lines[0]


def _series(tmp_path: Path, file: str) -> Path:
    load = f'[[scenario.loads]]\narea = 2\ntype = "series"\nfile = "{file}"\n'
    return _case(tmp_path, loads=STEP + load)


# --- the TOML reader: nesting, size, what a file is ------------------------------------------


@pytest.mark.parametrize(
    "text",
    [
        "a = " + "[" * 600 + "]" * 600,  # RecursionError in tomllib before
        "a = " + "{b = " * 600 + "1" + "}" * 600,
        "a = " + "[" * 40 + "]" * 40,  # parses, but deeper than MAX_NESTING
    ],
    ids=["arrays-600", "tables-600", "arrays-40"],
)
def test_deep_nesting_is_an_error(tmp_path, capsys, text):
    p = tmp_path / "deep.toml"
    p.write_text(text + "\n", encoding="utf-8")
    line = _error(capsys, ["simulate", str(p)])
    assert str(p) in line and "nested more than 32 levels" in line


def test_non_utf8_study_and_case_files(tmp_path, capsys):
    p = tmp_path / "study.toml"
    p.write_bytes(b'[study]\nname = "caf\xe9"\n')
    assert "not UTF-8" in _error(capsys, ["study", str(p), "--dry-run"])
    assert "not UTF-8" in _error(capsys, ["simulate", str(p)])


def test_a_device_is_no_case_file(capsys):
    # read to the end before: 5 GB of memory, then MemoryError
    line = _error(capsys, ["simulate", "/dev/zero"])
    assert "/dev/zero: is not a regular file" in line


def test_file_size_limit_is_checked_before_reading(tmp_path, capsys, monkeypatch):
    p = _case(tmp_path)
    monkeypatch.setattr(limits, "MAX_TOML_BYTES", 100)
    line = _error(capsys, ["simulate", str(p)])
    assert f"{p}: file is " in line and "larger than the limit of 100 bytes" in line


@pytest.mark.parametrize(
    "name,extra,field",
    [
        (
            "MAX_WINDOWS",
            "\n[metrics]\nwindows = [[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]]\n",
            "metrics.windows",
        ),
        ("MAX_LOADS", "", "scenario.loads"),
    ],
)
def test_counts_are_limited_before_validation(tmp_path, capsys, monkeypatch, name, extra, field):
    # 4 million windows in a 50 MB file allocated 1.5 GB before
    p = _case(tmp_path, loads=STEP * 3, extra=extra)
    monkeypatch.setattr(limits, name, 2)
    line = _error(capsys, ["simulate", str(p)])
    assert f"{p}: {field}: 3 entries, more than the limit of 2" in line


def test_inline_series_samples_are_limited(tmp_path, capsys, monkeypatch):
    load = (
        '[[scenario.loads]]\narea = 2\ntype = "series"\nt = [0.0, 1.0, 2.0]\n'
        "values = [0.0, 0.01, 0.0]\n"
    )
    p = _case(tmp_path, loads=load)
    monkeypatch.setattr(limits, "MAX_SERIES_SAMPLES", 2)
    assert "scenario.loads[1].t: 3 entries" in _error(capsys, ["simulate", str(p)])


# --- series CSV files -------------------------------------------------------------------------


def test_series_file_must_be_a_regular_file(tmp_path, capsys):
    line = _error(capsys, ["simulate", str(_series(tmp_path, "/dev/zero"))])
    assert "case.toml: scenario.loads[2].file: /dev/zero: is not a regular file" in line
    (tmp_path / "folder").mkdir()
    line = _error(capsys, ["simulate", str(_series(tmp_path, "folder"))])
    assert "scenario.loads[2].file" in line and "is a directory" in line


@pytest.mark.parametrize(
    "csv,match",
    [
        (
            "t,value\n0," + "1" * 200_000 + "\n",
            "line 2: a field is longer than 10000",
        ),  # _csv.Error
        ("t,value\n0," + "1" * 20_000 + "\n", "line 2: a field is longer than 10000"),
        ("0,0\n1,0.01\n2,0.01\n", "line 1 ('0,0') holds numbers, not a header"),  # swallowed
        ("t,value,other\n0,0,5\n1,0.01,5\n", "the header has 3 columns"),  # ignored
        ("t,value\n0,0\n1,0.01,7\n", "line 3 has 3 columns"),
        ("t,value\n0,0\n1,nan\n", "line 3 ('1,nan'): expected two finite numbers"),
        ("t,value\n0,0\n2,0\n1,0\n", "data row 3 goes back in time"),
        ("t,value\n", "needs a header row and at least one data row"),
        ('t,value\n0,"0\x00"\n', "line 2"),
    ],
    ids=[
        "field-200k",
        "field-20k",
        "no-header",
        "extra-header",
        "extra-row",
        "nan",
        "back",
        "no-data",
        "nul",
    ],
)
def test_bad_series_csv(tmp_path, capsys, csv, match):
    (tmp_path / "s.csv").write_text(csv, encoding="utf-8")
    line = _error(capsys, ["simulate", str(_series(tmp_path, "s.csv"))])
    assert "case.toml: scenario.loads[2].file: " in line and match in line, line


def test_series_csv_row_limit(tmp_path, capsys, monkeypatch):
    (tmp_path / "s.csv").write_text("t,value\n0,0\n1,0\n2,0\n", encoding="utf-8")
    monkeypatch.setattr(limits, "MAX_SERIES_SAMPLES", 2)
    line = _error(capsys, ["simulate", str(_series(tmp_path, "s.csv"))])
    assert "more than 2 data rows" in line


def test_a_good_series_csv_is_read_exactly(tmp_path):
    (tmp_path / "s.csv").write_text("time_s,load_pu\n0,0\n\n1,0.01\n2,0.02\n", encoding="utf-8")
    case = load_case(_series(tmp_path, "s.csv"))
    t, v = case.scenario.loads[1].data(case.base_dir)
    assert t.tolist() == [0.0, 1.0, 2.0] and v.tolist() == [0.0, 0.01, 0.02]


# --- CDM design overflow: the file and the design parameter -----------------------------------


@pytest.mark.parametrize(
    "ctrl,field,match",
    [
        (_cdm(tau="1e308"), "controller.tau", "a_1 ≈ 1e+309"),  # OverflowError before
        (_cdm(gamma="[1e308, 2, 2, 2, 2]"), "controller.gamma", "outside the float range"),
        (_cdm(gamma="[1e-300, 2, 2, 2, 2]"), "controller.gamma", "outside the float range"),
        (_cdm(kb0="[-20.0, 39.9]"), "controller.kb0", "kb0 must be > 0"),  # "a0: received"
        (_cdm(gamma="[]"), "controller", "needs 5 stability indices, got 0"),
    ],
    ids=["tau-1e308", "gamma-1e308", "gamma-1e-300", "kb0-negative", "gamma-empty"],
)
def test_cdm_design_errors_name_file_and_field(tmp_path, capsys, ctrl, field, match):
    p = _case(tmp_path, controller=ctrl)
    line = _error(capsys, ["simulate", str(p)])
    assert f"{p}: {field}: " in line and match in line, line


def test_target_polynomial_refuses_overflow_without_warnings():
    from lfckit.cdm import target_polynomial
    from lfckit.errors import DesignError

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DesignError, match=r"^tau: "):
            target_polynomial(1.0, 1e308, [2.5, 2.0])
        with pytest.raises(DesignError, match=r"^gamma: "):
            target_polynomial(1.0, 1.0, [1e-300, 2.0])
    # in range: unchanged (the docstring's example)
    assert target_polynomial(1.0, 1.0, [2.5, 2.0]).tolist() == [0.08, 0.4, 1.0, 1.0]


# --- horizons: the file and the field ---------------------------------------------------------


def test_too_many_steps_names_file_and_field(tmp_path, capsys):
    p = _case(tmp_path, t_end="2e7", dt="0.001")
    line = _error(capsys, ["simulate", str(p)])
    assert f"{p}: scenario.dt: t_end/dt = 2e+07 s / 0.001 s needs 2e+10 steps" in line


def test_library_step_limit_names_the_fields():
    import lfckit
    from lfckit.control import IController
    from lfckit.sim.scenario import Scenario

    with pytest.raises(SimulationError, match=r"scenario.t_end, scenario.dt: .*MAX_STEPS"):
        lfckit.simulate(
            lfckit.paper_two_area(), IController(ki=[0.3, 0.2]), Scenario(t_end=1e6, dt=0.01)
        )


def test_horizon_shorter_than_a_step_blames_t_end(tmp_path, capsys):
    # blamed metrics.window before (or ran 0 steps without one)
    p = _case(tmp_path, t_end="1e-300", dt="0.002", extra="\n[metrics]\nwindow = [0.0, 2.0]\n")
    line = _error(capsys, ["simulate", str(p)])
    assert f"{p}: scenario.t_end: t_end = 1e-300 s is shorter than one step" in line


def test_study_case_folder_is_named(tmp_path, capsys):
    p = tmp_path / "study.toml"
    p.write_text(
        '[study]\nname = "s"\ncase = "."\noptimizers = ["ga"]\nruns = 1\nseed = 1\npop = 4\n'
        "iters = 1\n",
        encoding="utf-8",
    )
    line = _error(capsys, ["study", str(p), "--dry-run"])
    assert f"{p}: study.case: case file '.' is a folder, not a case file" in line


def test_read_bounded_reads_at_most_the_limit(tmp_path):
    p = tmp_path / "x.toml"
    p.write_bytes(b"a = 1\n" * 10)
    assert limits.read_bounded(p, limit=60, what="TOML") == b"a = 1\n" * 10
    with pytest.raises(ConfigError, match="larger than the limit"):
        limits.read_bounded(p, limit=59, what="TOML")
    with pytest.raises(ConfigError, match="file not found"):
        limits.read_bounded(tmp_path / "no.toml", limit=60, what="TOML")
