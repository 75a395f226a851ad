"""An independent reference of the LFC model for tests: own equations + scipy ``solve_ivp``.

Nothing here comes from lfckit's assembly (``lfckit.sim.*``, the controllers' realisations,
``units.blocks()``): the reference reads only the *numbers* of the specs (D, M, R, Tg, …, the
gains, Ac/Bc) and builds its own model from the textbook equations:

* **Generic SISO blocks.** Every linear dynamic part is a transfer function num(s)/den(s) written
  out here and realised by :func:`phase_variable` (the phase-variable controllable canonical
  form: companion matrix with the coefficients in the *last* row; lfckit's CDM realisation uses
  the first-row form and its units chains of first-order blocks, so no realisation is shared).
* **Area** (paper eqs. 1–4): ``M Δf' = ΔPm − ΔPL − D Δf − ΔPtie``, ``ΔP_ij' = 2πT_ij (Δf_i −
  Δf_j)``, ``ACE = B Δf + ΔPtie``.
* **Units** (:func:`unit_factors`, the formulas of Kundur 1994 / Ramakrishna & Bhatti 2008 as
  quoted in ``lfckit/system/units.py``): governor input ``e_j = α_j ΔPc − Δf/R_j`` through the
  dead band, then the unit's transfer function. A GRC splits the unit at the first-order lag
  ``k/(T s + d)`` whose output rate it limits: ``pre`` block, the lag with its derivative clipped
  to ±rate (as a Simulink rate limit on the integrator input), ``post`` block.
* **Controllers** (:func:`controller_tf`): I, PI, PID (``Kp + Ki/s + Kd n s/(s + n)``), CDM
  (``−Bc/Ac``) as transfer functions; the fuzzy PI-PD with its own Mamdani min/max/centroid
  inference (:class:`Mamdani`, a direct numerical centroid on a fine universe that contains
  every breakpoint of the aggregated set).
* **Communication delay** ``ΔPc_units(t) = ΔPc(t − τ)``, exact (method of steps): the horizon
  is integrated in segments no longer than the shortest delay, and the delayed control signal
  is recomputed from the dense output of the segments already integrated (no Padé).
* **Dead zone, rate limit** as piecewise-linear functions of the state. The **backlash** is
  the play operator: its memory m follows the input e (m' = e', with e' computed from the
  model: linear controllers only) while e pushes against an edge of the band (e − m = ±width/2)
  and holds otherwise; the output is clip(m, e − width/2, e + width/2). The engagement is
  spread over the last ``EPS_BL`` = 1e-3 of the half band so that the right-hand side stays
  continuous (a switch exactly at the edge makes the memory cross it back and forth).
* **Kinks** (dead zone, rate limit, backlash, the fuzzy surface, delayed kinks) are handled by
  a tight ``max_step`` with ``rtol = 1e-10`` and breakpoints at every load event and, with a
  delay, every multiple of it (no event location): ``tests/sim/test_reference_blocks.py`` shows
  that max_step 1 ms and rtol 1e-11, or EPS_BL = 1e-4, move the indices by < 1e-6 relative.

The indices ISE, ITSE, IAE, ITAE are integrated as extra ODE states.
"""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

INDEX_NAMES = ("ISE", "ITSE", "IAE", "ITAE")
#: backlash: fraction of the half band over which the input engages an edge (see rhs_core)
EPS_BL = 1e-3


# --- generic SISO blocks ----------------------------------------------------------------------
def phase_variable(num, den) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    r"""Phase-variable (controllable canonical) realisation of num(s)/den(s).

    With ``den = s^n + a_1 s^{n−1} + … + a_n`` (after division by its leading coefficient) and
    ``num = b_0 s^n + … + b_n`` (zero-padded), the states are z, z', …, z^{(n−1)} with
    ``z^{(n)} = u − Σ a_k z^{(n−k)}``:

    .. math::
        A = \begin{bmatrix} 0 & 1 & & \\ & \ddots & \ddots & \\ & & 0 & 1 \\
            -a_n & \cdots & -a_2 & -a_1 \end{bmatrix},\quad B = e_n,\quad
        C_{n-k} = b_k - b_0 a_k,\quad D = b_0 .

    Returns ``(A, B, C, D)`` with B and C 1-D arrays (empty for a static gain).
    """
    den = np.trim_zeros(np.asarray(den, dtype=float), "f")
    num = np.trim_zeros(np.asarray(num, dtype=float), "f")
    if den.size == 0:
        raise ValueError("zero denominator")
    if num.size > den.size:
        raise ValueError("improper transfer function")
    n = den.size - 1
    a = den / den[0]
    b = (
        np.concatenate([np.zeros(den.size - num.size), num]) / den[0]
        if num.size
        else np.zeros(n + 1)
    )
    A = np.zeros((n, n))
    A[np.arange(n - 1), np.arange(1, n)] = 1.0
    if n:
        A[n - 1, :] = -a[:0:-1]
    B = np.zeros(n)
    if n:
        B[n - 1] = 1.0
    C = np.zeros(n)
    for k in range(1, n + 1):
        C[n - k] = b[k] - b[0] * a[k]
    return A, B, C, float(b[0])


@dataclass
class Siso:
    """A SISO block ``x' = A x + B u``, ``y = C x + D u`` from a transfer function."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float

    @classmethod
    def tf(cls, num, den) -> Siso:
        return cls(*phase_variable(num, den))

    @property
    def n(self) -> int:
        return self.B.size

    def response(self, s: complex) -> complex:
        """C (sI − A)^{-1} B + D at the complex frequency s."""
        if self.n == 0:
            return complex(self.D)
        return complex(self.C @ np.linalg.solve(s * np.eye(self.n) - self.A, self.B) + self.D)


def _polymul(*polys) -> np.ndarray:
    out = np.array([1.0])
    for p in polys:
        out = np.polymul(out, np.asarray(p, dtype=float))
    return out


# --- units: transfer functions from the textbook formulas --------------------------------------
@dataclass
class Factor:
    """One factor num(s)/den(s) of a unit's transfer function."""

    label: str
    num: list[float]
    den: list[float]


def unit_factors(kind: str, p) -> tuple[list[Factor], dict[str, str]]:
    """The factors of a unit's G(s) = ΔPm/e (governor input to mechanical power) and, per GRC
    placement, the label of the first-order lag whose output rate the GRC limits.

    ``p`` is any object with the unit's parameters as attributes (R, Tg, Tt, Kr, …, gdb).
    """
    df_gdb = p.gdb is not None and p.gdb.model == "describing-function"
    if kind in ("thermal", "reheat"):
        # describing-function governor (0.8 − (0.2/π) s)/(Tg s + 1) of the GDB literature
        gov = Factor("governor", [-0.2 / math.pi, 0.8] if df_gdb else [1.0], [p.Tg, 1.0])
        fs = [gov, Factor("turbine", [1.0], [p.Tt, 1.0])]
        if kind == "reheat":
            fs.append(Factor("reheater", [p.Kr * p.Tr, 1.0], [p.Tr, 1.0]))
        return fs, {"governor": "governor", "turbine": "turbine"}
    if df_gdb:
        raise NotImplementedError(f"describing-function GDB on a {kind} unit")
    if kind == "hydro":
        # transient droop compensation, pilot valve and servomotor, classic penstock
        return [
            Factor("droop", [p.Tr, 1.0], [p.Rt / p.R * p.Tr, 1.0]),
            Factor("servomotor", [1.0], [p.Tg, 1.0]),
            Factor("penstock", [-p.Tw, 1.0], [0.5 * p.Tw, 1.0]),
        ], {"governor": "servomotor"}
    if kind == "gas":
        # speed governor lead-lag, valve positioner, fuel/combustor, compressor discharge
        return [
            Factor("governor", [p.X, 1.0], [p.Y, 1.0]),
            Factor("valve", [1.0], [p.b, p.c]),
            Factor("combustor", [-p.T_CR, 1.0], [p.T_F, 1.0]),
            Factor("discharge", [1.0], [p.T_CD, 1.0]),
        ], {"governor": "valve", "turbine": "discharge"}
    raise NotImplementedError(f"unit type {kind!r}")


@dataclass
class _Implicit:
    """The implicit non-reheat thermal unit of an area without ``units``."""

    alpha: float
    R: float
    Tg: float
    Tt: float
    grc: object
    gdb: object
    type: str = "thermal"


@dataclass
class UnitModel:
    """A unit as ``pre`` block → (rate-limited lag) → ``post`` block."""

    alpha: float
    R: float
    gdb: str | None
    half: float
    pre: Siso
    lag: tuple[float, float, float] | None = None  # (k, T, d): y' = (k v − d y)/T
    rate: float = math.inf
    post: Siso | None = None
    off: int = 0  # first state (backlash memory if any, then pre, lag, post)

    @property
    def n(self) -> int:
        return (
            (self.gdb == "backlash")
            + self.pre.n
            + (self.lag is not None)
            + (self.post.n if self.post is not None else 0)
        )


def _product(factors: list[Factor]) -> Siso:
    """One block for a chain of factors (the identity for none)."""
    return Siso.tf(_polymul(*(f.num for f in factors)), _polymul(*(f.den for f in factors)))


def build_unit(u) -> UnitModel:
    """Own model of one unit spec (or :class:`_Implicit`)."""
    factors, grc_at = unit_factors(u.type, u)
    gdb = None if u.gdb is None or u.gdb.model == "describing-function" else u.gdb.model
    half = 0.0 if gdb is None else u.gdb.width / 2
    if u.grc is None:
        return UnitModel(u.alpha, u.R, gdb, half, _product(factors))
    k = [f.label for f in factors].index(grc_at[u.grc.on])
    lag = factors[k]
    if len(lag.num) != 1 or len(lag.den) != 2:
        raise NotImplementedError(f"GRC on the proper factor {lag.label}")
    pre, post = _product(factors[:k]), _product(factors[k + 1 :])
    k_t_d = (lag.num[0], lag.den[0], lag.den[1])
    return UnitModel(u.alpha, u.R, gdb, half, pre, k_t_d, u.grc.rate, post)


# --- controllers -------------------------------------------------------------------------------
def controller_tf(ctrl, i: int, na: int) -> tuple[list[float], list[float]] | None:
    """ΔPc/ACE of area ``i`` (0-based) as (num, den), negative feedback included; ``None`` for
    the fuzzy controller (not linear)."""
    t = ctrl.type
    if t == "none":
        return [0.0], [1.0]
    if t in ("i", "pi", "pid"):
        v = ctrl.per_area_values(na)
        ki = v["ki"][i]
        kp = v["kp"][i] if "kp" in v else 0.0
        if t != "pid":
            return [-kp, -ki], [1.0, 0.0]
        kd, n = v["kd"][i], ctrl.n
        # Kp + Ki/s + Kd n s/(s + n) over the common denominator s (s + n)
        return [-(kp + kd * n), -(kp * n + ki), -ki * n], [1.0, n, 0.0]
    if t == "cdm":
        if ctrl.ac is None:
            raise NotImplementedError("a CDM controller given by τ, γ, K_B0 (give ac and bc)")
        return [-c for c in ctrl.bc[i]], list(ctrl.ac[i])
    if t == "fuzzy-pi-pd":
        return None
    raise NotImplementedError(f"controller type {t!r}")


def _default_rules(n: int) -> np.ndarray:
    # Table A.1 of the paper: the output label index is the sum of the input label indices
    # counted from the centre (ZR + ZR = ZR, PS + PS = PM, …), saturated at NL and PL
    c = (n - 1) // 2
    return np.array([[min(max(i + j - c, 0), n - 1) for j in range(n)] for i in range(n)])


class Mamdani:
    """Two-input Mamdani inference (min AND, min implication, max aggregation, centroid) with
    ``n`` triangular MFs evenly spaced on [−1, 1] (50 % overlap, end MFs halved by the universe),
    inputs saturated to [−1, 1].

    The centroid is taken numerically on a universe of ``n_grid`` uniform points joined by every
    breakpoint of the aggregated set (the MF peaks and feet, every MF at every firing level,
    the crossings of neighbouring edges), with Simpson's rule on each interval: exact for the
    piecewise-linear set, whatever breakpoint might be missed costs O(1/n_grid²).
    """

    def __init__(self, n: int, table, n_grid: int = 201):
        self.n = n
        self.h = 2.0 / (n - 1)
        self.c = np.linspace(-1.0, 1.0, n)
        self.table = np.asarray(table, dtype=int)
        self.grid = np.linspace(-1.0, 1.0, n_grid)
        self.mid = 0.5 * (self.c[:-1] + self.c[1:])

    def mu(self, x):
        """Membership of x (scalar or array) in every MF: shape (n,) + x.shape."""
        x = np.asarray(x, dtype=float)
        return np.maximum(
            0.0, 1.0 - np.abs(x[None] - self.c.reshape((-1,) + (1,) * x.ndim)) / self.h
        )

    def levels(self, e: float, de: float) -> np.ndarray:
        """Firing level of each output MF (max over its rules of min(μ_e, μ_ė))."""
        me = self.mu(min(max(e, -1.0), 1.0))
        md = self.mu(min(max(de, -1.0), 1.0))
        w = np.minimum(me[:, None], md[None, :])
        lev = np.zeros(self.n)
        np.maximum.at(lev, self.table.ravel(), w.ravel())
        return lev

    def aggregated(self, lev: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.max(np.minimum(lev[:, None], self.mu(y)), axis=0)

    def __call__(self, e: float, de: float) -> float:
        if e != e or de != de:
            return math.nan
        lev = self.levels(e, de)
        on = lev[lev > 0]
        reach = self.h * (1.0 - on)  # where an MF edge meets a firing level
        clip = (self.c[:, None, None] + np.array([-1.0, 1.0])[:, None] * reach).ravel()
        pts = np.concatenate([self.grid, self.c, self.mid, clip])
        y = np.unique(np.clip(pts, -1.0, 1.0))
        ym = 0.5 * (y[:-1] + y[1:])
        a, am = self.aggregated(lev, y), self.aggregated(lev, ym)
        d = np.diff(y)
        area = np.sum(d * (a[:-1] + 4 * am + a[1:])) / 6
        mom = np.sum(d * (y[:-1] * a[:-1] + 4 * ym * am + y[1:] * a[1:])) / 6
        return float(mom / area) if area > 0 else 0.0


# --- loads -------------------------------------------------------------------------------------
def _load(scenario, na: int, t: float) -> np.ndarray:
    w = np.zeros(na)
    for ld in scenario.loads:
        if ld.type == "step":
            if t >= ld.at:
                w[ld.area - 1] += ld.size
        elif ld.type == "sine":
            end = ld.until if ld.until is not None else math.inf
            if ld.at <= t < end:
                w[ld.area - 1] += ld.offset + ld.amplitude * math.sin(
                    2 * math.pi * ld.frequency * (t - ld.at) + ld.phase
                )
        else:
            raise NotImplementedError(f"load type {ld.type!r}")
    return w


def _load_events(scenario) -> list[float]:
    out = []
    for ld in scenario.loads:
        out.append(ld.at)
        if getattr(ld, "until", None) is not None:
            out.append(ld.until)
    return out


# --- the model ---------------------------------------------------------------------------------
@dataclass
class _AreaModel:
    D: float
    M: float
    B: float
    delay: float | None
    units: list[UnitModel]
    ctrl: Siso | None = None  # linear controllers
    ctrl_off: int = 0
    lo: float = -math.inf
    hi: float = math.inf
    fuzzy: dict = field(default_factory=dict)


class Model:
    """The closed loop of a system and a controller, as an ODE right-hand side."""

    def __init__(self, system, ctrl, eps_bl: float = EPS_BL):
        na = system.n_areas
        self.na = na
        self.eps_bl = eps_bl
        self.ties = [
            (t.between[0] - 1, t.between[1] - 1, 2 * math.pi * t.T) for t in system.tie_lines
        ]
        lim = ctrl.limits(na)
        self.fuzzy = ctrl.type == "fuzzy-pi-pd"
        if self.fuzzy:
            ops = (ctrl.and_op, ctrl.implication, ctrl.aggregation, ctrl.defuzz)
            if ops != ("min", "min", "max", "centroid"):
                raise NotImplementedError("the reference infers with min/min/max/centroid only")
            table = ctrl.rule_table if ctrl.rule_table is not None else _default_rules(ctrl.n_mf)
            self.flc = Mamdani(ctrl.n_mf, table)
            self.derivative = ctrl.derivative
            self.n_filt = ctrl.n
            vals = ctrl.per_area_values(na)
        self.areas: list[_AreaModel] = []
        off = na + len(self.ties)  # Δf per area, then tie-line powers
        for i, a in enumerate(system.areas):
            specs = (
                list(a.units)
                if a.units is not None
                else [_Implicit(1.0, a.R, a.Tg, a.Tt, a.grc, a.gdb)]
            )
            units = [build_unit(u) for u in specs]
            am = _AreaModel(a.D, a.M, a.B, a.delay, units)
            if lim is not None:
                am.lo, am.hi = lim[0][i], lim[1][i]
            am.ctrl_off = off
            if self.fuzzy:
                am.fuzzy = {k: vals[k][i] for k in ("ke", "kde", "kpi", "kpd")}
                off += 1 + (self.derivative == "filtered")  # ∫u_f, derivative filter
            else:
                am.ctrl = Siso.tf(*controller_tf(ctrl, i, na))
                off += am.ctrl.n
            for um in units:
                um.off = off
                off += um.n
            self.areas.append(am)
        self.nx = off
        self.delays = sorted({a.delay for a in self.areas if a.delay})

    # the part of the loop up to the control signal: needed at t and, for delays, at t − τ
    def front(self, t: float, x: np.ndarray, w: np.ndarray, dx: np.ndarray):
        """Plant and control signals at (t, x) with the loads w; fills the derivatives of Δf,
        the tie-lines and the controllers into ``dx``. ``du`` is dΔPc/dt (linear controllers
        only: NaN for the fuzzy one)."""
        na = self.na
        f = x[:na]
        ptie = np.zeros(na)
        dptie = np.zeros(na)
        for k, (i, j, ks) in enumerate(self.ties):
            p = x[na + k]
            ptie[i] += p
            ptie[j] -= p
            r = ks * (f[i] - f[j])
            dptie[i] += r
            dptie[j] -= r
            dx[na + k] = r
        pm = np.array([sum(self._unit_out(um, x) for um in a.units) for a in self.areas])
        fdot = np.array(
            [(pm[i] - w[i] - a.D * f[i] - ptie[i]) / a.M for i, a in enumerate(self.areas)]
        )
        dx[:na] = fdot
        ace = np.array([a.B * f[i] + ptie[i] for i, a in enumerate(self.areas)])
        dace = np.array([a.B * fdot[i] + dptie[i] for i, a in enumerate(self.areas)])
        u = np.zeros(na)
        du = np.full(na, math.nan)
        for i, a in enumerate(self.areas):
            o = a.ctrl_off
            if self.fuzzy:
                g = a.fuzzy
                if self.derivative == "ideal":
                    de = dace[i]
                else:  # n s/(s + n) ACE, the filter state x' = n (ACE − x)
                    de = dx[o + 1] = self.n_filt * (ace[i] - x[o + 1])
                uf = dx[o] = self.flc(g["ke"] * -ace[i], g["kde"] * -de)
                u[i] = g["kpi"] * x[o] + g["kpd"] * uf
            else:
                c = a.ctrl
                xc = x[o : o + c.n]
                dxc = dx[o : o + c.n] = c.A @ xc + c.B * ace[i]
                u[i] = (c.C @ xc if c.n else 0.0) + c.D * ace[i]
                du[i] = (c.C @ dxc if c.n else 0.0) + c.D * dace[i]
            if not a.lo <= u[i] <= a.hi:
                u[i], du[i] = min(max(u[i], a.lo), a.hi), 0.0
        return {"df": f, "dptie": ptie, "ace": ace, "u": u, "du": du, "dpm": pm}

    @staticmethod
    def _unit_out(um: UnitModel, x: np.ndarray) -> float:
        o = um.off + (um.gdb == "backlash")
        if um.lag is None:
            if um.pre.D != 0.0:
                raise NotImplementedError("a unit with a direct feedthrough")
            return float(um.pre.C @ x[o : o + um.pre.n])
        o += um.pre.n
        y = x[o]
        q = x[o + 1 : o + 1 + um.post.n]
        return float((um.post.C @ q if um.post.n else 0.0) + um.post.D * y)

    def rhs_core(self, t, x, dx, scenario, history):
        w = _load(scenario, self.na, t)
        sig = self.front(t, x, w, dx)
        u_in, du_in = sig["u"].copy(), sig["du"].copy()
        for i, a in enumerate(self.areas):
            if a.delay:
                u_h, du_h = history(t - a.delay)
                u_in[i], du_in[i] = u_h[i], du_h[i]
        for i, a in enumerate(self.areas):
            for um in a.units:
                e = um.alpha * u_in[i] - x[i] / um.R
                o = um.off
                if um.gdb == "deadzone":
                    e = e - um.half if e > um.half else (e + um.half if e < -um.half else 0.0)
                elif um.gdb == "backlash":
                    # play operator: the memory follows the input while the input pushes
                    # against an edge of the band, and holds otherwise
                    mem = x[o]
                    de = um.alpha * du_in[i] - dx[i] / um.R
                    if math.isnan(de):
                        raise NotImplementedError("backlash behind a fuzzy controller")
                    # engages over the last EPS_BL of the half band: m' = e'·σ with σ rising
                    # from 0 to 1 there, so the right-hand side stays continuous and the
                    # memory rides on the edge (a switch exactly at the edge chatters)
                    g = (e - mem) / um.half if de > 0 else (mem - e) / um.half
                    dx[o] = de * min(max((g - 1.0) / self.eps_bl + 1.0, 0.0), 1.0)
                    e = min(max(mem, e - um.half), e + um.half)
                    o += 1
                pre = um.pre
                xp = x[o : o + pre.n]
                if pre.n:
                    dx[o : o + pre.n] = pre.A @ xp + pre.B * e
                if um.lag is None:
                    continue
                v = (pre.C @ xp if pre.n else 0.0) + pre.D * e
                o += pre.n
                k, T, d = um.lag
                dx[o] = min(max((k * v - d * x[o]) / T, -um.rate), um.rate)
                post = um.post
                if post.n:
                    dx[o + 1 : o + 1 + post.n] = post.A @ x[o + 1 : o + 1 + post.n] + post.B * x[o]
        return sig


def reference(
    system,
    ctrl,
    scenario,
    *,
    windows=((0.0, None),),
    rtol: float = 1e-10,
    atol: float = 1e-13,
    max_step: float = 2e-3,
    method: str = "LSODA",
    signals=("df", "dptie"),
    eps_bl: float = EPS_BL,
):
    """Return, per window, ``{signal: {index: value}}`` (signals ``df1``, ``dptie2``, …).

    Parameters
    ----------
    system, ctrl, scenario
        lfckit specs (read for their numbers only). Loads: steps and sines.
    windows : sequence of (t0, t1 or None), s
    rtol, atol, max_step, method
        ``solve_ivp`` settings.
    signals : sequence of {"df", "dptie", "ace", "u", "dpm"}
    eps_bl : float
        Fraction of the backlash's half band over which its input engages an edge.
    """
    model = Model(system, ctrl, eps_bl)
    na, nx = model.na, model.nx
    names = [(s, i) for s in signals for i in range(na)]
    t_end = scenario.t_end
    wins = [(a, t_end if b is None else b) for a, b in windows]
    n_tot = nx + 4 * len(names) * len(wins)

    segments: list[tuple[float, object]] = []  # (t0, dense output) of integrated segments
    starts: list[float] = []

    def history(s: float) -> tuple[np.ndarray, np.ndarray]:
        """Control signals (before the delay) and their rates at an earlier time s."""
        if s <= 0.0:
            return np.zeros(na), np.zeros(na)
        k = min(bisect.bisect_right(starts, s) - 1, len(segments) - 1)
        xs = segments[k][1](s)[:nx]
        sig = model.front(s, xs, _load(scenario, na, s), np.zeros(nx))
        return sig["u"], sig["du"]

    def rhs(t, x):
        dx = np.zeros_like(x)
        sig = model.rhs_core(t, x, dx, scenario, history)
        for wi, (ta, tb) in enumerate(wins):
            if ta <= t <= tb:
                for q, (s, i) in enumerate(names):
                    y = sig[s][i]
                    o = nx + 4 * (wi * len(names) + q)
                    dx[o] = y * y
                    dx[o + 1] = t * y * y
                    dx[o + 2] = abs(y)
                    dx[o + 3] = t * abs(y)
        return dx

    brk = {0.0, t_end, *_load_events(scenario), *[b for ab in wins for b in ab]}
    if model.delays:
        tau = model.delays[0]
        brk |= {k * tau for k in range(int(t_end / tau) + 1)}
        # kinks of the loads reach the units once per delay
        brk |= {t0 + k * d for t0 in _load_events(scenario) for d in model.delays for k in (1, 2)}
    brk = sorted(b for b in brk if 0 <= b <= t_end)
    x = np.zeros(n_tot)
    dense = bool(model.delays)
    for ta, tb in itertools.pairwise(brk):
        if tb - ta <= 1e-12:
            continue
        sol = solve_ivp(
            rhs,
            (ta, tb),
            x,
            method=method,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
            dense_output=dense,
        )
        assert sol.success, sol.message
        x = sol.y[:, -1]
        if dense:
            starts.append(ta)
            segments.append((ta, sol.sol))
    out = []
    for wi in range(len(wins)):
        d = {}
        for q, (s, i) in enumerate(names):
            o = nx + 4 * (wi * len(names) + q)
            d[f"{s}{i + 1}"] = dict(zip(INDEX_NAMES, x[o : o + 4], strict=True))
        out.append(d)
    return out
