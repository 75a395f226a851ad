"""The report's Assumptions: every reading the paper leaves open, and the one lfckit uses.

Each entry states its numbers from the object that implements the reading: the facts of the
specs (:class:`~lfckit.experiments.facts.Facts`), the cases of :mod:`lfckit.experiments.paper`
and, where a claim is about a run, the run itself (the GRC of Case 2). The entries are text;
the numbers in them are formatted, never typed.
"""

from __future__ import annotations

from lfckit.experiments import paper as P
from lfckit.experiments.facts import Facts, TuningFacts, paper_facts
from lfckit.experiments.model import Reproduction
from lfckit.experiments.prose import number_word, per_sixty, ranges, scale_changes, sci
from lfckit.experiments.prose import window_text as _w

__all__ = ["assumptions"]

_GDB = {"deadzone": "A dead zone", "backlash": "A backlash", "describing-function": "A GDB"}
_SUPERSCRIPT = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")
_SYMBOL = {"gamma": "γ_i", "tau": "τ", "kb0": "K_B0"}
_UNIT = {"tau": " s"}


def _powers(rows: tuple[int, ...]) -> str:
    return ", ".join(f"s{str(k).translate(_SUPERSCRIPT)}" for k in rows)


def _minus(v: float) -> str:
    """An integer-valued number with a true minus sign, digits grouped by three from 10 000."""
    s = f"{v:,.0f}" if abs(v) >= 1e4 else f"{v:.0f}"
    return s.replace(",", " ").replace("-", "−")


def _signal(name: str) -> str:
    return name.replace("dptie", "ΔPtie").replace("df", "Δf")


def _grc_in_case2(rep: Reproduction) -> str:
    runs = rep.paper.get(2)
    if runs is None:
        return ""
    active = [
        f"{name} {s:.2f} s in area {k.removeprefix('grc').split()[0]}"
        for name, r in runs.results.items()
        for k, s in r.channel_activity().items()
        if k.startswith("grc") and s > 0
    ]
    if not active:
        return " It never binds in Case 2 (see the channel activity table)."
    return f" In Case 2 it binds only for {', '.join(active)} (see the channel activity table)."


def _windows() -> str:
    pc = P.paper_cases()
    t4 = P.paper_tables()["tables"]["4"]["window"]
    c2 = pc[2]
    by: dict[tuple[float, ...], list[int]] = {}
    for k, c in pc.items():
        if c.assumed:
            by.setdefault(tuple(c.windows[c.table_window]), []).append(k)
    rest = "; ".join(
        f"Case{'s' if len(ks) > 1 else ''} {', '.join(map(str, ks))}: {_w(w)}"
        for w, ks in by.items()
    )
    return (
        f"Table 4: {_w(t4)} (its '30>' entries); Tables 5 and 6: "
        f"{_w(c2.windows[c2.table_window])} for Case 2/6; {rest}."
    )


def _steps(tf: TuningFacts) -> str:
    times = sorted({at for _, _, at in tf.steps})
    areas = sorted({a for a, _, _ in tf.steps})
    sizes = sorted({s for _, s, _ in tf.steps})
    where = "both areas" if areas == [1, 2] else "areas " + ", ".join(map(str, areas))
    size = f"{100 * sizes[0]:g} %" if len(sizes) == 1 else "/".join(f"{s:g} pu" for s in sizes)
    kind = "successive " if len(times) > 1 else ""
    return f"{number_word(len(times))} {kind}{size} steps in {where} at " + " and ".join(
        f"{t:g} s" for t in times
    )


def _scenarios(tf: TuningFacts) -> str:
    parts = []
    for _, scale in tf.scenarios:
        if not scale:
            parts.append("the nominal system")
        elif len(set(scale.values())) == 1:
            parts.append(f"{', '.join(scale)} × {next(iter(scale.values())):g}")
        else:
            parts.append(", ".join(f"{k} × {v:g}" for k, v in scale.items()))
    return " and ".join(parts)


def _tuning(f: Facts) -> str:
    tf = f.tuning
    if tf is None:
        return "The tuning case file is not shipped: Case 1 is not run."
    j = " + ".join(f"{tf.objective}({_signal(s)})" for s in tf.signals)
    how = "summed" if tf.combine == "sum" else "the worst (max)"
    bounds = ", ".join(
        f"{_SYMBOL.get(p, p)} ∈ [{lo:g}, {hi:g}]{_UNIT.get(p, '')}" for p, lo, hi in tf.bounds
    )
    text = (
        f"As in `{tf.file}` (and the PID/fuzzy files): {_steps(tf)}, horizon {tf.t_end:g} s, "
        f"J = {j} {how} over {_scenarios(tf)}; {bounds}; dt = {1e3 * tf.dt:g} ms while tuning; "
        f"study seed {tf.seed} (run k of every optimizer starts from the same random stream)."
    )
    if tf.max_hf_gain is not None:
        hf = max(f.cdm_opt.hf_gain)
        u = f.uncapped
        text += (
            " **Our addition, not the paper's:** a candidate whose controller high-frequency "
            f"gain |Bc/Ac(j∞)| exceeds {sci(tf.max_hf_gain)} ({tf.max_hf_gain / hf:.1f} × the "
            f"paper optimum's {hf:.0f}) counts as failed (`max_hf_gain`); without it an "
            f"uncapped {u.optimizer.upper()} search (seed {u.seed}, population {u.pop}, "
            f"{u.iters} iterations; rerun by `tests/experiments/test_facts.py`) drives Ac "
            f"towards zero (gain {sci(u.hf_gain, 3)}, a pole near {_minus(u.pole)} rad/s) and "
            f"exploits the {1e3 * u.dt_tune:g} ms integration error (J {u.J_tune:.3g} at "
            f"{1e3 * u.dt_tune:g} ms, {u.J_check:.3g} at {1e3 * u.dt_check:g} ms)."
        )
    if tf.idle:
        text += (
            " In the paper's design mode Ac and Bc both scale with K_B0, so J does not depend "
            f"on K_B0 at all (`tests/experiments/test_facts.py`): {number_word(len(tf.idle))} "
            f"of the {number_word(tf.n_var)} tuned variables are idle."
        )
    return text


def _cdm_opt(f: Facts) -> str:
    c = f.cdm_opt
    fp = c.filtered_pid[0]
    a2 = (
        f"a2 to its {number_word(c.a2_digits)} printed digits"
        if c.a2_rounds
        else "a2 not to its printed digits"
    )
    return (
        "Ac = a2 s² + a1 s, Bc = b2 s² + b1 s + b0; Ac·D + Bc·N = P_target "
        f"(degree {c.degree}) has {c.n_equations} equations for {len(c.unknowns)} unknowns. "
        f"The paper-faithful reading solves exactly the rows {_powers(c.rows)} (drops "
        f"{_powers(c.dropped)}): it reproduces Table 2 ({a2}, the rest within "
        f"{100 * c.other_max_dev:.2g} %). The achieved P is therefore not the printed P_target "
        "(which is not even Hurwitz; see the coefficient diagram). The simulations use Table "
        "2's printed Ac, Bc. Written as a filtered PID, the paper's CDM-OPT is "
        f"Kp ≈ {fp.Kp:.2f}, Ki ≈ {fp.Ki:.2f}, Kd ≈ {fp.Kd:.2f} s with a derivative-filter pole "
        f"near {_minus(round(fp.pole, -1))} rad/s (area 1)."
    )


def _fuzzy(f: Facts) -> str:
    z = f.fuzzy
    deriv = (
        "the exact (ideal) derivative"
        if z["derivative"] == "ideal"
        else "a filtered derivative n s/(s + n)"
    )
    return (
        f"Mamdani {z['and_op']} (AND) / {z['implication']} (implication) / {z['aggregation']} "
        f"(aggregation) / {z['defuzz']} defuzzification, {z['n_mf']} triangular MFs on [−1, 1] "
        "with 50 % overlap, Table A.1 rules; e = Ke·(−ACE), ė = Kde·(−dACE/dt) with "
        f"{deriv}, both saturated to [−1, 1]; ΔPc = K_PI ∫u_f + K_PD u_f."
    )


def _case5(f: Facts) -> str:
    printed = "/".join(f"{p:g} %" for _, _, p, _ in f.case5)
    actual = "/".join(f"{a:+.0f} %" for _, _, _, a in f.case5)
    return (
        f"{P.parameter_changes_text(P.paper_cases()[5].scenario)} as printed (the printed "
        f"changes, {printed}, against Table 1 are {actual}; the absolute values are used)."
    )


def _case6() -> str:
    info = P.paper_tables()["tables"]["6"]["row_info"].values()
    var = sorted({abs(r["variation"]) for r in info if r["param"] is not None})
    n = len(P.FIG9_SCALES)
    return (
        "Table 6: one parameter of one area scaled by "
        + ", ".join(f"1 ± {v / 100:g}" for v in var)
        + " (the printed 'Value' column is that product). Figs. 9/10: Tg and Tt of both areas "
        f"scaled together, all {n} × {n} combinations of {scale_changes(P.FIG9_SCALES)}."
    )


def assumptions(rep: Reproduction) -> list[tuple[str, str]]:
    """The Assumptions section: ``[(title, text), ...]`` with every number computed.

    Parameters
    ----------
    rep : Reproduction
        Its ``facts`` (computed here when missing) and its Case 2 run (whether the GRC binds).

    Returns
    -------
    list of (str, str)
    """
    f = rep.facts if rep.facts is not None else paper_facts()
    w = f.gdb_width
    on = "dPm/dt (turbine output)" if f.grc_on == "turbine" else "dPg/dt (governor output)"
    ki = ", ".join(f"{v:g}" for v in f.integral_ki)
    t0 = P.paper_cases()[2].windows[0][0]
    assumed = P.assumed_profiles()
    profiles = " ".join(f"Case {k}: {v}" for k, v in assumed.items())
    simulated = ranges(P.paper_cases())
    return [
        (
            "GDB model and width",
            f"{_GDB.get(f.gdb_model, 'A GDB')} on the governor input, total width {w:g} pu "
            f"(±{w / 2:g} pu): the paper's 'GDB as {f.gdb_printed}' read as {100 * w / 2:g} %. "
            "Backlash and describing-function models exist in lfckit "
            "(`paper_two_area(gdb=...)`) but are not used.",
        ),
        (
            "GRC placement and whether it binds",
            f"A rate limit on {on} of ±{f.grc_rate:g} pu/s: '{f.grc_printed}' read per "
            f"second.{_grc_in_case2(rep)} The literal {per_sixty(f.literal_grc)} pu/s is "
            "reported separately (Literal reading).",
        ),
        (
            "Step time",
            f"Every step load is applied at t = {P.STEP_TIME:g} s (Case 1 condition 1; the "
            f"paper's ITAE/IAE ratios agree); indices integrate from t = {t0:g}, as eqs. 29–33 "
            "with t from 0.",
        ),
        ("Index windows", _windows()),
        (
            "Settling band",
            f"Absolute band {sci(P.SETTLING_BAND)} (Hz for Δf, pu for ΔPtie), settling time = "
            "last time outside the band minus the step time; 'N.O' (no overshoot) = positive "
            "peak below the same band.",
        ),
        (
            "OS/US sign convention",
            "The paper's Table 4 'OS' column holds the negative peak and "
            "'US' the positive swing after the dip; we compare its OS with our undershoot "
            "(minimum) and its US with our overshoot (maximum).",
        ),
        (
            "'PI' = integral controller",
            f"Tables 4 and 5 label the Table B.1 integral controller (Ki = {ki}) 'PI'; our I "
            "controller reproduces that column.",
        ),
        ("Fuzzy operators and derivative", _fuzzy(f)),
        (
            "PID filter",
            f"PID with a first-order derivative filter Kd·n·s/(s + n), n = {f.pid_n:g} rad/s "
            "(Simulink's default).",
        ),
        ("CDM-OPT Ac/Bc from (τ, γ, K_B0)", _cdm_opt(f)),
        (
            f"Case {ranges(assumed)} load profiles",
            "Our choice (the paper prints no numbers): " + profiles,
        ),
        ("Case 5 parameters", _case5(f)),
        ("Case 6 variations", _case6()),
        ("Case 1 tuning problem", _tuning(f)),
        (
            "Integration",
            f"Exact-linear-part exponential integrator (ETD2) of lfckit, dt = {1e3 * P.DT:g} ms "
            f"for Cases {simulated} (the paper used MATLAB/Simulink).",
        ),
    ]
