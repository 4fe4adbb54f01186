"""Generalised (static) uplift of body wrenches, and the CX wind-load points.

The static uplift S of a set of body wrenches is the vertical force at the strip that does
the same virtual work in the pantograph's raising motion with the head suspension locked:

    S = sum_b (J_b^T w_b) . v / (J_strip,z . v)

with v the raising direction in qvel (CX: null space of the loop-closure Jacobian over the
frame's DOFs, strip joints held; lumped models: the frame's DOF) and J_b the body
Jacobians at the wrench points (`mj_jac`). Wind loads on the frame reach the contact only
through this S (quasi-statically); loads on the strip itself count fully.

`cx_load_kinematics` gives, for the wind area, the Table 4 application points at the
current state and their derivatives with respect to the raising angle alpha (the lower
arm's angle above the horizontal): X, Z [m], dX/dalpha, dZ/dalpha [m/rad], the body's
dtheta/dalpha (theta: pitch, rotation about -y of the train frame) and dz_strip/dalpha.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from pancat.errors import InputError
from pancat.pantograph.assembly import loop_jacobian, null_space
from pancat.pantograph.cx_geometry import TABLE4_LOADS

if TYPE_CHECKING:
    from pancat.pantograph.wrapper import Pantograph

Wrench = tuple[str, "Sequence[float] | np.ndarray", "Sequence[float] | np.ndarray",
               "Sequence[float] | np.ndarray | None"]
"""(body name or id, force [N] (3,), torque [N m] (3,), application point [m] (3,) or None)."""


def raising_direction(panto: Pantograph) -> np.ndarray:
    """Unit raising velocity in qvel at the current state (strip DOFs held), shape (nv,).

    Oriented so that the strip rises (J_strip,z . v > 0).
    """
    m, d = panto.model, panto.data
    dofs = panto.frame_dofs
    basis = null_space(loop_jacobian(m, d)[:, dofs], len(dofs))
    if basis.shape[1] != 1:
        raise RuntimeError(f"frame mechanism has {basis.shape[1]} DOF, expected 1")
    v = np.zeros(m.nv)
    v[dofs] = basis[:, 0]
    if strip_rate(panto, v) < 0:
        v = -v
    return v


def strip_rate(panto: Pantograph, v: np.ndarray) -> float:
    """Vertical strip CoM velocity for qvel = v [m/s per unit v]."""
    jz = np.zeros((3, panto.model.nv))
    mujoco.mj_jacBodyCom(panto.model, panto.data, jz, None, panto.strip_id)
    return float(jz[2] @ v)


def generalised_uplift(panto: Pantograph, wrenches: Iterable[Wrench],
                       direction: np.ndarray | None = None) -> float:
    """Static uplift S [N] at the strip of body wrenches (train frame).

    Args:
        wrenches: iterable of (body name, force [N] (3,), torque [N m] (3,), point [m] (3,)
            or None for the body's CoM).
        direction: `raising_direction(panto)` of the current state if known (the same
            result, without computing it again), or None.
    """
    m, d = panto.model, panto.data
    v = raising_direction(panto) if direction is None else direction
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    work = 0.0
    for body, force, torque, point in wrenches:
        b = panto.body_id(body)
        p = d.xipos[b] if point is None else np.asarray(point, dtype=float)
        mujoco.mj_jac(m, d, jp, jr, p, b)
        work += np.asarray(force, float) @ (jp @ v) + np.asarray(torque, float) @ (jr @ v)
    return float(work / strip_rate(panto, v))


@dataclass(frozen=True)
class LoadKinematics:
    """One Table 4 load: application point and its rates per raising angle.

    Attributes:
        name: Table 4 name ("lower_arm", "top_arm", "pan_head", "low_lever", "knee_joint").
        body: body it acts on.
        point: (X, Y, Z) in the train frame [m], shape (3,).
        d_point: d(X, Y, Z)/d(alpha) [m/rad], shape (3,).
        d_theta: body pitch rate d(theta)/d(alpha), theta about -y [rad/rad].
        d_strip_z: strip height rate dz_strip/d(alpha) [m/rad].
    """

    name: str
    body: str
    point: np.ndarray
    d_point: np.ndarray
    d_theta: float
    d_strip_z: float


def cx_load_kinematics(panto: Pantograph) -> list[LoadKinematics]:
    """Table 4 load points of the CX at the current state and their alpha-derivatives."""
    if panto.kind != "cx":
        raise InputError(panto.source, "model", "Table 4 load points exist for the CX only")
    m, d = panto.model, panto.data
    v = raising_direction(panto)
    raising = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "raising")]
    per_alpha = v / v[raising]  # hinge axis -y: q_raising rate = d(alpha)/dt
    dz_strip = strip_rate(panto, per_alpha)
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    out = []
    for name, (body, _) in TABLE4_LOADS.items():
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"load_{name}")
        mujoco.mj_jacSite(m, d, jp, jr, site)
        out.append(LoadKinematics(name, body, d.site_xpos[site].copy(), jp @ per_alpha,
                                  float(-(jr @ per_alpha)[1]), dz_strip))
    return out
