"""Planar kinematics of the CX pantograph, for Jacobians inside `wind`.

The linkage is `wind.cx_geometry`, the same module the simulated MuJoCo model is built
from (`pancat.pantograph.cx_mjcf`; every reconstruction decision in
docs/sources/cx_reconstruction.md): this module adds what the aerodynamics need, the
Table 4 load points, their Jacobians with respect to the raising angle alpha and the
strip rate. tests/test_windcoupling_calibration.py checks them against MuJoCo's own
(`pancat.pantograph.uplift.cx_load_kinematics`) at the home height and over the range.

Frame: the pantograph's base frame (x forward, z up, origin at the base centre of mass;
the MuJoCo train frame is this one shifted by the Table 5 attachment, z_train = z +
1.709069 m). Body angle theta from +x towards +z (a pitch about +y is -theta). A body-frame
point (xi, zeta) sits at (x + xi cos(theta) - zeta sin(theta), z + xi sin(theta) + zeta
cos(theta)). Home: the raising angle nearest (least squares) to the Table 1 poses (CoM
[m] and 0.5 m x angle), the MuJoCo model's `home` keyframe (strip 3.2017 m above the base
attachment, alpha = 21.02 deg); the Table 1 lower-arm angle itself is 19.58 deg.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from wind import cx_geometry as geo

THETA_LOWER0 = geo.TABLE1["lower_arm"][3]  # [rad], Table 1 lower arm
THETA_TOP0 = geo.TABLE1["top_arm"][3]  # [rad], Table 1 top arm (minus sign restored)
THETA_LINK0 = geo.TABLE1["lower_link"][3]  # [rad], Table 1 lower link
BASE_ATTACHMENT_Z = geo.BASE_ATTACHMENT[2]  # [m], Table 5 point below the base CoM
STRIP_OFFSET = geo.STRIP_OFFSET  # [m], strip CoM in the stabilisation-arm frame (Table 1)
ALPHA_RANGE = geo.ALPHA_RANGE  # [rad], the model's working range
# Table 2 points used by the identification's lever arms: (xi, zeta) [m] in each body.
SJ1_LINK = geo.TABLE2_POINTS["SJ1"][3]
SJ2_LINK = geo.TABLE2_POINTS["SJ2"][3]
# Table 4 application points (body, (xi, zeta)) plus the balance's fixed frame on the base.
LOAD_POINTS = {name: (body, (p[0], p[2])) for name, (body, p) in geo.TABLE4_LOADS.items()}
LOAD_POINTS["fixed_frame"] = ("base", (0.0, 0.0))


@dataclass(frozen=True)
class BodyPose:
    """CoM (x, z) [m] and angle theta [rad] of one body."""

    x: float
    z: float
    theta: float

    def point(self, local: Sequence[float] | np.ndarray) -> np.ndarray:
        """Position (x, z) [m] of the body-frame point local = (xi, zeta) [m]."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return np.array([self.x + local[0] * c - local[1] * s,
                         self.z + local[0] * s + local[1] * c])


def assemble(alpha: float) -> dict[str, BodyPose]:
    """Closed poses of the base and the six moving bodies at raising angle alpha [rad]."""
    return {n: BodyPose(p.x, p.z, p.theta) for n, p in geo.assemble_planar(alpha).items()}


HOME_ALPHA = geo.table1_alpha()


@dataclass(frozen=True)
class PlanarPose:
    """Positions (x, z) [m] and angles theta [rad] of the Table 4 load points at one alpha.

    `points` and `angles` are keyed by component name (LOAD_POINTS) plus "strip" (the
    contact point: the strip CoM); `theta_top` is the top arm's angle [rad].
    """

    alpha: float
    theta_top: float
    points: dict[str, np.ndarray]  # name -> (2,) position [m]
    angles: dict[str, float]  # name -> theta [rad] from +x towards +z


def planar_pose(alpha: float) -> PlanarPose:
    """Pose of the CX at raising angle alpha [rad] (home: HOME_ALPHA)."""
    poses = assemble(alpha)
    points = {n: poses[b].point(p) for n, (b, p) in LOAD_POINTS.items()}
    angles = {n: poses[b].theta for n, (b, _) in LOAD_POINTS.items()}
    points["strip"] = np.array([poses["strip"].x, poses["strip"].z])
    angles["strip"] = poses["strip"].theta
    return PlanarPose(alpha, poses["top_arm"].theta, points, angles)


def head_height(alpha: float) -> float:
    """Height of the head joint RJ-3 (stabilisation-arm CoM) above the base CoM [m]."""
    return float(planar_pose(alpha).points["pan_head"][1])


def strip_height(alpha: float) -> float:
    """Strip (contact) height above the base attachment point (Table 5) [m]."""
    return float(planar_pose(alpha).points["strip"][1] - BASE_ATTACHMENT_Z)


def alpha_for_head_height(height_m: float) -> float:
    """Raising angle [rad] that puts the head joint at height_m [m] above the base CoM."""
    return float(brentq(lambda a: head_height(a) - height_m, math.radians(5.0),
                        math.radians(50.0), xtol=1e-13))


def alpha_for_strip_height(height_m: float) -> float:
    """Raising angle [rad] that puts the strip height_m [m] above the base attachment."""
    return float(brentq(lambda a: strip_height(a) - height_m, math.radians(5.0),
                        math.radians(50.0), xtol=1e-13))


def planar_jacobians(alpha: float, step: float = 1e-6) -> dict[str, Any]:
    """Derivatives with respect to alpha, by central differences.

    Returns:
        {name: (dx/dalpha [m/rad], dz/dalpha [m/rad], dpitch/dalpha [-])} for each
        component and "strip", pitch being the rotation about +y (= -theta), plus
        "contact": dz_strip/dalpha [m/rad] of the contact point (the strip CoM).
    """
    lo, hi = planar_pose(alpha - step), planar_pose(alpha + step)
    out: dict[str, Any] = {}
    for name in lo.points:
        dp = (hi.points[name] - lo.points[name]) / (2 * step)
        dth = (hi.angles[name] - lo.angles[name]) / (2 * step)
        out[name] = (float(dp[0]), float(dp[1]), float(-dth))
    out["contact"] = out["strip"][1]
    return out
