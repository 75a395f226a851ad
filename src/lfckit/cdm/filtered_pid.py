r"""Bc/Ac of a CDM controller with Ac = a2 s² + a1 s read as a parallel filtered PID."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from lfckit.cdm._poly import as_poly, format_received
from lfckit.errors import DesignError

__all__ = ["FilteredPid", "as_filtered_pid"]


class FilteredPid(NamedTuple):
    r"""Parallel filtered PID equivalent of Bc/Ac: Kp + Ki/s + Kd s / (1 + s/|pole|).

    Attributes
    ----------
    Kp : float, pu/pu
    Ki : float, 1/s
    Kd : float, s
    pole : float, rad/s
        The derivative filter pole, −a1/a2 (negative).
    """

    Kp: float
    Ki: float
    Kd: float
    pole: float


def as_filtered_pid(ac: ArrayLike, bc: ArrayLike) -> FilteredPid:
    r"""Write Bc/Ac with Ac = a2 s² + a1 s as a filtered PID (Kp, Ki, Kd, pole).

    Parameters
    ----------
    ac : array_like, shape (3,)
        ``[a2, a1, 0]``, a2 != 0, a1 != 0.
    bc : array_like, shape (<= 3,)
        ``[b2, b1, b0]`` (shorter arrays are padded with leading zeros).

    Returns
    -------
    FilteredPid

    Notes
    -----
    With :math:`T = a_2/a_1`,

    .. math::
        \frac{b_2 s^2 + b_1 s + b_0}{a_1 s (1 + T s)}
        = K_p + \frac{K_i}{s} + \frac{K_d s}{1 + T s}, \quad
        K_i = \frac{b_0}{a_1},\;
        K_p = \frac{b_1 - b_0 T}{a_1},\;
        K_d = \frac{b_2 - b_1 T + b_0 T^2}{a_1},\;
        \text{pole} = -\frac{1}{T} = -\frac{a_1}{a_2}.

    The loop applies u = −(Kp + Ki/s + Kd s/(1 + Ts))·ACE. For the paper's area-1
    controller: Kp ≈ 6.11, Ki ≈ 10.10, Kd ≈ 3.40 s, pole ≈ −1451 rad/s.
    """
    a = as_poly(ac, "ac", min_len=3)
    b = as_poly(bc, "bc", min_len=1, leading_nonzero=False)
    if a.size != 3 or a[2] != 0.0 or a[1] == 0.0:
        raise DesignError(
            f"ac: received {format_received(a)}, expected [a2, a1, 0] with a2 != 0 and "
            f"a1 != 0 (Ac = a2 s^2 + a1 s); hint: only this structure is a filtered PID"
        )
    b = np.trim_zeros(b, "f") if np.any(b != 0.0) else np.zeros(1)
    if b.size > 3:
        raise DesignError(
            f"bc: received {format_received(b)} of degree {b.size - 1}, expected degree <= 2 "
            f"(deg Bc <= deg Ac for a proper controller)"
        )
    b = np.concatenate((np.zeros(3 - b.size), b))
    a2, a1 = float(a[0]), float(a[1])
    b2, b1, b0 = (float(v) for v in b)
    t = a2 / a1
    ki = b0 / a1
    kp = (b1 - b0 * t) / a1
    kd = (b2 - b1 * t + b0 * t * t) / a1
    return FilteredPid(Kp=kp, Ki=ki, Kd=kd, pole=-a1 / a2)
