"""Compiled kernels of the wind package (numba), with a plain-Python fallback.

`wind` never imports `pancat`, so it has its own minimal numba seam: `njit` gives
numba's `njit(cache=True, nogil=True)` of the function, compiled (or loaded from the
cache) at its first call, cache=False when no cache directory is writable, and the plain
Python function when numba is missing or fails. `NUMBA_AVAILABLE` says whether numba is
installed.
Environment variable `PANCAT_COMPUTE_PATH=reference` makes the callers
(`wind.moving_point`) take their NumPy reference implementation instead.

The kernels here are the moving point's OU-bridge series (`bridge_group`, see
`wind.moving_point` for the law) and the field's section recursion (`markov_chain`,
bit-identical). The bridge does the same arithmetic as the reference except for three
exact identities that remove most transcendental calls:
- e2 = expm1(-a d_right) of a point follows from the next point's by
  e2 = e2' + e_h + e2' e_h (e_h = expm1(-a h), h the step between the two points);
- the total e = expm1(-a (d_left + d_right)) of a point of rank r > 0 is e2 of the
  point before it (d_left + d_right is the distance from that point to the section);
- e_h is cached while the step between points stays the same (to 1e-12 of the position);
the two expm1 left per interval (its first and last point) are evaluated in vector lanes
(`negative_expm1`, within 4 ulp; numba's math.expm1 is a scalar library call, 10 ns here,
a third of the kernel's time), and its sum over the lines runs in vector lanes
(reassociated). So the series equals the reference to roundoff, not bit for bit.

`unit_phasors` gives the field's random phasors exp(i 2 pi r) by a polynomial sine and
cosine that vectorise (the reference: NumPy's cos and sin of 2 pi r, ten times slower
here); the two agree to roundoff (within 1e-15), the kernel being the closer to the exact
values (its argument reduction is exact).
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys
import threading
import types
from collections.abc import Callable
from typing import Any

import numpy as np

NUMBA_AVAILABLE = importlib.util.find_spec("numba") is not None
"""numba is installed (imported at the first kernel call: importing `wind` stays cheap)."""


def _cache_writable() -> bool:
    """Whether numba can cache next to this file or in NUMBA_CACHE_DIR."""
    folder = os.environ.get("NUMBA_CACHE_DIR") or os.path.dirname(os.path.abspath(__file__))
    return os.access(folder, os.W_OK)


_COMPILING = threading.RLock()
"""Held while a kernel is compiled or loaded (a kernel's compilation may compile those it
calls: reentrant)."""


class _Kernel:
    """numba.njit(cache=True, nogil=True, error_model="numpy") of `func` at its first call;
    the plain function if numba does not import or compile (one line on stderr). A kernel
    may call another kernel of this module: it is compiled against that kernel's numba
    dispatcher."""

    def __init__(self, func: Callable[..., Any], fastmath: frozenset[str] = frozenset()) -> None:
        self.py_func = func
        self.fastmath = fastmath
        self._run: Callable[..., Any] | None = None
        self._dispatcher: Any = None
        self.__name__, self.__doc__ = func.__name__, func.__doc__

    def __call__(self, *args: Any) -> Any:
        run = self._run
        if run is None:
            with _COMPILING:  # the components' threads may call a kernel first together
                if self._run is None:
                    self._run = self._compile()
                run = self._run
        return run(*args)

    def dispatcher(self) -> Any:
        """numba's dispatcher of this kernel, made once (raises what numba raises)."""
        if self._dispatcher is None:
            import numba

            func = self.py_func
            calls = {name: g for name, g in func.__globals__.items()
                     if name in func.__code__.co_names and isinstance(g, _Kernel)}
            if calls:  # the same code, its kernel globals bound to their dispatchers
                bound = dict(func.__globals__)
                bound.update({name: g.dispatcher() for name, g in calls.items()})
                func = types.FunctionType(func.__code__, bound, func.__name__,
                                          func.__defaults__, func.__closure__)
                func.__qualname__, func.__module__ = (self.py_func.__qualname__,
                                                      self.py_func.__module__)
            # error_model="numpy": a float division by zero gives inf/nan instead of a
            # Python exception check, which also lets LLVM vectorise the loops
            self._dispatcher = numba.njit(cache=_cache_writable(), nogil=True,
                                          error_model="numpy",
                                          fastmath=set(self.fastmath))(func)
        return self._dispatcher

    def _compile(self) -> Callable[..., Any]:
        try:
            compiled: Callable[..., Any] = self.dispatcher()
            return compiled
        except Exception as exc:  # noqa: BLE001 - never crash on a numba problem
            print(f"wind: numba unavailable for {self.__name__} ({exc}); using Python",
                  file=sys.stderr)
            return self.py_func


def njit(func: Callable[..., Any]) -> Callable[..., Any]:
    """The compiled-at-first-call kernel of `func`, or `func` itself without numba."""
    return _Kernel(func) if NUMBA_AVAILABLE else func


def njit_fastmath(*flags: str) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """`njit` with these LLVM fast-math flags (e.g. "reassoc": sums in vector lanes)."""
    def decorate(func: Callable[..., Any]) -> Callable[..., Any]:
        return _Kernel(func, frozenset(flags)) if NUMBA_AVAILABLE else func
    return decorate


def use_kernels() -> bool:
    """True when the compiled kernels should run: numba present and not disabled
    (NUMBA_DISABLE_JIT, as in `pancat.kernels`), path not 'reference'."""
    return (NUMBA_AVAILABLE and os.environ.get("NUMBA_DISABLE_JIT", "0") in ("", "0")
            and os.environ.get("PANCAT_COMPUTE_PATH", "auto") != "reference")


_EXPM1_P = (1.2617719307481059087798e-4, 3.0299440770744196129956e-2,
            9.9999999999999999991025e-1)
_EXPM1_Q = (3.0019850513866445504159e-6, 2.5244834034968410419224e-3,
            2.2726554820815502876593e-1, 2.0000000000000000000897e0)
"""Pade form of expm1 on |r| <= ln(2)/2: e = r P(r^2) / (Q(r^2) - r P(r^2)), expm1(r) = 2 e
(S. L. Moshier's Cephes library, expm1.c)."""
_LN2_HI, _LN2_LO = 6.93145751953125e-1, 1.42860682030941723212e-6  # ln 2 = hi + lo
_POW2_NEG = 2.0 ** -np.arange(0, 1011, dtype=np.float64)
"""2^-k for k = 0..1010, exact (the scale of the reduced expm1; a table lookup vectorises
where building the exponent's bits would not)."""


@njit
def negative_expm1(x: Any, out: Any) -> None:  # pragma: no cover - compiled
    """out[i] = expm1(x[i]) for x (n,) <= 0, within 4 ulp (a test keeps it so), in vector
    lanes (numba's math.expm1 is a scalar library call: 10 ns here, this 3).

    x = k ln 2 + r with k = round(x / ln 2) (Cody-Waite, two-part ln 2) and |r| <= ln(2)/2,
    then expm1(x) = 2^k expm1(r) + (2^k - 1); x below -700 gives -1 (as expm1 does, to
    double precision).
    """
    p0, p1, p2 = _EXPM1_P
    q0, q1, q2, q3 = _EXPM1_Q
    for i in range(x.size):
        v = max(x[i], -700.0)
        k = math.floor(v * (1.0 / math.log(2.0)) + 0.5)
        r = (v - k * _LN2_HI) - k * _LN2_LO
        rr = r * r
        pr = r * ((p0 * rr + p1) * rr + p2)
        e = pr / ((((q0 * rr + q1) * rr + q2) * rr + q3) - pr)
        s = _POW2_NEG[int(-k)]
        out[i] = s * (e + e) + (s - 1.0)


@njit_fastmath("reassoc")  # the line sum in vector lanes
def bridge_group(xs: Any, z_sec: Any, rate: Any, amp: Any,  # pragma: no cover
                 omega: Any,
                 step_r: Any, step_i: Any, x: Any, t: Any, k: Any, rows: Any, innov: Any,
                 lo: Any, hi: Any, uniform: Any, out: Any, e2buf: Any, e_len: Any,
                 len_row: Any, pr: Any, pi: Any) -> None:
    """Bridge the points lo..hi-1 (one group of intervals) and write their series.

    Args:
        xs: section positions (n_sec,); z_sec: the section amplitudes as (re, im) pairs,
            (n_sec, 2 n_f) (the complex (n_sec, n_f) array viewed as floats: no copy).
        rate: decay rates (n_f,) [1/m], > 0; amp: line amplitudes (n_f,) [m/s].
        omega: angular frequencies (n_f,) [rad/s]; step_r, step_i: exp(i omega dt) (n_f,).
        x, t: point positions and times (n,), x increasing; k: interval of each point.
        rows: row of each point in `innov` (the reference's draw order).
        innov: the group's uniform draws on [0, 1), (n_group, 2 n_f) as (re, im) pairs;
            the innovation is (draw - 0.5) sqrt(6), as in
            `wind.moving_point.unit_innovations` (scaled here: two passes fewer).
        uniform: constant time step (phasors advance by `step`, recomputed exactly every
            256 points and at the group's first point).
        out: (n,) written at lo..hi-1; e2buf: scratch (>= points per interval, n_f).
        e_len: expm1(-rate L) of the distinct interval lengths L, (n_len, n_f);
            len_row: (n_sec - 1,) row of each interval in it.
        pr, pi: the phasor exp(i omega t) carried from point to point, (n_f,) each.
    """
    n_f = rate.size
    root6 = math.sqrt(6.0)
    zr, zi = np.empty(n_f), np.empty(n_f)
    wa, wb, ws = np.empty(n_f), np.empty(n_f), np.empty(n_f)
    e1v = np.empty(n_f)
    eh = np.empty(n_f)
    arg = np.empty(n_f)
    h_cached = -1.0
    j0 = lo
    while j0 < hi:
        kk = k[j0]
        j1 = j0
        while j1 + 1 < hi and k[j1 + 1] == kk:
            j1 += 1
        xr = xs[kk + 1]
        m = j1 - j0
        # e2 of the last point exactly, then backwards by the step identity
        d = xr - x[j1]
        for f in range(n_f):
            arg[f] = -rate[f] * d
        negative_expm1(arg, e2buf[m])
        for i in range(m - 1, -1, -1):
            h = x[j0 + i + 1] - x[j0 + i]
            if abs(h - h_cached) > 1e-12 * max(1.0, abs(x[j0 + i])):
                h_cached = h
                for f in range(n_f):
                    arg[f] = -rate[f] * h
                negative_expm1(arg, eh)
            for f in range(n_f):
                e2 = e2buf[i + 1, f]
                e2buf[i, f] = e2 + eh[f] + e2 * eh[f]
        for i in range(m + 1):
            j = j0 + i
            row = rows[j]
            if i == 0:
                dl = x[j] - xs[kk]
                for f in range(n_f):
                    arg[f] = -rate[f] * dl
                    zr[f], zi[f] = z_sec[kk, 2 * f], z_sec[kk, 2 * f + 1]
                negative_expm1(arg, e1v)
                e1p, ep = e1v, e_len[len_row[kk]]
            else:
                h = x[j] - x[j - 1]
                if abs(h - h_cached) > 1e-12 * max(1.0, abs(x[j])):
                    h_cached = h
                    for f in range(n_f):
                        arg[f] = -rate[f] * h
                    negative_expm1(arg, eh)
                e1p, ep = eh, e2buf[i - 1]
            e2p = e2buf[i]
            for f in range(n_f):
                e1, e2, e = e1p[f], e2p[f], ep[f]
                q1, q2 = -e1 * (2.0 + e1), -e2 * (2.0 + e2)
                inv = 1.0 / (-e * (2.0 + e))
                wa[f] = (1.0 + e1) * q2 * inv
                wb[f] = (1.0 + e2) * q1 * inv
                ws[f] = math.sqrt(q1 * q2 * inv)
            for f in range(n_f):
                xi_r = (innov[row, 2 * f] - 0.5) * root6
                xi_i = (innov[row, 2 * f + 1] - 0.5) * root6
                zr[f] = wa[f] * zr[f] + wb[f] * z_sec[kk + 1, 2 * f] + ws[f] * xi_r
                zi[f] = wa[f] * zi[f] + wb[f] * z_sec[kk + 1, 2 * f + 1] + ws[f] * xi_i
            if j == lo or not uniform or j % 256 == 0:
                for f in range(n_f):
                    phase = t[j] * omega[f]
                    pr[f], pi[f] = math.cos(phase), math.sin(phase)
            else:
                for f in range(n_f):
                    a, b = pr[f], pi[f]
                    pr[f] = a * step_r[f] - b * step_i[f]
                    pi[f] = a * step_i[f] + b * step_r[f]
            acc = 0.0
            for f in range(n_f):
                acc += (zr[f] * pr[f] - zi[f] * pi[f]) * amp[f]
            out[j] = acc
        j0 = j1 + 1


@njit
def markov_chain(z: Any, r_rows: Any, s_rows: Any, which: Any  # pragma: no cover - compiled
                 ) -> None:
    """In place z[k] = s z[k] + r z[k-1] for k >= 1 (the field's Cholesky recursion).

    r_rows, s_rows: (n_steps, n_f) ratios of the distinct steps; which: (n_sec,) row of
    the step before each section (which[0] unused).
    """
    for kk in range(1, z.shape[0]):
        w = which[kk]
        for f in range(z.shape[1]):
            a, b = z[kk, f], z[kk - 1, f]  # as NumPy: z *= s; z += r * z_prev
            z[kk, f] = complex(a.real * s_rows[w, f] + r_rows[w, f] * b.real,
                               a.imag * s_rows[w, f] + r_rows[w, f] * b.imag)


_SIN_COEFFS = (1.58962301576546568060e-10, -2.50507477628578072866e-8,
               2.75573136213857245213e-6, -1.98412698295895385996e-4,
               8.33333333332211858878e-3, -1.66666666666666307295e-1)
_COS_COEFFS = (-1.13585365213876817300e-11, 2.08757008419747316778e-9,
               -2.75573141792967388112e-7, 2.48015872888517045348e-5,
               -1.38888888888730564116e-3, 4.16666666666665929218e-2)
"""Minimax polynomials of sin(x)/x - 1 and (cos(x) - 1 + x^2/2)/x^4 in x^2 on
|x| <= pi/4 (S. L. Moshier's Cephes library, sin.c; about 1 ulp)."""


@njit
def unit_phasors(r: Any, out: Any) -> None:  # pragma: no cover - compiled
    """out[2 i], out[2 i + 1] = cos(2 pi r_i), sin(2 pi r_i) for r (n,) in [0, 1).

    The turn is reduced exactly, r = q/4 + f with q = round(4 r) and |f| <= 1/8 (f is
    exact in floating point), then x = 2 pi f lies in [-pi/4, pi/4] and the quadrant q
    swaps and signs the polynomial sine and cosine of x.
    """
    s0, s1, s2, s3, s4, s5 = _SIN_COEFFS
    c0, c1, c2, c3, c4, c5 = _COS_COEFFS
    for i in range(r.size):
        q = math.floor(4.0 * r[i] + 0.5)
        x = (r[i] - 0.25 * q) * (2.0 * math.pi)
        z = x * x
        sin_x = x + x * z * (((((s0 * z + s1) * z + s2) * z + s3) * z + s4) * z + s5)
        cos_x = 1.0 - 0.5 * z + z * z * (((((c0 * z + c1) * z + c2) * z + c3) * z + c4) * z + c5)
        odd = (q == 1.0) | (q == 3.0)
        a = sin_x if odd else cos_x
        b = cos_x if odd else sin_x
        out[2 * i] = -a if (q == 1.0) | (q == 2.0) else a
        out[2 * i + 1] = -b if (q == 2.0) | (q == 3.0) else b
