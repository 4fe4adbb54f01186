"""NumPy's PCG64 uniform draws, the same bits, in four interleaved lanes (numba).

`Generator.random(out=...)` of a PCG64 stream costs 2.7 ns a draw here: PCG64 is a 128-bit
linear congruential generator, s_{i+1} = a s_i + c (mod 2^128), whose draw i is the
XSL-RR output of s_i (the two halves xor-ed, rotated by the top six bits), and one chain
of 128-bit multiply-adds is bound by its latency. Four chains of the same sequence, lane l
holding s_{4m+l+1} and stepping by (a^4, c (a^3 + a^2 + a + 1)), keep the multiplier busy:
1.7 ns a draw, the very draws NumPy gives, in its order, and the generator is then
advanced past them (`PCG64.advance`), so it continues as if NumPy had drawn them.

The 128-bit multiply-add is an LLVM intrinsic (`i128` arithmetic). This module imports
numba: import it only where the compiled kernels run (`wind.moving_point`).
"""

from __future__ import annotations

import sys
from typing import Any

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from wind._kernels import njit

_MULTIPLIER = (2549297995355413924 << 64) + 4865540595714422341
"""PCG64's 128-bit LCG multiplier (O'Neill's default, NumPy's PCG64)."""
_MOD = (1 << 128) - 1
_LOW = (1 << 64) - 1
LANES = 4
_MULTIPLIER_4 = pow(_MULTIPLIER, LANES, 1 << 128)
"""a^4 mod 2^128: the lanes' multiplier (each lane steps four draws at a time)."""


def _mul_add_128_typing(typingctx: Any, s_hi: Any, s_lo: Any, a_hi: Any, a_lo: Any,
                        c_hi: Any, c_lo: Any) -> Any:
    """(s a + c) mod 2^128 of 128-bit numbers given as (high, low) uint64 halves."""
    u64 = types.uint64
    signature = types.UniTuple(u64, 2)(u64, u64, u64, u64, u64, u64)  # type: ignore[no-untyped-call]

    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        i128, i64 = ir.IntType(128), ir.IntType(64)
        shift = ir.Constant(i128, 64)

        def join(hi: Any, lo: Any) -> Any:
            return builder.or_(builder.shl(builder.zext(hi, i128), shift),
                               builder.zext(lo, i128))

        r = builder.add(builder.mul(join(args[0], args[1]), join(args[2], args[3])),
                        join(args[4], args[5]))
        return context.make_tuple(builder, sig.return_type,
                                  [builder.trunc(builder.lshr(r, shift), i64),
                                   builder.trunc(r, i64)])

    return signature, codegen


_mul_add_128: Any = intrinsic(_mul_add_128_typing)


@njit
def _draw(hi: Any, lo: Any) -> float:  # pragma: no cover - compiled
    """The double of the state (hi, lo): XSL-RR output, top 53 bits times 2^-53 (NumPy's
    next_double)."""
    x, rot = hi ^ lo, hi >> np.uint64(58)
    word = (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))
    return float(np.int64(word >> np.uint64(11))) * (1.0 / 9007199254740992.0)


@njit
def _fill_lanes(s_hi: Any, s_lo: Any, a_hi: Any, a_lo: Any, c_hi: Any, c_lo: Any,
                out: Any) -> None:  # pragma: no cover - compiled
    """out[i] = the (i+1)-th double of the stream, (n,); s_hi, s_lo: the lanes' states
    s_1..s_4 (4,) as uint64 halves; (a, c): four steps of the LCG. The four chains are
    written out (not a loop over lanes) so that their multiply-adds overlap."""
    h0, l0, h1, l1 = s_hi[0], s_lo[0], s_hi[1], s_lo[1]
    h2, l2, h3, l3 = s_hi[2], s_lo[2], s_hi[3], s_lo[3]
    n = out.size
    full = n - n % 4
    for i in range(0, full, 4):
        out[i] = _draw(h0, l0)
        out[i + 1] = _draw(h1, l1)
        out[i + 2] = _draw(h2, l2)
        out[i + 3] = _draw(h3, l3)
        h0, l0 = _mul_add_128(h0, l0, a_hi, a_lo, c_hi, c_lo)
        h1, l1 = _mul_add_128(h1, l1, a_hi, a_lo, c_hi, c_lo)
        h2, l2 = _mul_add_128(h2, l2, a_hi, a_lo, c_hi, c_lo)
        h3, l3 = _mul_add_128(h3, l3, a_hi, a_lo, c_hi, c_lo)
    if full < n:
        out[full] = _draw(h0, l0)
    if full + 1 < n:
        out[full + 1] = _draw(h1, l1)
    if full + 2 < n:
        out[full + 2] = _draw(h2, l2)


def _halves(values: list[int]) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([v >> 64 for v in values], dtype=np.uint64),
            np.array([v & _LOW for v in values], dtype=np.uint64))


def pcg64_random(rng: np.random.Generator, out: np.ndarray) -> None:
    """Fill `out` (n,) float64, contiguous, with exactly the doubles ``rng.random(n)``
    would give, and advance `rng` past them. A generator that is not a plain PCG64 (or
    holds a buffered half word) is simply asked: ``rng.random(out=out)``."""
    bits = rng.bit_generator
    state = bits.state
    if type(bits) is not np.random.PCG64 or state.get("has_uint32") or out.ndim != 1 \
            or not out.flags.c_contiguous or out.dtype != np.float64:
        rng.random(out=out)
        return
    s0, inc = int(state["state"]["state"]), int(state["state"]["inc"])
    lanes = [s0]
    for _ in range(LANES):
        lanes.append((lanes[-1] * _MULTIPLIER + inc) & _MOD)
    c = (lanes[-1] - _MULTIPLIER_4 * s0) & _MOD  # s_4 = a^4 s_0 + c: four steps' increment
    s_hi, s_lo = _halves(lanes[1:])
    a = _MULTIPLIER_4
    try:
        _fill_lanes(s_hi, s_lo, np.uint64(a >> 64), np.uint64(a & _LOW), np.uint64(c >> 64),
                    np.uint64(c & _LOW), out)
    except numba.core.errors.NumbaError as exc:  # pragma: no cover - a numba problem
        print(f"wind: PCG64 lanes unavailable ({exc}); using NumPy", file=sys.stderr)
        rng.random(out=out)
        return
    bits.advance(out.size)
