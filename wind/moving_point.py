"""Wind seen by a point moving along the line (the pantograph at x0 + V t).

Linear interpolation between sections is wrong twice: mid-section the variance drops to
sum var_l (1 + rho_l)/2 (85 % for u, 66 % for w with the defaults and 5 m sections), and
that periodic dip is a periodic mean of u^2, so the loads, which go with (U + u)^2, get a
false line at V / dx (16.7 Hz at 300 km/h); the series' own spectrum gets the sinc^2
notch of the interpolation there. Instead the moving point is sampled from the
*same* field: for each frequency the section amplitudes Z_k are one realisation of a
Markov (Ornstein-Uhlenbeck) process in x with correlation exp(-a |dx|); the amplitude at
any x between two sections is drawn from the exact conditional law of that process
given its neighbours (the OU bridge: mean  A Z_left + B Z_right,  variance V)
    A = r1 (1 - r2^2) / (1 - R^2),  B = r2 (1 - r1^2) / (1 - R^2),
    V = (1 - r1^2)(1 - r2^2) / (1 - R^2),  r1 = e^{-a d1}, r2 = e^{-a d2}, R = r1 r2,
point after point (the previous point is the left neighbour), and the series is the
direct sum  U + sum_l a_l Re(Z_l(x(t)) e^{i 2 pi f_l t}). The sections are not changed,
the joint statistics of sections and moving point are exactly those of the model, the
point variance is kept everywhere and nothing happens at V / dx.

What a moving point sees is NOT the point spectrum: in a field whose coherence decays
along x, a probe crossing it at speed V decorrelates faster. Within Davenport's model the
probe's autocovariance is  R(tau) = sum_l var_l exp(-a_l V |tau|) cos(2 pi f_l tau),  a
Lorentzian broadening of each line (`moving_point_psd`), of the same total variance; at
V = 0 it is the point spectrum.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from numpy.typing import ArrayLike

from wind import _kernels
from wind.errors import WindInputError
from wind.field import ComponentSpectrum, WindField
from wind.threads import map_components

GROUP_AMPLITUDES = 65536
"""Amplitudes bridged together (intervals per group = this // n_f): sets the order in which
the innovations are drawn, hence the realisation; never change it."""


def bridge_weights(rate: np.ndarray, d_left: ArrayLike, d_right: ArrayLike
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """OU-bridge weights (A, B, sqrt(V)) for points d_left [m] after their left and
    d_right [m] before their right neighbour, decay rates `rate` [1/m] > 0; all arguments
    broadcast together. A point on a neighbour (d = 0) gets that neighbour's value (V = 0);
    d_left + d_right must be > 0."""
    dl, dr = np.asarray(d_left, float), np.asarray(d_right, float)
    e1, e2 = np.expm1(-rate * dl), np.expm1(-rate * dr)
    e = np.expm1(-rate * (dl + dr))
    q1, q2, q = -e1 * (2.0 + e1), -e2 * (2.0 + e2), -e * (2.0 + e)
    return (1.0 + e1) * q2 / q, (1.0 + e2) * q1 / q, np.sqrt(q1 * q2 / q)


def unit_innovations(rng: np.random.Generator, n: int) -> np.ndarray:
    """Complex innovations of unit variance, E|xi|^2 = 1, uncorrelated [-], shape (n,).

    Real and imaginary parts are independent uniforms of variance 1/2 (cheaper than
    Gaussian or unit-modulus draws; only second moments enter the field's statistics),
    drawn as (re, im) pairs: (draw - 0.5) sqrt(6). The compiled bridge
    (`wind._kernels.bridge_group`) takes the same draws and scales them itself.
    """
    parts = rng.random(2 * n)
    parts -= 0.5
    parts *= np.sqrt(6.0)
    return parts.view(complex)


def _bridged_amplitudes(xs: np.ndarray, z_sec: np.ndarray, rate: np.ndarray, x: np.ndarray,
                        rng: np.random.Generator
                        ) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, int]]:
    """Yield (j, z, row, r): amplitudes z (len(j), n_f) at the points x[j] (x sorted
    increasing), the rows of their intervals within the group and their rank r within
    their interval.

    The Markov chain runs along each interval between sections, so the r-th point of every
    interval of a group is bridged at once (groups of about 65 000 amplitudes); within an
    interval the blocks come in increasing x.
    """
    rate = np.maximum(rate, 1e-12)[None, :]  # C = 0: the fully coherent limit
    k = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
    rank = np.arange(x.size) - np.searchsorted(k, k, side="left")
    intervals = np.unique(k)
    group = max(1, GROUP_AMPLITUDES // rate.size)
    for g in range(0, intervals.size, group):
        ids = intervals[g : g + group]
        lo, hi = np.searchsorted(k, ids[0], side="left"), np.searchsorted(k, ids[-1], "right")
        z_left, x_left = z_sec[ids].copy(), xs[ids].copy()
        for r in range(int(rank[lo:hi].max()) + 1):
            j = lo + np.flatnonzero(rank[lo:hi] == r)
            row = np.searchsorted(ids, k[j])
            a, b, sd = bridge_weights(rate, (x[j] - x_left[row])[:, None],
                                      (xs[k[j] + 1] - x[j])[:, None])
            z = a * z_left[row]
            z += b * z_sec[k[j] + 1]
            z += sd * unit_innovations(rng, z.size).reshape(z.shape)
            z_left[row], x_left[row] = z, x[j]
            yield j, z, row, r


def _moving_component(field: WindField, spec: ComponentSpectrum, z_sec: np.ndarray,
                      x: np.ndarray, t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Fluctuation [m/s] of one component at (x_j, t_j), x sorted increasing; shape (n,).

    Direct sum over the lines of the bridged amplitudes; the phasors advance by one
    complex product per time step when the step is constant (re-evaluated every 256).
    A fixed point (all x equal) is bridged once and synthesised in blocks of times.
    """
    amp, omega = spec.amplitudes_ms, 2.0 * np.pi * spec.frequencies_hz
    out = np.empty(x.size)
    if x.size and x[0] == x[-1]:
        _, z, _, _ = next(_bridged_amplitudes(field.x_m, z_sec, spec.decay_per_m, x[:1], rng))
        for lo in range(0, t.size, 256):
            phase = np.outer(t[lo : lo + 256], omega)
            out[lo : lo + 256] = (np.cos(phase) * z[0].real - np.sin(phase) * z[0].imag) @ amp
        return out
    dt = np.diff(t)
    uniform = t.size > 1 and bool(np.all(np.abs(dt - dt[0]) <= 1e-12 * max(1.0, abs(t[-1]))))
    if _kernels.use_kernels():
        return np.asarray(_moving_component_kernel(field.x_m, z_sec, spec, x, t, rng, uniform))
    step = np.exp(1j * omega * dt[0])[None, :] if uniform else None
    prev_rows, prev_ph = np.empty(0, dtype=np.intp), np.empty((0, omega.size), dtype=complex)
    for j, z, row, r in _bridged_amplitudes(field.x_m, z_sec, spec.decay_per_m, x, rng):
        if r == 0 or step is None or r % 256 == 0:
            phase = np.outer(t[j], omega)
            ph = np.cos(phase) + 1j * np.sin(phase)
        else:  # rows of rank r are a subset of those of rank r - 1 (sorted)
            ph = prev_ph[np.searchsorted(prev_rows, row)] * step
        prev_rows, prev_ph = row, ph
        out[j] = (z.real * ph.real - z.imag * ph.imag) @ amp
    return out


def _moving_component_kernel(xs: np.ndarray, z_sec: np.ndarray, spec: ComponentSpectrum,
                             x: np.ndarray, t: np.ndarray, rng: np.random.Generator,
                             uniform: bool) -> np.ndarray:
    """`_moving_component` by the compiled kernel (`wind._kernels.bridge_group`): the same
    groups and the same draws in the same order as the reference, equal to roundoff."""
    from wind import _pcg64  # imports numba: only on the compiled path
    rate = np.maximum(spec.decay_per_m, 1e-12)
    n_f = rate.size
    omega = 2.0 * np.pi * spec.frequencies_hz
    step = np.exp(1j * omega * (t[1] - t[0])) if uniform else np.ones(n_f, dtype=complex)
    k = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
    first = np.searchsorted(k, k, side="left")
    rank = np.arange(x.size) - first
    intervals = np.unique(k)
    group = max(1, GROUP_AMPLITUDES // n_f)
    out = np.empty(x.size)
    e2buf = np.empty((int(rank.max()) + 1, n_f))
    rows = np.empty(x.size, dtype=np.intp)
    z_pairs = np.ascontiguousarray(z_sec).view(np.float64)  # (re, im) pairs, no copy
    step_r, step_i = np.ascontiguousarray(step.real), np.ascontiguousarray(step.imag)
    parts = np.empty(2 * n_f * min(x.size, int(rank.max() + 1) * group))
    lengths = np.diff(xs)  # distinct interval lengths (to roundoff of the positions)
    tol = 1e-12 * max(1.0, float(np.max(np.abs(xs))))
    order = np.argsort(lengths, kind="stable")
    new = np.concatenate(([True], np.diff(lengths[order]) > tol))
    len_row = np.empty(lengths.size, dtype=np.intp)
    len_row[order] = np.cumsum(new) - 1
    e_len = np.expm1(-rate[None, :] * lengths[order][new][:, None])
    ph_r, ph_i = np.empty(n_f), np.empty(n_f)
    for g in range(0, intervals.size, group):
        ids = intervals[g : g + group]
        lo = int(np.searchsorted(k, ids[0], side="left"))
        hi = int(np.searchsorted(k, ids[-1], side="right"))
        order = np.lexsort((np.arange(lo, hi), rank[lo:hi]))  # rank-major, as drawn
        rows[lo + order] = np.arange(hi - lo)
        innov = parts[: 2 * n_f * (hi - lo)].reshape(hi - lo, 2 * n_f)
        # the draws of unit_innovations (NumPy's bits, in lanes), scaled in the kernel
        _pcg64.pcg64_random(rng, innov.reshape(-1))
        _kernels.bridge_group(xs, z_pairs, rate, spec.amplitudes_ms, omega, step_r, step_i,
                              x, t, k, rows, innov, lo, hi, uniform, out, e2buf, e_len,
                              len_row, ph_r, ph_i)
    return out


def moving_point_series(field: WindField, x0_m: float, speed_ms: float, t_s: np.ndarray,
                        probe: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Along-wind u and vertical w [m/s] seen by a point at x0 + V t.

    Args:
        field: the generated field (its sections bracket every position visited).
        x0_m: position at t = 0 [m].
        speed_ms: speed along +x [m/s], >= 0 (0 gives a fixed point).
        t_s: times [s], shape (n,), increasing (any step; need not be the field's).
        probe: index of the probe's random stream (SeedSequence(seed, (2, probe))); two
            pantographs use two indices. Same field + same probe -> same series.

    Returns:
        (u_ms including the mean U, w_ms), each shape (n,).
    """
    t = np.asarray(t_s, dtype=float)
    x = x0_m + speed_ms * t
    if t.size == 0:
        return np.empty(0), np.empty(0)
    if speed_ms < 0 or t.ndim != 1 or np.any(np.diff(t) < 0):
        raise WindInputError(field.params.source, "moving point",
                             "need speed >= 0 and increasing times")
    if field.x_m.size < 2 or x.min() < field.x_m[0] or x.max() > field.x_m[-1]:
        raise WindInputError(field.params.source, "moving point",
                             f"positions {x.min():.1f}..{x.max():.1f} m leave the sections "
                             f"{field.x_m[0]:.1f}..{field.x_m[-1]:.1f} m")

    def component(key: int) -> np.ndarray:
        comp = ("u", "w")[key]
        rng = np.random.Generator(np.random.PCG64(
            np.random.SeedSequence(field.params.seed, spawn_key=(2, probe, key))))
        return _moving_component(field, field.spectra[comp], field.amplitudes[comp], x, t,
                                 rng)

    result = map_components(component, (0, 1))  # u and w side by side (wind.threads)
    result[0] += field.params.mean_speed_ms
    return result[0], result[1]


def moving_point_psd(spec: ComponentSpectrum, speed_ms: float, f_hz: np.ndarray,
                     time_step_s: float | None = None) -> np.ndarray:
    """Expected one-sided PSD [m^2/s^2/Hz] of the moving point's series, at f_hz (n,).

    Each synthesis line of variance var_l becomes a Lorentzian of rate b_l = a_l V:
    continuous time, S(f) = sum_l var_l [L(f - f_l) + L(f + f_l)],
    L(v) = 2 b / (b^2 + (2 pi v)^2). With time_step_s, the exact PSD of the sampled
    series (all aliases folded in): with rho = exp(-b dt), phi = 2 pi f dt,
    S(f) = dt sum_l var_l [P(phi - theta_l) + P(phi + theta_l)], theta_l = 2 pi f_l dt,
    P(x) = (1 - rho^2) / (1 - 2 rho cos x + rho^2). At V = 0 the lines stay lines: use
    the point spectrum instead.
    """
    if speed_ms <= 0:
        raise WindInputError("moving_point_psd", "speed_ms", "must be > 0 (V = 0 is the point PSD)")
    var = 0.5 * spec.amplitudes_ms**2
    b = spec.decay_per_m * speed_ms
    f = np.asarray(f_hz, dtype=float)[:, None]
    fl = spec.frequencies_hz[None, :]
    if time_step_s is None:
        lor = 2.0 * b / (b**2 + (2.0 * np.pi * (f - fl)) ** 2)
        lor += 2.0 * b / (b**2 + (2.0 * np.pi * (f + fl)) ** 2)
        return np.asarray(lor @ var)
    rho = np.exp(-b * time_step_s)
    num = -np.expm1(-2.0 * b * time_step_s)
    phi, theta = 2.0 * np.pi * f * time_step_s, 2.0 * np.pi * fl * time_step_s
    p = num / (1.0 - 2.0 * rho * np.cos(phi - theta) + rho**2)
    p += num / (1.0 - 2.0 * rho * np.cos(phi + theta) + rho**2)
    return np.asarray(time_step_s * (p @ var))
