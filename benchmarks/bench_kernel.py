"""Speed of the batch kernel against a hand-specialised numba RK4 loop and scipy solve_ivp.

Run: ``python benchmarks/bench_kernel.py`` (a script, not a test). All three solve the paper's
two-area system with the PID of Table B.1, GDB dead zone ±0.0005 pu and GRC 0.1 pu/s on dPm/dt,
a 1 % step in area 1 at t = 1 s, 60 s; the accuracy is J = IAE(Δf1) + IAE(Δf2) against a tight
solve_ivp reference (LSODA, rtol 1e-10, max_step 0.5 ms). Times are per simulation, measured in
one process, reported as ratios.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import lfckit
from lfckit.control import PIDController
from lfckit.sim import LoadStep, Scenario
from reference_model import reference

KP = (3.8830, 4.4420)
KI = (8.9908, 8.1478)
KD = (2.9089, 1.0651)
T_END = 60.0
# D, M, R, B, Tg, Tt per area
P = np.array(
    [
        [0.015, 0.1667, 3.0, 0.015 + 1 / 3.0, 0.08, 0.4],
        [0.016, 0.2017, 2.73, 0.016 + 1 / 2.73, 0.06, 0.44],
    ]
)
KS = 2 * math.pi * 0.2
HW = 0.0005
RATE = 0.1
NF = 100.0


@njit(cache=True)
def _rhs(t, x, p, kp, ki, kd, dx):
    # x: f1 pg1 pm1 xi1 xf1 f2 pg2 pm2 xi2 xf2 ptie
    ptie = x[10]
    dx[10] = KS * (x[0] - x[5])
    for i in range(2):
        o = 5 * i
        f, pg, pm, xi, xf = x[o], x[o + 1], x[o + 2], x[o + 3], x[o + 4]
        pt = ptie if i == 0 else -ptie
        ace = p[i, 3] * f + pt
        u = -(kp[i] * ace + ki[i] * xi + kd[i] * NF * (ace - xf))
        g = u - f / p[i, 2]
        if g > HW:
            g -= HW
        elif g < -HW:
            g += HW
        else:
            g = 0.0
        load = 0.01 if (i == 0 and t >= 1.0) else 0.0
        dx[o] = (pm - load - p[i, 0] * f - pt) / p[i, 1]
        dx[o + 1] = (g - pg) / p[i, 4]
        r = (pg - pm) / p[i, 5]
        dx[o + 2] = min(max(r, -RATE), RATE)
        dx[o + 3] = ace
        dx[o + 4] = NF * (ace - xf)


@njit(cache=True)
def hand_rk4(dt, n, p, kp, ki, kd):
    x = np.zeros(11)
    k1 = np.zeros(11)
    k2 = np.zeros(11)
    k3 = np.zeros(11)
    k4 = np.zeros(11)
    tmp = np.zeros(11)
    j = 0.0
    fa = abs(x[0]) + abs(x[5])
    for s in range(n):
        t = s * dt
        _rhs(t, x, p, kp, ki, kd, k1)
        for i in range(11):
            tmp[i] = x[i] + 0.5 * dt * k1[i]
        _rhs(t + 0.5 * dt, tmp, p, kp, ki, kd, k2)
        for i in range(11):
            tmp[i] = x[i] + 0.5 * dt * k2[i]
        _rhs(t + 0.5 * dt, tmp, p, kp, ki, kd, k3)
        for i in range(11):
            tmp[i] = x[i] + dt * k3[i]
        _rhs(t + dt, tmp, p, kp, ki, kd, k4)
        for i in range(11):
            x[i] += dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])
        fb = abs(x[0]) + abs(x[5])
        j += 0.5 * dt * (fa + fb)
        fa = fb
    return j


def py_rhs(t, x):
    dx = np.zeros(12)
    ptie = x[10]
    dx[10] = KS * (x[0] - x[5])
    for i in range(2):
        o = 5 * i
        f, pg, pm, xi, xf = x[o : o + 5]
        pt = ptie if i == 0 else -ptie
        ace = P[i, 3] * f + pt
        u = -(KP[i] * ace + KI[i] * xi + KD[i] * NF * (ace - xf))
        g = u - f / P[i, 2]
        g = g - HW if g > HW else (g + HW if g < -HW else 0.0)
        load = 0.01 if (i == 0 and t >= 1.0) else 0.0
        dx[o] = (pm - load - P[i, 0] * f - pt) / P[i, 1]
        dx[o + 1] = (g - pg) / P[i, 4]
        dx[o + 2] = min(max((pg - pm) / P[i, 5], -RATE), RATE)
        dx[o + 3] = ace
        dx[o + 4] = NF * (ace - xf)
    dx[11] = abs(x[0]) + abs(x[5])
    return dx


def run_solve_ivp(rtol: float) -> float:
    x = np.zeros(12)
    for a, b in ((0.0, 1.0), (1.0, T_END)):
        sol = solve_ivp(py_rhs, (a, b), x, method="LSODA", rtol=rtol, atol=rtol * 1e-3)
        x = sol.y[:, -1]
    return float(x[11])


def best_of(fn, repeat: int = 3) -> float:
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main() -> None:
    sysm = lfckit.paper_two_area()
    pid = PIDController(kp=list(KP), ki=list(KI), kd=list(KD), n=NF)
    sc_ref = Scenario(t_end=T_END, dt=0.001, loads=[LoadStep(area=1, size=0.01, at=1.0)])
    ref = reference(sysm, pid, sc_ref, max_step=5e-4)[0]
    j_ref = ref["df1"]["IAE"] + ref["df2"]["IAE"]
    print(f"reference J = {j_ref:.8e}")
    kp, ki, kd = np.array(KP), np.array(KI), np.array(KD)
    n_batch = 50
    rows = []
    for dt in (0.005, 0.002, 0.001):
        n = round(T_END / dt)
        hand_rk4(dt, n, P, kp, ki, kd)
        th = best_of(lambda: hand_rk4(dt, n, P, kp, ki, kd))  # noqa: B023
        jh = hand_rk4(dt, n, P, kp, ki, kd)
        sc = Scenario(t_end=T_END, dt=dt, loads=[LoadStep(area=1, size=0.01, at=1.0)])
        case = lfckit.Case(
            system=sysm,
            controller=pid,
            scenario=sc,
            metrics=lfckit.load_case("paper-case2-pid").metrics.model_copy(
                update={"window": None, "windows": []}
            ),
        )
        batch = [case] * n_batch
        lfckit.simulate_batch(batch[:2])
        tb = best_of(lambda: lfckit.simulate_batch(batch)) / n_batch  # noqa: B023
        jb = lfckit.simulate_batch(batch[:1])[0].J()["IAE"]
        rows.append((dt, th, jh, tb, jb))
        print(
            f"dt={dt * 1e3:.0f} ms  hand RK4 {th * 1e3:7.3f} ms (J err {abs(jh / j_ref - 1):.1e})"
            f"   lfckit batch-{n_batch} {tb * 1e3:7.3f} ms/sim (J err {abs(jb / j_ref - 1):.1e})"
            f"   lfckit/hand = {tb / th:.2f}"
        )
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
        ts = best_of(lambda: run_solve_ivp(rtol), repeat=2)  # noqa: B023
        js = run_solve_ivp(rtol)
        err = abs(js / j_ref - 1)
        print(f"solve_ivp LSODA rtol={rtol:g}: {ts * 1e3:8.1f} ms (J err {err:.1e})")
    # controllers in the same batch kernel: fuzzy and CDM relative to PID
    from lfckit.control import CDMController, FuzzyPIPDController

    ctrls = {
        "pid": pid,
        "cdm-opt": CDMController(
            ac=[[0.0014, 2.0318, 0.0], [0.0027, 3.9521, 0.0]],
            bc=[[6.9261, 12.4314, 20.5126], [11.917, 23.1225, 39.9347]],
        ),
        "fuzzy": FuzzyPIPDController(
            ke=[0.7514, 0.4311], kde=[0.3033, 0.3074], kpi=[3.3655, 6.0457], kpd=[2.1726, 7.9261]
        ),
    }
    sc = Scenario(t_end=T_END, dt=0.005, loads=[LoadStep(area=1, size=0.01, at=1.0)])
    base = None
    for name, ctrl in ctrls.items():
        cases = [
            lfckit.Case(
                system=sysm,
                controller=ctrl,
                scenario=sc,
                metrics=lfckit.load_case("paper-case2-pid").metrics,
            )
        ] * n_batch
        lfckit.simulate_batch(cases[:2])
        t = best_of(lambda: lfckit.simulate_batch(cases)) / n_batch  # noqa: B023
        base = base or t
        print(f"{name:8s} batch-{n_batch}, dt 5 ms: {t * 1e3:7.3f} ms/sim  ({t / base:.2f}× PID)")
    print("(ratios computed in this process; see README for the recorded figures)")


if __name__ == "__main__":
    main()
