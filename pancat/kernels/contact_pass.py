"""The contact exchange of one step in one compiled call (kernel path, one contact wire).

`contact_pass` runs, for every member, what the loop otherwise calls one by one after
`strip_world` and the pantographs' wind:

    catenary.contact_wire(x_w)       -> wire kinematics (`kernels.contact_readout`)
    contact_apply(...)               -> force, wrench into MuJoCo, stops, record
    catenary.set_contact_loads(...)  -> FE point loads (`kernels.point_load_entries`)
    steady-arm uplift                -> the supports' record (`kernels.gather_rows`, less
                                        the static state)

the same functions on the same arrays in the same order, so the results are bit-identical
to the separate calls. The arrays are bound once in an `ArrayTable` (slots `S_*`); a
compiled call per step instead of four (and no Python between them) saves their argument
unboxing and the Python calls, which cost most after a catenary step has swept the cache.

Integer parameters (`ints`, slots `I_*`): pantographs per member, has-offset flag, the
lateral read-out flag, the lateral plane flag, members.

Returns the number of members whose status changed, or -1 with `err` (slot `S_ERR`):
err[0] the flat index (member, pantograph) of an x outside the line at the read-out, or
err[1] that of a point load (then nothing is guaranteed about the outputs).
"""

from __future__ import annotations

from pancat.catenary.kernels import contact_readout, gather_rows, point_load_entries
from pancat.kernels import njit
from pancat.kernels.contact import contact_apply
from pancat.kernels.table import b1_1, f64_1, f64_2, f64_2f, f64_3, i64_1, i64_2

# slots of the array table, in order (kind, dimensions in `SLOT_KINDS`)
(S_WORK, S_XW, S_WIRE, S_PARAMS, S_FRAME, S_IDS, S_PTR, S_STATIC_X, S_STATIC_NODES,
 S_OFF_PAR, S_OFF_DZ, S_ACTIVE, S_STATUS, S_STOPS, S_LOAD, S_CUR, S_REC, S_COUNTS,
 S_WIRE_X, S_SLOT, S_DOFS_V, S_DESIGN_V, S_U_V, S_V_V, S_DOFS_L, S_DESIGN_L, S_U_L, S_V_L,
 S_EDOFS_V, S_PL_DOF_V, S_PL_VAL_V, S_PL_CNT_V, S_EDOFS_L, S_PL_DOF_L, S_PL_VAL_L,
 S_PL_CNT_L, S_ARM_ROWS, S_ARM_OFFSET, S_ARM_STATIC, S_SUPPORT_NOW, S_SUPPORT_REC, S_T_REC,
 S_ERR) = range(43)
SLOT_KINDS = (
    ("f64", 2), ("f64", 1), ("f64", 3), ("f64", 2), ("f64", 2), ("i64", 2), ("i64", 2),
    ("f64", 1), ("f64", 3), ("f64", 2), ("f64", 2), ("b1", 1), ("i64", 1), ("f64", 2),
    ("f64", 2), ("f64", 2), ("f64", 3), ("i64", 1),
    ("f64", 1), ("i64", 1), ("i64", 2), ("f64", 2), ("f64F", 2), ("f64F", 2), ("i64", 2),
    ("f64", 2), ("f64F", 2), ("f64F", 2),
    ("i64", 2), ("i64", 2), ("f64", 2), ("i64", 1), ("i64", 2), ("i64", 2), ("f64", 2),
    ("i64", 1), ("i64", 1), ("f64", 1), ("f64", 2), ("f64", 2), ("f64", 3), ("f64", 1),
    ("i64", 1))
I_NP, I_HAS_OFFSET, I_LATERAL_READ, I_LATERAL_PLANE, I_MEMBERS = range(5)
N_INTS = 5


@njit
def contact_pass(tab, ints, t, i_rec):
    """Read-out, contact, FE point loads and supports of every member at t_n (module doc).

    Args:
        tab: the `ArrayTable` of the `S_*` slots; ints: (N_INTS,) int64.
        t: time t_n [s]; i_rec: sample index of this step, or -1.
    """
    n_p, n = ints[I_NP], ints[I_MEMBERS]
    work, x_w, wire = f64_2(tab, S_WORK), f64_1(tab, S_XW), f64_3(tab, S_WIRE)
    slot, xs = i64_1(tab, S_SLOT), f64_1(tab, S_WIRE_X)
    err = i64_1(tab, S_ERR)
    x2 = x_w.reshape((n, n_p))
    bad = contact_readout(xs, x2, slot, i64_2(tab, S_DOFS_V), f64_2(tab, S_DESIGN_V),
                          f64_2f(tab, S_U_V), f64_2f(tab, S_V_V), ints[I_LATERAL_READ] != 0,
                          i64_2(tab, S_DOFS_L), f64_2(tab, S_DESIGN_L), f64_2f(tab, S_U_L),
                          f64_2f(tab, S_V_L), wire)
    if bad >= 0:
        err[0] = bad
        return -1
    if i_rec >= 0:
        t_rec = f64_1(tab, S_T_REC)
        t_rec[i_rec] = t
    load = f64_2(tab, S_LOAD)
    changed = contact_apply(
        work, x_w, wire.reshape((n * n_p, 6)), f64_2(tab, S_PARAMS), n_p,
        f64_2(tab, S_FRAME), i64_2(tab, S_IDS), i64_2(tab, S_PTR), f64_1(tab, S_STATIC_X),
        f64_3(tab, S_STATIC_NODES), ints[I_HAS_OFFSET] != 0, f64_2(tab, S_OFF_PAR),
        f64_2(tab, S_OFF_DZ), b1_1(tab, S_ACTIVE), i64_1(tab, S_STATUS),
        f64_2(tab, S_STOPS), load, f64_2(tab, S_CUR), f64_3(tab, S_REC),
        i64_1(tab, S_COUNTS), t, i_rec)
    lx = load[0].reshape((n, n_p))
    bad = point_load_entries(xs, lx, load[1].reshape((n, n_p)), slot, n,
                             i64_2(tab, S_EDOFS_V), i64_2(tab, S_PL_DOF_V),
                             f64_2(tab, S_PL_VAL_V), i64_1(tab, S_PL_CNT_V))
    if bad < 0 and ints[I_LATERAL_PLANE] != 0:
        bad = point_load_entries(xs, lx, load[2].reshape((n, n_p)), slot, n,
                                 i64_2(tab, S_EDOFS_L), i64_2(tab, S_PL_DOF_L),
                                 f64_2(tab, S_PL_VAL_L), i64_1(tab, S_PL_CNT_L))
    if bad >= 0:
        err[1] = bad
        return -1
    # the supports: the steady arms' uplift (as `steady_arm_uplift`) less the static one
    arm_static, now = f64_2(tab, S_ARM_STATIC), f64_2(tab, S_SUPPORT_NOW)
    gather_rows(f64_2f(tab, S_U_V), i64_1(tab, S_ARM_ROWS), slot, f64_1(tab, S_ARM_OFFSET),
                now)
    now -= arm_static
    if i_rec >= 0:
        f64_3(tab, S_SUPPORT_REC)[i_rec] = now
    return changed
