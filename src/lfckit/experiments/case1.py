"""Case 1: lfckit's own WCA / GA / PSO study (the paper's Table 3 and Fig. 4) and the tuned
controllers of the "our tuning" column.

Three studies run through :func:`lfckit.studies.run_study` with
:func:`lfckit.tuning.tune.tune_run` on the shipped case files, sharing one executor:

``cdm-opt``  ``paper-tune-cdm-opt.toml``, optimizers GA, PSO, WCA × ``runs`` (Table 3)
``pid``      ``paper-tune-pid.toml``, one WCA run
``fuzzy``    ``paper-tune-fuzzy.toml``, one WCA run

Full: 10 runs × pop 50 × 50 iterations (the paper's Appendix A.3); ``quick``: the same cases
with 2 runs, pop 10, 4 iterations (a smoke test of the whole pipeline, not a result).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lfckit.errors import ConfigError
from lfckit.experiments.table3 import table3

__all__ = ["Case1Result", "case1_specs", "penalty_stats", "run_case1", "tuned_controllers"]

#: root seed of the Case 1 studies (run k of every optimizer uses SeedSequence(SEED, (k,)))
SEED = 2024
FULL = {"runs": 10, "pop": 50, "iters": 50}
QUICK = {"runs": 2, "pop": 10, "iters": 4}
_FILES = {"cdm-opt": "paper-tune-cdm-opt", "pid": "paper-tune-pid", "fuzzy": "paper-tune-fuzzy"}
_OPTIMIZERS = {"cdm-opt": ("ga", "pso", "wca"), "pid": ("wca",), "fuzzy": ("wca",)}


def case1_specs(*, quick: bool = False) -> dict[str, Any]:
    """The three :class:`~lfckit.studies.StudySpec` of Case 1 (``cdm-opt``, ``pid``,
    ``fuzzy``); only ``cdm-opt`` has several runs per optimizer."""
    from lfckit.examples import example_path
    from lfckit.studies import StudySpec

    budget = QUICK if quick else FULL
    out = {}
    for key, name in _FILES.items():
        try:
            path = example_path(name)
        except ConfigError:
            continue  # that case file is not shipped (yet): no study for it
        out[key] = StudySpec(
            name=f"case1-{key}{'-quick' if quick else ''}",
            case=str(path),
            optimizers=_OPTIMIZERS[key],
            runs=budget["runs"] if key == "cdm-opt" else 1,
            seed=SEED,
            pop=budget["pop"],
            iters=budget["iters"],
        )
    return out


@dataclass(frozen=True)
class Case1Result:
    """The finished studies of Case 1.

    Attributes
    ----------
    studies : dict of str to StudyResult
        ``cdm-opt``, ``pid``, ``fuzzy`` (those whose case file exists).
    quick : bool
    paper_optimum_J : float
        J of the paper's own CDM-OPT (Table 2) on the same tuning problem (dt of the problem).
    """

    studies: dict[str, Any]
    quick: bool
    paper_optimum_J: float = math.nan
    elapsed_s: float = 0.0
    notes: tuple[str, ...] = ()
    problems: dict[str, Any] = field(default_factory=dict)

    def table3(self) -> dict[str, dict[str, float]]:
        """Our Table 3: ``{"GA" | "PSO" | "WCA": {"min", "max", "mean", "std", "runs",
        "mean_time_s"}}``."""
        st = self.studies.get("cdm-opt")
        if st is None:
            return {}
        return table3(st)


def penalty_stats(study: Any) -> dict[str, dict[str, float]]:
    """Per optimizer: runs whose final J is a failure penalty (no stable candidate ever
    found), and the share of evaluations that were penalised (design impossible or
    diverged), read from the run files.

    Returns
    -------
    dict
        ``{optimizer: {"runs", "runs_at_penalty", "penalized_share"}}``.
    """
    import json

    out: dict[str, dict[str, float]] = {}
    for rec in study.records:
        d = out.setdefault(
            rec.optimizer.upper(), {"runs": 0, "runs_at_penalty": 0, "_pen": 0, "_nfev": 0}
        )
        d["runs"] += 1
        d["runs_at_penalty"] += rec.fun >= 1e3
        try:
            doc = json.loads((Path(study.out_dir) / rec.path).read_text(encoding="utf-8"))
            d["_pen"] += int(doc.get("details", {}).get("n_penalized") or 0)
        except (OSError, ValueError, TypeError):
            pass
        d["_nfev"] += rec.nfev or 0
    for d in out.values():
        pen, nfev = d.pop("_pen"), d.pop("_nfev")
        d["penalized_share"] = pen / nfev if nfev else math.nan
    return out


def run_case1(
    out_dir: str | Path,
    *,
    quick: bool = False,
    executor: cf.Executor | None = None,
    resume: bool = False,
    progress: Callable[[str, Any], None] | None = None,
) -> Case1Result:
    """Run the Case 1 studies (concurrently, on one shared executor).

    Parameters
    ----------
    out_dir : path
        Parent folder; each study gets ``out_dir/<key>/`` (the study folder layout of
        :mod:`lfckit.studies`).
    quick : bool
        :data:`QUICK` budget instead of :data:`FULL`.
    executor : Executor, optional
        Where the runs execute (default: a process pool with one worker per core).
    resume : bool
        Reuse finished runs found in the study folders.
    progress : callable, optional
        ``progress(study_key, StudyProgress)`` after every finished run.
    """
    import time

    from lfckit.studies import file_digest, run_study
    from lfckit.studies.executors import open_executor
    from lfckit.tuning.tune import tune_run

    t0 = time.perf_counter()
    specs = case1_specs(quick=quick)
    out = Path(out_dir)
    results: dict[str, Any] = {}
    errors: dict[str, BaseException] = {}

    def one(key: str, spec: Any, ex: cf.Executor) -> None:
        try:
            cb = (lambda p, k=key: progress(k, p)) if progress else None
            results[key] = run_study(
                spec,
                tune_run,
                out / key,
                executor=ex,
                resume=resume,
                progress=cb,
                extra_hash={"case": file_digest(spec.case_path())},
            )
        except BaseException as exc:  # re-raised in the calling thread
            errors[key] = exc

    with open_executor() if executor is None else contextlib.nullcontext(executor) as ex:
        # longest single run first (the fuzzy one), so it is not the tail of the schedule
        rank = {"fuzzy": 0, "cdm-opt": 1, "pid": 2}
        order = sorted(specs, key=lambda k: rank.get(k, 3))
        threads = [threading.Thread(target=one, args=(k, specs[k], ex), daemon=True) for k in order]
        for th in threads:
            th.start()
        for th in threads:
            while th.is_alive():
                th.join(0.2)
    if errors:  # the first study in a fixed order, not the first thread to fail
        raise next(errors[k] for k in specs if k in errors)
    # in the specs' order, never the threads' finishing order (tables, report, CSV follow it)
    results = {k: results[k] for k in specs if k in results}
    notes = []
    for key, name in _FILES.items():
        if key not in specs:
            notes.append(f"{name}.toml is not shipped: no '{key}' study, no tuned {key}")
    for key, st in results.items():
        if not st.complete:
            notes.append(
                f"study {key}: {len(st.records)} of {st.total} runs finished "
                f"(failures: {dict(st.failures)})"
            )
    return Case1Result(
        results, quick, _paper_optimum_J(specs), time.perf_counter() - t0, tuple(notes)
    )


def _paper_optimum_J(specs: dict[str, Any]) -> float:
    """J of the paper's CDM-OPT (the case file's [controller]) on the tuning problem."""
    if "cdm-opt" not in specs:
        return math.nan
    from lfckit import load_case
    from lfckit.tuning.problem import TuningProblem

    prob = TuningProblem.from_case(load_case(specs["cdm-opt"].case_path()))
    x0 = prob.x_case()
    return float(prob.evaluate(x0[None, :])[0]) if x0 is not None else math.nan


def tuned_controllers(case1: Case1Result) -> dict[str, dict[str, Any]]:
    """The "our tuning" controllers: best WCA run of each study.

    Returns
    -------
    dict
        ``{"CDM-OPT" | "PID" | "Fuzzy": {"controller": spec for the simulator, "spec": the
        tuned spec before design (CDM: τ, γ, K_B0), "x": {name: value}, "J": float,
        "run": task id}}``; the CDM-OPT entry also has ``"filtered_pid"``, its Bc/Ac per area
        as a :class:`~lfckit.cdm.FilteredPid`.
    """
    from lfckit import load_case
    from lfckit.tuning.problem import TuningProblem

    names = {"cdm-opt": "CDM-OPT", "pid": "PID", "fuzzy": "Fuzzy"}
    out = {}
    for key in sorted(case1.studies, key=lambda k: list(names).index(k) if k in names else 3):
        st = case1.studies[key]
        try:
            best = st.best("wca")
        except KeyError:
            continue
        prob = TuningProblem.from_case(load_case(st.spec.case_path()))
        ctrl = prob.controller(best.x)
        out[names[key]] = {
            "controller": ctrl,
            "spec": prob.spec_of(best.x),
            "x": prob.as_dict(best.x),
            "J": best.fun,
            "run": best.task_id,
        }
        if key == "cdm-opt":
            from lfckit.cdm import as_filtered_pid

            out[names[key]]["filtered_pid"] = [
                as_filtered_pid(ac, bc) for ac, bc in zip(ctrl.ac, ctrl.bc, strict=True)
            ]
    return out
