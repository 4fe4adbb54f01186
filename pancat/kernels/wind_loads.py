"""Wind loads of an ensemble as compiled loops (numba, `pancat.kernels.njit`).

Three kernels, each over all members of an ensemble at once (member k = row k; rows of
inactive members are left as they are):

- `node_wind`: the wind normal to the wires at the mesh stations, linear in time between
  the field's samples and in x between its sections (the arithmetic of `wind.NodeWind`,
  in the same order: bit-identical);
- `wire_loads`: drag and lift per unit length with the relative flow (wind minus the
  wire's own velocity: the aerodynamic damping, explicit, never in the FE factor), the
  arithmetic of `wind.WireLoads` (bit-identical);
- `nodal_loads`: the consistent nodal loads of loads per length, one CSR product per
  member (`pancat.catenary` does this inside its integrators; the kernel is here for
  integrators that take nodal loads and for checks);
- `table_rows`: rows of per-member tables linear in time (the pantographs' aerodynamic
  wrenches, `PantographWind.apply`'s arithmetic), and `interp_rows` (np.interp's
  arithmetic, for the wind seen by each pantograph);
- `pantograph_wrenches`: `table_rows` written into each pantograph's external wrench
  rows and its `xfrc_applied` synchronised (`Pantograph.sync_wrenches`'s arithmetic):
  the wind of every pantograph of an ensemble in one call.

Fields of different members are stacked, padded to the longest (`n_t` per member says how
many samples are real). No member's result depends on another's (no reduction across
members).
"""

from __future__ import annotations

import math

import numpy as np

from pancat.kernels import njit
from pancat.kernels.table import mj_view


@njit
def node_wind(t_s, active, lateral, vertical, n_t, dt, left, right, weight, out_y,
              out_z, row):  # pragma: no cover - compiled
    """Wind (v_y, v_z) [m/s] at the stations of every active member at t_s [s].

    Args:
        t_s: time [s] (inside every active member's field: the caller checks).
        active: (N,) bool.
        lateral, vertical: (N, n_t_max, n_sec) field series normal to the wires [m/s].
        n_t: (N,) samples of each member's field; dt: (N,) their step [s].
        left, right: (N, n_s) section indices of each station; weight: (N, n_s) [-].
        out_y, out_z: (N, n_s) written for the active members.
        row: scratch (n_sec,).
    """
    n_members, n_s = out_y.shape
    for k in range(n_members):
        if not active[k]:
            continue
        s = t_s / dt[k]
        last = n_t[k] - 1
        i = min(max(int(math.floor(s)), 0), max(last - 1, 0))
        theta = min(max(s - i, 0.0), 1.0)
        for c in range(2):
            series = lateral if c == 0 else vertical
            out = out_y if c == 0 else out_z
            n_sec = series.shape[2]
            if last == 0:
                for m in range(n_sec):
                    row[m] = series[k, 0, m]
            else:
                for m in range(n_sec):
                    r = series[k, i + 1, m] - series[k, i, m]
                    r *= theta
                    row[m] = r + series[k, i, m]
            for n in range(n_s):
                a = row[left[k, n]]
                b = row[right[k, n]]
                out[k, n] = a + (b - a) * weight[k, n]


@njit
def wire_loads(active, wind_y, wind_z, wire_vy, wire_vz, drag, lift, half_rho_d, out_fy,
               out_fz):  # pragma: no cover - compiled
    """Drag and lift per length [N/m] of one wire for every active member, (N, n_s).

    f_y = q (C_D r_y - C_L r_z), f_z = q (C_D r_z + C_L r_y), q = 1/2 rho d |r|, with
    r = wind - wire velocity (`wind.wire_loads`). drag, lift: (n_s,) [-];
    half_rho_d: (N, n_s) 1/2 rho d [kg/m^2] (rho may differ per member).
    """
    n_members, n_s = out_fy.shape
    for k in range(n_members):
        if not active[k]:
            continue
        for n in range(n_s):
            ry = wind_y[k, n] - wire_vy[k, n]
            rz = wind_z[k, n] - wire_vz[k, n]
            q = math.sqrt(ry * ry + rz * rz) * half_rho_d[k, n]
            out_fy[k, n] = (drag[n] * ry - lift[n] * rz) * q
            out_fz[k, n] = (drag[n] * rz + lift[n] * ry) * q


@njit
def nodal_loads(active, indptr, indices, data, q, out):  # pragma: no cover - compiled
    """out[k] = A q[k] for the active members: A (n, n_s) in CSR, q (N, n_s), out (N, n)."""
    n_members, n = out.shape
    for k in range(n_members):
        if not active[k]:
            continue
        for i in range(n):
            acc = 0.0
            for p in range(indptr[i], indptr[i + 1]):
                acc += data[p] * q[k, indices[p]]
            out[k, i] = acc


@njit
def table_rows(t_s, active, t0, step, n_t, times, uniform, tables, out):  # pragma: no cover
    """Rows of time tables at t_s [s], linear in time, held beyond the ends.

    Args:
        active: (M,) bool; t0, step: (M,) first time and step [s] (uniform tables).
        n_t: (M,) rows of each table; times: (M, n_t_max) table times (non-uniform).
        uniform: (M,) bool; tables: (M, n_t_max, r, c); out: (M, r, c).
    """
    for m in range(tables.shape[0]):
        if not active[m]:
            continue
        nt = n_t[m]
        if uniform[m]:
            s = (t_s - t0[m]) / step[m]
            i = min(max(int(math.floor(s)), 0), nt - 2)
            theta = min(max(s - i, 0.0), 1.0)
        else:
            lo, hi = 0, nt
            while lo < hi:  # searchsorted(side="right")
                mid = (lo + hi) // 2
                if times[m, mid] <= t_s:
                    lo = mid + 1
                else:
                    hi = mid
            i = min(max(lo - 1, 0), nt - 2)
            theta = min(max((t_s - times[m, i]) / (times[m, i + 1] - times[m, i]), 0.0), 1.0)
        for r in range(tables.shape[2]):
            for c in range(tables.shape[3]):
                d = tables[m, i + 1, r, c] - tables[m, i, r, c]
                d *= theta
                out[m, r, c] = d + tables[m, i, r, c]


@njit
def interp_rows(x, xp, fp, n, out):  # pragma: no cover - compiled
    """out[m] = np.interp(x, xp[m, :n[m]], fp[m, :n[m]]) (its arithmetic), (M,)."""
    for m in range(out.size):
        nm = n[m]
        if x <= xp[m, 0]:
            out[m] = fp[m, 0]
            continue
        if x >= xp[m, nm - 1]:
            out[m] = fp[m, nm - 1]
            continue
        lo, hi = 0, nm
        while lo < hi:
            mid = (lo + hi) // 2
            if xp[m, mid] <= x:
                lo = mid + 1
            else:
                hi = mid
        j = lo - 1
        if x == xp[m, j]:
            out[m] = fp[m, j]
            continue
        slope = (fp[m, j + 1] - fp[m, j]) / (xp[m, j + 1] - xp[m, j])
        out[m] = slope * (x - xp[m, j]) + fp[m, j]


def stack_padded(arrays, dtype=float) -> tuple[np.ndarray, np.ndarray]:
    """Stack arrays of shapes (n_i, ...) into (M, max n_i, ...) (zero padding), and n_i."""
    n = np.array([a.shape[0] for a in arrays], dtype=np.intp)
    shape = (len(arrays), int(n.max()), *arrays[0].shape[1:])
    out = np.zeros(shape, dtype=dtype)
    for m, a in enumerate(arrays):
        out[m, : a.shape[0]] = a
    return out, n


@njit
def wire_loads_columns(active, wind_y, wind_z, v_lat, rows_lat, v_vert, rows_vert, slot,
                       lateral, velocity, drag, lift, half_rho_d, out_fy, out_fz, q_lat,
                       q_vert, base):  # pragma: no cover - compiled
    """`wire_loads` reading the wire's velocity from an ensemble integrator's state and
    writing the loads into its distributed-load columns as well (bit-identical to
    `wire_state` + `wire_loads` + `set_distributed_loads`).

    Args:
        v_lat, v_vert: velocity state of the lateral and vertical planes (n + 1, N) (the
            vertical one stands in for a missing lateral plane); rows_lat, rows_vert: the
            wire's DOF row of each station (n_s,) (the padding row n where constrained).
        slot: column of each member (N,); lateral: the model has the lateral plane;
        velocity: include the wire's velocity (aerodynamic damping).
        out_fy, out_fz: (N, n_s) loads [N/m]; q_lat, q_vert: the integrator's station
            loads (2 n_s, N), rows base .. base + n_s - 1 written for this wire.
    """
    n_members, n_s = out_fy.shape
    for k in range(n_members):
        if not active[k]:
            continue
        col = slot[k]
        for n in range(n_s):
            vy, vz = 0.0, 0.0
            if velocity:
                vz = v_vert[rows_vert[n], col]
                if lateral:
                    vy = v_lat[rows_lat[n], col]
            ry = wind_y[k, n] - vy
            rz = wind_z[k, n] - vz
            q = math.sqrt(ry * ry + rz * rz) * half_rho_d[k, n]
            fy = (drag[n] * ry - lift[n] * rz) * q
            fz = (drag[n] * rz + lift[n] * ry) * q
            out_fy[k, n] = fy
            out_fz[k, n] = fz
            q_vert[base + n, col] = fz
            if lateral:
                q_lat[base + n, col] = fy


# columns of `pantograph_wrenches`' address table (one row per table m)
PW_EXT, PW_INERTIAL, PW_XFRC, PW_STRIP_SUM, PW_CONTACT, N_PW = 0, 1, 2, 3, 4, 5


@njit
def pantograph_wrenches(t_s, active, t0, step, n_t, times, uniform, tables, out, body_ids,
                        ptr, strip, nbody):  # pragma: no cover
    """The tables' rows at t_s [s] (`table_rows`, into out) as each pantograph's external
    wrench rows, then its `xfrc_applied` = external + inertial, the strip's non-contact
    sum kept and the contact wrench added (as `Pantograph.sync_wrenches`).

    Args:
        as `table_rows` for t_s .. out; body_ids: (M, r) body of each table row;
        ptr: (M, N_PW) addresses (`pancat.kernels.table.address`) of each pantograph's
            ext_wrench, inertial_wrench, xfrc_applied (nbody, 6) and strip sum and contact
            wrench (6,); strip, nbody: (M,) its strip body and body count.
    """
    table_rows(t_s, active, t0, step, n_t, times, uniform, tables, out)
    for m in range(tables.shape[0]):
        if not active[m]:
            continue
        nb = nbody[m]
        ext = mj_view(ptr[m, PW_EXT], nb, 6)
        ine = mj_view(ptr[m, PW_INERTIAL], nb, 6)
        xf = mj_view(ptr[m, PW_XFRC], nb, 6)
        ss = mj_view(ptr[m, PW_STRIP_SUM], 1, 6)
        ct = mj_view(ptr[m, PW_CONTACT], 1, 6)
        for r in range(body_ids.shape[1]):
            b = body_ids[m, r]
            for c in range(6):
                ext[b, c] = out[m, r, c]
        for b in range(nb):
            for c in range(6):
                xf[b, c] = ext[b, c] + ine[b, c]
        s = strip[m]
        for c in range(6):
            ss[0, c] = xf[s, c]
        for c in range(6):
            xf[s, c] = ss[0, c] + ct[0, c]

