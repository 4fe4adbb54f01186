"""Contact of every pantograph with every contact wire across its strip (overlaps).

The multi-wire form of `pancat.kernels.contact.contact_apply`, for a line of several
tension lengths (`pancat.catenary.overlap`): index jw = j W + w runs over pantograph
j = k P + p and contact wire w (W wires). The caller reads every wire at the strip
(``wires`` (NP W, 6), at line coordinates ``s_w``; ``present`` says which wires span the
strip's x). Per wire: the same geometry (`contact.contact_geometry`) and law
(`contact.law_force`) as one wire, its own penetration and contact point; the strip
gets the sum of the wires' wrenches, each wire its own point load. Per pantograph the
record keeps the total force and, for the *main* wire (the one pressed deepest into the
strip, i.e. carrying the most force when in contact), the strip height, the contact
offset and the wire uplift; ``wcur`` keeps each wire's force and contact offset.

Dewirement: a present wire whose contact point lies outside the strip's ends P-Q while
below the strip (penetration > 0) has left the strip. A wire outside P-Q above the strip
(a lifted wire heading to its anchor) touches nothing: no force, no dewirement.
"""

from __future__ import annotations

import math

import numpy as np

from pancat.kernels import njit
from pancat.kernels.contact import (
    FR_ORIGIN,
    ID_NBODY,
    ID_STRIP,
    PAR_C,
    PAR_EXP,
    PAR_FMAX,
    PAR_K,
    PAR_LAW,
    PAR_ZHIGH,
    PAR_ZLOW,
    PTR_STRIP_SUM,
    PTR_WRENCH,
    PTR_XFRC,
    PTR_XIPOS,
    ST_DEWIRED,
    ST_FORCE,
    ST_PARALLEL,
    ST_RUNNING,
    ST_STRIP,
    ST_WIRE,
    WK_FORCE,
    WK_POINT,
    contact_geometry,
    hermite_value,
    law_force,
    mj_view,
)

N_WIRE_CHANNELS = 2
"""Per-wire channels of ``wcur``: force [N], contact offset on the strip [m]."""


@njit
def wire_read_positions(x_w, shift, s_lo, s_hi, s_w, present):
    """Line coordinate s = x + shift_w of every wire at every strip, clipped to the wire's
    ends, and whether the wire spans x (x_w (NP,), shift/s_lo/s_hi (W,), out (NP W,))."""
    n_w = shift.size
    for j in range(x_w.size):
        for w in range(n_w):
            s = x_w[j] + shift[w]
            jw = j * n_w + w
            present[jw] = s_lo[w] <= s <= s_hi[w]
            s_w[jw] = min(max(s, s_lo[w]), s_hi[w])


@njit
def contact_apply_wires(work, x_w, wires, present, s_w, s_lo, s_hi, n_w, params, n_p,
                        frame, ids, ptr, static_x, static_nodes, active, status, stops,
                        load, cur, rec, counts, wcur, wrec, crec, t, i_rec):
    """Contact forces of every active (k, p) with every present wire at t_n.

    Args:
        work (NP, N_WORK), x_w (NP,): from `contact.strip_world` (the main wire's contact
            point and the total force on the wires are written into `work`).
        wires: (NP W, 6) z, y, dz/dt, dy/dt, dz/dx, dy/dx of wire w at the strip.
        present: (NP W,) bool, wire w spans x_w; s_w: (NP W,) line coordinate read [m].
        s_lo, s_hi: (W,) line coordinates of each wire's ends [m] (loads are kept inside).
        n_w: wires per pantograph W.
        params: (N, N_PARAMS) and the other arguments not listed here (n_p, frame, ids,
            ptr, static_x, static_nodes, active, status, stops, cur, rec, counts, t,
            i_rec): as `contact.contact_apply` (static_x and static_nodes on the line
            coordinate).
        load: out (3, NP W) FE point loads: s [m], f_z, f_y [N] on each wire.
        wcur: out (N_WIRE_CHANNELS, NP W) each wire's force [N] and contact offset [m]
            (NaN where absent); wrec: (N_WIRE_CHANNELS, n_samples, NP W) its record.
        crec: (n_samples, NP) record of the world height of each strip's centre of mass.

    Returns:
        The number of members whose status changed in this call.
    """
    res = np.empty(10)
    best = np.empty(10)
    tot = np.empty(6)
    changed = 0
    for k in range(params.shape[0]):
        if not active[k]:
            continue
        law = int(params[k, PAR_LAW])
        k_stiff, c_damp, expo = params[k, PAR_K], params[k, PAR_C], params[k, PAR_EXP]
        z_low, z_high, f_max = params[k, PAR_ZLOW], params[k, PAR_ZHIGH], params[k, PAR_FMAX]
        before = status[k]
        stopped = False
        for p in range(n_p):
            j = k * n_p + p
            xw = x_w[j]
            w = work[j]
            fr = frame[j]
            b = ids[j, ID_STRIP]
            nbody = ids[j, ID_NBODY]
            com = mj_view(ptr[j, PTR_XIPOS], nbody, 3)
            for c in range(6):
                tot[c] = 0.0
            f_sum = 0.0
            main, main_pen, main_s = -1, -math.inf, 0.0
            strip_z = w[2]
            if not (z_low < strip_z < z_high):
                status[k], stopped = ST_STRIP, True
                stops[k, 0], stops[k, 1], stops[k, 2], stops[k, 3] = t, xw, strip_z, p
                break
            for wi in range(n_w):
                jw = j * n_w + wi
                load[0, jw], load[1, jw], load[2, jw] = s_w[jw], 0.0, 0.0
                wcur[0, jw], wcur[1, jw] = 0.0, math.nan
                if not present[jw]:
                    continue
                wz = wires[jw, 0]
                if not (z_low < wz < z_high):
                    status[k], stopped = ST_WIRE, True
                    stops[k, 0], stops[k, 1], stops[k, 2], stops[k, 3] = t, xw, wz, p
                    break
                ok = contact_geometry(w, xw, wires[jw, 1], wz, wires[jw, 5], wires[jw, 4],
                                      wires[jw, 3], wires[jw, 2], res)
                if not ok:
                    status[k], stopped = ST_PARALLEL, True
                    stops[k, 0], stops[k, 1], stops[k, 2], stops[k, 3] = t, xw, 0.0, p
                    break
                pen, rate = res[5], res[6]
                f = law_force(law, k_stiff, c_damp, expo, pen, rate)
                if not (f <= f_max and rate == rate):
                    status[k], stopped = ST_FORCE, True
                    stops[k, 0], stops[k, 1], stops[k, 2], stops[k, 3] = t, xw, f, p
                    break
                s = res[3]
                if (s < 0.0 or s > 1.0) and pen > 0.0 and status[k] == ST_RUNNING:
                    status[k] = ST_DEWIRED
                    stops[k, 4], stops[k, 5], stops[k, 6], stops[k, 7] = t, xw, p, res[4]
                if pen > main_pen:
                    main, main_pen, main_s = wi, pen, s_w[jw]
                    for c in range(10):
                        best[c] = res[c]
                wcur[0, jw], wcur[1, jw] = f, res[4]
                if f == 0.0:
                    continue
                nx, ny, nz = res[7], res[8], res[9]
                cx, cy, cz = res[0], res[1], res[2]
                gx, gy, gz = -f * nx, -f * ny, -f * nz
                ex, ey, ez = cx - fr[FR_ORIGIN], cy - fr[FR_ORIGIN + 1], cz - fr[FR_ORIGIN + 2]
                fx = fr[0] * gx + fr[3] * gy + fr[6] * gz
                fy = fr[1] * gx + fr[4] * gy + fr[7] * gz
                fz = fr[2] * gx + fr[5] * gy + fr[8] * gz
                px = fr[0] * ex + fr[3] * ey + fr[6] * ez
                py = fr[1] * ex + fr[4] * ey + fr[7] * ez
                pz = fr[2] * ex + fr[5] * ey + fr[8] * ez
                rx, ry, rz = px - com[b, 0], py - com[b, 1], pz - com[b, 2]
                tot[0] += fx
                tot[1] += fy
                tot[2] += fz
                tot[3] += ry * fz - rz * fy
                tot[4] += rz * fx - rx * fz
                tot[5] += rx * fy - ry * fx
                f_sum += f
                sl = s_w[jw] + (cx - xw)
                load[0, jw] = min(max(sl, s_lo[wi]), s_hi[wi])
                load[1, jw], load[2, jw] = f * nz, f * ny
            if stopped:
                break
            if main < 0:
                status[k], stopped = ST_WIRE, True
                stops[k, 0], stops[k, 1], stops[k, 2], stops[k, 3] = t, xw, math.nan, p
                break
            xf = mj_view(ptr[j, PTR_XFRC], nbody, 6)
            ss = mj_view(ptr[j, PTR_STRIP_SUM], 1, 6)
            wr = mj_view(ptr[j, PTR_WRENCH], 1, 6)
            for c in range(6):
                wr[0, c] = tot[c]
                xf[b, c] = ss[0, c] + tot[c]
            w[WK_POINT], w[WK_POINT + 1], w[WK_POINT + 2] = best[0], best[1], best[2]
            # the total force on the wires, in the world: the strip's force reversed
            gx = fr[0] * tot[0] + fr[1] * tot[1] + fr[2] * tot[2]
            gy = fr[3] * tot[0] + fr[4] * tot[1] + fr[5] * tot[2]
            gz = fr[6] * tot[0] + fr[7] * tot[1] + fr[8] * tot[2]
            w[WK_FORCE], w[WK_FORCE + 1], w[WK_FORCE + 2] = -gx, -gy, -gz
            jm = j * n_w + main
            zs = hermite_value(static_x, static_nodes[k, 0], static_nodes[k, 1], main_s)
            cur[0, j], cur[1, j], cur[2, j], cur[3, j] = xw, f_sum, best[2], best[4]
            cur[4, j] = wires[jm, 0] - zs
            if i_rec >= 0:
                crec[i_rec, j] = (fr[FR_ORIGIN + 2] + fr[6] * com[b, 0] + fr[7] * com[b, 1]
                                  + fr[8] * com[b, 2])
        if status[k] != before:
            changed += 1
        if stopped:
            continue
        if i_rec >= 0:
            for p in range(n_p):
                j = k * n_p + p
                for c in range(5):
                    rec[c, i_rec, j] = cur[c, j]
                for wi in range(n_w):
                    jw = j * n_w + wi
                    for c in range(N_WIRE_CHANNELS):
                        wrec[c, i_rec, jw] = wcur[c, jw]
            counts[k] += 1
    return changed
