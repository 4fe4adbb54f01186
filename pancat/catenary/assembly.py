"""Assembly of the catenary's finite-element matrices in one plane.

DOF layout of a plane (vertical: w = z displacement; lateral: v = y displacement), station
by station so that the matrices are banded (half-bandwidth 5):

    full DOF 4 i + 0: contact wire displacement [m] at station i
    full DOF 4 i + 1: contact wire slope [rad]
    full DOF 4 i + 2: messenger displacement [m]
    full DOF 4 i + 3: messenger slope [rad]

Constrained DOFs (pinned line ends) are removed; ``free_of_full[d]`` is the free index of
full DOF d, or -1. A single wire alone uses 2 DOFs per station (``2 i``, ``2 i + 1``).
"""

from __future__ import annotations

from typing import overload

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from pancat.catenary import elements

CONTACT, MESSENGER = 0, 1
DOFS_PER_STATION = 4


@overload
def full_dof(station: np.ndarray, wire: int, slope: bool = False) -> np.ndarray: ...
@overload
def full_dof(station: int, wire: int, slope: bool = False) -> int: ...
def full_dof(station: np.ndarray | int, wire: int, slope: bool = False) -> np.ndarray | int:
    """Full DOF index of a wire's displacement (or slope) at a station."""
    return DOFS_PER_STATION * station + 2 * wire + int(slope)


def wire_matrices(station_x: np.ndarray, tension: float, mass_per_length: ArrayLike,
                  ei: ArrayLike) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Stiffness and consistent mass of one wire alone (2 DOFs per station).

    Args:
        station_x: node positions [m], shape (n_s,).
        tension: axial tension [N]; mass_per_length [kg/m]; ei: bending stiffness [N m^2]
            (each a scalar, or mass and EI per element, shape (n_s - 1,): a worn wire).

    Returns:
        (K, M) sparse, shape (2 n_s, 2 n_s).
    """
    h = np.diff(station_x)
    n = 2 * station_x.size
    rows, cols, kv, mv = [], [], [], []
    per_element = np.ndim(mass_per_length) or np.ndim(ei)
    if per_element:
        m_e = np.broadcast_to(np.asarray(mass_per_length, float), h.shape)
        ei_e = np.broadcast_to(np.asarray(ei, float), h.shape)
        keys = np.column_stack([np.round(h, 9), m_e, ei_e])
        groups = [(tuple(k), np.nonzero(np.all(keys == k, axis=1))[0])
                  for k in np.unique(keys, axis=0)]
    else:
        key = np.round(h, 9)
        groups = [((hv, mass_per_length, ei), np.nonzero(key == hv)[0])
                  for hv in np.unique(key)]
    for (hv, mv_e, ei_v), e in groups:
        ke = elements.bending_stiffness(hv, ei_v) + elements.tension_stiffness(hv, tension)
        me = elements.consistent_mass(hv, mv_e)
        dofs = 2 * e[:, None] + np.arange(4)[None, :]
        rows.append(np.repeat(dofs, 4, axis=1).ravel())
        cols.append(np.tile(dofs, (1, 4)).ravel())
        kv.append(np.tile(ke.ravel(), e.size))
        mv.append(np.tile(me.ravel(), e.size))
    r, c = np.concatenate(rows), np.concatenate(cols)
    k = sp.coo_matrix((np.concatenate(kv), (r, c)), shape=(n, n)).tocsr()
    m = sp.coo_matrix((np.concatenate(mv), (r, c)), shape=(n, n)).tocsr()
    return k, m


def wire_load_matrix(station_x: np.ndarray) -> sp.csr_matrix:
    """Consistent loads of a load per length given at the nodes, linear in between.

    Returns:
        L, shape (2 n_s, n_s): ``L @ q`` are the nodal loads [N, N m] of the wire (2 DOFs
        per station) for q [N/m] at the stations.
    """
    h = np.diff(station_x)
    ne = h.size
    e = np.arange(ne)[:, None, None]
    a, b = np.arange(4)[None, :, None], np.arange(2)[None, None, :]
    rows = np.broadcast_to(2 * e + a, (ne, 4, 2)).ravel()  # entries element by element,
    cols = np.broadcast_to(e + b, (ne, 4, 2)).ravel()      # (a, b) row-major in each
    vals = elements.linear_load_matrix(h).reshape(4, 2, ne).transpose(2, 0, 1).ravel()
    n_s = station_x.size
    return sp.coo_matrix((vals, (rows, cols)), shape=(2 * n_s, n_s)).tocsr()


def embed_wire(a: sp.spmatrix, wire: int, n_stations: int) -> sp.csr_matrix:
    """Place a single-wire matrix (rows, and columns if square) into the 4-DOF layout."""
    n_full = DOFS_PER_STATION * n_stations
    d = np.arange(2 * n_stations)
    perm = DOFS_PER_STATION * (d // 2) + 2 * wire + d % 2
    coo = a.tocoo()
    rows = perm[coo.row]
    if a.shape[0] == a.shape[1]:
        return sp.coo_matrix((coo.data, (rows, perm[coo.col])), shape=(n_full, n_full)).tocsr()
    return sp.coo_matrix((coo.data, (rows, coo.col)), shape=(n_full, a.shape[1])).tocsr()


def point_springs(n_full: int, dofs: np.ndarray, stiffness: np.ndarray) -> sp.csr_matrix:
    """Springs to ground [N/m] at full DOFs, shape (n_full, n_full)."""
    return sp.coo_matrix((stiffness, (dofs, dofs)), shape=(n_full, n_full)).tocsr()


def two_node_springs(n_full: int, dof_a: np.ndarray, dof_b: np.ndarray,
                     stiffness: np.ndarray) -> sp.csr_matrix:
    """Springs [N/m] between pairs of full DOFs (k b b^T with b = e_a - e_b)."""
    r = np.concatenate([dof_a, dof_b, dof_a, dof_b])
    c = np.concatenate([dof_a, dof_b, dof_b, dof_a])
    v = np.concatenate([stiffness, stiffness, -stiffness, -stiffness])
    return sp.coo_matrix((v, (r, c)), shape=(n_full, n_full)).tocsr()


def free_map(n_full: int, constrained: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(free_of_full (n_full,) with -1 for constrained DOFs, full_of_free (n_free,))."""
    mask = np.ones(n_full, dtype=bool)
    mask[constrained] = False
    full_of_free = np.nonzero(mask)[0]
    free_of_full = np.full(n_full, -1, dtype=np.int64)
    free_of_full[full_of_free] = np.arange(full_of_free.size)
    return free_of_full, full_of_free


def lower_banded(a: sp.spmatrix) -> np.ndarray:
    """Symmetric sparse matrix in LAPACK lower band storage, shape (kd + 1, n), F-order.

    ``ab[i - j, j] = a[i, j]`` for ``j <= i <= j + kd``.
    """
    coo = sp.tril(a, format="coo")
    kd = int((coo.row - coo.col).max()) if coo.nnz else 0
    ab = np.zeros((kd + 1, a.shape[0]), order="F")
    np.add.at(ab, (coo.row - coo.col, coo.col), coo.data)
    return ab
