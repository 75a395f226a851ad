"""The table of channel kinds: consistent, read by the plan and analysis, named in options."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

import lfckit
from lfckit.control import PIDController
from lfckit.errors import ConfigError
from lfckit.sim import LoadStep, Scenario
from lfckit.sim import channels as ch
from lfckit.sim.assemble import assemble
from lfckit.sim.plan import channel_slopes, make_plan
from lfckit.sim.simulate import Member, simulate_members

PID = PIDController(kp=[3.9, 4.4], ki=[9.0, 8.1], kd=[2.9, 1.1], u_min=-0.015, u_max=0.015)


def test_table_is_indexed_by_code_with_unique_names():
    assert [k.code for k in ch.KINDS] == list(range(len(ch.KINDS)))
    assert len({k.name for k in ch.KINDS}) == len(ch.KINDS)
    codes = (ch.CH_SAT, ch.CH_DEADZONE, ch.CH_BACKLASH, ch.CH_FUZZY, ch.CH_DELAY)
    names = ("saturation", "deadzone", "backlash", "fuzzy", "delay")
    assert [ch.KINDS[c].name for c in codes] == list(names)
    assert ch.CHANNEL_NAMES == dict(zip(codes, names, strict=True))
    assert ch.N_INPUTS == {c: 2 if c == ch.CH_FUZZY else 1 for c in codes}


def test_slopes_are_keyed_by_name():
    core = assemble([lfckit.paper_two_area(grc=0.004, gdb="deadzone")], [PID])
    kinds = [ch.KINDS[k].name for k in core.ch_kind]
    assert set(kinds) == {"saturation", "deadzone"}
    sl = channel_slopes(core, {"saturation": 0.25})
    assert sl.tolist() == [0.25 if n == "saturation" else 1.0 for n in kinds]
    # the defaults: σ = 1 for the piecewise-linear kinds, 0 for fuzzy and delay
    assert ch.slope_table().tolist() == [1.0, 1.0, 1.0, 0.0, 0.0]
    with pytest.raises(ConfigError, match="saturation, deadzone, backlash, fuzzy, delay"):
        ch.slope_table({"sat": 0.0})
    with pytest.raises(ConfigError, match="keyed by channel kind name"):
        ch.slope_table({ch.CH_SAT: 0.0})


def test_simulate_refuses_bad_slopes_before_any_work():
    m = Member(lfckit.paper_two_area(), PID, Scenario(t_end=1.0, loads=[]))
    for bad, msg in (({"grc": 1.0}, "unknown channel kind 'grc'"), ("fast", "'auto', None")):
        with pytest.raises(ConfigError, match=msg) as exc:
            simulate_members([m], slopes=bad)
        assert exc.value.field == "slopes"


def test_named_slopes_equal_the_internal_codes():
    """``{"saturation": 0}`` is the binding regime of the rate limit in the exact part: the
    same plan as the code-indexed slope array."""
    core = assemble([lfckit.paper_two_area(grc=0.1 / 60)], [PID])
    p = make_plan(core, 0.005, {"saturation": 0.0})
    want = np.where(core.ch_kind == ch.CH_SAT, 0.0, 1.0)
    np.testing.assert_array_equal(p.ch_slope, want)
    sc = Scenario(t_end=5.0, dt=0.005, loads=[LoadStep(area=1, size=0.01, at=0.5)])
    a = simulate_members([Member(lfckit.paper_two_area(grc=0.1 / 60), PID, sc)], store=False)[0]
    b = simulate_members(
        [Member(lfckit.paper_two_area(grc=0.1 / 60), PID, sc)],
        store=False,
        slopes={"saturation": 0.0},
    )[0]
    # the literal GRC binds most of the horizon: "auto" reruns with exactly these slopes
    assert max(v for n, v in a.channel_activity().items() if "grc" in n) > 0.2 * sc.t_end
    np.testing.assert_array_equal(a.integrals, b.integrals)


def test_kink_terms_only_where_the_table_says():
    core = assemble([lfckit.paper_two_area(grc=0.004, gdb="deadzone")], [PID])
    on = make_plan(core, 0.005).ch_kink
    assert on.tolist() == [ch.KINDS[k].kink for k in core.ch_kind]
    assert on.any() and not on[core.ch_kind == ch.CH_SAT].any()
    assert not make_plan(core, 0.005, kink_terms=False).ch_kink.any()


def test_linearisations_of_each_kind():
    """Each kind's linear map, against its law's derivative at 0 (or Padé from scipy)."""
    core = assemble([lfckit.paper_two_area(grc=0.004, gdb="deadzone")], [PID])
    par = np.array([0.1, 0.0])
    for name in ("saturation", "deadzone", "backlash"):
        lin = ch.kind_named(name).linearise(par, "removed", 3, core)
        assert lin.d == (1.0,) and lin.a.shape == (0, 0)
    assert ch.kind_named("saturation").linearise(par, "slope", 3, core).d == (1.0,)
    for name in ("deadzone", "backlash"):  # inside the band / the play nothing passes
        assert ch.kind_named(name).linearise(par, "slope", 3, core).d == (0.0,)
    delay = ch.kind_named("delay")
    assert delay.linearise(np.zeros(2), "removed", 3, core).d == (1.0,)
    lin = delay.linearise(np.array([0.2, 0.0]), "removed", 4, core)
    assert lin.a.shape == (4, 4) and lin.state == "pade"
    # the state space's transfer function at a few frequencies against e^{-sτ}'s Padé(4)
    # from the closed-form coefficients (scipy.interpolate.pade of the Taylor series)
    from math import factorial

    from scipy.interpolate import pade as taylor_pade

    taylor = [(-0.2) ** k / factorial(k) for k in range(9)]
    p, q = taylor_pade(taylor, 4)
    for w in (0.3, 2.0, 9.0):
        s = 1j * w
        h = lin.c @ np.linalg.solve(s * np.eye(4) - lin.a, lin.b[:, 0]) + lin.d[0]
        assert h == pytest.approx(p(s) / q(s), rel=1e-9)
    num, den = ch.pade(0.2, 4)
    _, h_tf = signal.freqs(num, den, worN=[2.0])
    assert h_tf[0] == pytest.approx(p(2j) / q(2j), rel=1e-9)
