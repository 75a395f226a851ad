"""The Examples sections of lfckit's docstrings run as doctests (of the installed package).

Collected by module, so a failing example names its module; run by plain ``pytest`` (the
README's test command) with no extra flags, whether lfckit is installed editable or not.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import lfckit

_SKIP_PREFIXES = ("lfckit.cli.__main__",)


def _modules() -> list[str]:
    names = ["lfckit"]
    for info in pkgutil.walk_packages(lfckit.__path__, prefix="lfckit."):
        if not info.name.startswith(_SKIP_PREFIXES):
            names.append(info.name)
    return sorted(names)


def _tests_of(name: str) -> list[doctest.DocTest]:
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    return [t for t in finder.find(module) if t.examples]


MODULES = [m for m in _modules() if _tests_of(m)]


def test_doctests_exist():
    """Guards against a collection that silently finds nothing."""
    n = sum(len(t.examples) for m in MODULES for t in _tests_of(m))
    assert len(MODULES) >= 10, MODULES
    assert n >= 40, n


@pytest.mark.parametrize("name", MODULES)
def test_module_doctests(name: str):
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    failed = 0
    for t in _tests_of(name):
        failed += runner.run(t, out=lambda s: print(s, end="")).failed
    assert failed == 0, f"{failed} doctest example(s) failed in {name} (output above)"
