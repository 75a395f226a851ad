"""Input files and their grammar.

:mod:`~lfckit.config.case` (case files), :mod:`~lfckit.config.sweep` (sweep files),
:mod:`~lfckit.config.address` (the one parameter-address grammar),
:mod:`~lfckit.config.errors` (the one pydantic-error translator), :mod:`~lfckit.config.toml`.
"""
