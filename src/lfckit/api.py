"""The public simulation entry points: :func:`simulate` and :func:`simulate_batch`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from lfckit.config.case import Case, load_case
from lfckit.sim.result import SimulationResult
from lfckit.sim.scenario import Scenario
from lfckit.sim.simulate import Member, simulate_members
from lfckit.system.spec import System

__all__ = ["simulate", "simulate_batch"]


def _as_case(case: Case | str | Path) -> Case:
    return case if isinstance(case, Case) else load_case(case)


def simulate(
    case: Case | str | Path | System,
    controller: Any = None,
    scenario: Scenario | None = None,
    *,
    windows: Sequence[tuple[float, float]] | None = None,
    settling_band: float | None = None,
    store: bool = True,
    decimate: int | None = None,
) -> SimulationResult:
    """Simulate one case.

    Parameters
    ----------
    case : Case, path or System
        A loaded case, a case file (or built-in example name), or a System (then give
        ``controller`` and ``scenario``).
    controller, scenario : optional
        Override the case's controller / scenario.
    windows : list of (t0, t1), s, optional
        Index windows; default the case's ``[metrics]`` windows.
    settling_band : float, optional
        Absolute settling band; default the case's.
    store : bool
        Keep trajectories (``result.to_pandas()``).
    decimate : int, optional
        Store every n-th sample (default ≈ 10 ms).

    Returns
    -------
    SimulationResult

    Examples
    --------
    >>> import lfckit
    >>> r = lfckit.simulate("paper-case2-pid")
    >>> round(r.J()["IAE"], 4)
    0.0064
    """
    if isinstance(case, System):
        if controller is None or scenario is None:
            raise TypeError("simulate(system, controller, scenario) needs all three")
        c = Case(system=case, controller=controller, scenario=scenario, metrics=_default_metrics())
    else:
        c = _as_case(case)
        if controller is not None:
            c = c.with_controller(controller)
        if scenario is not None:
            from dataclasses import replace

            c = replace(c, scenario=scenario)
    return simulate_batch(
        [c], windows=windows, settling_band=settling_band, store=store, decimate=decimate
    )[0]


def _default_metrics():
    from lfckit.config.case import MetricsSpec

    return MetricsSpec()


def simulate_batch(
    cases: Sequence[Case],
    *,
    windows: Sequence[tuple[float, float]] | None = None,
    settling_band: float | None = None,
    store: bool = False,
    decimate: int | None = None,
) -> list[SimulationResult]:
    """Simulate many cases; members of equal structure run as one compiled batch.

    The windows, settling band and ``decimate`` are taken from the first case unless given.
    """
    if not cases:
        return []
    c0 = cases[0]
    if windows is None:
        windows = c0.windows
    band = settling_band if settling_band is not None else c0.metrics.settling_band
    if decimate is None:
        decimate = c0.metrics.decimate
    members = [Member(c.system, c.controller, c.scenario, c.base_dir, c.name) for c in cases]
    return simulate_members(
        members, windows=windows, settling_band=band, store=store, decimate=decimate
    )
