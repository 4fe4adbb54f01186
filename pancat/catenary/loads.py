"""Hermite evaluation and loading of the wires at arbitrary x.

`WireStencil` locates x on a wire of one plane and gives, with scalar math only, the
wire's value (height or lateral position), slope and rate at x from the Hermite shape
functions, and the consistent nodal loads [N, N m] of a point force at x (N_i(x) F).
`DistributedLoad` turns a load per length given at the wire's stations into consistent
nodal loads with a precomputed sparse matrix, in place (one sparse product).
"""

from __future__ import annotations

from bisect import bisect_right
from typing import Any

import numpy as np
import scipy.sparse as sp

from pancat.catenary import assembly as asm
from pancat.catenary.elements import shape_functions, shape_slopes
from pancat.kernels import NUMBA_AVAILABLE, njit


@njit
def csr_matvec_add(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray,
                   x: np.ndarray, y: np.ndarray) -> None:  # pragma: no cover - compiled
    """y += A x in place for a CSR matrix A (indptr, indices, data), without allocating.

    Each row's sum starts from y[i] and adds the row's entries in storage order, the same
    order of operations as SciPy's own CSR kernel, so the result is the same to the bit.
    """
    for i in range(indptr.size - 1):
        acc = y[i]
        for k in range(indptr[i], indptr[i + 1]):
            acc += data[k] * x[indices[k]]
        y[i] = acc


class WireStencil:
    """One wire in one plane: element search and Hermite interpolation.

    Args:
        station_x: stations [m], shape (n_s,).
        free_of_full: free index of each full DOF of the plane (-1 constrained), (n_full,).
        design_full: design configuration of the plane (absolute), shape (n_full,).
        wire: asm.CONTACT or asm.MESSENGER.
    """

    def __init__(self, station_x: np.ndarray, free_of_full: np.ndarray,
                 design_full: np.ndarray, wire: int):
        self.x = station_x.tolist()
        self.h = np.diff(station_x).tolist()
        self.x0, self.x1 = self.x[0], self.x[-1]
        self.n_el = len(self.h)
        e = np.arange(self.n_el)
        full = np.stack([asm.full_dof(e, wire), asm.full_dof(e, wire, True),
                         asm.full_dof(e + 1, wire), asm.full_dof(e + 1, wire, True)], axis=1)
        # per element: free DOFs and design values of (w1, theta1, w2, theta2), Python
        # ints and floats (scalar math in `evaluate`)
        self.dofs: list[list[int]] = free_of_full[full].tolist()
        self.design: list[list[float]] = np.asarray(design_full[full], dtype=float).tolist()

    def locate(self, x: float) -> tuple[int, float, float]:
        """(element, xi in [0, 1], element length [m]) of position x [m]."""
        if not self.x0 <= x <= self.x1:
            raise ValueError(f"x = {x} m is outside the line [{self.x0}, {self.x1}] m")
        e = min(bisect_right(self.x, x) - 1, self.n_el - 1)
        h = self.h[e]
        return e, (x - self.x[e]) / h, h

    def evaluate(self, x: float, u: np.ndarray | None, v: np.ndarray | None
                 ) -> tuple[float, float, float]:
        """(value [m], slope [-], rate [m/s]) at x: design + displacement u, velocity v.

        u and v are padded state vectors (index -1 reads 0), or v None for no motion.
        """
        e, xi, h = self.locate(x)
        n0, n1, n2, n3 = shape_functions(xi, h)
        s0, s1, s2, s3 = shape_slopes(xi, h)
        d0, d1, d2, d3 = self.dofs[e]
        q0, q1, q2, q3 = self.design[e]
        if u is not None:
            q0, q1, q2, q3 = q0 + u[d0], q1 + u[d1], q2 + u[d2], q3 + u[d3]
        value = n0 * q0 + n1 * q1 + n2 * q2 + n3 * q3
        slope = s0 * q0 + s1 * q1 + s2 * q2 + s3 * q3
        rate = 0.0 if v is None else n0 * v[d0] + n1 * v[d1] + n2 * v[d2] + n3 * v[d3]
        return float(value), float(slope), float(rate)

    def point_load(self, x: float, force: float, dofs_out: list[int], values_out: list[float],
                   start: int) -> int:
        """Write the consistent nodal loads of force [N] at x into the lists from ``start``.

        Constrained DOFs are skipped. Returns the next free slot.
        """
        e, xi, h = self.locate(x)
        k = start
        for d, n in zip(self.dofs[e], shape_functions(xi, h), strict=True):
            if d >= 0:
                dofs_out[k] = d
                values_out[k] = n * force
                k += 1
        return k


def model_stencil(model: Any, plane: str, wire: int) -> WireStencil:
    """The `WireStencil` of `wire` in `plane` of a built model, made once per model
    (`CatenaryModel.derived`: read-only, shared by its static solver, integrators and
    start).

    Args:
        model: a `CatenaryModel`.
        plane: "vertical", "lateral", or "lateral_design" (the stagger's design shape, no
            free DOF: for a model without the lateral plane too).
        wire: asm.CONTACT or asm.MESSENGER.
    """
    def build() -> WireStencil:
        x = model.geometry.station_x
        if plane == "lateral_design":
            design = model.lateral_design_full
            return WireStencil(x, np.full(design.size, -1), design, wire)
        p = getattr(model, plane)
        return WireStencil(x, p.free_of_full, p.design_full, wire)

    stencil: WireStencil = model.derived(("wire stencil", plane, wire), build)
    return stencil


class DistributedLoad:
    """Consistent nodal loads of loads per length at the stations of both wires, one plane.

    Args:
        load_matrix: per wire, sparse (n, n_s) from `PlaneModel.load_matrix`.
        out: the plane's load buffer, shape (n,), overwritten by `apply`.
    """

    def __init__(self, load_matrix: dict[int, Any], out: np.ndarray) -> None:
        self.mats = {w: sp.csr_matrix(m) for w, m in load_matrix.items()}
        n_s = next(iter(self.mats.values())).shape[1]
        self.q = {w: np.zeros(n_s) for w in self.mats}
        self.active = {w: False for w in self.mats}
        self.out = out
        self.dirty = False

    def set(self, wire: int, q: np.ndarray | None) -> None:
        """Set the load per length [N/m] of a wire at its stations (shape (n_s,)) or None."""
        if q is None:
            self.active[wire] = False
        else:
            np.copyto(self.q[wire], q)
            self.active[wire] = True
        self.dirty = True

    def apply(self) -> None:
        """Recompute the nodal loads if a wire's load changed (one sparse product each)."""
        if not self.dirty:
            return
        self.dirty = False
        self.out.fill(0.0)
        for w, m in self.mats.items():
            if not self.active[w]:
                continue
            if NUMBA_AVAILABLE:
                csr_matvec_add(m.indptr, m.indices, m.data, self.q[w], self.out)
            else:  # pragma: no cover - the plain-Python kernel would be slow: one product
                self.out += m @ self.q[w]
