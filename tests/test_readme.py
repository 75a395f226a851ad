"""Every Python block of the README runs as written, and prints what the README says.

A fenced ``python`` block is executed (blocks share one namespace, in order, in a temporary
working directory). When the next fenced block is a ``text`` block, it is the block's expected
standard output and must match exactly (trailing spaces ignored). A ``toml`` block holding a
``[system]`` table must load as a case file.
"""

from __future__ import annotations

import contextlib
import io
import re
import tomllib
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
FENCE = re.compile(r"^```(\w*)\s*$")


def _blocks(text: str) -> list[tuple[str, str, int]]:
    out, lang, buf, start = [], None, [], 0
    for n, line in enumerate(text.splitlines(), 1):
        m = FENCE.match(line)
        if m and lang is None:
            lang, buf, start = m.group(1) or "", [], n
        elif line.strip() == "```" and lang is not None:
            out.append((lang, "\n".join(buf) + "\n", start))
            lang = None
        elif lang is not None:
            buf.append(line)
    assert lang is None, f"README.md: unclosed code fence opened at line {start}"
    return out


BLOCKS = _blocks(README.read_text(encoding="utf-8"))


def _norm(s: str) -> str:
    return "\n".join(line.rstrip() for line in s.strip().splitlines())


def test_readme_has_python_blocks():
    assert sum(lang == "python" for lang, _, _ in BLOCKS) >= 2


def test_readme_python_blocks_run_and_print_as_shown(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ns: dict = {"__name__": "__readme__"}
    checked = 0
    for k, (lang, code, line) in enumerate(BLOCKS):
        if lang != "python":
            continue
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            try:
                exec(compile(code, f"README.md:{line}", "exec", dont_inherit=True), ns)
            except Exception as exc:  # pragma: no cover - the failure message is the point
                pytest.fail(f"README.md python block at line {line} raised {exc!r}")
        nxt = BLOCKS[k + 1] if k + 1 < len(BLOCKS) else None
        if nxt is not None and nxt[0] == "text":
            assert _norm(buf.getvalue()) == _norm(nxt[1]), (
                f"README.md python block at line {line}: printed\n{buf.getvalue()}\n"
                f"but the README shows (line {nxt[2]})\n{nxt[1]}"
            )
            checked += 1
    assert checked >= 1, "no python block of the README has its output shown and checked"


def test_readme_case_blocks_load():
    from lfckit.config.case import case_from_dict

    n = 0
    for lang, code, line in BLOCKS:
        if lang == "toml" and "[system]" in code:
            case_from_dict(tomllib.loads(code), source=f"README.md:{line}")
            n += 1
    assert n >= 1


def test_readme_limits_table_matches_lfckit_config_limits():
    """The README's Limits table states the values of lfckit.config.limits."""
    from lfckit.config import limits

    text = README.read_text(encoding="utf-8")
    sec = text[text.index("### Limits") :]
    rows = re.findall(r"^\| `(MAX_[A-Z_]+)`[^|]*\| ([^|]+) \|$", sec, flags=re.M)
    assert len(rows) >= 12
    mib = {"MiB": 2**20}
    for name, shown in rows:
        value = getattr(limits, name)
        first = shown.split("(")[0].strip()
        num, _, unit = first.partition(" ")
        if unit in mib:
            got = float(num) * mib[unit]
        else:
            got = float(num.replace(",", ""))
        assert got == value, f"README says {name} = {shown}, lfckit.config.limits has {value}"
