"""The EN 50317 low-pass without scipy.signal: a digital Butterworth in second-order
sections and its zero-phase (forward-backward) application, compiled.

Importing scipy.signal costs a sweep worker or a ``pancat run`` 0.7-1.4 s on a 2-core
machine (it imports scipy.stats and its array-API layers), once per process, for the one
filter every run's statistics need. This module gives the same filter:

- design (`lowpass_sos`): the analog prototype's poles p_k = -exp(i pi m / (2N)),
  m = -N+1, -N+3, ..., N-1, scaled to the pre-warped cut-off w = 4 tan(pi fc / fs) (the
  frequencies normalised to fs = 2), mapped by the bilinear transform
  z = (4 + p) / (4 - p) with N zeros at z = -1 and the gain w^N / prod(4 - p); sections
  of one conjugate pair each (a real pole with a pole at the origin for odd N), the poles
  nearest the unit circle last, two zeros at -1 in each (one, and one at the origin, in
  the last for odd N), the gain in the first section's numerator: the arrangement of
  `scipy.signal.butter(..., output="sos")`.
- application (`zero_phase`): odd extension by 3 (2 n_sections + 1) samples at both ends,
  each section's steady state for a constant input (`steady_state`) scaled by the first
  sample, a forward pass, the same from the end on the reversed output: the algorithm of
  `scipy.signal.sosfiltfilt`. The sections run in transposed direct form II
  (`filter_sections`, compiled), the arithmetic of `scipy.signal.sosfilt`.

The results equal SciPy's to roundoff (tests: the sections to 1e-13, the filtered
records to 1e-12 of their scale). `pancat.results.statistics.low_pass` uses SciPy's own
functions on the reference compute path.
"""

from __future__ import annotations

import math

import numpy as np

from pancat.kernels import njit


def lowpass_sos(order: int, cutoff_hz: float, fs_hz: float) -> np.ndarray:
    """Digital Butterworth low-pass of `order` with cut-off `cutoff_hz` [Hz] at sampling
    `fs_hz` [Hz] (0 < fc < fs / 2), as second-order sections (n_sections, 6) rows
    [b0, b1, b2, 1, a1, a2] (see the module docstring)."""
    if order < 1 or not 0.0 < cutoff_hz < 0.5 * fs_hz:
        raise ValueError(f"need order >= 1 and 0 < cut-off < fs / 2, got order {order}, "
                         f"cut-off {cutoff_hz} Hz, fs {fs_hz} Hz")
    m = np.arange(-order + 1, order, 2)
    analog = -np.exp(1j * math.pi * m / (2 * order))
    warped = 4.0 * math.tan(math.pi * cutoff_hz / fs_hz)  # fs normalised to 2: 2 fs tan(...)
    p = warped * analog
    gain = float(np.real(warped**order / np.prod(4.0 - p)))
    z_poles = (4.0 + p) / (4.0 - p)
    sos = _sections(z_poles, order)
    sos[0, :3] *= gain
    return sos


def _sections(z_poles: np.ndarray, order: int) -> np.ndarray:
    """The poles and the N zeros at -1 paired into sections as `scipy.signal.zpk2sos`
    pairs them ("nearest"): an odd count gets a pole and a zero at the origin; the pole
    nearest the unit circle fills the last section, with its conjugate (or, real, the
    next real pole nearest the circle) and the two zeros nearest it; and so on backwards.
    Rows [b0, b1, b2, 1, a1, a2] of unit gain, shape ((N + 1) // 2, 6)."""
    poles = [complex(q) for q in z_poles if q.imag > 0]  # one of each conjugate pair
    poles += [float(q.real) for q in z_poles if q.imag == 0]
    zeros = [-1.0] * order
    if order % 2:
        poles.append(0.0)
        zeros.append(0.0)
    sos = np.zeros(((order + 1) // 2, 6))
    for si in range(sos.shape[0] - 1, -1, -1):
        p1 = poles.pop(int(np.argmin([abs(1.0 - abs(q)) for q in poles])))
        if isinstance(p1, float):  # real: with the real pole nearest the circle
            reals = [k for k, q in enumerate(poles) if isinstance(q, float)]
            p2 = poles.pop(reals[int(np.argmin([abs(abs(poles[k]) - 1.0) for k in reals]))])
            a = (1.0, -(p1 + p2), p1 * p2)
        else:
            a = (1.0, -2.0 * p1.real, abs(p1) ** 2)
        z1 = zeros.pop(int(np.argmin([abs(z - p1) for z in zeros])))
        z2 = zeros.pop(int(np.argmin([abs(z - p1) for z in zeros])))
        sos[si] = (1.0, -(z1 + z2), z1 * z2, *a)
    return sos


def steady_state(sos: np.ndarray) -> np.ndarray:
    """Each section's state (n_sections, 2) in the steady state of a unit constant input
    (`scipy.signal.sosfilt_zi`): section s sees the DC gain of the sections before it."""
    zi = np.empty((sos.shape[0], 2))
    scale = 1.0
    for s, (b0, b1, b2, _, a1, a2) in enumerate(sos):
        # (I - A^T) z = b[1:] - a[1:] b0, A the companion matrix of [1, a1, a2]
        lhs = np.array([[1.0 + a1, -1.0], [a2, 1.0]])
        zi[s] = scale * np.linalg.solve(lhs, [b1 - a1 * b0, b2 - a2 * b0])
        scale *= (b0 + b1 + b2) / (1.0 + a1 + a2)
    return zi


@njit
def filter_sections(sos, x, zi):  # pragma: no cover - compiled
    """x (n,) through the sections (n_sections, 6) in place, transposed direct form II;
    zi (n_sections, 2): the initial state, left as the final state."""
    n_sec = sos.shape[0]
    for i in range(x.size):
        v = x[i]
        for s in range(n_sec):
            y = sos[s, 0] * v + zi[s, 0]
            zi[s, 0] = sos[s, 1] * v - sos[s, 4] * y + zi[s, 1]
            zi[s, 1] = sos[s, 2] * v - sos[s, 5] * y
            v = y
        x[i] = v


def zero_phase(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """`x` (n,) filtered forward and backward by `sos` (zero phase), shape (n,); needs
    n > 3 (2 n_sections + 1) (raises ValueError otherwise, as SciPy does)."""
    x = np.asarray(x, dtype=float)
    taps = 2 * sos.shape[0] + 1 - min(int(np.sum(sos[:, 2] == 0)), int(np.sum(sos[:, 5] == 0)))
    edge = 3 * taps
    if x.ndim != 1 or x.size <= edge:
        raise ValueError(f"the record must be 1-D and longer than {edge} samples (the "
                         f"filter's padding), got shape {x.shape}")
    ext = np.concatenate((2.0 * x[0] - x[edge:0:-1], x,
                          2.0 * x[-1] - x[-2 : -(edge + 2) : -1]))
    zi = steady_state(sos)
    state = zi * ext[0]
    filter_sections(sos, ext, state)
    back = ext[::-1].copy()
    state = zi * back[0]
    filter_sections(sos, back, state)
    return back[::-1][edge:-edge].copy()


def causal(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """`x` (n,) filtered once, forward, from a zero state (`scipy.signal.sosfilt`)."""
    y = np.array(x, dtype=float)
    filter_sections(sos, y, np.zeros((sos.shape[0], 2)))
    return y
