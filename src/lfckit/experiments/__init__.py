"""Reproduction of the paper (Heidary & Rastegar): Cases 1–6 as data, runs, tables, figures and
the report behind ``lfckit reproduce``.

- :mod:`~lfckit.experiments.paper` — the printed tables (``data/paper_tables.json``), the
  paper's controllers and the cases as frozen data;
- :mod:`~lfckit.experiments.runs` — batched simulations of the cases;
- :mod:`~lfckit.experiments.case1` — the WCA/GA/PSO study (Table 3, Fig. 4) and our tuning;
- :mod:`~lfckit.experiments.tables` — our values beside the paper's, cell by cell;
- :mod:`~lfckit.experiments.facts` — the numbers of the report's prose taken from the specs;
- :mod:`~lfckit.experiments.model` — :class:`Reproduction`, what a run holds and the report
  reads;
- :mod:`~lfckit.experiments.fuzzy_options` — every fuzzy inference option on Case 2;
- :mod:`~lfckit.experiments.figures` — figures;
- :mod:`~lfckit.experiments.report` (with :mod:`~lfckit.experiments.assumptions`,
  :mod:`~lfckit.experiments.prose` for its numbers and :mod:`~lfckit.experiments.html`) — the
  report, which only reads a :class:`Reproduction`;
- :func:`reproduce` — runs everything into one folder (:mod:`~lfckit.experiments.progress`
  shows it) and calls the report.

The paper's numbers have one source, ``data/paper_tables.json``, read through
:mod:`lfckit._paper_data` (which :mod:`lfckit.cdm.presets` uses too).

Importing this package imports neither matplotlib nor the CLI.
"""

from lfckit.experiments.model import Reproduction
from lfckit.experiments.paper import (
    CONTROLLER_ORDER,
    PaperCase,
    paper_cases,
    paper_controllers,
    paper_tables,
    parse_cell,
)
from lfckit.experiments.reproduce import reproduce

__all__ = [
    "CONTROLLER_ORDER",
    "PaperCase",
    "Reproduction",
    "paper_cases",
    "paper_controllers",
    "paper_tables",
    "parse_cell",
    "reproduce",
]
