"""Arrays bound once, passed to a compiled kernel as one int64 table of addresses.

Numba unboxes every array argument of a call (~0.2 us each on the 2-core test machine, and
more when the arrays' headers are out of cache, as they are after a catenary step has swept
the L2 cache); a kernel called every step with dozens of arrays that never move takes them
as one table instead, and rebuilds its views from the addresses at no cost.

    tab = ArrayTable([(work, "f64", 2), (slot, "i64", 1), (u, "f64F", 2), ...])
    kernel(tab.table, ...)            # inside: work = f64_2(tab, 0); u = f64_2f(tab, 2)

The owner keeps the arrays alive and in place (`ArrayTable` holds references too); an
array that is reallocated needs a new table (`ArrayTable.matches`). Without numba (or on
the Python path of a kernel that did not compile) the views return the registered arrays
themselves, so the same kernel source runs in Python.

Kinds: "f64" (C-contiguous float64), "f64F" (Fortran-contiguous float64, 2-D), "i64"
(C-contiguous int64), "b1" (C-contiguous bool); 1 to 3 dimensions.
"""

from __future__ import annotations

import itertools
import weakref
from collections.abc import Sequence
from typing import Any

import numpy as np

from pancat.kernels import NUMBA_AVAILABLE

_DTYPES = {"f64": np.float64, "f64F": np.float64, "i64": np.int64, "b1": np.bool_}
_REGISTRY: weakref.WeakValueDictionary[int, np.ndarray] = weakref.WeakValueDictionary()
"""Address -> array, for the Python path (an empty array: a negative key, never read)."""
_EMPTY_KEYS = itertools.count(1)
MAX_NDIM = 3
# columns of a table row: address, then the shape (unused dimensions 1)
T_ADDR, T_SHAPE = 0, 1
N_COLS = 1 + MAX_NDIM


class ArrayTable:
    """The address table of arrays bound once (see module docstring).

    Args:
        entries: (array, kind, ndim) per slot, in the kernel's slot order.

    Raises:
        ValueError: an array of the wrong dtype, layout or number of dimensions.
    """

    def __init__(self, entries: Sequence[tuple[np.ndarray, str, int]]) -> None:
        self.arrays = [a for a, _, _ in entries]
        self.table = np.zeros((len(entries), N_COLS), dtype=np.int64)
        for i, (a, kind, ndim) in enumerate(entries):
            if a.dtype != _DTYPES[kind] or a.ndim != ndim or not 1 <= ndim <= MAX_NDIM:
                raise ValueError(f"slot {i}: expected {ndim}-D {kind}, got {a.ndim}-D "
                                 f"{a.dtype}")
            contiguous = a.flags.f_contiguous if kind == "f64F" else a.flags.c_contiguous
            if not contiguous:
                raise ValueError(f"slot {i}: a {kind} array must be contiguous in that order")
            addr = int(a.ctypes.data) if a.size else -next(_EMPTY_KEYS)
            self.table[i, T_ADDR] = addr
            self.table[i, T_SHAPE:T_SHAPE + ndim] = a.shape
            self.table[i, T_SHAPE + ndim:] = 1
            seen = _REGISTRY.get(addr)
            if seen is not None and seen is not a and (
                    seen.shape != a.shape or seen.strides != a.strides
                    or seen.dtype != a.dtype):
                raise ValueError(f"slot {i}: a view of another bound array at the same "
                                 "address (bind the base array and reshape in the kernel)")
            _REGISTRY[addr] = a

    def matches(self, arrays: Sequence[np.ndarray]) -> bool:
        """True when `arrays` are the bound ones, slot by slot (nothing reallocated)."""
        return len(arrays) == len(self.arrays) and all(
            a is b for a, b in zip(arrays, self.arrays, strict=True))


def address(array: np.ndarray) -> int:
    """Address of a C-contiguous float64 array for `mj_view` (registered for the Python
    path; the caller keeps the array alive)."""
    if array.dtype != np.float64 or not array.flags.c_contiguous:
        raise ValueError("kernel arrays must be C-contiguous float64")
    addr = int(array.ctypes.data)
    _REGISTRY[addr] = array
    return addr


def mj_view(addr: Any, rows: Any, cols: Any) -> np.ndarray:
    """The (rows, cols) float64 array at `addr` (registered by `address`)."""
    return _REGISTRY[int(addr)].reshape(rows, cols)


# (name, kind, ndim) of the slot views: `name(tab, i)` is slot i of a table
_VIEWS = (("f64_1", "f64", 1), ("f64_2", "f64", 2), ("f64_2f", "f64F", 2),
          ("f64_3", "f64", 3), ("i64_1", "i64", 1), ("i64_2", "i64", 2), ("b1_1", "b1", 1))


def _slot_view(name: str, kind: str, ndim: int) -> Any:
    def view(tab: Any, i: int) -> np.ndarray:
        return _REGISTRY[int(tab[i, T_ADDR])]

    view.__name__ = view.__qualname__ = name
    view.__doc__ = f"Slot i of a table as a {ndim}-D {kind} array."
    return view


f64_1, f64_2, f64_2f, f64_3, i64_1, i64_2, b1_1 = (_slot_view(*v) for v in _VIEWS)


if NUMBA_AVAILABLE:  # pragma: no branch
    import numba
    from numba import types
    from numba.extending import intrinsic, overload

    def _pointer_intrinsic(element: Any) -> Any:
        @intrinsic
        def pointer(typingctx: Any, addr: Any) -> Any:
            sig = types.CPointer(element)(types.int64)

            def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
                return builder.inttoptr(args[0],
                                        context.get_value_type(types.CPointer(element)))

            return sig, codegen

        return pointer

    _POINTERS = {"f64": _pointer_intrinsic(types.float64),
                 "i64": _pointer_intrinsic(types.int64),
                 "b1": _pointer_intrinsic(types.boolean)}
    _f64p = _POINTERS["f64"]

    @overload(mj_view)
    def _mj_view_compiled(addr, rows, cols):  # type: ignore[no-untyped-def]
        return lambda addr, rows, cols: numba.carray(_f64p(addr), (rows, cols))

    def _compiled_view(kind: str, ndim: int) -> Any:
        """The compiled form of a slot view: the array at the row's address and shape."""
        ptr = _POINTERS[kind.rstrip("F")]
        make = numba.farray if kind.endswith("F") else numba.carray
        if ndim == 1:
            return lambda tab, i: make(ptr(tab[i, 0]), (tab[i, 1],))
        if ndim == 2:
            return lambda tab, i: make(ptr(tab[i, 0]), (tab[i, 1], tab[i, 2]))
        return lambda tab, i: make(ptr(tab[i, 0]), (tab[i, 1], tab[i, 2], tab[i, 3]))

    def _typer(impl: Any) -> Any:
        def typer(tab, i):  # type: ignore[no-untyped-def]  # numba compares signatures
            return impl

        return typer

    for _name, _kind, _ndim in _VIEWS:
        overload(globals()[_name])(_typer(_compiled_view(_kind, _ndim)))
