"""``lfckit examples``: list the built-in example case files with their descriptions."""

from __future__ import annotations

import argparse
import textwrap
from pathlib import Path
from typing import Any

__all__ = ["describe", "register"]


def register(subparsers: Any) -> None:
    """Add the ``examples`` command to the ``lfckit`` parser."""
    e = subparsers.add_parser(
        "examples", help="list the built-in example cases and what each one is"
    )
    e.add_argument("--paths", action="store_true", help="print each example's file path too")
    e.set_defaults(func=_cmd_examples)


def describe(path: Path) -> str:
    """An example's ``description`` key, else the first sentence of its leading comment."""
    from lfckit.config.toml import read_toml

    desc = read_toml(path).get("description")
    if isinstance(desc, str) and desc.strip():
        return " ".join(desc.split())
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    text = " ".join(lines)
    # the first sentence: up to a full stop followed by a space (not "e.g. " or "2012. ")
    for k in range(len(text) - 1):
        if text[k] == "." and text[k + 1] == " " and not text[max(0, k - 3) : k].endswith("e.g"):
            return text[: k + 1]
    return text


def _cmd_examples(args: argparse.Namespace) -> int:
    from lfckit.examples import example_names, example_path

    names = example_names()
    width = max(len(n) for n in names) + 2
    for n in names:
        p = example_path(n)
        print(
            textwrap.fill(
                describe(p), 100, initial_indent=f"{n:<{width}}", subsequent_indent=" " * width
            )
        )
        if args.paths:
            print(f"{'':<{width}}{p}")
    print(f"\nuse a name wherever a case file is expected, e.g. `lfckit simulate {names[0]}`")
    return 0
