"""Compiled per-step kernels of the catenary (numba, see `pancat.kernels`).

State layout: one array per plane and quantity, shape (n + 1, N): row i is DOF i, column
k member k, in Fortran order for N > 1 (each member's column contiguous); row n is a
padding row that stays 0 (a constrained DOF, index -1, is mapped to n). The kernels run
the first ``m`` columns only (the ensemble keeps its running members there).

`fe_step` is one Newmark / HHT-alpha step of one plane, member after member, fused in two
sweeps over the member's DOFs (see `stepper` for the scheme and the coefficients):

    forward sweep  i = 0 .. n-1:  w_{i+kd} = c . (u, v, a)          (history, one row ahead)
                                  y_i = F_i (+ HHT combination) + (M w)_i
                                  y_i = y_i / L_ii - sum_d L_{i,i-d} / L_ii  y_{i-d}
    backward sweep i = n-1 .. 0:  x_i = y_i / L_ii - sum_d L_{i+d,i} / L_ii  x_{i+d}
                                  a_new, u, v of row i from x_i

with L the banded Cholesky factor of K_eff (LAPACK ``dpbtrf``, computed once) and the
reciprocal of the diagonal folded into the factor, so each row of the dependent chain costs
one multiply and one subtract. The point loads are added to F in place and F restored
exactly afterwards; the dropper taut-force test (no dropper slack and none in compression:
nothing else to do) ends the kernel. The substitutions and the update flush |x| < `GUARD`
to 0 in every step (the solve's decaying tail would otherwise run through subnormal floats,
~100 cycles each; the reference path flushes the state every ``flush_interval`` steps).

In an ensemble, members go through the substitutions two at a time
(`_forward_recurrence5_pair`, `_backward_recurrence5_pair`): each row's factor entries
are loaded once for both, and the two dependent chains interleave, so the multiply and
subtract of one member's row fill the other's wait; every other pass runs per member.
Per member, the arithmetic is the same whatever N and m are (each member's rows take the
same operations in the same order; no fastmath, no FMA contraction), so a member of an
ensemble equals its single run bit for bit.
"""

from __future__ import annotations

import numpy as np

from pancat.catenary.banded import SUBNORMAL_GUARD
from pancat.kernels import njit

GUARD = SUBNORMAL_GUARD  # |u|, |v|, |a| below this are set to 0 in every step
# coefficient vector of fe_step (see `FePlane.coefficients`)
C_W = 0        # w = c0 u + c1 v + c2 a
C_A = 3        # a_new = a0 x + c3 u + c4 v + c5 a
C_U = 6        # u += c6 v + c7 a + c8 a_new
C_V = 9        # v += c9 a + c10 a_new
C_A0 = 11
C_AL = 12      # HHT alpha (0: Newmark)
C_BR = 13      # Rayleigh beta [s] (dropper damping force)
N_COEF = 14


@njit(inline="always")  # no call (and no array refcounting) per row
def _history_row(j, c, u, v, a, w, m):
    c0, c1, c2 = c[C_W], c[C_W + 1], c[C_W + 2]
    for k in range(m):
        t = u[j, k] * c0
        t = t + c1 * v[j, k]
        w[j, k] = t + c2 * a[j, k]


@njit
def _add_point_loads(f, pl_dof, pl_val, pl_cnt, pl_save, m):
    for k in range(m):
        for i in range(pl_cnt[k]):
            pl_save[k, i] = f[pl_dof[k, i], k]
        for i in range(pl_cnt[k]):
            d = pl_dof[k, i]
            f[d, k] = f[d, k] + pl_val[k, i]


@njit
def _restore_point_loads(f, pl_dof, pl_cnt, pl_save, m):
    for k in range(m):
        for i in range(pl_cnt[k] - 1, -1, -1):
            f[pl_dof[k, i], k] = pl_save[k, i]


@njit
def _forward_one(lf, md, dinv, c, hht, u, v, a, f, fp, y, w):
    """Forward sweep of one member, 1-D contiguous arrays (same arithmetic as the rows).

    The row-local part (`_forward_rows`: history, mass product by diagonals, load, scaling
    by ``dinv`` = 1 / L_ii) runs as passes over the DOFs that vectorise; only the
    substitution pass carries the recurrence.
    """
    _forward_rows(lf, md, dinv, c, hht, u, v, a, f, fp, y, w)
    if lf.shape[1] == 6:
        _forward_recurrence5(lf, y)
    else:
        _forward_recurrence(lf, y)


@njit
def _forward_rows(lf, md, dinv, c, hht, u, v, a, f, fp, y, w):
    """The row-local part of the forward sweep of one member into y (1-D contiguous):
    per entry the mass product adds m0 w_i, the lower diagonals d = 1..kd, then the upper
    ones, as the rows."""
    n, kd1 = lf.shape
    kd = kd1 - 1
    al = c[C_AL]
    opal = 1.0 + al
    c0, c1, c2 = c[C_W], c[C_W + 1], c[C_W + 2]
    for j in range(n):
        t = u[j] * c0
        t = t + c1 * v[j]
        w[j] = t + c2 * a[j]
    if kd == 5 and n > 10:
        _mass_product5(md, w, y)
    else:
        for i in range(n):
            y[i] = md[0, i] * w[i]
        for d in range(1, kd + 1):
            for i in range(d, n):
                y[i] = y[i] + md[d, i - d] * w[i - d]
        for d in range(1, kd + 1):
            for i in range(n - d):
                y[i] = y[i] + md[d, i] * w[i + d]
    if hht:
        for i in range(n):
            fn = f[i]
            r = opal * fn
            r = r - al * fp[i]
            fp[i] = fn
            y[i] = (r + y[i]) * dinv[i]
    else:
        for i in range(n):
            y[i] = (f[i] + y[i]) * dinv[i]


@njit
def _forward_recurrence(lf, y):
    """y_i -= sum_d lf[i, d] y_{i-d}, any half-bandwidth."""
    n, kd1 = lf.shape
    kd = kd1 - 1
    for i in range(n):
        dlo = min(kd, i)
        t = y[i]
        for d in range(dlo, 0, -1):
            t = t - lf[i, d] * y[i - d]
        if abs(t) < GUARD:  # no subnormal tail in the solve
            t = 0.0
        y[i] = t


@njit(inline="always")  # no call (and no array refcounting) per row
def _mass_row(md, w, i, n, kd):
    s = md[0, i] * w[i]
    for d in range(1, min(kd, i) + 1):
        s = s + md[d, i - d] * w[i - d]
    for d in range(1, min(kd, n - 1 - i) + 1):
        s = s + md[d, i] * w[i + d]
    return s


@njit
def _mass_product5(md, w, y):
    """y = M w for kd = 5: boundary rows as `_mass_row`; interior rows j = k + 5 with the
    pairs of diagonal d summed as a tree (short dependent chains).

    The interior indexes the two base arrays with k + offset, k >= 0 from the loop: LLVM
    proves the indices non-negative (no wrap-around branch), needs two aliasing checks
    only, and the loop vectorises (measured 3x faster than one call per row)."""
    n = md.shape[1]
    for i in range(5):
        y[i] = _mass_row(md, w, i, n, 5)
    for k in range(n - 10):
        p1 = md[1, k + 4] * w[k + 4] + md[1, k + 5] * w[k + 6]
        p2 = md[2, k + 3] * w[k + 3] + md[2, k + 5] * w[k + 7]
        p3 = md[3, k + 2] * w[k + 2] + md[3, k + 5] * w[k + 8]
        p4 = md[4, k + 1] * w[k + 1] + md[4, k + 5] * w[k + 9]
        p5 = md[5, k] * w[k] + md[5, k + 5] * w[k + 10]
        y[k + 5] = ((md[0, k + 5] * w[k + 5] + p1) + (p2 + p3)) + (p4 + p5)
    for j in range(max(n - 5, 5), n):
        y[j] = _mass_row(md, w, j, n, 5)


@njit(inline="always")  # no call (and no array refcounting)
def _forward_head5(lf, y):
    """Rows 0..4 of `_forward_recurrence5` (fewer than five rows before them)."""
    for i in range(min(5, lf.shape[0])):
        t = y[i]
        for d in range(i, 0, -1):
            t = t - lf[i, d] * y[i - d]
        if abs(t) < GUARD:  # no subnormal tail in the solve
            t = 0.0
        y[i] = t


@njit(inline="always")  # no call (and no array refcounting)
def _backward_head5(lb, y):
    """Rows n-1..n-5 of `_backward_recurrence5` (fewer than five rows after them)."""
    n = lb.shape[0]
    for i in range(n - 1, max(n - 6, -1), -1):
        t = y[i]
        for d in range(n - 1 - i, 0, -1):
            t = t - lb[i, d] * y[i + d]
        if abs(t) < GUARD:  # no subnormal tail in the solve
            t = 0.0
        y[i] = t


@njit
def _forward_recurrence5(lf, y):
    """y_i -= sum_{d=5..1} lf[i, d] y_{i-d}, the last five y kept in registers (kd = 5)."""
    n = lf.shape[0]
    _forward_head5(lf, y)
    if n <= 5:
        return
    y1, y2, y3, y4, y5 = y[4], y[3], y[2], y[1], y[0]
    for i in range(5, n):
        t = y[i]
        t = t - lf[i, 5] * y5
        t = t - lf[i, 4] * y4
        t = t - lf[i, 3] * y3
        t = t - lf[i, 2] * y2
        t = t - lf[i, 1] * y1
        if abs(t) < GUARD:  # no subnormal tail in the solve
            t = 0.0
        y[i] = t
        y5, y4, y3, y2, y1 = y4, y3, y2, y1, t


@njit(inline="always")  # no call (and no array refcounting) per row
def _pair_row(lr, ya, yb, i, a5, a4, a3, a2, a1, b5, b4, b3, b2, b1):
    """Row i of two members' substitutions with the factor row lr[i] (kd = 5), the last
    five values of each chain given (a, b: 5 = farthest): the new values, also stored."""
    l5, l4, l3, l2, l1 = lr[i, 5], lr[i, 4], lr[i, 3], lr[i, 2], lr[i, 1]
    t = ya[i]
    r = yb[i]
    t = t - l5 * a5
    r = r - l5 * b5
    t = t - l4 * a4
    r = r - l4 * b4
    t = t - l3 * a3
    r = r - l3 * b3
    t = t - l2 * a2
    r = r - l2 * b2
    t = t - l1 * a1
    r = r - l1 * b1
    if abs(t) < GUARD:  # no subnormal tail in the solve
        t = 0.0
    if abs(r) < GUARD:
        r = 0.0
    ya[i] = t
    yb[i] = r
    return t, r


@njit
def _forward_recurrence5_pair(lf, ya, yb):
    """`_forward_recurrence5` of two members at once: each row's factor entries loaded
    once, the two dependent chains interleaved (each member's arithmetic unchanged)."""
    n = lf.shape[0]
    if n <= 10:
        _forward_recurrence5(lf, ya)
        _forward_recurrence5(lf, yb)
        return
    _forward_head5(lf, ya)
    _forward_head5(lf, yb)
    a1, a2, a3, a4, a5 = ya[4], ya[3], ya[2], ya[1], ya[0]
    b1, b2, b3, b4, b5 = yb[4], yb[3], yb[2], yb[1], yb[0]
    for i in range(5, n):
        t, r = _pair_row(lf, ya, yb, i, a5, a4, a3, a2, a1, b5, b4, b3, b2, b1)
        a5, a4, a3, a2, a1 = a4, a3, a2, a1, t
        b5, b4, b3, b2, b1 = b4, b3, b2, b1, r


@njit
def _backward_recurrence5_pair(lb, ya, yb):
    """`_backward_recurrence5` of two members at once (as `_forward_recurrence5_pair`)."""
    n = lb.shape[0]
    if n <= 10:
        _backward_recurrence5(lb, ya)
        _backward_recurrence5(lb, yb)
        return
    _backward_head5(lb, ya)
    _backward_head5(lb, yb)
    a1, a2, a3, a4, a5 = ya[n - 5], ya[n - 4], ya[n - 3], ya[n - 2], ya[n - 1]
    b1, b2, b3, b4, b5 = yb[n - 5], yb[n - 4], yb[n - 3], yb[n - 2], yb[n - 1]
    for j in range(n - 5):
        t, r = _pair_row(lb, ya, yb, n - 6 - j, a5, a4, a3, a2, a1, b5, b4, b3, b2, b1)
        a5, a4, a3, a2, a1 = a4, a3, a2, a1, t
        b5, b4, b3, b2, b1 = b4, b3, b2, b1, r


@njit
def _backward_recurrence5(lb, y):
    """y_i -= sum_{d=5..1} lb[i, d] y_{i+d} from the last row up (kd = 5)."""
    n = lb.shape[0]
    _backward_head5(lb, y)
    if n <= 5:
        return
    y1, y2, y3, y4, y5 = y[n - 5], y[n - 4], y[n - 3], y[n - 2], y[n - 1]
    for i in range(n - 6, -1, -1):
        t = y[i]
        t = t - lb[i, 5] * y5
        t = t - lb[i, 4] * y4
        t = t - lb[i, 3] * y3
        t = t - lb[i, 2] * y2
        t = t - lb[i, 1] * y1
        if abs(t) < GUARD:  # no subnormal tail in the solve
            t = 0.0
        y[i] = t
        y5, y4, y3, y2, y1 = y4, y3, y2, y1, t


@njit(inline="always")  # no call (and no array refcounting)
def _scale(n, dinv, y):
    """y_i *= 1 / L_ii for rows 0..n-1 (before the back substitution)."""
    for i in range(n):
        y[i] = y[i] * dinv[i]


@njit
def _backward_one(lb, dinv, c, u, v, a, y):
    """Backward sweep and state update of one member, 1-D contiguous arrays."""
    n = lb.shape[0]
    _scale(n, dinv, y)
    if lb.shape[1] == 6:
        _backward_recurrence5(lb, y)
    else:
        _backward_recurrence(lb, y)
    _update(n, c, u, v, a, y)


@njit
def _backward_recurrence(lb, y):
    """y_i -= sum_d lb[i, d] y_{i+d} from the last row up, any half-bandwidth."""
    n, kd1 = lb.shape
    kd = kd1 - 1
    for i in range(n - 1, -1, -1):
        dhi = min(kd, n - 1 - i)
        t = y[i]
        for d in range(dhi, 0, -1):
            t = t - lb[i, d] * y[i + d]
        if abs(t) < GUARD:  # no subnormal tail in the solve
            t = 0.0
        y[i] = t


@njit
def _update(n, c, u, v, a, y):
    """New acceleration, displacement and velocity of rows 0..n-1 of one member from the
    solution y."""
    a0 = c[C_A0]
    ca0, ca1, ca2 = c[C_A], c[C_A + 1], c[C_A + 2]
    cu0, cu1, cun = c[C_U], c[C_U + 1], c[C_U + 2]
    cvo, cvn = c[C_V], c[C_V + 1]
    for i in range(n):
        t = y[i]
        ui, vi, ai = u[i], v[i], a[i]
        an = a0 * t
        an = an + ca0 * ui
        an = an + ca1 * vi
        an = an + ca2 * ai
        ui = ui + cu0 * vi
        ui = ui + cu1 * ai
        ui = ui + cun * an
        vi = vi + cvo * ai
        vi = vi + cvn * an
        if abs(ui) < GUARD:  # flush (NaN stays NaN)
            ui = 0.0
        if abs(vi) < GUARD:
            vi = 0.0
        if abs(an) < GUARD:
            an = 0.0
        u[i] = ui
        v[i] = vi
        a[i] = an


@njit
def _taut_test(c, u, v, mdof, cdof, k_d, f0, slack, q, flags, m):
    """Taut-model dropper forces F0 + k (e + beta_R de/dt) into q (N, n_d); flags (N,);
    F0 per column, f0 (N, n_d) (a built line's preloads differ by member).

    flags[k] = 1 when member k needs the slack-dropper LCP (a dropper is slack or in
    compression); returns how many members do.
    """
    br = c[C_BR]
    need = 0
    for k in range(m):
        bad = 0
        for j in range(mdof.size):
            mj, cj = mdof[j], cdof[j]
            t = v[mj, k] - v[cj, k]
            t = t * br
            t = t + u[mj, k]
            t = t - u[cj, k]
            t = t * k_d[j]
            t = t + f0[k, j]
            q[k, j] = t
            if slack[k, j] or not t >= 0.0:
                bad = 1
        flags[k] = bad
        need += bad
    return need


@njit
def fe_step(lf, lb, dinv, md, c, u, v, a, f, fp, y, w, pl_dof, pl_val, pl_cnt, pl_save, m,
            mdof, cdof, k_d, f0, slack, q, flags):
    """One time step of one plane for columns 0..m-1, taut model, then the dropper test.

    Args:
        lf, lb: forward and backward substitution rows of the scaled factor, (n, kd+1);
            dinv: their common column 0 (1 / L_ii), contiguous (n,).
        md: mass matrix in lower band storage, ``md[d, i] = M[i + d, i]``, (kd+1, n).
        c: coefficients (N_COEF,); u, v, a: state (n+1, N); f: distributed nodal loads
            (n+1, N) (point loads are added and removed in place); fp: HHT load of the
            previous step (n+1, N); all five member-major (Fortran order, N > 1: each
            member's column contiguous, so every member runs the one-member code at its
            speed); y, w: work of two columns, (n+1, 2), Fortran order.
        pl_dof, pl_val, pl_cnt, pl_save: point loads per column (free DOF, value [N]),
            (N, L), (N, L), (N,), work (N, L).
        m: columns to run.
        mdof, cdof, k_d: droppers (free DOFs, stiffness), (n_d,) each (n_d = 0 for no
            dropper test); f0: preload per column (N, n_d); slack: (N, n_d) bool; q: taut
            forces out (N, n_d); flags: out (N,).

    Returns:
        Number of columns whose droppers need the slack LCP.
    """
    if m == 0:
        return 0
    hht = c[C_AL] != 0.0
    _add_point_loads(f, pl_dof, pl_val, pl_cnt, pl_save, m)
    if m == 1 and u.shape[1] == 1:  # one member: contiguous 1-D views
        r = u.shape[0]
        u1, v1, a1 = u.reshape(r), v.reshape(r), a.reshape(r)
        y1 = y[:, 0]
        _forward_one(lf, md, dinv, c, hht, u1, v1, a1, f.reshape(r), fp.reshape(r), y1,
                     w[:, 0])
        _backward_one(lb, dinv, c, u1, v1, a1, y1)
    else:  # member by member (the one-member code), two at a time in the substitutions
        n = lf.shape[0]
        ya, yb, wa, wb = y[:, 0], y[:, 1], w[:, 0], w[:, 1]
        k = 0
        while k + 1 < m and lf.shape[1] == 6:
            _forward_rows(lf, md, dinv, c, hht, u[:, k], v[:, k], a[:, k], f[:, k],
                          fp[:, k], ya, wa)
            _forward_rows(lf, md, dinv, c, hht, u[:, k + 1], v[:, k + 1], a[:, k + 1],
                          f[:, k + 1], fp[:, k + 1], yb, wb)
            _forward_recurrence5_pair(lf, ya, yb)
            _scale(n, dinv, ya)
            _scale(n, dinv, yb)
            _backward_recurrence5_pair(lb, ya, yb)
            _update(n, c, u[:, k], v[:, k], a[:, k], ya)
            _update(n, c, u[:, k + 1], v[:, k + 1], a[:, k + 1], yb)
            k += 2
        while k < m:
            uk, vk, ak = u[:, k], v[:, k], a[:, k]
            _forward_one(lf, md, dinv, c, hht, uk, vk, ak, f[:, k], fp[:, k], ya, wa)
            _backward_one(lb, dinv, c, uk, vk, ak, ya)
            k += 1
    _restore_point_loads(f, pl_dof, pl_cnt, pl_save, m)
    return _taut_test(c, u, v, mdof, cdof, k_d, f0, slack, q, flags, m)


@njit
def slack_droppers_step(flags, m, q, slack, g, sk, tol, max_iter, weight, a0, cu, hht,
                        win_lo, win_hi, win_off, win_z, mdof, cdof, u, v, a, fp, work, iwork,
                        wss):
    """Slack-dropper LCP and correction of every flagged column (see `droppers`).

    For each column k < m with flags[k]: the slack set S and the removed compression mu_S
    of the taut forces q[k] (Murty's least-index principal pivoting, warm-started from
    slack[k], as `SlackDroppers.active_set`), then u, a, v += -weight mu_j (1, a0, cu) Z_j
    on each window (HHT: the slack force is part of this step's load).

    Args:
        g: B^T K_eff^-1 B (n_d, n_d); sk: s_K k (n_d,); tol: force tolerance [N].
        work: scratch (2, n_d) floats; iwork: (2, n_d) ints; wss: (n_d, n_d + 1).

    Returns:
        0, or -1 when the pivoting did not terminate (the caller raises).
    """
    nd = q.shape[1]
    p, mu = work[0], work[1]
    mask, idx = iwork[0], iwork[1]
    for k in range(m):
        if not flags[k]:
            continue
        ns = _active_set(q[k], slack[k], g, sk, tol, max_iter, p, mu, mask, idx, wss)
        if ns < 0:
            return -1
        for j in range(nd):
            slack[k, j] = False
        for r in range(ns):
            j = idx[r]
            slack[k, j] = True
            amount = -weight * mu[r]
            ca, cv = a0 * amount, cu * amount
            base = win_off[j] - win_lo[j]
            for i in range(win_lo[j], win_hi[j]):
                z = win_z[base + i]
                u[i, k] = u[i, k] + amount * z
                a[i, k] = a[i, k] + ca * z
                v[i, k] = v[i, k] + cv * z
            if hht:
                fp[mdof[j], k] = fp[mdof[j], k] - mu[r]
                fp[cdof[j], k] = fp[cdof[j], k] + mu[r]
    return 0


@njit(inline="always")  # no call (and no array refcounting) per member
def _active_set(q, prev, g, sk, tol, max_iter, p, mu, mask, idx, wss):
    """Slack set (idx[:ns], sorted) and mu[:ns] of taut forces q; returns ns or -1."""
    nd = q.size
    for j in range(nd):
        mask[j] = 1 if (q[j] < -tol or prev[j]) else 0
    for _ in range(max_iter * max(nd, 1)):
        ns = 0
        for j in range(nd):
            p[j] = q[j]
            if mask[j]:
                idx[ns] = j
                ns += 1
        if ns == 0:
            return 0
        if ns == 1:
            j = idx[0]
            mu[0] = -q[j] / (1.0 - sk[j] * g[j, j])
        else:
            _solve_principal(q, g, sk, idx, ns, wss, mu)
        for j in range(nd):
            acc = 0.0
            for r in range(ns):
                acc += g[j, idx[r]] * mu[r]
            p[j] = p[j] - sk[j] * acc
        for r in range(ns):
            p[idx[r]] = p[idx[r]] + mu[r]
        worst = nd
        for j in range(nd):
            if p[j] < -tol and not mask[j]:
                worst = j
                break
        for r in range(ns):
            if mu[r] < -tol:
                worst = min(worst, idx[r])
                break
        if worst == nd:
            return ns
        mask[worst] = 1 - mask[worst]
    return -1


@njit(inline="always")
def _solve_principal(q, g, sk, idx, ns, wss, mu):
    """mu solving (I - diag(sk_S) G_SS) mu = -q_S (Gauss, partial pivoting)."""
    for r in range(ns):
        for c in range(ns):
            wss[r, c] = (1.0 if r == c else 0.0) - sk[idx[r]] * g[idx[r], idx[c]]
        wss[r, ns] = -q[idx[r]]
    for c in range(ns):
        piv = c
        for r in range(c + 1, ns):
            if abs(wss[r, c]) > abs(wss[piv, c]):
                piv = r
        if piv != c:
            for cc in range(ns + 1):
                wss[c, cc], wss[piv, cc] = wss[piv, cc], wss[c, cc]
        for r in range(c + 1, ns):
            f = wss[r, c] / wss[c, c]
            for cc in range(c, ns + 1):
                wss[r, cc] = wss[r, cc] - f * wss[c, cc]
    for r in range(ns - 1, -1, -1):
        t = wss[r, ns]
        for c in range(r + 1, ns):
            t = t - wss[r, c] * mu[c]
        mu[r] = t / wss[r, r]


@njit
def distributed_nodal_rows(cols, coef, q, f, m, f_const):
    """f[i, k] = sum_j L[i, j] q[j, k] for columns k < m, L's rows padded to the same
    number of entries (cols, coef (n, w), `padded_rows`; a padding entry adds exactly 0),
    plus a constant nodal load f_const (n + 1, N) when it has columns (a built line's
    member over the ideal line's matrices; f_const of shape (0, 0): none).

    Each sum runs in a register from 0.0 (or f_const[i, k]), entries in CSR order; the
    fixed trip count lets the rows overlap (2x faster for w = 3 than CSR rows accumulated
    in f)."""
    n, w = cols.shape
    const = f_const.shape[1] > 0
    if q.shape[1] == 1 and m == 1 and w == 3 and not const:  # one member: contiguous
        q1, f1 = q[:, 0], f[:, 0]
        for i in range(n):
            t = 0.0
            t = t + coef[i, 0] * q1[cols[i, 0]]
            t = t + coef[i, 1] * q1[cols[i, 1]]
            t = t + coef[i, 2] * q1[cols[i, 2]]
            f1[i] = t
        return
    for k in range(m):
        for i in range(n):
            t = f_const[i, k] if const else 0.0
            for c in range(w):
                t = t + coef[i, c] * q[cols[i, c], k]
            f[i, k] = t


def padded_rows(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray):
    """CSR rows as (cols, coef), each (n, max entries per row), for
    `distributed_nodal_rows` (padding: coefficient 0 at the row's first column, or
    column 0 for an empty row)."""
    n = indptr.size - 1
    cnt = np.diff(indptr)
    w = max(int(cnt.max(initial=0)), 1)
    cols = np.zeros((n, w), dtype=np.int64)
    coef = np.zeros((n, w))
    first = np.zeros(n, dtype=np.int64)
    nz = cnt > 0
    first[nz] = indices[indptr[:-1][nz]]
    cols[:] = first[:, None]
    rows = np.repeat(np.arange(n), cnt)
    pos = np.arange(indices.size) - indptr[rows]
    cols[rows, pos] = indices
    coef[rows, pos] = data
    return cols, coef


@njit(inline="always")  # no call (and no array refcounting) per row
def _locate(xs, x):
    """(element, xi, h) of x on stations xs, as `WireStencil.locate` (x inside)."""
    lo, hi = 0, xs.size
    while lo < hi:  # bisect_right
        mid = (lo + hi) // 2
        if x < xs[mid]:
            hi = mid
        else:
            lo = mid + 1
    e = min(lo - 1, xs.size - 2)
    h = xs[e + 1] - xs[e]
    return e, (x - xs[e]) / h, h


@njit
def point_load_entries(xs, x, force, slot, m, dofs, out_dof, out_val, out_cnt):
    """Consistent nodal loads of point forces, per member, into its column's slots.

    Args:
        xs: stations [m] (n_s,); x, force: (N, P) [m], [N]; slot: column of each member
            (N,); m: members with slot < m are written (the others keep nothing).
        dofs: free DOFs of each element's 4 wire DOFs (n_el, 4), -1 constrained.
        out_dof, out_val, out_cnt: (N, L), (N, L), (N,) per column.

    Returns:
        -1, or the flat index of the first (member, load) with a non-zero force at an x
        outside the line (nothing is then guaranteed about the output).
    """
    x0, x1 = xs[0], xs[xs.size - 1]
    for k in range(x.shape[0]):
        col = slot[k]
        if col >= m:
            continue
        cnt = 0
        for p in range(x.shape[1]):
            fk = force[k, p]
            if fk == 0.0:
                continue
            xp = x[k, p]
            if not (x0 <= xp <= x1):
                return k * x.shape[1] + p
            e, xi, h = _locate(xs, xp)
            xi2 = xi * xi
            xi3 = xi2 * xi
            n0 = 1.0 - 3.0 * xi2 + 2.0 * xi3
            n1 = h * (xi - 2.0 * xi2 + xi3)
            n2 = 3.0 * xi2 - 2.0 * xi3
            n3 = h * (xi3 - xi2)
            for r in range(4):
                d = dofs[e, r]
                if d >= 0:
                    sf = n0 if r == 0 else n1 if r == 1 else n2 if r == 2 else n3
                    out_dof[col, cnt] = d
                    out_val[col, cnt] = sf * fk
                    cnt += 1
        out_cnt[col] = cnt
    return -1


@njit(inline="always")  # no call (and no array refcounting) per row
def _hermite(xs, xp, dofs, design, u, v, col, moving):
    e, xi, h = _locate(xs, xp)
    xi2 = xi * xi
    xi3 = xi2 * xi
    n0 = 1.0 - 3.0 * xi2 + 2.0 * xi3
    n1 = h * (xi - 2.0 * xi2 + xi3)
    n2 = 3.0 * xi2 - 2.0 * xi3
    n3 = h * (xi3 - xi2)
    s0 = (6.0 * xi2 - 6.0 * xi) / h
    s1 = 1.0 - 4.0 * xi + 3.0 * xi2
    s2 = (6.0 * xi - 6.0 * xi2) / h
    s3 = 3.0 * xi2 - 2.0 * xi
    d0, d1, d2, d3 = dofs[e, 0], dofs[e, 1], dofs[e, 2], dofs[e, 3]
    q0, q1, q2, q3 = design[e, 0], design[e, 1], design[e, 2], design[e, 3]
    if moving:
        q0, q1, q2, q3 = q0 + u[d0, col], q1 + u[d1, col], q2 + u[d2, col], q3 + u[d3, col]
    value = n0 * q0 + n1 * q1 + n2 * q2 + n3 * q3
    slope = s0 * q0 + s1 * q1 + s2 * q2 + s3 * q3
    rate = 0.0
    if moving:
        rate = n0 * v[d0, col] + n1 * v[d1, col] + n2 * v[d2, col] + n3 * v[d3, col]
    return value, slope, rate


@njit
def contact_readout(xs, x, slot, dofs_v, design_v, u_v, v_v, lateral, dofs_l, design_l,
                    u_l, v_l, out):
    """Contact-wire kinematics at x (N, P) into out (N, P, 6): z, y, dz/dt, dy/dt, dz/dx,
    dy/dx, as `WireStencil.evaluate` (dofs with -1 mapped to the padding row n).

    Returns -1, or the flat index of the first x outside the line.
    """
    x0, x1 = xs[0], xs[xs.size - 1]
    for k in range(x.shape[0]):
        col = slot[k]
        for p in range(x.shape[1]):
            xp = x[k, p]
            if not (x0 <= xp <= x1):
                return k * x.shape[1] + p
            z, dzdx, dzdt = _hermite(xs, xp, dofs_v, design_v, u_v, v_v, col, True)
            y, dydx, dydt = _hermite(xs, xp, dofs_l, design_l, u_l, v_l, col, lateral)
            out[k, p, 0] = z
            out[k, p, 1] = y
            out[k, p, 2] = dzdt
            out[k, p, 3] = dydt
            out[k, p, 4] = dzdx
            out[k, p, 5] = dydx
    return -1


@njit
def gather_rows(src, rows, slot, offset, out):
    """out[k, j] = src[rows[j], slot[k]] (+ offset[j] if offset.size)."""
    add = offset.size > 0
    for k in range(out.shape[0]):
        col = slot[k]
        for j in range(rows.size):
            t = src[rows[j], col]
            out[k, j] = t + offset[j] if add else t


@njit
def dropper_forces(u, v, slot, mdof, cdof, k_d, f0, br, slack, use_slack, out):
    """Dropper forces [N] per member (N, n_d): taut F0 + k (e + beta_R de/dt), 0 if slack;
    F0 per column, f0 (N, n_d)."""
    for k in range(out.shape[0]):
        col = slot[k]
        for j in range(mdof.size):
            mj, cj = mdof[j], cdof[j]
            if use_slack:  # same arithmetic as the kernel's taut test
                if slack[col, j]:
                    out[k, j] = 0.0
                    continue
                t = v[mj, col] - v[cj, col]
                t = t * br
                t = t + u[mj, col]
                t = t - u[cj, col]
                t = t * k_d[j]
                out[k, j] = t + f0[col, j]
            else:  # as the reference without slack droppers
                e = u[mj, col] - u[cj, col] + br * (v[mj, col] - v[cj, col])
                out[k, j] = e * k_d[j] + f0[col, j]


def scaled_factor_rows(factor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward and backward substitution rows of a LAPACK lower band Cholesky factor.

    Args:
        factor: ``dpbtrf`` output, lower band storage (kd + 1, n): factor[d, j] = L[j+d, j].

    Returns:
        (lf, lb), each (n, kd + 1): ``lf[i, 0] = lb[i, 0] = 1 / L_ii``,
        ``lf[i, d] = L[i, i-d] / L_ii`` and ``lb[i, d] = L[i+d, i] / L_ii`` (0 outside).
    """
    kd1, n = factor.shape
    diag = factor[0].copy()
    lf = np.zeros((n, kd1))
    lb = np.zeros((n, kd1))
    lf[:, 0] = lb[:, 0] = 1.0 / diag
    for d in range(1, kd1):
        lb[: n - d, d] = factor[d, : n - d] / diag[: n - d]
        lf[d:, d] = factor[d, : n - d] / diag[d:]
    return lf, lb
