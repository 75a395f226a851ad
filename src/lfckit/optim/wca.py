"""Water cycle algorithm (WCA) of Eskandar et al. (2012), as used in Section 4 of the paper.

References
----------
H. Eskandar, A. Sadollah, A. Bahreininejad, M. Hamdi, "Water cycle algorithm - A novel
metaheuristic optimization method for solving constrained engineering optimization problems",
Computers & Structures 110-111 (2012) 151-166.

A. Sadollah's reference MATLAB implementation "Water Cycle Algorithm (WCA) (Standard Version)",
last revised 4 April 2016 (``WCA.m``), read for every detail the equations leave open.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from types import MappingProxyType
from typing import Any

import numpy as np

from lfckit.errors import ConfigError
from lfckit.optim._checks import check_choice, check_int, check_real
from lfckit.optim.base import Optimizer

__all__ = ["WCA", "assign_streams"]


def _matlab_round(x: np.ndarray) -> np.ndarray:
    """MATLAB's ``round`` for non-negative input (halves away from zero, not to even)."""
    return np.floor(x + 0.5)


def assign_streams(sr_costs: Any, first_stream_cost: float, n_raindrops: int) -> np.ndarray:
    """Number of streams flowing to the sea and to each river (eq. 20), summing to N_raindrops.

    Parameters
    ----------
    sr_costs : array_like, shape (n_sr,)
        Costs of the sea and the rivers, best first (sorted ascending).
    first_stream_cost : float
        Cost of the best stream (the (n_sr+1)-th best member of the population).
    n_raindrops : int
        Number of streams, ``N_pop - N_sr`` (eq. 19); must be >= n_sr.

    Returns
    -------
    ndarray of int, shape (n_sr,)
        ``NS_n`` for the sea (entry 0) and rivers 1..n_sr-1: every entry >= 1, sorted in
        descending order, summing exactly to ``n_raindrops``.

    Notes
    -----
    Eq. 20 reads ``NS_n = round(|C_n / sum_i C_i| * N_raindrops)``. Like the reference code we
    use the costs *shifted by the cost of the first stream*, ``C_n = cost_n - cost_stream1``
    (which makes the weights independent of the cost's offset and gives the sea the most
    streams), with equal shares if all these costs are equal. The rounding (MATLAB's, halves
    away from zero) rarely sums to ``N_raindrops``; the counts are then repaired as in the
    reference code:

    1. while the sum is too large, take one stream from the last entry that has more than one;
    2. if the sum is too small, give the shortfall to the sea;
    3. while an entry is zero, move one stream to it from the largest entry (the reference
       code moves ``round(NS_i / 6)`` streams from an entry chosen by a loop index; one at a
       time from the largest is our simplification, with the same purpose);
    4. sort descending (as the reference code does).

    Examples
    --------
    >>> assign_streams([1.0, 2.0, 3.0, 4.0], 5.0, 46).tolist()
    [18, 14, 9, 5]
    """
    c = np.asarray(sr_costs, dtype=np.float64)
    n_raindrops = check_int("n_raindrops", n_raindrops, minimum=c.size)
    if (
        c.ndim != 1
        or c.size == 0
        or not np.all(np.isfinite(c))
        or not math.isfinite(first_stream_cost)
    ):
        raise ConfigError(f"need finite costs of the sea and rivers, got {c!r}", field="sr_costs")
    shifted = c - float(first_stream_cost)
    total = float(np.sum(shifted))
    if total == 0.0:
        weights = np.full(c.size, 1.0 / c.size)
    else:
        weights = np.abs(shifted / total)
    ns = _matlab_round(weights * n_raindrops).astype(np.int64)
    i = ns.size - 1
    while ns.sum() > n_raindrops:
        if ns[i] > 1:
            ns[i] -= 1
        else:
            i -= 1
            if i < 0:  # pragma: no cover - impossible with n_raindrops >= n_sr
                break
    if ns.sum() < n_raindrops:
        ns[0] += n_raindrops - ns.sum()
    while np.any(ns == 0):
        ns[int(np.argmax(ns))] -= 1
        ns[int(np.flatnonzero(ns == 0)[0])] += 1
    return np.sort(ns)[::-1].copy()


class WCA(Optimizer):
    """Water cycle algorithm: a sea, rivers and streams flowing towards them.

    Parameters
    ----------
    lower, upper, pop_size, max_iter, rng
        See :class:`~lfckit.optim.base.Optimizer`. Paper defaults: N_pop = 50, Max-it = 50.
    n_sr : int, default 4
        N_sr, the number of rivers plus the sea (eq. 18). ``pop_size >= 2 * n_sr`` so that the
        sea and every river get at least one stream.
    d_max : float, default 1e-16
        Initial evaporation distance of eq. 25 (in the units of x; Euclidean norm).
    C : float, default 2.0
        Step factor of eqs. 22-24 (1 < C <= 2; the paper's and Eskandar's choice is 2).
    evaporation_probability : float, default 0.1
        The reference code evaporates a river (rains all its streams anew) when
        ``norm(X_sea - X_river) < d_max`` *or* ``rand < 0.1``; this is that 0.1 (0 disables).
    sea_raining : {"uniform", "normal"}, default "uniform"
        Where a stream that flows directly to the sea is rained after it evaporates:
        ``"uniform"`` in the whole box (eq. 27, what the reference code does), or ``"normal"``
        near the sea, ``X_sea + sqrt(mu) * randn(d)`` (Eskandar et al. 2012), clipped.
    mu : float, default 0.1
        Variance of the ``"normal"`` raining.
    step_random : {"dimension", "move", "reference"}, default "dimension"
        ``rand`` in eqs. 22-24: one uniform number per dimension of every move, one per move,
        or as in the reference code (one per move for stream->sea, one per dimension for
        stream->river and river->sea).
    order : {"batch", "sequential"}, default "batch"
        How the iteration is split into evaluations (see Notes).

    Notes
    -----
    Initialisation (iteration 0): ``pop_size`` points uniform in the box are evaluated and
    sorted; the best is the sea, the next ``n_sr - 1`` the rivers, the rest streams. Streams are
    designated once, by :func:`assign_streams` (eq. 20): the best ``NS_0`` streams flow to the
    sea, the next ``NS_1`` to river 1, and so on -- as in the reference code, the designation
    is not recomputed later.

    Moves (eqs. 22-24), with ``C = 2`` and ``r`` uniform in [0, 1)::

        X_stream <- X_stream + C r (X_river - X_stream)   (or X_sea for the sea's streams)
        X_river  <- X_river  + C r (X_sea - X_river)

    Moves are always accepted (no greedy selection, as in the reference code), then clipped to
    the bounds (the reference code's ``min(max(x, LB), UB)``). Position swaps: a stream better
    than its river takes the river's place (the river becomes that stream), a river or a stream
    of the sea better than the sea takes the sea's place, so the sea is always the best point
    evaluated.

    Evaporation and raining, after the moves of each iteration: for each river, if
    ``||X_sea - X_river|| < d_max`` (eq. 25) or ``rand < evaporation_probability``, all its
    streams are rained anew by eq. 27, ``X = LB + rand(d) (UB - LB)``; each stream of the sea
    with ``||X_sea - X_stream|| < d_max`` is rained by ``sea_raining``. Rained streams are not
    evaluated where they land -- they move and are evaluated in the next iteration, exactly as
    in the reference code. Finally ``d_max <- d_max - d_max / max_iter`` (eq. 26). The counters
    are in :attr:`stats`.

    Evaluations per iteration: ``pop_size - 1`` (all streams and rivers; the sea is never
    re-evaluated), so a run costs ``pop_size + max_iter (pop_size - 1)`` evaluations.

    Batching. The reference code is sequential: streams of the sea move and are compared one by
    one, then the streams of each river, then the rivers, each move seeing every swap before
    it. ``order="batch"`` (default) makes the iteration ONE population for the batch simulator:
    every stream and river moves from its *iteration-start* position towards its
    *iteration-start* river/sea, the ``pop_size - 1`` candidates are evaluated together, then
    the swaps are applied -- in each river's family the best stream replaces the river if
    better, then the best of the rivers and the sea's streams replaces the sea if better. The
    end state has the same invariants (each river the best of its family, the sea the best of
    all). ``order="sequential"`` reproduces the reference code's order exactly by asking one
    candidate at a time (``pop_size - 1`` ask/tell pairs per iteration); use it to compare
    with the reference, not for speed.

    Examples
    --------
    >>> import numpy as np
    >>> from lfckit.optim import minimize
    >>> res = minimize(lambda x: np.sum(x**2, axis=1), [-5] * 3, [5] * 3, "wca", rng=0)
    >>> bool(res.fun < 1e-6), res.nfev
    (True, 2500)
    """

    name = "wca"
    defaults = MappingProxyType(
        {
            "n_sr": 4,
            "d_max": 1e-16,
            "C": 2.0,
            "evaporation_probability": 0.1,
            "sea_raining": "uniform",
            "mu": 0.1,
            "step_random": "dimension",
            "order": "batch",
        }
    )
    min_pop_size = 2

    def _check_options(self, options: dict[str, Any]) -> dict[str, Any]:
        n_sr = check_int("options.n_sr", options["n_sr"], minimum=1)
        if self.pop_size < 2 * n_sr:
            raise ConfigError(
                f"pop_size={self.pop_size} is too small for n_sr={n_sr}: the sea and each "
                f"river need at least one stream, so pop_size >= 2 * n_sr = {2 * n_sr}",
                field="pop_size",
            )
        options["n_sr"] = n_sr
        options["d_max"] = check_real("options.d_max", options["d_max"], low=0.0)
        options["C"] = check_real("options.C", options["C"], low=0.0, low_open=True)
        options["evaporation_probability"] = check_real(
            "options.evaporation_probability", options["evaporation_probability"], low=0.0, high=1.0
        )
        check_choice("options.sea_raining", options["sea_raining"], ("uniform", "normal"))
        options["mu"] = check_real("options.mu", options["mu"], low=0.0, low_open=True)
        check_choice(
            "options.step_random", options["step_random"], ("dimension", "move", "reference")
        )
        check_choice("options.order", options["order"], ("batch", "sequential"))
        return options

    def __init__(
        self,
        lower: Any,
        upper: Any,
        *,
        pop_size: int = 50,
        max_iter: int = 50,
        rng: Any = None,
        **options: Any,
    ) -> None:
        super().__init__(lower, upper, pop_size=pop_size, max_iter=max_iter, rng=rng, **options)
        o = self.options
        self._n_sr: int = o["n_sr"]
        self._C: float = o["C"]
        self._dmax: float = o["d_max"]
        self._initialized = False
        self._counts = {
            "river_evaporations": 0,
            "river_evaporations_by_distance": 0,
            "sea_stream_evaporations": 0,
            "rained_streams": 0,
        }
        self._gen: Generator[np.ndarray, float, None] | None = None
        self._next_x: np.ndarray | None = None
        self._iteration_complete = False

    # ------------------------------------------------------------------ public state
    @property
    def d_max(self) -> float:
        """Current evaporation distance (eq. 26 applied once per completed iteration)."""
        return self._dmax

    @property
    def stream_counts(self) -> np.ndarray:
        """``NS_n`` of the sea and each river (eq. 20), after initialisation."""
        if not self._initialized:
            raise RuntimeError("streams are designated after the initial population is told")
        return self._ns.copy()

    @property
    def sea(self) -> tuple[np.ndarray, float]:
        """Position and cost of the sea."""
        return self._xs[0].copy(), float(self._fs[0])

    def _stats(self) -> dict[str, Any]:
        stats: dict[str, Any] = dict(self._counts)
        stats["d_max"] = self._dmax
        if self._initialized:
            stats["stream_counts"] = tuple(int(n) for n in self._ns)
        return stats

    # ------------------------------------------------------------------ ask / tell
    def _ask(self) -> np.ndarray:
        if not self._initialized:
            return self._uniform(self.pop_size)
        if self.options["order"] == "sequential":
            assert self._next_x is not None
            return self._next_x.copy()
        return self._batch_moves()

    def _tell(self, x: np.ndarray, f: np.ndarray) -> bool:
        if not self._initialized:
            self._initialize(x, f)
            return True
        if self.options["order"] == "sequential":
            assert self._gen is not None
            self._iteration_complete = False
            try:
                self._next_x = self._gen.send(float(f[0]))
            except StopIteration:
                self._next_x = None
            return self._iteration_complete
        self._batch_update(x, f)
        self._evaporate_and_rain()
        return True

    # ------------------------------------------------------------------ algorithm
    def _initialize(self, x: np.ndarray, f: np.ndarray) -> None:
        order = np.argsort(f, kind="stable")
        x, f = x[order], f[order]
        n_sr = self._n_sr
        self._xs = x[:n_sr].copy()
        self._fs = f[:n_sr].copy()
        self._xt = x[n_sr:].copy()
        self._ft = f[n_sr:].copy()
        self._ns = assign_streams(self._fs, float(self._ft[0]), self.pop_size - n_sr)
        self._group = np.repeat(np.arange(n_sr), self._ns)
        bounds = np.concatenate([[0], np.cumsum(self._ns)])
        self._members = [np.arange(bounds[k], bounds[k + 1]) for k in range(n_sr)]
        self._sea_stream_rows = self._members[0]
        self._initialized = True
        if self.options["order"] == "sequential" and self.max_iter > 0:
            self._gen = self._sequential()
            self._next_x = next(self._gen)

    def _step(self, n: int, per_dimension: bool) -> np.ndarray:
        if per_dimension:
            return self.rng.random((n, self.dim))
        return self.rng.random((n, 1))

    def _batch_moves(self) -> np.ndarray:
        mode = self.options["step_random"]
        xs, xt = self._xs, self._xt
        n_st = xt.shape[0]
        r = self._step(n_st, mode != "move")
        if mode == "reference":  # one number per move for the streams of the sea
            rows = self._sea_stream_rows
            r[rows] = r[rows, :1]
        new_t = xt + self._C * r * (xs[self._group] - xt)
        rr = self._step(self._n_sr - 1, mode != "move")
        new_r = xs[1:] + self._C * rr * (xs[0] - xs[1:])
        cand = np.concatenate([new_r, new_t])
        np.clip(cand, self.lower, self.upper, out=cand)
        return cand

    @staticmethod
    def _swap(
        xa: np.ndarray, fa: np.ndarray, i: int, xb: np.ndarray, fb: np.ndarray, j: int
    ) -> None:
        tmp = xa[i].copy()
        xa[i] = xb[j]
        xb[j] = tmp
        fa[i], fb[j] = fb[j], fa[i]

    def _batch_update(self, x: np.ndarray, f: np.ndarray) -> None:
        nr = self._n_sr - 1
        xs, fs, xt, ft = self._xs, self._fs, self._xt, self._ft
        xs[1:] = x[:nr]
        fs[1:] = f[:nr]
        xt[:] = x[nr:]
        ft[:] = f[nr:]
        for k in range(1, self._n_sr):  # each river's family: best stream vs the river
            m = self._members[k]
            j = int(m[np.argmin(ft[m])])
            if ft[j] < fs[k]:
                self._swap(xs, fs, k, xt, ft, j)
        m0 = self._sea_stream_rows  # the sea: best of the rivers and of its own streams
        j = int(m0[np.argmin(ft[m0])])
        k = 1 + int(np.argmin(fs[1:])) if nr else 0
        if nr and fs[k] <= ft[j]:
            if fs[k] < fs[0]:
                self._swap(xs, fs, 0, xs, fs, k)
        elif ft[j] < fs[0]:
            self._swap(xs, fs, 0, xt, ft, j)

    def _clip_row(self, x: np.ndarray) -> np.ndarray:
        return np.clip(x, self.lower, self.upper)

    def _sequential(self) -> Generator[np.ndarray, float, None]:
        """The reference code's iteration order, one candidate per ask (a coroutine)."""
        xs, fs, xt, ft = self._xs, self._fs, self._xt, self._ft
        C, mode = self._C, self.options["step_random"]
        per_dim_sea = mode == "dimension"
        per_dim_other = mode != "move"
        for _ in range(self.max_iter):
            for j in self._members[0]:  # streams -> sea
                r = self._step(1, per_dim_sea)[0]
                cand = self._clip_row(xt[j] + C * r * (xs[0] - xt[j]))
                fj = yield cand[None, :]
                xt[j], ft[j] = cand, fj
                if ft[j] < fs[0]:
                    self._swap(xs, fs, 0, xt, ft, j)
            for k in range(1, self._n_sr):  # streams -> rivers
                for j in self._members[k]:
                    r = self._step(1, per_dim_other)[0]
                    cand = self._clip_row(xt[j] + C * r * (xs[k] - xt[j]))
                    fj = yield cand[None, :]
                    xt[j], ft[j] = cand, fj
                    if ft[j] < fs[k]:
                        self._swap(xs, fs, k, xt, ft, j)
                        if fs[k] < fs[0]:
                            self._swap(xs, fs, 0, xs, fs, k)
            for k in range(1, self._n_sr):  # rivers -> sea
                r = self._step(1, per_dim_other)[0]
                cand = self._clip_row(xs[k] + C * r * (xs[0] - xs[k]))
                fk = yield cand[None, :]
                xs[k], fs[k] = cand, fk
                if fs[k] < fs[0]:
                    self._swap(xs, fs, 0, xs, fs, k)
            self._evaporate_and_rain()
            self._iteration_complete = True

    def _evaporate_and_rain(self) -> None:
        xs, xt, ft = self._xs, self._xt, self._ft
        dmax = self._dmax
        nr = self._n_sr - 1
        u = self.rng.random(nr)
        for k in range(1, self._n_sr):
            by_distance = bool(np.linalg.norm(xs[0] - xs[k]) < dmax)
            if by_distance or u[k - 1] < self.options["evaporation_probability"]:
                m = self._members[k]
                xt[m] = self._uniform(m.size)
                ft[m] = np.inf  # not evaluated where it lands (reference code)
                self._counts["river_evaporations"] += 1
                self._counts["river_evaporations_by_distance"] += int(by_distance)
                self._counts["rained_streams"] += int(m.size)
        m0 = self._sea_stream_rows
        near = m0[np.linalg.norm(xt[m0] - xs[0], axis=1) < dmax]
        if near.size:
            if self.options["sea_raining"] == "uniform":
                xt[near] = self._uniform(near.size)
            else:
                new = xs[0] + math.sqrt(self.options["mu"]) * self.rng.standard_normal(
                    (near.size, self.dim)
                )
                xt[near] = np.clip(new, self.lower, self.upper)
            ft[near] = np.inf
            self._counts["sea_stream_evaporations"] += int(near.size)
            self._counts["rained_streams"] += int(near.size)
        if self.max_iter > 0:
            self._dmax = dmax - dmax / self.max_iter  # eq. 26
