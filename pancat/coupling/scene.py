"""What a running co-simulation looks like, for recorders that draw (`SceneGeometry`).

`scene_geometry(loop)` assembles wires, droppers, steady arms, pantograph body poses and
contact points/forces at the loop's current state. Body poses are given in the leading
pantograph's train frame (origin at (x_train, 0, 0), axes parallel to the world's), each
pantograph shifted by its base offset and height (and carried by its moving train frame
under a carbody perturbation). Assembling costs about a millisecond,
so recorders call it at their display rate only (`StepState.geometry`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pancat.recorders.base import SceneGeometry


def scene_geometry(loop: Any) -> SceneGeometry:
    """The current `SceneGeometry` of a `CoSimulation` (world frame, see module docstring)."""
    from pancat.pantograph.visual import body_poses

    cat, pans = loop.catenary, loop.pantographs
    x_train = pans[0].x_m if np.isfinite(pans[0].x_m) else loop.start_x
    bodies = {}
    for cp in pans:
        x_base = cp.x_m if np.isfinite(cp.x_m) else loop.start_x - cp.offset_m
        poses = body_poses(cp.panto)
        if cp.sway is not None:  # moving train frame: its pose at the current time
            poses = _moved(poses, cp.sway.motion(loop.time_s, x_base), x_train)
        else:
            shift = np.array([x_base - x_train, cp.base_lateral_m, cp.base_height_m])
            poses = {b: (pos + shift, quat) for b, (pos, quat) in poses.items()}
        bodies.update({f"{cp.name}/{b}": pose for b, pose in poses.items()})
    return SceneGeometry(
        train_x_m=float(x_train),
        wires={"contact_wire": cat.node_positions("contact"),
               "messenger_wire": cat.node_positions("messenger")},
        segments={"droppers": cat.dropper_endpoints(), "steady_arms": cat.steady_arm_points()},
        bodies=bodies, contact_points=np.array(loop.contact_points, float),
        contact_forces=np.array(loop.contact_forces, float), bodies_in_train_frame=True,
        **_wind_arrows(loop))


WIND_ARROW_HEIGHT_M = 0.5
"""Wind arrows are drawn this far above each pantograph's contact point [m]."""


def _wind_arrows(loop: Any) -> dict[str, Any]:
    """Lateral wind met by each pantograph, drawn above its contact point (wind runs)."""
    if loop.hooks.wind_seen is None:
        return {}
    pts = np.array(loop.contact_points, float)
    pts[:, 2] += WIND_ARROW_HEIGHT_M
    vec = np.zeros_like(pts)
    vec[:, 1] = loop.state.wind_m_per_s
    return {"wind_points": pts, "wind_vectors": vec}


def _moved(poses: dict[str, Any], motion: Any, x_train: float) -> dict[str, Any]:
    """Train-frame body poses carried by a `FrameMotion`, relative to (x_train, 0, 0)."""
    import mujoco

    q_frame, out = np.zeros(4), {}
    mujoco.mju_mat2Quat(q_frame, np.ascontiguousarray(motion.rotation).ravel())
    origin = motion.origin - np.array([x_train, 0.0, 0.0])
    for body, (pos, quat) in poses.items():
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, q_frame, quat)
        out[body] = (origin + motion.rotation @ pos, q)
    return out


def pantograph_meshes(loop: Any) -> dict[str, Any]:
    """Visual mesh of every pantograph body, {"<pantograph>/<body>": trimesh.Trimesh}."""
    from pancat.pantograph.visual import body_meshes

    return {f"{cp.name}/{body}": mesh for cp in loop.pantographs
            for body, mesh in body_meshes(cp.panto.model).items()}
