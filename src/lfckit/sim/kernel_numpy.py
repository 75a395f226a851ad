"""Plain-NumPy twin of :func:`lfckit.sim.kernel.etd2_batch` (tests check that they agree).

Same scheme (ETD2RK), written with dense matrices and ``einsum`` over the member axis, without
sparsity or in-place tricks. Slow; for verification only. Delay channels keep their whole input
history in a list (the numba kernel keeps a ring buffer). It returns the trajectory only: the
indices the kernel accumulates on the fly are checked against quadratures of this trajectory
(``tests/sim/test_kernel_twin.py``).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lfckit.sim.assemble import LinearCore
from lfckit.sim.channels import CH_BACKLASH, CH_DEADZONE, CH_DELAY, CH_FUZZY, CH_SAT, KINDS
from lfckit.sim.plan import channel_slopes, delay_steps, discretize, split_channels

__all__ = ["etd2_numpy"]


def _channels(
    core: LinearCore,
    Sz: np.ndarray,
    sl: np.ndarray,
    s: np.ndarray,
    nx: int,
    nw: int,
    mem: np.ndarray,
    commit: bool,
    hist: dict | None = None,
    step: int = 0,
    dt: float = 1.0,
    zs: dict | None = None,
    vs: dict | None = None,
) -> None:
    """Evaluate every channel (the laws of :mod:`lfckit.sim.channels`), writing the residual
    ``phi(z) − σ z`` into ``s[:, nx + nw + k]``; ``zs``/``vs`` collect the first input and the
    output of each channel."""
    from lfckit.control._fuzzy_kernel import fuzzy_infer

    for k in core.ch_order:
        r = core.ch_zrow[k]
        z = np.einsum("mc,mc->m", Sz[:, r, :], s)
        if zs is not None:
            zs[int(k)] = z
        par = core.ch_par[:, k, :]
        kind = core.ch_kind[k]
        if kind == CH_SAT:
            v = np.clip(z, par[:, 0], par[:, 1])
        elif kind == CH_DEADZONE:
            hw = par[:, 0]
            v = np.where(z > hw, z - hw, np.where(z < -hw, z + hw, 0.0))
        elif kind == CH_BACKLASH:
            hw = par[:, 0]
            v = np.minimum(np.maximum(mem[k], z - hw), z + hw)
            if commit:
                mem[k] = v
        elif kind == CH_DELAY:
            # history of the left (predictor) and right (committed) limits, by grid index
            d, f = delay_steps(par[:, 0], dt)
            hm = hist.setdefault((int(k), "-"), {})  # type: ignore[union-attr]
            hp = hist.setdefault((int(k), "+"), {})  # type: ignore[union-attr]
            if not commit or step == 0:
                hm[step] = z.copy()
            if commit:
                hp[step] = z.copy()
            v = np.zeros_like(z)
            for q in range(z.size):
                j0, dq = step - int(d[q]), int(d[q])
                if f[q] == 0.0:
                    src = hp if commit else hm
                    v[q] = z[q] if dq == 0 else (src[j0][q] if j0 >= 0 else 0.0)
                else:
                    zm = hm[j0][q] if j0 >= 0 else 0.0
                    zp = hp[j0 - 1][q] if j0 >= 1 else 0.0
                    v[q] = (1 - f[q]) * zm + f[q] * zp
        elif kind == CH_FUZZY:
            z2 = np.einsum("mc,mc->m", Sz[:, r + 1, :], s)
            f = getattr(fuzzy_infer, "py_func", fuzzy_infer)
            v = np.array([f(a, b, core.rule_table, core.fuzzy_mode) for a, b in zip(z, z2)])
        else:
            raise ValueError(f"the NumPy twin has no channel kind {kind}")
        if vs is not None:
            vs[int(k)] = v
        s[:, nx + nw + k] = v - sl[k] * z


def _kink(core: LinearCore, G1: np.ndarray, zc: dict, zp: dict) -> np.ndarray:
    """The kink term of :func:`lfckit.sim.kernel._kink_terms` (thresholds ±θ0 of the kinds with
    ``kink``: dead zones), shape (M, nx)."""
    out = np.zeros(G1.shape[:2])
    for k in np.flatnonzero([KINDS[c].kink for c in core.ch_kind]):
        z0, dz = zc[int(k)], zp[int(k)] - zc[int(k)]
        hw = core.ch_par[:, k, 0]
        fac = np.zeros_like(z0)
        for zs, jump in ((hw, 1.0), (-hw, -1.0)):
            hit = ((z0 < zs) & (zs < z0 + dz)) | ((z0 + dz < zs) & (zs < z0))
            with np.errstate(invalid="ignore", divide="ignore"):
                th = np.where(hit, (zs - z0) / np.where(dz == 0, 1.0, dz), 0.0)
            fac -= np.where(hit, 0.5 * jump * np.abs(dz) * th * (1 - th), 0.0)
        out += G1[:, :, k] * fac[:, None]
    return out


def etd2_numpy(
    core: LinearCore,
    w_plus: np.ndarray,
    w_minus: np.ndarray,
    dt: float,
    n_steps: int,
    slopes: Mapping[str, float] | None = None,
    *,
    kink_terms: bool = True,
    channels: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate and return the outputs ``y`` at every grid point, shape (n_steps+1, M, ny).

    ``w_plus``/``w_minus`` have shape (n_steps + 1, nw) and are shared by all members;
    ``slopes`` as :func:`lfckit.sim.plan.channel_slopes`. ``kink_terms`` adds the dead-zone
    kink term (as the numba kernel's default). With ``channels``, also return each channel's
    first input ``z`` and output ``v`` at every grid point (the committed values), each of
    shape (n_steps+1, M, nv): ``(y, z, v)``.
    """
    m, nx, _ = core.A.shape
    nw, nv = core.Bw.shape[2], core.Bv.shape[2]
    sl = channel_slopes(core, slopes)
    A, Bw, Br, Sz, Sy = split_channels(core, sl)
    Bu = np.concatenate([Br, Bw], axis=2)
    Phi, G1, G2 = discretize(A, Bu, dt)
    s = np.zeros((m, nx + nw + nv))
    mem = np.zeros((max(nv, 1), m))
    s[:, nx : nx + nw] = w_plus[0]
    hist: dict = {}
    zc: dict = {}
    zp: dict = {}
    vc: dict = {}
    _channels(core, Sz, sl, s, nx, nw, mem, True, hist, 0, dt, zc, vc)
    ys = [np.einsum("myc,mc->my", Sy, s)]
    z_rec = [_stack(zc, nv, m)]
    v_rec = [_stack(vc, nv, m)]
    for k in range(n_steps):
        un = np.concatenate([s[:, nx + nw :], s[:, nx : nx + nw]], axis=1)
        a = np.einsum("mij,mj->mi", Phi, s[:, :nx]) + np.einsum("mij,mj->mi", G1, un)
        sa = s.copy()
        sa[:, :nx] = a
        sa[:, nx : nx + nw] = w_minus[k + 1]
        _channels(core, Sz, sl, sa, nx, nw, mem, False, hist, k + 1, dt, zp)
        ua = np.concatenate([sa[:, nx + nw :], sa[:, nx : nx + nw]], axis=1)
        s = sa.copy()
        s[:, :nx] = a + np.einsum("mij,mj->mi", G2, ua - un)
        if kink_terms:
            s[:, :nx] += _kink(core, G1, zc, zp)
        s[:, nx : nx + nw] = w_plus[k + 1]
        _channels(core, Sz, sl, s, nx, nw, mem, True, hist, k + 1, dt, zc, vc)
        ys.append(np.einsum("myc,mc->my", Sy, s))
        if channels:
            z_rec.append(_stack(zc, nv, m))
            v_rec.append(_stack(vc, nv, m))
    if channels:
        return np.array(ys), np.array(z_rec), np.array(v_rec)
    return np.array(ys)


def _stack(d: dict, nv: int, m: int) -> np.ndarray:
    """Per-channel values {k: (M,)} as an array (M, nv)."""
    out = np.zeros((m, nv))
    for k, v in d.items():
        out[:, k] = v
    return out
