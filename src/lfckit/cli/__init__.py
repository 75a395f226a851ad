"""The ``lfckit`` command line: one thin module per command over the library."""

from lfckit.cli.main import main

__all__ = ["main"]
