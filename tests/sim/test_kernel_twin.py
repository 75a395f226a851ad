"""The numba kernel equals its plain-NumPy twin (same scheme) to round-off, for every channel
kind of the table, and its on-the-fly indices equal quadratures of the twin's trajectory."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import simpson, trapezoid

import lfckit
from lfckit.control import CDMController, FuzzyPIPDController, PIDController
from lfckit.sim import LoadSine, LoadStep, Scenario
from lfckit.sim.assemble import assemble
from lfckit.sim.channels import KINDS
from lfckit.sim.kernel import etd2_batch
from lfckit.sim.kernel_numpy import _channels as twin_channels
from lfckit.sim.kernel_numpy import etd2_numpy
from lfckit.sim.plan import channel_slopes, make_plan, split_channels
from lfckit.sim.scenario import load_grid
from lfckit.sim.simulate import Member, simulate_members

CTRLS = {
    "pid-limited": PIDController(
        kp=[3.9, 4.4], ki=[9.0, 8.1], kd=[2.9, 1.1], u_min=-0.015, u_max=0.015
    ),
    "cdm": CDMController(
        ac=[[0.0014, 2.0318, 0.0], [0.0027, 3.9521, 0.0]],
        bc=[[6.9261, 12.4314, 20.5126], [11.917, 23.1225, 39.9347]],
    ),
    "fuzzy": FuzzyPIPDController(ke=[0.75, 0.43], kde=[0.30, 0.31], kpi=[3.4, 6.0], kpd=[2.2, 7.9]),
}
SC = Scenario(
    t_end=4.0,
    dt=0.005,
    loads=[LoadStep(area=1, size=0.02, at=0.5), LoadSine(area=2, amplitude=0.01, frequency=0.5)],
)


def _delayed(sysm, tau):
    """``sysm`` with a communication delay ``tau`` (s) of area 1's control signal."""
    areas = list(sysm.areas)
    areas[0] = areas[0].model_copy(update={"delay": tau})
    return sysm.model_copy(update={"areas": areas})


@pytest.mark.parametrize("gdb", ["deadzone", "backlash"])
@pytest.mark.parametrize("name", list(CTRLS))
@pytest.mark.parametrize("sat_slope", [0.0, 1.0])
def test_kernel_matches_numpy_twin(name, gdb, sat_slope):
    sysm = lfckit.paper_two_area(grc=0.004, gdb=gdb, gdb_width=0.002)
    ctrl = CTRLS[name].for_simulation(sysm)
    # two members with different values, same structure
    sys2 = sysm.with_area(2, Tg=0.09)
    slopes = {"saturation": sat_slope}
    res = simulate_members(
        [Member(sysm, ctrl, SC), Member(sys2, ctrl, SC)],
        store=True,
        decimate=1,
        windows=[(0.0, 4.0)],
        slopes=slopes,
    )
    core = assemble([sysm, sys2], [ctrl, ctrl])
    wp, wm = load_grid(SC, 2)
    y = etd2_numpy(core, wp, wm, SC.dt, SC.n_steps, slopes)
    assert res[0].success and res[1].success
    for k in range(2):
        np.testing.assert_allclose(res[k].y, y[:, k, :], rtol=1e-9, atol=1e-13)
    if gdb == "deadzone":  # the dead-zone kink term is exercised, and twinned
        y0 = etd2_numpy(core, wp, wm, SC.dt, SC.n_steps, slopes, kink_terms=False)
        assert np.max(np.abs(y0[:, 0, :] - res[0].y)) > 1e-7
        r0 = simulate_members(
            [Member(sysm, ctrl, SC)], store=True, decimate=1, slopes=slopes, kink_terms=False
        )[0]
        np.testing.assert_allclose(r0.y, y0[:, 0, :], rtol=1e-9, atol=1e-13)
    # the nonlinear channels were really exercised
    act = res[0].channel_activity()
    assert any(v > 0 for n, v in act.items() if "grc" in n)
    assert any(v > 0 for n, v in act.items() if "gdb" in n)


def _every_kind():
    """(system, controller) pairs whose channels cover every kind of the table between them.

    A new kind needs a member here that uses it (the coverage assertion below fails
    otherwise)."""
    backlash = lfckit.paper_two_area(grc=0.004, gdb="backlash", gdb_width=0.002)
    return [
        (lfckit.paper_two_area(grc=0.004, gdb="deadzone", gdb_width=0.002), CTRLS["pid-limited"]),
        (_delayed(backlash, 0.0513), CTRLS["fuzzy"]),
    ]


def test_every_kind_meets_kernel_and_twin():
    """Every kind of lfckit.sim.channels.KINDS is evaluated by the kernel and by its twin, and
    the two agree (a kind missing from the kernel gives NaN there, one missing from the twin
    raises)."""
    covered = set()
    for sysm, ctrl in _every_kind():
        core = assemble([sysm], [ctrl])
        r = simulate_members([Member(sysm, ctrl, SC)], store=True, decimate=1, slopes={})[0]
        wp, wm = load_grid(SC, 2)
        y, _, v = etd2_numpy(core, wp, wm, SC.dt, SC.n_steps, channels=True)
        assert r.success
        np.testing.assert_allclose(r.y, y[:, 0, :], rtol=1e-9, atol=1e-13)
        for k, kind in enumerate(core.ch_kind):
            if np.abs(v[:, 0, k]).max() > 0:  # the channel did something
                covered.add(int(kind))
    assert covered == {k.code for k in KINDS}


def test_a_kind_without_an_implementation_is_caught():
    sysm, ctrl = _every_kind()[0]
    core = assemble([sysm], [ctrl])
    unknown = len(KINDS)
    bad = replace(core, ch_kind=np.full_like(core.ch_kind, unknown))
    sl = channel_slopes(core)
    Sz = split_channels(core, sl)[3]
    nx, nw, nv = core.nx, core.Bw.shape[2], core.Bv.shape[2]
    s = np.zeros((1, nx + nw + nv))
    with pytest.raises(ValueError, match=f"no channel kind {unknown}"):
        twin_channels(bad, Sz, sl, s, nx, nw, np.zeros((nv, 1)), True, {}, 0, SC.dt)
    wp, wm = load_grid(SC, 2)
    plan = replace(make_plan(core, SC.dt), ch_kind=bad.ch_kind)
    args = plan.kernel_args(wp[None], wm[None], 4, store_every=1, xmax=1e3)
    etd2_batch(args)
    assert np.isnan(args.store[0]).any()  # the channels' outputs at t = 0
    assert args.t_div[0] == SC.dt  # and the divergence guard stops the member


# --- the indices the kernel accumulates on the fly, against the twin's trajectory -----------


def _crossings(t, y):
    """The samples with the zeros of the linear interpolant inserted between sign changes."""
    tt, yy = [t[0]], [y[0]]
    for j in range(t.size - 1):
        a, b = y[j], y[j + 1]
        if a * b < 0:
            tt.append(t[j] + (t[j + 1] - t[j]) * abs(a) / (abs(a) + abs(b)))
            yy.append(0.0)
        tt.append(t[j + 1])
        yy.append(b)
    return np.array(tt), np.array(yy)


def _reference_indices(t, y, band):
    """Indices of one signal on one window from its samples, by the rules the kernel states:
    trapezoid for ∫y², ∫t y², ∫|y| and ∫t|y|, except that a step in which y changes sign
    integrates |y| and t|y| exactly for the linear interpolant (here: the zero inserted, then
    the trapezoid for |y| — exact for a linear piece — and Simpson for t|y| — exact for a
    quadratic one)."""
    ise = trapezoid(y**2, t)
    itse = trapezoid(t * y**2, t)
    tc, yc = _crossings(t, y)
    iae = trapezoid(np.abs(yc), tc)
    itae = 0.0
    for j in range(t.size - 1):
        a, b = y[j], y[j + 1]
        if a * b < 0:
            tz = t[j] + (t[j + 1] - t[j]) * abs(a) / (abs(a) + abs(b))
            for t0, t1, f0, f1 in ((t[j], tz, abs(a), 0.0), (tz, t[j + 1], 0.0, abs(b))):
                tm = 0.5 * (t0 + t1)
                itae += simpson([t0 * f0, tm * 0.5 * (f0 + f1), t1 * f1], x=[t0, tm, t1])
        else:
            itae += 0.5 * (t[j + 1] - t[j]) * (t[j] * abs(a) + t[j + 1] * abs(b))
    out = np.abs(y) > band
    if not out.any():
        t_last = -1.0
    else:
        j = int(np.flatnonzero(out)[-1])
        if j == y.size - 1:
            t_last = t[j]
        else:  # leaves the band between t_j and t_{j+1}: linear crossing time
            a, b = abs(y[j]), abs(y[j + 1])
            t_last = t[j] + (t[j + 1] - t[j]) * (a - band) / (a - b)
    return {
        "integ": np.array([ise, itse, iae, itae]),
        "max": y.max(),
        "min": y.min(),
        "final": y[-1],
        "t_last": t_last,
    }


def _reference_activity(kind, hw, z, v):
    """Seconds active, counted at the committed grid points 1..n from the channel laws."""
    if kind == "saturation":
        on = v[1:] != z[1:]  # clipped
    elif kind == "deadzone":
        on = np.abs(z[1:]) <= hw  # inside the band
    elif kind == "backlash":
        on = v[1:] == v[:-1]  # inside the play: the output holds
    else:  # delay, fuzzy: no activity
        on = np.zeros(z.size - 1, dtype=bool)
    return on


@pytest.mark.parametrize("case", [0, 1])
def test_on_the_fly_indices_equal_quadratures_of_the_twin(case):
    """ISE, ITSE, IAE, ITAE, peaks, final values, the last time outside the settling band and
    the channels' active time, on two windows, from the kernel against the same quantities of
    the twin's stored trajectory, computed here with scipy's quadratures.

    Tolerances: the integrals to rtol 1e-11. The two trajectories agree to ~1e-11 relative
    (dense einsum against sparse loops; measured 8e-12 at worst, on values near 1e-3 of the
    signal's peak), and an integral averages that over the window; the quadratures add only
    the round-off of their summation order. Measured: 5e-14 at worst, so 1e-11 leaves a
    margin of 200 and still resolves any rule error (the plain trapezoid on |y| is off by
    > 1e-6, asserted below; a window time origin by ~10 %). Peaks and final values to the
    trajectories' own agreement (rtol 1e-9, atol 1e-13, as ``test_kernel_matches_numpy_twin``),
    the last time outside the band to 1e-9 s (a crossing time divides by |Δy|; measured 0),
    the active time to rtol 1e-12 (dt per committed step, counted here, summed there)."""
    sysm, ctrl = _every_kind()[case]
    windows = [(0.0, 4.0), (1.2, 3.0)]
    band = 2e-4
    r = simulate_members(
        [Member(sysm, ctrl, SC)],
        store=True,
        decimate=1,
        windows=windows,
        settling_band=band,
        slopes={},
    )[0]
    core = assemble([sysm], [ctrl])
    wp, wm = load_grid(SC, 2)
    y, z, v = etd2_numpy(core, wp, wm, SC.dt, SC.n_steps, channels=True)
    y, z, v = y[:, 0, :], z[:, 0, :], v[:, 0, :]
    t = np.arange(SC.n_steps + 1) * SC.dt
    naive_iae_off = 0.0
    for w, (a, b) in enumerate(windows):
        k0, k1 = round(a / SC.dt), round(b / SC.dt)
        sl = slice(k0, k1 + 1)
        for q, name in enumerate(r.signal_names):
            ref = _reference_indices(t[sl], y[sl, q], band)
            np.testing.assert_allclose(r.integrals[w, q], ref["integ"], rtol=1e-11, atol=1e-18)
            np.testing.assert_allclose(r.peak_max[w, q], ref["max"], rtol=1e-9, atol=1e-13)
            np.testing.assert_allclose(r.peak_min[w, q], ref["min"], rtol=1e-9, atol=1e-13)
            np.testing.assert_allclose(r.final[w, q], ref["final"], rtol=1e-9, atol=1e-13)
            assert r.t_last_outside[w, q] == pytest.approx(ref["t_last"], abs=1e-9), name
            naive = trapezoid(np.abs(y[sl, q]), t[sl])
            naive_iae_off = max(naive_iae_off, abs(naive / ref["integ"][2] - 1))
    # the crossing rule matters far beyond the tolerance: the test can tell it from the plain
    # trapezoid on |y|
    assert naive_iae_off > 1e-6
    for k, kind in enumerate(core.ch_kind):
        name = KINDS[kind].name
        on = _reference_activity(name, core.ch_par[0, k, 0], z[:, k], v[:, k])
        assert r.channel_active_time[k] == pytest.approx(SC.dt * on.sum(), rel=1e-12), name
    assert any(r.channel_active_time > 0)
