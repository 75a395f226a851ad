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


# --- output files (--plot, --csv, --diagram, --export): refused before any computation ---

FILE_OPTIONS = [
    (["simulate", "paper-case2-pid"], "--plot", "png"),
    (["simulate", "paper-case2-pid"], "--csv", "csv"),
    (["analyze", "paper-case2-pid"], "--plot", "png"),
    (["analyze", "paper-case2-pid"], "--export", "npz"),
    (["cdm", "check", "--poly", "1 2 3 4"], "--diagram", "png"),
    (
        ["cdm", "design", "--tau", "2", "--gamma", "2.5 2 2 2 2", "--kb0", "0.5"],
        "--diagram",
        "png",
    ),
]
IDS = ["simulate-plot", "simulate-csv", "analyze-plot", "analyze-export", "check", "design"]


def _bad_paths(tmp_path, ext):
    afile = tmp_path / "a-file"
    afile.write_text("x", encoding="utf-8")
    (tmp_path / "a-folder.png").mkdir()
    return {
        "read-only folder": ("/proc/out." + ext, "cannot write"),
        "missing folder": (str(tmp_path / "no" / "such" / f"out.{ext}"), "does not exist"),
        "file as folder": (str(afile / f"out.{ext}"), "is not a folder"),
        "unknown format": (str(tmp_path / "x.jpgg"), "unknown format 'jpgg'"),
        "a folder": (str(tmp_path / "a-folder.png"), "is a folder"),
    }


@pytest.mark.parametrize(("cmd", "opt", "ext"), FILE_OPTIONS, ids=IDS)
def test_bad_output_file_refused_before_work(tmp_path, capsys, monkeypatch, cmd, opt, ext):
    # fails before the fix: each gave a traceback after the simulation/design had run
    import lfckit
    import lfckit.analysis
    import lfckit.cdm

    def boom(*a, **k):
        raise AssertionError("the computation ran before the output path was checked")

    monkeypatch.setattr(lfckit, "simulate", boom)
    monkeypatch.setattr(lfckit.analysis, "linearize", boom)
    monkeypatch.setattr(lfckit.cdm, "lipatov_check", boom)
    monkeypatch.setattr(lfckit.cdm, "paper_cdm_opt_design", boom)
    for what, (path, expect) in _bad_paths(tmp_path, ext).items():
        if what == "unknown format" and opt == "--csv":
            path, expect = str(tmp_path / "x.cvs"), "unknown format 'cvs'"
        if what == "unknown format" and opt == "--export":
            path, expect = str(tmp_path / "x.mat"), "unknown format 'mat'"
        if what == "a folder" and opt != "--plot":
            continue
        assert main([*cmd, opt, path]) == 2, what
        out = capsys.readouterr()
        assert out.out == "", what
        assert expect in out.err and opt in out.err, (what, out.err)
        assert len(out.err.strip().splitlines()) == 1 and "Traceback" not in out.err


def test_check_output_file_accepts_and_leaves_nothing(tmp_path):
    from lfckit._io import check_output_file, image_formats

    assert {"png", "pdf", "svg"} <= set(image_formats())
    p = check_output_file(tmp_path / "fig.PDF", kinds=image_formats(), field="--plot")
    assert p == tmp_path / "fig.PDF"
    check_output_file(tmp_path / "noext", kinds=image_formats())  # written as kinds[0]
    assert list(tmp_path.iterdir()) == []  # the probe is removed, the file not created


def test_diagram_keeps_its_format_per_area(tmp_path, capsys):
    # before: x.svg became x.svg_area1.png
    out = tmp_path / "d.svg"
    code = main(
        ["cdm", "design", "--tau", "2", "--gamma", "2.5 2 2 2 2", "--kb0", "0.5", "--json",
         "--diagram", str(out)]
    )  # fmt: skip
    assert code == 0, capsys.readouterr().err
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["d_area1.svg", "d_area2.svg"]
    assert (tmp_path / "d_area1.svg").read_text(encoding="utf-8").lstrip().startswith("<?xml")


@pytest.mark.parametrize(("cmd", "opt", "ext"), FILE_OPTIONS, ids=IDS)
def test_full_disk_while_writing_is_a_clean_error(tmp_path, capsys, monkeypatch, cmd, opt, ext):
    # the probe passes, then the disk fills while the output is written (fsync fails):
    # before, a traceback; now one line, and no file or temporary file left behind
    import errno
    import os

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    out = tmp_path / f"out.{ext}"
    assert main([*cmd, opt, str(out)]) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and opt in err
    assert len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
