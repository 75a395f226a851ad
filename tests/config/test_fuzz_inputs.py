"""Generated bad input: mutated case and sweep files always end in a clean lfckit error.

Every mutated file either runs (exit 0, or 3 for a diverged simulation) or ends with exit code 2
and one line ``lfckit: error: …`` — never a traceback, a crash or a hang.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lfckit.sim.simulate as _sim
from lfckit.cli import main

BASE: dict[str, Any] = {
    "system": {
        "areas": [
            {
                "D": 0.015,
                "M": 0.1667,
                "R": 3.0,
                "Tg": 0.08,
                "Tt": 0.4,
                "grc": {"rate": 0.1},
                "gdb": {"model": "deadzone", "width": 0.001},
            },
            {"D": 0.016, "two_H": 0.2017, "R": 2.73, "Tg": 0.06, "Tt": 0.44},
        ],
        "tie_lines": [{"between": [1, 2], "T": 0.2}],
    },
    "controller": {"type": "pid", "kp": [3.9, 4.4], "ki": [9.0, 8.1], "kd": [2.9, 1.1], "n": 100.0},
    "scenario": {
        "t_end": 2.0,
        "dt": 0.01,
        "loads": [
            {"area": 1, "type": "step", "size": 0.01, "at": 0.5},
            {"area": 2, "type": "random", "low": -0.01, "high": 0.01, "hold": 0.5, "seed": 1},
            {
                "area": 1,
                "type": "wind",
                "mean": 0.01,
                "turbulence": 0.002,
                "gust_rate": 0.5,
                "gust_amplitude": 0.005,
                "gust_duration": 0.5,
                "sample": 0.1,
                "seed": 3,
            },
            {
                "area": 2,
                "type": "pv",
                "level": 0.01,
                "cloud_rate": 0.5,
                "duration_min": 0.2,
                "duration_max": 1.0,
                "edge": 0.1,
                "seed": 4,
            },
        ],
        "changes": [{"param": "Tg", "area": 1, "scale": 1.5}],
    },
    "metrics": {"window": [0.0, 2.0], "settling_band": 1e-5},
}

WEIRD = st.one_of(
    st.sampled_from(
        [
            0,
            -1,
            0.0,
            -0.5,
            math.nan,
            math.inf,
            -math.inf,
            1e308,
            -1e308,
            10**30,
            "x",
            "",
            True,
            False,
            [],
            [[]],
            {},
            {"a": 1},
            [1, 2, 3],
            [0.0] * 300,
            99,
            -99,
            3,
            [1, 1],
            [2, 1],
            [1, 99],
            "pid",
            "deadzone",
        ]
    ),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.text(max_size=5),
    st.lists(st.floats(-1e3, 1e3), max_size=6),
)


def _paths(obj: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix]
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += _paths(v, (*prefix, i))
    return out


PATHS = [p for p in _paths(BASE) if p]


@pytest.fixture(autouse=True)
def _small_horizons(monkeypatch):
    """Valid-but-huge horizons are refused sooner here (the refusal path is what is tested)."""
    monkeypatch.setattr(_sim, "MAX_STEPS", 20_000)
    monkeypatch.setattr(_sim, "MAX_MEMBER_STEPS", 200_000)


def _mutate(doc: dict, path: tuple, op: str, value: Any) -> dict:
    doc = copy.deepcopy(doc)
    parent = doc
    for k in path[:-1]:
        parent = parent[k]
    key = path[-1]
    if op == "delete":
        del parent[key]
    elif op == "set":
        parent[key] = value
    elif op == "unknown" and isinstance(parent, dict):
        parent["bogus_key"] = value
    elif op == "duplicate" and isinstance(parent, list):
        parent.append(copy.deepcopy(parent[key]))
    return doc


def _check(code: int, err: str) -> None:
    assert "Traceback" not in err
    assert code in (0, 2, 3), (code, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("lfckit: error: "), err


@settings(
    max_examples=1000,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    path=st.sampled_from(PATHS),
    op=st.sampled_from(["delete", "set", "set", "unknown", "duplicate"]),
    value=WEIRD,
    second=st.sampled_from(PATHS),
    value2=WEIRD,
)
def test_mutated_case_files(tmp_path_factory, capsys, path, op, value, second, value2):
    doc = _mutate(BASE, path, op, value)
    try:
        doc = _mutate(doc, second, "set", value2)
    except (KeyError, IndexError, TypeError):
        pass
    try:
        text = tomli_w.dumps(doc)
    except (TypeError, ValueError):
        return  # not representable as TOML (the file could not exist)
    p = tmp_path_factory.mktemp("case") / "case.toml"
    p.write_text(text, encoding="utf-8")
    code = main(["simulate", str(p)])
    _check(code, capsys.readouterr().err)


@settings(
    max_examples=200,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    raw=st.one_of(
        st.binary(max_size=200),
        st.sampled_from(
            [b"", b"\xff\xfe\x00", b"[system]\npreset = 3\n", tomli_w.dumps(BASE).encode()[:150]]
        ),
    )
)
def test_raw_bytes(tmp_path_factory, capsys, raw):
    p = tmp_path_factory.mktemp("raw") / "case.toml"
    p.write_bytes(raw)
    code = main(["simulate", str(p)])
    _check(code, capsys.readouterr().err)


@settings(
    max_examples=200,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    header=st.lists(
        st.sampled_from(["kp1", "ki2", "kd1", "Tg2", "kp3", "zz1", "kp", "Tt1", "kp1", ""]),
        min_size=1,
        max_size=4,
    ),
    cells=st.lists(
        st.sampled_from(["1.0", "nan", "inf", "-1", "0", "x", "", "1e400"]), min_size=0, max_size=8
    ),
)
def test_mutated_sweep_files(tmp_path_factory, capsys, header, cells):
    d = tmp_path_factory.mktemp("sweep")
    case = d / "case.toml"
    case.write_text(tomli_w.dumps(BASE), encoding="utf-8")
    n = len(header)
    rows = [",".join(header)] + [",".join(cells[i : i + n]) for i in range(0, len(cells), n)]
    sw = d / "sweep.csv"
    sw.write_text("\n".join(rows) + "\n", encoding="utf-8")
    code = main(["simulate", str(case), "--sweep", str(sw)])
    _check(code, capsys.readouterr().err)


TUNE_BASE: dict[str, Any] = {
    **BASE,
    "tune": {
        "parameters": ["kp", "ki", "kd"],
        "lower": [0.0, 0.0, 0.0],
        "upper": [10.0, 10, 10],
        "objective": "IAE",
        "combine": "sum",
        "dt": 0.01,
        "scenarios": [{"name": "nominal"}, {"name": "slow", "scale": {"Tg": 1.5}}],
    },
}
STUDY_BASE: dict[str, Any] = {
    "study": {
        "name": "s",
        "case": "case.toml",
        "optimizers": ["wca", "ga", "pso"],
        "runs": 2,
        "seed": 1,
        "pop": 10,
        "iters": 3,
    }
}
TUNE_PATHS = [p for p in _paths(TUNE_BASE) if p and p[0] == "tune"]
STUDY_PATHS = [p for p in _paths(STUDY_BASE) if p]


@settings(
    max_examples=500,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    path=st.sampled_from(TUNE_PATHS),
    op=st.sampled_from(["delete", "set", "unknown", "duplicate"]),
    value=WEIRD,
    spath=st.sampled_from(STUDY_PATHS),
    sop=st.sampled_from(["set", "delete", "unknown", "keep"]),
    svalue=WEIRD,
)
def test_mutated_tune_and_study_files(
    tmp_path_factory, capsys, path, op, value, spath, sop, svalue
):
    d = tmp_path_factory.mktemp("study")
    try:
        case_text = tomli_w.dumps(_mutate(TUNE_BASE, path, op, value))
        study_doc = STUDY_BASE if sop == "keep" else _mutate(STUDY_BASE, spath, sop, svalue)
        study_text = tomli_w.dumps(study_doc)
    except (TypeError, ValueError):
        return
    (d / "case.toml").write_text(case_text, encoding="utf-8")
    (d / "study.toml").write_text(study_text, encoding="utf-8")
    code = main(["tune", str(d / "case.toml"), "--dry-run"])
    _check(code, capsys.readouterr().err)
    code = main(["study", str(d / "study.toml"), "--dry-run"])
    _check(code, capsys.readouterr().err)
