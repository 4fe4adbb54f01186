"""Contact of every pantograph of every ensemble member in two compiled passes.

Index j = k P + p runs over member k and pantograph p (N members, P pantographs each).
Per step, after each pantograph's `mj_step1`:

    strip_world(...)      # strip ends P, Q and their velocities in the world (train frame
                          # pose R, origin o, velocity, angular velocity omega), and the
                          # x at which the contact wire is read: x_w = (P_x + Q_x) / 2
    catenary.contact_wire(x_w, wire)                       # wire kinematics (N, P, 6)
    contact_apply(...)    # strip P-Q against the wire's tangent line (the same formulas,
                          # in the same order, as `coupling.contact_geometry
                          # .strip_contact_point`), penetration and rate, the law
                          # (0 linear penalty, 1 Hertz-Hunt-Crossley), the wrench about the
                          # strip's centre of mass into MuJoCo's `xfrc_applied`, the FE point
                          # loads, the divergence checks and dewirement flags, the wire
                          # uplift from the static state and the per-step record.

MuJoCo arrays reach the kernels by address (`mj_view`, bound once: an `MjData`'s arrays
never move; a numba typed list costs ~3 us per call to unbox, an address nothing). Site
velocities are computed as `mj_objectVelocity` does (the body's
`cvel` moved from the root's subtree centre of mass to the site). The frame maps a
train-frame point p to the world as o + R p and a velocity v at p to
v_o + omega x (R p) + R v; a fixed base has R = I, omega = 0 (exact: the same numbers as
without a frame). Forces go back to the train frame with R^T.

Status codes (`status[k]`): 0 running, `ST_WIRE` contact wire out of range,
`ST_STRIP` strip out of range, `ST_FORCE` force beyond the bound or NaN rate,
`ST_PARALLEL` strip parallel to the wire, `ST_DEWIRED` the wire left the strip.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from typing import Any

import numpy as np

from pancat.kernels import njit, record_failure
from pancat.kernels.table import address, mj_view

ST_RUNNING, ST_WIRE, ST_STRIP, ST_FORCE, ST_PARALLEL, ST_DEWIRED = 0, 1, 2, 3, 4, 5
LAW_LINEAR, LAW_HERTZ = 0, 1
PARALLEL_TOL = 1e-12  # as coupling.contact_geometry._PARALLEL_TOL

# columns of the int index table `ids` (one row per j)
(ID_SITE_P, ID_SITE_Q, ID_BODY_P, ID_BODY_Q, ID_ROOT_P, ID_ROOT_Q, ID_STRIP, ID_NSITE,
 ID_NBODY) = range(9)
N_IDS = 9
# columns of the address table `ptr` (one row per j): MjData arrays and wrench buffers
(PTR_SITE_XPOS, PTR_CVEL, PTR_SUBTREE_COM, PTR_XIPOS, PTR_XFRC, PTR_STRIP_SUM,
 PTR_WRENCH) = range(7)
N_PTR = 7
# columns of the frame table `frame` (one row per j): R (row-major), origin, velocity, omega
FR_ROT, FR_ORIGIN, FR_VEL, FR_OMEGA, N_FRAME = 0, 9, 12, 15, 18
# columns of the work table `work` (one row per j): P, Q, v_P, v_Q, contact point, force
WK_ENDS, WK_POINT, WK_FORCE, N_WORK = 0, 12, 15, 18
# columns of the stop table `stops` (one row per member)
SP_FAIL_T, SP_FAIL_X, SP_FAIL_VALUE, SP_FAIL_P, SP_DEW_T, SP_DEW_X, SP_DEW_P, SP_DEW_OFFSET = \
    range(8)
N_STOPS = 8



def compiled_or_python(kernel: Callable[..., Any], *args: Any,
                       then: str = "the contact runs its Python (reference) form"
                       ) -> tuple[Callable[..., Any], Any]:
    """Call `kernel(*args)`; if numba fails to compile it, say so once (stderr, ending
    with `then`), record it (`pancat.kernels.failed_kernels`) and call its Python function
    instead. Returns (the function to use from now on, its result)."""
    py = getattr(kernel, "py_func", None)
    if py is None:
        return kernel, kernel(*args)
    try:
        return kernel, kernel(*args)
    except Exception as exc:
        from numba.core.errors import NumbaError

        if not isinstance(exc, NumbaError):
            raise
        record_failure(py.__name__)
        print(f"pancat: compiling {py.__name__} failed ({type(exc).__name__}): {then}",
              file=sys.stderr)
        return py, py(*args)


# columns of the per-member parameter table `params` (one row per k)
PAR_LAW, PAR_K, PAR_C, PAR_EXP, PAR_ZLOW, PAR_ZHIGH, PAR_FMAX = range(7)
N_PARAMS = 7


@njit
def _site_velocity(cvel, subtree_com, site_pos, body, root, out, o):
    """Linear velocity of a site (as mj_objectVelocity, world orientation) into out[o:o+3]."""
    wx, wy, wz = cvel[body, 0], cvel[body, 1], cvel[body, 2]
    dx = site_pos[0] - subtree_com[root, 0]
    dy = site_pos[1] - subtree_com[root, 1]
    dz = site_pos[2] - subtree_com[root, 2]
    out[o] = cvel[body, 3] - (dy * wz - dz * wy)
    out[o + 1] = cvel[body, 4] - (dz * wx - dx * wz)
    out[o + 2] = cvel[body, 5] - (dx * wy - dy * wx)


@njit
def strip_world(motion, ptr, ids, moving, n_p, frame, active, x_idle, work, x_w, base_x, t):
    """Strip ends in the world and the wire's read-out x, for every active (k, p).

    Args:
        motion: (NP, 3) start x of the leading base [m], offset behind it [m] and train
            speed [m/s]: the base is at x = (start - offset) + speed t.
        ptr: (NP, N_PTR) int64 addresses of each j's MjData arrays (`address`).
        ids: (NP, N_IDS) int64 site/body/root/strip indices and array sizes (ID_*).
        moving: (NP,) bool, the frame is set by the caller (carbody sway); otherwise the
            kernel sets the origin's x to the base position.
        n_p: pantographs per member P.
        frame: (NP, N_FRAME) frames: R row-major, origin [m], velocity [m/s], omega [1/s].
        active: (N,) bool; x_idle: x [m] read for stopped members (any point on the line).
        work: out (NP, N_WORK): P, Q [m], v_P, v_Q [m/s], world (WK_ENDS).
        x_w: out (NP,) [m]; base_x: out (NP,) base positions [m].
        t: time t_n [s].
    """
    loc = np.empty(12)
    for j in range(ids.shape[0]):
        k = j // n_p
        if not active[k]:
            x_w[j] = x_idle
            continue
        bx = (motion[j, 0] - motion[j, 1]) + motion[j, 2] * t
        base_x[j] = bx
        fr = frame[j]
        if not moving[j]:
            fr[FR_ORIGIN] = bx
        nsite, nbody = ids[j, ID_NSITE], ids[j, ID_NBODY]
        sp = mj_view(ptr[j, PTR_SITE_XPOS], nsite, 3)
        cv = mj_view(ptr[j, PTR_CVEL], nbody, 6)
        sc = mj_view(ptr[j, PTR_SUBTREE_COM], nbody, 3)
        i_p, i_q = ids[j, ID_SITE_P], ids[j, ID_SITE_Q]
        for c in range(3):
            loc[c] = sp[i_p, c]
            loc[3 + c] = sp[i_q, c]
        _site_velocity(cv, sc, sp[i_p], ids[j, ID_BODY_P], ids[j, ID_ROOT_P], loc, 6)
        _site_velocity(cv, sc, sp[i_q], ids[j, ID_BODY_Q], ids[j, ID_ROOT_Q], loc, 9)
        w = work[j]
        ox, oy, oz = fr[FR_OMEGA], fr[FR_OMEGA + 1], fr[FR_OMEGA + 2]
        for e in range(2):
            px, py, pz = loc[3 * e], loc[3 * e + 1], loc[3 * e + 2]
            vx, vy, vz = loc[6 + 3 * e], loc[7 + 3 * e], loc[8 + 3 * e]
            rpx = fr[0] * px + fr[1] * py + fr[2] * pz
            rpy = fr[3] * px + fr[4] * py + fr[5] * pz
            rpz = fr[6] * px + fr[7] * py + fr[8] * pz
            w[3 * e] = fr[FR_ORIGIN] + rpx
            w[3 * e + 1] = fr[FR_ORIGIN + 1] + rpy
            w[3 * e + 2] = fr[FR_ORIGIN + 2] + rpz
            rvx = fr[0] * vx + fr[1] * vy + fr[2] * vz
            rvy = fr[3] * vx + fr[4] * vy + fr[5] * vz
            rvz = fr[6] * vx + fr[7] * vy + fr[8] * vz
            w[6 + 3 * e] = fr[FR_VEL] + (oy * rpz - oz * rpy) + rvx
            w[7 + 3 * e] = fr[FR_VEL + 1] + (oz * rpx - ox * rpz) + rvy
            w[8 + 3 * e] = fr[FR_VEL + 2] + (ox * rpy - oy * rpx) + rvz
        x_w[j] = 0.5 * (w[0] + w[3])


@njit
def contact_geometry(ends, x_w, y_w, z_w, dydx, dzdx, vy_w, vz_w, out):
    """`strip_contact_point` in compiled form. ends (12,): P, Q [m], v_P, v_Q [m/s];
    out (10,): point (3), s, offset, pen, rate, normal (3). Returns False when the strip
    is parallel to the wire."""
    p0, p1, p2 = ends[0], ends[1], ends[2]
    dx, dy, dz = ends[3] - p0, ends[4] - p1, ends[5] - p2
    tx, ty, tz = 1.0, dydx, dzdx
    wx, wy, wz = p0 - x_w, p1 - y_w, p2 - z_w
    a = dx * dx + dy * dy + dz * dz
    b = dx * tx + dy * ty + dz * tz
    c = tx * tx + ty * ty + tz * tz
    e = dx * wx + dy * wy + dz * wz
    f = tx * wx + ty * wy + tz * wz
    den = a * c - b * b
    if den <= PARALLEL_TOL * a * c:
        return False
    s = (b * f - c * e) / den
    u = (a * f - b * e) / den
    nx, ny, nz = dy * tz - dz * ty, dz * tx - dx * tz, dx * ty - dy * tx
    inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
    if nz < 0.0:
        inv = -inv
    nx, ny, nz = nx * inv, ny * inv, nz * inv
    sx, sy, sz = p0 + s * dx, p1 + s * dy, p2 + s * dz
    pen = (sx - x_w - u) * nx + (sy - y_w - u * ty) * ny + (sz - z_w - u * tz) * nz
    vsx = ends[6] + s * (ends[9] - ends[6])
    vsy = ends[7] + s * (ends[10] - ends[7])
    vsz = ends[8] + s * (ends[11] - ends[8])
    rate = vsx * nx + (vsy - vy_w) * ny + (vsz - vz_w) * nz
    out[0], out[1], out[2] = sx, sy, sz
    out[3], out[4], out[5], out[6] = s, (s - 0.5) * math.sqrt(a), pen, rate
    out[7], out[8], out[9] = nx, ny, nz
    return True


@njit
def law_force(law, k_stiff, c_damp, exponent, pen, rate):
    """Normal force [N] of law 0 (f = k d + c rate) or 1 (f = K d^n (1 + c rate), c = 3/2
    alpha), clipped at 0, 0 when separated (as `LinearPenalty.force`,
    `HertzHuntCrossley.force`)."""
    if pen <= 0.0:
        return 0.0
    if law == LAW_LINEAR:
        f = k_stiff * pen + c_damp * rate
    else:
        f = k_stiff * pen ** exponent * (1.0 + c_damp * rate)
    return f if f > 0.0 else 0.0


@njit
def hermite_value(station_x, value, slope, x):
    """Hermite interpolation of nodal values and slopes (n_s,) at x [m] (clamped to the
    line); the same shape functions as `catenary.elements.shape_functions`."""
    n = station_x.size
    if x <= station_x[0]:
        e = 0
    else:
        e = min(np.searchsorted(station_x, x, side="right") - 1, n - 2)
    h = station_x[e + 1] - station_x[e]
    xi = (x - station_x[e]) / h
    xi2 = xi * xi
    xi3 = xi2 * xi
    return ((1.0 - 3.0 * xi2 + 2.0 * xi3) * value[e] + h * (xi - 2.0 * xi2 + xi3) * slope[e]
            + (3.0 * xi2 - 2.0 * xi3) * value[e + 1] + h * (xi3 - xi2) * slope[e + 1])


@njit
def surface_offset(x0, dx, dz, m, x):
    """Contact-surface offset [m] and its slope [-] at x from the first m values of dz on
    the grid x0 + i dx, linear between them (0 outside the grid)."""
    if m < 2 or not dx > 0.0:
        return 0.0, 0.0
    r = (x - x0) / dx
    if not (r >= 0.0 and r <= m - 1):
        return 0.0, 0.0
    i = min(int(math.floor(r)), m - 2)
    w = r - i
    return dz[i] + w * (dz[i + 1] - dz[i]), (dz[i + 1] - dz[i]) / dx


@njit(inline="always")  # no call (and no array refcounting) per pantograph
def _strip_wrench(ptr, ids, px, py, pz, fx, fy, fz):
    """Force (fx, fy, fz) [N] at (px, py, pz) [m] (train frame) on the strip: the wrench
    about the strip's centre of mass into the pantograph's contact buffer, and its
    xfrc_applied row = the non-contact wrench + that (as `Pantograph.apply_contact_force`).
    ptr, ids: the pantograph's rows (`pantograph_tables`)."""
    b, nbody = ids[ID_STRIP], ids[ID_NBODY]
    com = mj_view(ptr[PTR_XIPOS], nbody, 3)
    xf = mj_view(ptr[PTR_XFRC], nbody, 6)
    ss = mj_view(ptr[PTR_STRIP_SUM], 1, 6)
    wr = mj_view(ptr[PTR_WRENCH], 1, 6)
    rx, ry, rz = px - com[b, 0], py - com[b, 1], pz - com[b, 2]
    wr[0, 0], wr[0, 1], wr[0, 2] = fx, fy, fz
    wr[0, 3] = ry * fz - rz * fy
    wr[0, 4] = rz * fx - rx * fz
    wr[0, 5] = rx * fy - ry * fx
    for c in range(6):
        xf[b, c] = ss[0, c] + wr[0, c]


@njit
def contact_apply(work, x_w, wire, params, n_p, frame, ids, ptr, static_x, static_nodes,
                  has_offset, off_par, off_dz, active, status, stops, load, cur, rec, counts,
                  t, i_rec):
    """Contact force of every active (k, p) at t_n, applied to both sides (see module doc).

    Args:
        work (NP, N_WORK), x_w (NP,): from `strip_world` (the contact
            point and the force on the wire are written into `work`); wire: (NP, 6) z, y,
            dz/dt, dy/dt, dz/dx, dy/dx at x_w.
        params: (N, N_PARAMS): law id, stiffness, damping (linear: c [N s/m]; Hertz:
            3/2 alpha [s/m]), exponent, z bounds [m], force bound [N].
        frame: (NP, N_FRAME); ids: (NP, N_IDS); ptr: (NP, N_PTR) (see `strip_world`;
            the strip's xfrc_applied row = its non-contact wrench + the contact wrench,
            which is also kept in the pantograph's contact buffer).
        static_x (n_s,), static_nodes (N, 2, n_s): each member's static contact-wire
            heights [m] and slopes [-] at the stations, for the wire uplift.
        has_offset, off_par (N, 3) x0 [m], dx [m], grid size m; off_dz (N, m_max) [m]:
            each member's contact-surface offset (`surface_offset`).
        active: (N,) bool; status: (N,) int64, set on a stop; stops: (N, N_STOPS) time,
            x, value, pantograph of a divergence and time, x, pantograph, offset of the
            first dewirement.
        load: out (3, NP) FE point loads: x [m], f_z, f_y [N].
        cur: out (5, NP) x_w [m], force [N], strip height [m], contact offset [m], wire
            uplift from the static state [m].
        rec: (5, n_samples, NP) record of `cur`, written at sample i_rec when i_rec >= 0;
        counts: (N,) samples recorded per member (incremented).
        t: time t_n [s]; i_rec: sample index of this step, or -1.

    Returns:
        The number of members whose status changed in this call.
    """
    res = np.empty(10)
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
            wz = wire[j, 0]
            wdz = wire[j, 4]
            if has_offset:
                oz, os_ = surface_offset(off_par[k, 0], off_par[k, 1], off_dz[k],
                                         int(off_par[k, 2]), xw)
                wz += oz
                wdz += os_
            w = work[j]
            ok = contact_geometry(w, xw, wire[j, 1], wz, wire[j, 5], wdz, wire[j, 3],
                                  wire[j, 2], res)
            if not ok:
                status[k], stopped = ST_PARALLEL, True
                stops[k, 0], stops[k, 1], stops[k, 2], stops[k, 3] = t, xw, 0.0, p
                break
            pen, rate = res[5], res[6]
            f = law_force(law, k_stiff, c_damp, expo, pen, rate)
            strip_z = w[2]
            code, value = ST_RUNNING, 0.0
            if not (z_low < wz < z_high):
                code, value = ST_WIRE, wz
            elif not (z_low < strip_z < z_high):
                code, value = ST_STRIP, strip_z
            elif not (f <= f_max and rate == rate):
                code, value = ST_FORCE, f
            if code != ST_RUNNING:
                status[k], stopped = code, True
                stops[k, 0], stops[k, 1], stops[k, 2], stops[k, 3] = t, xw, value, p
                break
            nx, ny, nz = res[7], res[8], res[9]
            cx, cy, cz = res[0], res[1], res[2]
            # force -f n on the strip, back into the train frame (R^T), about the strip CoM
            gx, gy, gz = -f * nx, -f * ny, -f * nz
            fr = frame[j]
            ex, ey, ez = cx - fr[FR_ORIGIN], cy - fr[FR_ORIGIN + 1], cz - fr[FR_ORIGIN + 2]
            fx = fr[0] * gx + fr[3] * gy + fr[6] * gz
            fy = fr[1] * gx + fr[4] * gy + fr[7] * gz
            fz = fr[2] * gx + fr[5] * gy + fr[8] * gz
            px = fr[0] * ex + fr[3] * ey + fr[6] * ez
            py = fr[1] * ex + fr[4] * ey + fr[7] * ez
            pz = fr[2] * ex + fr[5] * ey + fr[8] * ez
            _strip_wrench(ptr[j], ids[j], px, py, pz, fx, fy, fz)
            load[0, j], load[1, j], load[2, j] = cx, f * nz, f * ny
            w[WK_POINT], w[WK_POINT + 1], w[WK_POINT + 2] = cx, cy, cz
            w[WK_FORCE], w[WK_FORCE + 1], w[WK_FORCE + 2] = f * nx, f * ny, f * nz
            zs = hermite_value(static_x, static_nodes[k, 0], static_nodes[k, 1], xw)
            cur[0, j], cur[1, j], cur[2, j], cur[3, j] = xw, f, cz, res[4]
            cur[4, j] = wire[j, 0] - zs
            s = res[3]
            if (s < 0.0 or s > 1.0) and status[k] == ST_RUNNING:
                status[k] = ST_DEWIRED
                stops[k, 4], stops[k, 5], stops[k, 6], stops[k, 7] = t, xw, p, res[4]
        if status[k] != before:
            changed += 1
        if stopped:
            continue
        if i_rec >= 0:
            for p in range(n_p):
                j = k * n_p + p
                for c in range(5):
                    rec[c, i_rec, j] = cur[c, j]
            counts[k] += 1
    return changed


def pantograph_tables(panto: Any) -> tuple[tuple[int, ...], tuple[int, ...], tuple[Any, ...]]:
    """(ids, addresses, arrays) of one pantograph for the kernels: a row of `ids`
    (ID_*), a row of `ptr` (PTR_*: its `MjData` arrays and the strip's wrench buffers,
    registered by `address`) and the arrays themselves (keep them alive with the row)."""
    m, d = panto.model, panto.data
    site_p, site_q = panto._site_p, panto._site_q
    body_p, body_q = int(m.site_bodyid[site_p]), int(m.site_bodyid[site_q])
    ids = (site_p, site_q, body_p, body_q, int(m.body_rootid[body_p]),
           int(m.body_rootid[body_q]), panto.strip_id, m.nsite, m.nbody)
    arrays = (d.site_xpos, d.cvel, d.subtree_com, d.xipos, d.xfrc_applied,
              panto._strip_sum, panto._contact)
    return ids, tuple(address(a) for a in arrays), arrays


@njit
def settle_contact(ptr, ids, y_w, z_w, law, k_stiff, c_damp, exponent, damping, res):
    """The contact of one settling step against a fixed level wire at (y_w, z_w) [m]
    (train frame), after `mj_step1`: what `coupling.start.settle_in_contact` does per step
    in Python, the same formulas in the same order (site velocities as
    `mj_objectVelocity`, `strip_contact_point`, the law at zero rate plus `damping`
    [N s/m] times the rate while in contact, the wrench about the strip's centre of mass
    into `xfrc_applied` and the pantograph's contact buffer).

    Args:
        ptr, ids: the pantograph's rows (`pantograph_tables`); law, k_stiff, c_damp,
            exponent: as `law_force`; res: work (10,) (`contact_geometry`'s output).

    Returns:
        The penetration [m] of the step.
    """
    nsite, nbody = ids[ID_NSITE], ids[ID_NBODY]
    sp = mj_view(ptr[PTR_SITE_XPOS], nsite, 3)
    cv = mj_view(ptr[PTR_CVEL], nbody, 6)
    sc = mj_view(ptr[PTR_SUBTREE_COM], nbody, 3)
    ends = np.empty(12)
    i_p, i_q = ids[ID_SITE_P], ids[ID_SITE_Q]
    for c in range(3):
        ends[c] = sp[i_p, c]
        ends[3 + c] = sp[i_q, c]
    _site_velocity(cv, sc, sp[i_p], ids[ID_BODY_P], ids[ID_ROOT_P], ends, 6)
    _site_velocity(cv, sc, sp[i_q], ids[ID_BODY_Q], ids[ID_ROOT_Q], ends, 9)
    x_w = 0.5 * (ends[0] + ends[3])
    contact_geometry(ends, x_w, y_w, z_w, 0.0, 0.0, 0.0, 0.0, res)
    pen, rate = res[5], res[6]
    f = law_force(law, k_stiff, c_damp, exponent, pen, 0.0)
    if f > 0.0:
        f = max(f + damping * rate, 0.0)
    _strip_wrench(ptr, ids, res[0], res[1], res[2], -f * res[7], -f * res[8], -f * res[9])
    return pen

