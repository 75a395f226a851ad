r"""The nonlinear channel kinds of the simulator: one table, read by every stage.

The assembler compiles every nonlinearity of a case into a channel ``v_k = phi_k(z_k; θ_k)``
(:mod:`lfckit.sim.assemble`): ``z_k`` are its inputs (linear in the states, loads and earlier
channels), ``θ_k = par[k, :2]`` its parameters per member. :data:`KINDS` holds, per kind,
everything the stages ask about it:

============  ====  ======  =====  ==============================================  ==========
kind          code  inputs  slope  law ``v = phi(z; θ)``                           analysis
============  ====  ======  =====  ==============================================  ==========
saturation    0     1       1      ``clip(z, θ0, θ1)`` (GRC on a derivative,       identity
                                   output limits)
deadzone      1     1       1      0 for ``|z| <= θ0``, else ``z ∓ θ0`` (GDB)      identity / 0
backlash      2     1       1      play of half-width θ0: the output follows z     identity / 0
                                   once ``|z − v| > θ0`` (memory: v)
fuzzy         3     2       0      the Mamdani surface ``f(z0, z1)`` of the         gradient
                                   controller's rule table, in (−1, 1)
delay         4     1       0      ``z(t − θ0)``, θ0 in s, 0 before t = 0           Padé
                                   (memory: the input's past)
============  ====  ======  =====  ==============================================  ==========

*slope* is the nominal slope σ the plan folds into the exactly integrated linear part
(:func:`lfckit.sim.plan.split_channels`); *analysis* the linear map
:func:`lfckit.analysis.linearize` puts in the channel's place (``nonlinear="removed"`` /
``"slope"``; see :attr:`ChannelKind.linearise`).

Adding a kind
-------------
1. One row in :data:`KINDS`, with the next free code (a new module-level ``CH_*`` constant).
2. Its evaluation branch in :func:`lfckit.sim.kernel._channels` (the numba kernel: the one place
   that evaluates channels, numba needs the branches there) and the same law in its NumPy twin
   :func:`lfckit.sim.kernel_numpy._channels`. The kernel gives NaN for a kind it does not know,
   and ``tests/sim/test_kernel_twin.py::test_every_kind_meets_kernel_and_twin`` evaluates every
   kind of this table through both (give it a system that uses the new kind).
3. A place in the assembler that creates it (``bld.channel(CH_NEW, name, params)``).

Codes are compile-time constants of the numba kernel, which is cached on disk keyed by the
source of ``kernel.py`` only: never renumber a kind (a renumbering without an edit of
``kernel.py`` would run a stale cache; clear ``__pycache__/*.nb[ic]`` then).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from math import factorial
from typing import TYPE_CHECKING

import numpy as np

from lfckit.control._fuzzy_kernel import fuzzy_infer
from lfckit.errors import ConfigError

if TYPE_CHECKING:
    from lfckit.sim.assemble import LinearCore

__all__ = [
    "CHANNEL_NAMES",
    "CH_BACKLASH",
    "CH_DEADZONE",
    "CH_DELAY",
    "CH_FUZZY",
    "CH_SAT",
    "KINDS",
    "N_INPUTS",
    "ChannelKind",
    "Linearisation",
    "fuzzy_gradient",
    "kind_named",
    "pade",
    "slope_table",
]

CH_SAT = 0
CH_DEADZONE = 1
CH_BACKLASH = 2
CH_FUZZY = 3
CH_DELAY = 4


@dataclass(frozen=True)
class Linearisation:
    """A channel replaced by a linear system from its inputs ``z`` (n_in) to its output ``v``::

        v = d·z + c·ξ,      ξ' = a ξ + b z          (no ξ when ``a`` is empty: v = d·z)

    Entries of ``d`` that are 0 contribute nothing (not even a signed zero).
    """

    d: tuple[float, ...]
    a: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    b: np.ndarray = field(default_factory=lambda: np.zeros((0, 1)))
    c: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: stem of the names of the states ξ (``<channel>.<state>1 …``)
    state: str = ""


#: ``linearise(par, nonlinear, pade_order, core)``: ``par`` the channel's parameters of one
#: member (2,), ``nonlinear`` "removed" or "slope", ``core`` the compiled batch
Linearise = Callable[[np.ndarray, str, int, "LinearCore"], Linearisation]


@dataclass(frozen=True)
class ChannelKind:
    """One kind of nonlinear channel (a row of :data:`KINDS`).

    Attributes
    ----------
    code : int
        Its number in the compiled arrays (``LinearCore.ch_kind``) and in the kernel.
    name : str
        Its name in results (``"grc1 (saturation)"``) and in public options
        (``simulate_members(slopes={"saturation": 0.0})``).
    n_inputs : int
        Number of input rows ``z`` (the fuzzy surface reads the error and its derivative).
    slope : float
        Nominal slope σ folded into the exact linear part (``v = σ z + r``, only the residual
        ``r`` is explicit): 1 where the channel is the identity most of the time.
    linearise : callable
        The linear map that replaces the channel in :func:`lfckit.analysis.linearize`.
    slope_binding : float or None
        With ``slopes="auto"``, a member in which a channel of this kind is active (binding)
        over 20 % of the horizon is integrated again with this σ; None: never.
    kink : bool
        The kernel adds the second-order kink term of a step in which the input crosses the
        thresholds ±θ0 (slope jumping by ±1 there; :func:`lfckit.sim.kernel._kink_terms`).
    delay : bool
        θ0 is a delay in s, which the plan turns into whole steps and a fraction
        (:func:`lfckit.sim.plan.delay_steps`).
    """

    code: int
    name: str
    n_inputs: int
    slope: float
    linearise: Linearise
    slope_binding: float | None = None
    kink: bool = False
    delay: bool = False


def pade(tau: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    r"""Padé approximation of ``e^{−τ s}`` of order (n, n), as (num, den) in descending powers.

    .. math:: e^{-\tau s} \approx \frac{\sum_k (-1)^k c_k (\tau s)^k}{\sum_k c_k (\tau s)^k},
              \qquad c_k = \frac{(2n-k)!\, n!}{(2n)!\, k!\, (n-k)!}

    Examples
    --------
    >>> num, den = pade(0.1, 1)
    >>> num.round(3), den.round(3)
    (array([-0.05,  1.  ]), array([0.05, 1.  ]))
    """
    if order < 1:
        raise ConfigError(f"pade_order must be >= 1, got {order}", field="pade_order")
    n = order
    c = [
        factorial(2 * n - k) * factorial(n) / (factorial(2 * n) * factorial(k) * factorial(n - k))
        for k in range(n + 1)
    ]
    num = np.array([(-1) ** k * c[k] * tau**k for k in range(n, -1, -1)])
    den = np.array([c[k] * tau**k for k in range(n, -1, -1)])
    return num, den


def fuzzy_gradient(rule_table: np.ndarray, mode: int) -> tuple[float, float]:
    """Gradient of the fuzzy surface at the origin (central differences, step 1e-5)."""
    f = getattr(fuzzy_infer, "py_func", fuzzy_infer)
    h = 1e-5

    def val(a: float, b: float) -> float:
        return float(f(a, b, rule_table, mode))

    g1 = (val(h, 0.0) - val(-h, 0.0)) / (2 * h)
    g2 = (val(0.0, h) - val(0.0, -h)) / (2 * h)
    return g1, g2


def _limit(par: np.ndarray, nonlinear: str, pade_order: int, core: LinearCore) -> Linearisation:
    """A limit is not active at the origin: v = z."""
    return Linearisation(d=(1.0,))


def _band(par: np.ndarray, nonlinear: str, pade_order: int, core: LinearCore) -> Linearisation:
    """Removed (v = z), or its slope at the origin, inside the band or the play (v = 0)."""
    return Linearisation(d=(1.0,) if nonlinear == "removed" else (0.0,))


def _fuzzy(par: np.ndarray, nonlinear: str, pade_order: int, core: LinearCore) -> Linearisation:
    """The surface's gradient at the origin (both modes: the surface is the controller)."""
    return Linearisation(d=fuzzy_gradient(core.rule_table, core.fuzzy_mode))


def _delay(par: np.ndarray, nonlinear: str, pade_order: int, core: LinearCore) -> Linearisation:
    """Padé approximation of order ``pade_order`` of ``e^{−θ0 s}`` (identity for θ0 = 0)."""
    from scipy.signal import tf2ss

    tau = float(par[0])
    if not tau > 0:
        return Linearisation(d=(1.0,))
    a, b, c, d = tf2ss(*pade(tau, pade_order))
    return Linearisation(d=(float(d[0, 0]),), a=a, b=b, c=c[0], state="pade")


#: the channel kinds, indexed by code
KINDS: tuple[ChannelKind, ...] = (
    ChannelKind(CH_SAT, "saturation", n_inputs=1, slope=1.0, linearise=_limit, slope_binding=0.0),
    ChannelKind(CH_DEADZONE, "deadzone", n_inputs=1, slope=1.0, linearise=_band, kink=True),
    ChannelKind(CH_BACKLASH, "backlash", n_inputs=1, slope=1.0, linearise=_band),
    ChannelKind(CH_FUZZY, "fuzzy", n_inputs=2, slope=0.0, linearise=_fuzzy),
    ChannelKind(CH_DELAY, "delay", n_inputs=1, slope=0.0, linearise=_delay, delay=True),
)

#: code → name
CHANNEL_NAMES: dict[int, str] = {k.code: k.name for k in KINDS}
#: code → number of input rows
N_INPUTS: dict[int, int] = {k.code: k.n_inputs for k in KINDS}


def kind_named(name: str, *, field: str = "slopes") -> ChannelKind:
    """The kind called ``name``; a ConfigError listing the kinds otherwise."""
    for k in KINDS:
        if k.name == name:
            return k
    raise ConfigError(
        f"unknown channel kind {name!r}; the kinds are {', '.join(CHANNEL_NAMES.values())}",
        field=field,
    )


def slope_table(slopes: Mapping[str, float] | None = None) -> np.ndarray:
    """σ per code: the defaults of :data:`KINDS`, overridden by ``{kind name: σ}``."""
    out = np.array([k.slope for k in KINDS], dtype=float)
    for name, value in (slopes or {}).items():
        if not isinstance(name, str):
            raise ConfigError(
                f"slopes are keyed by channel kind name ({', '.join(CHANNEL_NAMES.values())}), "
                f"got {name!r}",
                field="slopes",
            )
        out[kind_named(name).code] = float(value)
    return out
