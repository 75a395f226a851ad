"""A deterministic fuzz corpus: generated broken inputs always end in a clean lfckit outcome.

A seeded generator (``random.Random(SEED)``) mutates a valid case file, its ``[tune]`` table, a
study file, a sweep CSV and a series CSV, and writes raw bytes (bad UTF-8, truncated TOML,
deep nesting, files over the size limit). Mutations: wrong types (strings, booleans, tables
where numbers belong), ``"nan"``/``"inf"`` strings and NaN/inf values, negative and zero
physical values, unknown keys, huge and tiny numbers, deep nesting, wrong list lengths,
missing tables and keys. Each input runs through :func:`lfckit.cli.main` in-process, with a
timeout guard. Every run must end in

* exit 2 and exactly one ``lfckit: error: …`` line on stderr that names the input file
  (warning lines ``lfckit: warning: …`` may precede it), or
* a documented verdict code (0 settled/not settled, 3 diverged, 5 unstable),

never a traceback, another exit code or a hang. The counts (inputs tried, clean errors,
accepted-valid, tracebacks, hangs) are written to ``fuzz_counts.json`` in the test's tmp
folder and printed; "huge" inputs stay small because the size limits are lowered here.
"""

from __future__ import annotations

import copy
import io
import json
import math
import random
import signal
import time
import traceback
import warnings
from collections import Counter
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path
from typing import Any

import pytest
import tomli_w

import lfckit.config.limits as limits
from lfckit.cli import main

pytestmark = pytest.mark.slow

SEED = 15
#: seconds one input may run before it counts as a hang
TIMEOUT = 20.0
#: documented exit codes of an accepted input (lfckit.cli.simulate: verdicts)
VERDICT_CODES = {0, 3, 5}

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
            {"area": 2, "type": "series", "t": [0.0, 1.0, 2.0], "values": [0.0, 0.005, 0.0]},
        ],
        "changes": [{"param": "Tg", "area": 1, "scale": 1.5}],
    },
    "metrics": {"window": [0.0, 2.0], "windows": [[0.0, 1.0]], "settling_band": 1e-5},
}
CDM_CONTROLLER = {
    "type": "cdm",
    "design": "paper",
    "tau": 0.8832,
    "gamma": [25.33, 0.01, 17.62, 9.88, 29.98],
    "kb0": [20.5126, 39.9347],
}
TUNE: dict[str, Any] = {
    "parameters": ["kp", "ki", "kd"],
    "lower": [0.0, 0.0, 0.0],
    "upper": [10.0, 10, 10],
    "objective": "IAE",
    "combine": "sum",
    "dt": 0.01,
    "scenarios": [{"name": "nominal"}, {"name": "slow", "scale": {"Tg": 1.5}}],
}
STUDY: dict[str, Any] = {
    "study": {
        "name": "s",
        "case": "case.toml",
        "optimizers": ["wca", "ga", "pso"],
        "runs": 2,
        "seed": 1,
        "pop": 10,
        "iters": 3,
        "grid": [{"load": 0.01}],
    }
}


def _nested(depth: int) -> Any:
    v: Any = 1.0
    for _ in range(depth):
        v = [v]
    return v


#: values a mutation puts where something else belongs
VALUES: list[Any] = [
    # wrong types
    "x",
    "",
    "0.01",
    True,
    False,
    [],
    [[]],
    {},
    {"a": 1},
    [1, 2, 3],
    [0.0] * 300,
    ["1", "2"],
    "x" * 5000,
    # NaN/inf, as strings and as values
    "nan",
    "inf",
    "-inf",
    "1e400",
    math.nan,
    math.inf,
    -math.inf,
    # negative, zero, huge, tiny
    0,
    -1,
    0.0,
    -0.5,
    -25.0,
    1e308,
    -1e308,
    1e-300,
    10**18,
    99,
    3,
    # deep nesting
    _nested(40),
    # plausible tags
    "pid",
    "cdm",
    "deadzone",
    [1, 1],
    [2, 1],
    [1, 99],
]


def _paths(obj: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix]
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += _paths(v, (*prefix, i))
    return out


def _mutate(doc: Any, rng: random.Random, paths: list[tuple]) -> Any:
    """One random mutation of a copy of ``doc`` at one of ``paths``."""
    doc = copy.deepcopy(doc)
    path = rng.choice(paths)
    op = rng.choice(["set", "set", "set", "delete", "unknown", "duplicate", "truncate", "nest"])
    parent = doc
    try:
        for k in path[:-1]:
            parent = parent[k]
        key = path[-1]
        cur = parent[key]
    except (KeyError, IndexError, TypeError):
        return doc  # an earlier mutation removed it
    if not isinstance(parent, dict | list):
        return doc  # an earlier mutation replaced a table by a string
    if op == "set":
        parent[key] = copy.deepcopy(rng.choice(VALUES))
    elif op == "delete":
        del parent[key]
    elif op == "unknown":
        target = cur if isinstance(cur, dict) else parent
        if isinstance(target, dict):
            target["bogus_key"] = rng.choice(VALUES)
    elif op == "duplicate" and isinstance(cur, list) and cur:
        cur.append(copy.deepcopy(cur[-1]))
    elif op == "truncate" and isinstance(cur, list) and cur:
        cur.pop()
    elif op == "nest":
        parent[key] = [[[[[cur]]]]] if rng.random() < 0.5 else _nested(40)
    return doc


def _toml(doc: Any) -> bytes | None:
    try:
        return tomli_w.dumps(doc).encode("utf-8")
    except (TypeError, ValueError):
        return None  # not representable as TOML (such a file cannot exist)


# --- the generator ----------------------------------------------------------------------------

Input = tuple[dict[str, bytes], list[list[str]]]


def _case_inputs(rng: random.Random, n: int) -> list[Input]:
    out: list[Input] = []
    cdm = {**BASE, "controller": CDM_CONTROLLER}
    paths = [p for p in _paths(BASE) if p]
    cdm_paths = [p for p in _paths(cdm) if p and p[0] == "controller"]
    while len(out) < n:
        base, ps = (cdm, cdm_paths) if rng.random() < 0.25 else (BASE, paths)
        doc = base
        for _ in range(rng.choice([1, 1, 2, 3])):
            doc = _mutate(doc, rng, ps)
        text = _toml(doc)
        if text is not None:
            out.append(({"case.toml": text}, [["simulate", "case.toml"]]))
    return out


def _tune_study_inputs(rng: random.Random, n: int) -> list[Input]:
    out: list[Input] = []
    tpaths = [p for p in _paths({"tune": TUNE}) if p]
    spaths = [p for p in _paths(STUDY) if p]
    while len(out) < n:
        case = _mutate({**BASE, "tune": TUNE}, rng, tpaths) if rng.random() < 0.7 else BASE
        study = _mutate(STUDY, rng, spaths) if rng.random() < 0.7 else STUDY
        c, s = _toml(case), _toml(study)
        if c is not None and s is not None:
            argv = [["tune", "case.toml", "--dry-run"], ["study", "study.toml", "--dry-run"]]
            out.append(({"case.toml": c, "study.toml": s}, argv))
    return out


def _raw_inputs(rng: random.Random, n: int) -> list[Input]:
    valid = _toml(BASE)
    assert valid is not None
    fixed = [
        b"",
        b"   \n",
        b"\xff\xfe\x00",
        b"[system]\npreset = 3\n",
        b"a = " + b"[" * 600 + b"]" * 600 + b"\n",  # RecursionError in the parser before
        b"a = " + b"{b = " * 600 + b"1" + b"}" * 600 + b"\n",
        valid + b"# " + b"x" * (limits.MAX_TOML_BYTES + 10) + b"\n",  # over the size limit
        valid.replace(b'"step"', b'"st\xe9p"'),  # Latin-1, not UTF-8
    ]
    many = copy.deepcopy(BASE)
    many["metrics"]["windows"] = [[0.0, 1.0]] * (limits.MAX_WINDOWS + 1)  # 1.5 GB before
    fixed.append(tomli_w.dumps(many).encode())
    out: list[Input] = [({"case.toml": b}, [["simulate", "case.toml"]]) for b in fixed]
    while len(out) < n:
        kind = rng.choice(["cut", "byte", "junk"])
        if kind == "cut":
            raw = valid[: rng.randrange(len(valid))]
        elif kind == "byte":
            i = rng.randrange(len(valid))
            raw = valid[:i] + bytes([rng.choice([0x00, 0x80, 0xFF, 0xC3, ord("["), ord('"')])])
            raw += valid[i + 1 :]
        else:
            raw = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200)))
        out.append(({"case.toml": raw}, [["simulate", "case.toml"]]))
    return out


def _sweep_inputs(rng: random.Random, n: int) -> list[Input]:
    names = ["kp1", "ki2", "kd1", "Tg2", "kp3", "zz1", "kp", "Tt1", "kp1", "", "gamma[9]"]
    cells = ["1.0", "nan", "inf", "-1", "0", "x", "", "1e400", "1e308", '"2"']
    case = _toml(BASE)
    assert case is not None
    out: list[Input] = []
    while len(out) < n:
        head = [rng.choice(names) for _ in range(rng.randint(1, 4))]
        rows = [",".join(head)]
        for _ in range(rng.randint(0, 3)):
            rows.append(",".join(rng.choice(cells) for _ in range(rng.randint(0, len(head) + 1))))
        sweep = ("\n".join(rows) + "\n").encode()
        argv = [["simulate", "case.toml", "--sweep", "sweep.csv"]]
        out.append(({"case.toml": case, "sweep.csv": sweep}, argv))
    return out


def _series_inputs(rng: random.Random, n: int) -> list[Input]:
    fixed = [
        b"0,0\n1,0.01\n2,0.01\n",  # no header: its first row was swallowed before
        b"t,value,other\n0,0,5\n1,0.01,5\n",  # extra column: ignored before
        b"t,value\n0," + b"1" * 200_000 + b"\n",  # _csv.Error before
        b"t,value\n0,nan\n",
        b"t,value\n0,0\n2,0\n1,0\n",
        b"t,value\n",
        b"t,value\n0,\xff\n",
        b't,value\n0,"0\x00"\n',
    ]
    good = [b"t,value", b"0,0", b"0.5,0.01", b"1,0.01", b"2,0"]
    out: list[Input] = []
    files = ["s.csv"] * (n - 3) + ["/dev/zero", "folder", "missing.csv"]
    for k, name in enumerate(files):
        if k < len(fixed):
            csv = fixed[k]
        else:
            rows = list(good)
            for _ in range(rng.randint(1, 3)):
                i = rng.randrange(len(rows))
                rows[i] = rng.choice([b"", b"x,y", b"1", b"1,2,3", b"inf,1", b"-1,0", b"1e400,0"])
            csv = b"\n".join(rows) + b"\n"
        doc = copy.deepcopy(BASE)
        doc["scenario"]["loads"].append({"area": 2, "type": "series", "file": name})
        text = _toml(doc)
        assert text is not None
        out.append(({"case.toml": text, "s.csv": csv}, [["simulate", "case.toml"]]))
    return out


GENERATORS = {
    "case": (_case_inputs, 800),
    "tune_study": (_tune_study_inputs, 150),
    "raw": (_raw_inputs, 120),
    "sweep": (_sweep_inputs, 80),
    "series": (_series_inputs, 40),
}


# --- running one input ------------------------------------------------------------------------


class _Hang(BaseException):
    """Raised by the timer: the input ran longer than TIMEOUT."""


def _alarm(signum, frame):
    raise _Hang


def _run(argv: list[str], names: list[str]) -> tuple[str, str]:
    """Run the CLI in-process; classify the outcome as clean_error, accepted, traceback,
    unclean_error or hang (with the detail of anything but the first two)."""
    out, err = io.StringIO(), io.StringIO()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, TIMEOUT)
    try:
        with redirect_stdout(out), redirect_stderr(err), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            code = main(argv)
    except _Hang:
        return "hang", " ".join(argv)
    except BaseException:  # a traceback the user would see
        return "traceback", traceback.format_exc(limit=-3)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    text = err.getvalue()
    if "Traceback" in text:
        return "traceback", text
    lines = text.strip().splitlines()
    if code == 2:
        errors = [ln for ln in lines if ln.startswith("lfckit: error: ")]
        others = [ln for ln in lines if not ln.startswith(("lfckit: error: ", "lfckit: warning:"))]
        if len(errors) == 1 and not others and any(nm in errors[0] for nm in names):
            return "clean_error", ""
        return "unclean_error", text
    if code in VERDICT_CODES:
        return "accepted", ""
    return "traceback", f"exit {code}: {text}"


@pytest.fixture
def small_limits(monkeypatch):
    """Valid-but-huge horizons are refused sooner and 'huge' files stay small."""
    monkeypatch.setattr(limits, "MAX_STEPS", 20_000)
    monkeypatch.setattr(limits, "MAX_MEMBER_STEPS", 200_000)
    monkeypatch.setattr(limits, "MAX_TOML_BYTES", 64 * 1024)
    monkeypatch.setattr(limits, "MAX_CSV_BYTES", 1024 * 1024)


def test_fuzz_corpus(tmp_path, monkeypatch, small_limits):
    rng = random.Random(SEED)
    counts: dict[str, Counter] = {}
    problems: list[str] = []
    seconds: dict[str, float] = {}
    for kind, (gen, n) in GENERATORS.items():
        c = counts[kind] = Counter()
        t0 = time.perf_counter()
        for k, (files, argvs) in enumerate(gen(rng, n)):
            d = tmp_path / f"{kind}{k}"
            d.mkdir()
            (d / "folder").mkdir()
            for name, data in files.items():
                (d / name).write_bytes(data)
            monkeypatch.chdir(d)
            for argv in argvs:
                names = [*files, "/dev/zero", "folder", "missing.csv"]
                outcome, detail = _run(argv, names)
                c["inputs"] += 1
                c[outcome] += 1
                if detail:
                    problems.append(f"{kind}{k} {argv}: {detail}")
        seconds[kind] = round(time.perf_counter() - t0, 1)
    monkeypatch.chdir(tmp_path)
    total = sum(counts.values(), Counter())
    keys = ("inputs", "clean_error", "accepted", "traceback", "unclean_error", "hang")
    summary: dict[str, Any] = {
        kind: {k: c[k] for k in keys} for kind, c in {**counts, "total": total}.items()
    }
    summary["seconds"] = seconds
    Path(tmp_path / "fuzz_counts.json").write_text(json.dumps(summary, indent=2))
    (tmp_path / "fuzz_problems.txt").write_text("\n".join(problems))
    print(json.dumps(summary, indent=2))
    assert not problems, "\n".join(problems[:10])
    assert total["traceback"] == 0 and total["hang"] == 0 and total["unclean_error"] == 0
    assert total["inputs"] == total["clean_error"] + total["accepted"]
    expected = sum(n * (2 if kind == "tune_study" else 1) for kind, (_, n) in GENERATORS.items())
    assert total["inputs"] == expected
    # the corpus is broken on purpose: most inputs are refused, a few stay valid
    assert total["clean_error"] > 0.6 * total["inputs"] and total["accepted"] > 0
