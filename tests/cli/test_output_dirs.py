"""An unusable output folder is refused before any long computation starts."""

from __future__ import annotations

import pytest

from lfckit.cli import main

COMMANDS = [
    ["tune", "paper-tune-pid", "--pop", "8", "--iters", "2"],
    ["reproduce", "--quick", "--case", "2"],
]


@pytest.mark.parametrize("cmd", COMMANDS, ids=["tune", "reproduce"])
def test_output_is_a_file(tmp_path, capsys, cmd):
    f = tmp_path / "a-file"
    f.write_text("x", encoding="utf-8")
    assert main([*cmd, "--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert "not a folder" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("cmd", COMMANDS, ids=["tune", "reproduce"])
def test_output_cannot_be_created(capsys, cmd):
    # /proc refuses new folders even for root: a read-only place
    assert main([*cmd, "--out", "/proc/lfckit-cannot-write/out"]) == 2
    err = capsys.readouterr().err
    assert "cannot write" in err and "Traceback" not in err
