"""The paper's Table 3 from a study: the statistics of the final J per optimizer, paper labels.

A study computes the generic per-group statistics
(:meth:`lfckit.studies.StudyResult.statistics`); this module gives them the paper's shape:
rows named as the paper names the optimizers (``GA``, ``PSO``, ``WCA``) and, for
:func:`table3_frame`, the paper's columns with its printed labels (read from
``data/paper_tables.json``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from lfckit._paper_data import paper_tables

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from lfckit.studies import StudyResult

__all__ = ["TABLE3_STATS", "optimizer_label", "table3", "table3_frame"]

#: the statistics of each row of :func:`table3` (the paper prints min, max, mean and std)
TABLE3_STATS = ("min", "max", "mean", "std", "median", "runs", "mean_time_s")


def optimizer_label(name: str) -> str:
    """The paper's name of an optimizer: ``"wca"`` -> ``"WCA"``."""
    return name.upper()


def table3(study: StudyResult) -> dict[str, dict[str, float]]:
    """Table 3 of a study without a grid, as ``{label: {statistic: value}}``.

    Parameters
    ----------
    study : StudyResult

    Returns
    -------
    dict
        ``{"GA" | "PSO" | "WCA" | ...: {"min", "max", "mean", "std", "median", "runs",
        "mean_time_s"}}`` (J is dimensionless, ``mean_time_s`` in s), in the study's
        optimizer order; optimizers without a finished run are absent.

    Raises
    ------
    ValueError
        The study has a grid (Table 3 has one row per optimizer).
    """
    if study.spec.grid is not None:
        raise ValueError("Table 3 has one row per optimizer; this study has a grid")
    return {
        optimizer_label(row["optimizer"]): {k: float(row[k]) for k in TABLE3_STATS}
        for row in study.statistics().to_dict("records")
    }


def table3_frame(study: StudyResult) -> pd.DataFrame:
    """Table 3 as the paper prints it: one row per optimizer, its columns and labels.

    Returns
    -------
    pandas.DataFrame
        Index: optimizer labels; columns: the paper's labels (``Min, Max, Average, Standard
        deviation``) of the statistics ``min, max, mean, std``.
    """
    import pandas as pd

    spec: dict[str, Any] = paper_tables()["tables"]["3"]
    rows = table3(study)
    data = {
        label: [rows[opt][col] for opt in rows]
        for col, label in zip(spec["columns"], spec["labels"], strict=True)
    }
    return pd.DataFrame(data, index=pd.Index(list(rows), name="optimizer"))
