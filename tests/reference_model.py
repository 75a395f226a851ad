"""An independent reference of the LFC model for tests: hand-written equations + scipy solve_ivp.

It shares nothing with lfckit's assembler or kernel: the right-hand side is written out from the
paper's eqs. 1–4 per area, and the indices are integrated as extra ODE states.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.integrate import solve_ivp

from lfckit.control.spec import IController, NoController, PIController, PIDController
from lfckit.sim.scenario import LoadSine, LoadStep, Scenario
from lfckit.system.spec import System

K_BL = 1e5


def _load(scenario: Scenario, na: int, t: float) -> np.ndarray:
    w = np.zeros(na)
    for ld in scenario.loads:
        if isinstance(ld, LoadStep):
            if t >= ld.at:
                w[ld.area - 1] += ld.size
        elif isinstance(ld, LoadSine):
            end = ld.until if ld.until is not None else math.inf
            if ld.at <= t < end:
                w[ld.area - 1] += ld.offset + ld.amplitude * math.sin(
                    2 * math.pi * ld.frequency * (t - ld.at) + ld.phase
                )
        else:
            raise NotImplementedError(type(ld).__name__)
    return w


def reference(
    system: System,
    ctrl,
    scenario: Scenario,
    *,
    windows=((0.0, None),),
    rtol: float = 1e-10,
    atol: float = 1e-13,
    max_step: float = 2e-3,
    method: str = "LSODA",
    signals=("df", "dptie"),
):
    """Return {signal: {index: value}} per window, from solve_ivp.

    Per area the states are Δf, ΔPg, ΔPm, xg (describing-function governor), ∫ACE, the PID
    filter state, and a backlash memory; per tie-line ΔP_ij; then 4 indices × signals × windows.
    """
    na = system.n_areas
    tls = [(t.between[0] - 1, t.between[1] - 1, 2 * math.pi * t.T) for t in system.tie_lines]
    A = system.areas
    if isinstance(ctrl, NoController):
        kp = ki = kd = [0.0] * na
        n_f = 1.0
    elif isinstance(ctrl, (IController, PIController, PIDController)):
        vals = ctrl.per_area_values(na)
        ki = vals["ki"]
        kp = vals.get("kp", [0.0] * na)
        kd = vals.get("kd", [0.0] * na)
        n_f = getattr(ctrl, "n", 1.0)
    else:
        raise NotImplementedError
    ntl = len(tls)
    per = 7
    base = per * na + ntl
    names = [f"{s}{i + 1}" for s in signals for i in range(na)]
    nwin = len(windows)
    nidx = 4 * len(names) * nwin
    t_end = scenario.t_end
    wins = [(a, t_end if b is None else b) for a, b in windows]

    def rhs(t, x):
        dx = np.zeros_like(x)
        w = _load(scenario, na, t)
        ptie = np.zeros(na)
        for k, (i, j, ks) in enumerate(tls):
            p = x[per * na + k]
            ptie[i] += p
            ptie[j] -= p
            dx[per * na + k] = ks * (x[per * i] - x[per * j])
        sig = {}
        for i, a in enumerate(A):
            f, pg, pm, xg, xi, xf, bm = x[per * i : per * i + 7]
            ace = a.B * f + ptie[i]
            dx[per * i + 4] = ace
            dx[per * i + 5] = n_f * (ace - xf)
            u = -(kp[i] * ace + ki[i] * xi + kd[i] * n_f * (ace - xf))
            gin = u - f / a.R
            gdb = a.gdb
            if gdb is not None and gdb.model == "deadzone":
                hw = gdb.width / 2
                gin = gin - hw if gin > hw else (gin + hw if gin < -hw else 0.0)
            if gdb is not None and gdb.model == "backlash":
                # play operator as a fast relaxation of the memory (time constant 1/K_BL)
                hw = gdb.width / 2
                target = min(max(bm, gin - hw), gin + hw)
                dx[per * i + 6] = K_BL * (target - bm)
                gin = target
            if gdb is not None and gdb.model == "describing-function":
                dx[per * i + 3] = (gin - xg) / a.Tg
                b_df = -0.2 / math.pi
                pg_sig = b_df / a.Tg * gin + (0.8 - b_df / a.Tg) * xg
            else:
                dpg = (gin - pg) / a.Tg
                if a.grc is not None and a.grc.on == "governor":
                    dpg = min(max(dpg, -a.grc.rate), a.grc.rate)
                dx[per * i + 1] = dpg
                pg_sig = pg
            dpm = (pg_sig - pm) / a.Tt
            if a.grc is not None and a.grc.on == "turbine":
                dpm = min(max(dpm, -a.grc.rate), a.grc.rate)
            dx[per * i + 2] = dpm
            dx[per * i] = (pm - w[i] - a.D * f - ptie[i]) / a.M
            sig[f"df{i + 1}"] = f
            sig[f"dptie{i + 1}"] = ptie[i]
            sig[f"dpm{i + 1}"] = pm
        for wi, (ta, tb) in enumerate(wins):
            if ta <= t <= tb:
                for q, nm in enumerate(names):
                    y = sig[nm]
                    o = base + 4 * (wi * len(names) + q)
                    dx[o] = y * y
                    dx[o + 1] = t * y * y
                    dx[o + 2] = abs(y)
                    dx[o + 3] = t * abs(y)
        return dx

    x = np.zeros(base + nidx)
    breaks = sorted(
        {0.0, t_end, *[ld.at for ld in scenario.loads], *[w for ab in wins for w in ab]}
    )
    breaks = [b for b in breaks if 0 <= b <= t_end]
    for ta, tb in itertools.pairwise(breaks):
        if tb <= ta:
            continue
        sol = solve_ivp(rhs, (ta, tb), x, method=method, rtol=rtol, atol=atol, max_step=max_step)
        assert sol.success, sol.message
        x = sol.y[:, -1]
    out = []
    for wi in range(nwin):
        d = {}
        for q, nm in enumerate(names):
            o = base + 4 * (wi * len(names) + q)
            d[nm] = dict(zip(("ISE", "ITSE", "IAE", "ITAE"), x[o : o + 4], strict=True))
        out.append(d)
    return out
