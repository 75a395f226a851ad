"""Accuracy of the batch kernel against a tight scipy solve_ivp reference (the README table).

The paper's two-area system with the PID of Table B.1, a 1 % step in area 1 at t = 1 s, 50 s:
worst relative error of ISE, ITSE, IAE, ITAE of Δf1, Δf2, ΔPtie against
``tests/reference_model.py`` (LSODA, rtol 1e-10, max_step 0.5 ms), for the linear system, the
paper's reading (GDB dead zone ±0.0005 pu, GRC 0.1 pu/s on dΔPm/dt, rarely binding) and the
literal reading (GRC 0.1/60 pu/s, binding most of the time), at dt = 5, 2, 1 ms, with and
without the dead-zone kink term of the kernel.

Run: ``python benchmarks/bench_accuracy.py`` (about half a minute).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import lfckit
from lfckit.control import PIDController
from lfckit.sim import LoadStep, Member, Scenario, simulate_members
from reference_model import reference

PID = PIDController(kp=[3.8830, 4.4420], ki=[8.9908, 8.1478], kd=[2.9089, 1.0651])
CASES = {
    "linear": lfckit.paper_two_area(grc=None, gdb=None),
    "paper reading (GDB + GRC 0.1)": lfckit.paper_two_area(),
    "literal (GRC 0.1/60)": lfckit.paper_two_area(grc=0.1 / 60),
}


def main() -> None:
    sc = Scenario(t_end=50.0, loads=[LoadStep(area=1, size=0.01, at=1.0)])
    print(f"{'case':<32}{'dt':>6}{'kink on':>10}{'kink off':>10}")
    for name, sysm in CASES.items():
        ref = reference(sysm, PID, sc, max_step=5e-4)[0]
        for dt in (0.005, 0.002, 0.001):
            errs = []
            for kink in (True, False):
                m = Member(sysm, PID, sc.model_copy(update={"dt": dt}))
                r = simulate_members([m], store=False, kink_terms=kink)[0]
                errs.append(
                    max(
                        abs(r.indices(s)[k] / v - 1)
                        for s, idx in ref.items()
                        for k, v in idx.items()
                    )
                )
            print(f"{name:<32}{dt * 1e3:>4g}ms{errs[0]:>10.1e}{errs[1]:>10.1e}", flush=True)


if __name__ == "__main__":
    main()
