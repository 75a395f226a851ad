"""A study's runs: :class:`RunTask`, their enumeration and seeds, and the study's hash.

Seeds
-----
One child of ``numpy.random.SeedSequence(spec.seed)`` per **run index**, shared by every
optimizer and grid point: run ``k`` of any optimizer uses
``SeedSequence(spec.seed, spawn_key=(k,))``, which is ``SeedSequence(spec.seed).spawn(n)[k]`` for
any ``n > k``. These are common random numbers: run ``k`` of GA, PSO and WCA starts from the same
random stream (the fair comparison), adding an optimizer or a grid point changes no other run,
and raising ``runs`` keeps the seeds of the existing runs. Each run file records ``entropy``
and ``spawn_key``, so one run is reproduced alone with :meth:`RunTask.seed_sequence`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from lfckit.studies.spec import StudySpec

__all__ = ["SEED_SCHEME", "STUDY_FORMAT", "RunTask", "file_digest", "make_tasks", "spec_hash"]

#: format tag of ``study.json`` (and part of every study's hash)
STUDY_FORMAT = "lfckit.study/1"
#: the seed scheme in words, stored in ``study.json``
SEED_SCHEME = (
    "run k of every optimizer and grid point uses "
    "numpy.random.SeedSequence(seed, spawn_key=(k,)) == SeedSequence(seed).spawn(n)[k]"
)


def _canonical_json(obj: Any) -> str:
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


def spec_hash(spec: StudySpec, extra: Any = None) -> str:
    """Stable SHA-256 of a study: its spec plus whatever ``extra`` identifies (JSON values).

    Parameters
    ----------
    spec : StudySpec
    extra : JSON value, optional
        What else fixes the results, e.g. the contents hash of the case file
        (:func:`file_digest`) and the problem's version.

    Returns
    -------
    str
        64 hex digits. Key order, tuples vs lists and fields left at their defaults do not
        change it; the case path is hashed as written, not as resolved.
    """
    payload = {"format": STUDY_FORMAT, "spec": spec.to_json(), "extra": extra}
    return hashlib.sha256(_canonical_json(payload).encode("utf-8")).hexdigest()


def file_digest(path: str | os.PathLike[str]) -> str:
    """SHA-256 of a file's bytes, as ``"sha256:<hex>"`` (for ``extra`` of :func:`spec_hash`)."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return f"sha256:{digest.hexdigest()}"


@dataclasses.dataclass(frozen=True)
class RunTask:
    """One tuning run: what ``run_fn`` receives.

    Attributes
    ----------
    index : int
        Position in the study's task order (grid point, optimizer, run).
    task_id : str
        ``"<optimizer>/run_<k>"`` or ``"<optimizer>/run_<k>_g<j>"``.
    optimizer : str
        Optimizer name.
    run : int
        Run index ``k`` (from 0).
    grid_index : int or None
        Grid point ``j`` (from 0), None without a grid.
    overrides : dict
        The grid point's overrides (empty without a grid).
    case : str
        Absolute path of the case file.
    pop, iters : int
        Population size and iterations.
    options : dict
        The optimizer's options from the spec.
    entropy : int
        Root seed.
    spawn_key : tuple of int
        ``(k,)``; the run's seed is ``SeedSequence(entropy, spawn_key=spawn_key)``.
    spec_hash : str
        Hash of the study the run belongs to.
    study : str
        Study name.
    """

    index: int
    task_id: str
    optimizer: str
    run: int
    grid_index: int | None
    overrides: Mapping[str, Any]
    case: str
    pop: int
    iters: int
    options: Mapping[str, Any]
    entropy: int
    spawn_key: tuple[int, ...]
    spec_hash: str = ""
    study: str = ""

    @property
    def relpath(self) -> str:
        """Path of the run file inside the study folder."""
        suffix = "" if self.grid_index is None else f"_g{self.grid_index}"
        return f"runs/{self.optimizer}/run_{self.run}{suffix}.json"

    def seed_sequence(self) -> np.random.SeedSequence:
        """A fresh ``SeedSequence`` of this run (pass it as ``rng=`` to an optimizer)."""
        return np.random.SeedSequence(self.entropy, spawn_key=self.spawn_key)

    def rng(self) -> np.random.Generator:
        """``numpy.random.default_rng(self.seed_sequence())``."""
        return np.random.default_rng(self.seed_sequence())


def make_tasks(spec: StudySpec, spec_hash: str = "") -> list[RunTask]:
    """Enumerate a study's runs: for each grid point, for each optimizer, for each run index.

    Parameters
    ----------
    spec : StudySpec
    spec_hash : str, optional
        Stored in each task (and so in each run file).

    Returns
    -------
    list of RunTask
        Deterministic order; seeds per the module notes (one child per run index).
    """
    points: list[tuple[int | None, Mapping[str, Any]]]
    points = [(None, {})] if spec.grid is None else list(enumerate(spec.grid))
    case = str(spec.case_path())
    tasks = []
    for j, overrides in points:
        for optimizer in spec.optimizers:
            for k in range(spec.runs):
                suffix = "" if j is None else f"_g{j}"
                tasks.append(
                    RunTask(
                        index=len(tasks),
                        task_id=f"{optimizer}/run_{k}{suffix}",
                        optimizer=optimizer,
                        run=k,
                        grid_index=j,
                        overrides=dict(overrides),
                        case=case,
                        pop=spec.pop,
                        iters=spec.iters,
                        options=dict(spec.options.get(optimizer, {})),
                        entropy=spec.seed,
                        spawn_key=(k,),
                        spec_hash=spec_hash,
                        study=spec.name,
                    )
                )
    return tasks
