"""``lfckit examples``: list the built-in example case files."""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add the ``examples`` command to the ``lfckit`` parser."""
    e = subparsers.add_parser("examples", help="list the built-in example cases")
    e.set_defaults(func=_cmd_examples)


def _cmd_examples(args: argparse.Namespace) -> int:
    from lfckit.examples import example_names, example_path

    for n in example_names():
        print(f"{n:<28} {example_path(n)}")
    return 0
