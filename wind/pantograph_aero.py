"""Aerodynamic loads on the pantograph components (Eq. 6-7 of Pombo et al. 2009).

Relative flow: the air's velocity relative to the pantograph is v = wind - (V, 0, 0)
(train along +x at V). Its horizontal magnitude is V_rel and the yaw angle
psi = atan2(v_y, -v_x) is 0 for flow from straight ahead, > 0 for wind towards +y. The
vertical wind w is not used (the tables have no angle-of-attack dependence).

Per component i, with q = 1/2 rho V_rel^2 (Eq. 6) and pressure coefficients taken from
tables over |psi| (the CX is symmetric in y):
    drag  = q (C_D A)_i(psi), the LONGITUDINAL force, aft (-x) when positive (the
            paper's Fig. 4 gives "drag longitudinal components");
    lift  = q (C_L A)_i(psi), vertical (+z);
    couple = q (C_M A h)_i(psi), a pitch couple about +y [N m].
World-frame force F_i = (-drag, 0, lift) acts at the aerodynamic centre (the Table 4
application point); at the body's centre of mass it is F_i plus the transport moment
(r_app - r_com) x F_i + couple e_y (MuJoCo's `xfrc_applied` is such a wrench at `xipos`).
The lateral (side) force is not modelled, as in the paper (drag, lift and couple only).

Global loads about a balance point (x_B, z_B) (Eq. 7, signs by r x F since the
extracted equation lost its minus signs): D = sum drag, L = sum lift,
M_y = sum [(z_i - z_B) F_x,i - (x_i - x_B) F_z,i] + sum couple_i, and the aerodynamic
uplift S = sum_i (F_x,i x_i' + F_z,i z_i' + couple_i pitch_i') / z_C'  (virtual work
on the raising angle; ' = d/dalpha; components on the prescribed base have zero
Jacobians). Component names and bodies: `wind.cx_coefficients`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from wind.cx_coefficients import CXCoefficients


def relative_flow(train_speed_ms: float, wind_velocity_ms: Sequence[float] | np.ndarray
                  ) -> tuple[float, float]:
    """Horizontal relative flow speed V_rel [m/s] and yaw angle psi [rad].

    Args:
        train_speed_ms: V along +x [m/s].
        wind_velocity_ms: wind velocity (v_x, v_y, v_z) in the track frame [m/s], (3,).
    """
    vx = wind_velocity_ms[0] - train_speed_ms
    vy = wind_velocity_ms[1]
    return math.hypot(vx, vy), math.atan2(vy, -vx)


def wind_velocity(along_wind_ms: float, vertical_ms: float, direction_rad: float) -> np.ndarray:
    """Track-frame wind vector (3,) [m/s] from the along-wind speed and direction beta."""
    return np.array([along_wind_ms * math.cos(direction_rad),
                     along_wind_ms * math.sin(direction_rad), vertical_ms])


class PantographAero:
    """Per-component aerodynamic wrenches of the CX.

    Args:
        coefficients: the component tables (`wind.cx_coefficients.load_cx_coefficients`).
        air_density_kg_m3: rho [kg/m^3].
    """

    def __init__(self, coefficients: CXCoefficients, air_density_kg_m3: float = 1.225):
        self.coefficients = coefficients
        self.names = tuple(c.name for c in coefficients.components)
        self.bodies = tuple(c.body for c in coefficients.components)
        self.rho = air_density_kg_m3
        n = len(self.names)
        self._coef = np.empty((3, n))
        self._arm = np.empty((n, 3))

    def component_forces(self, train_speed_ms: float,
                         wind_velocity_ms: Sequence[float] | np.ndarray,
                         out: np.ndarray | None = None) -> np.ndarray:
        """Drag, lift and couple of every component [N, N, N m], as an array (3, n_c).

        Args:
            out: optional (3, n_c) output (no allocation).
        """
        v_rel, yaw = relative_flow(train_speed_ms, wind_velocity_ms)
        out = self.coefficients.at_yaw(yaw, out=out)
        out *= 0.5 * self.rho * v_rel**2
        return out

    def component_forces_series(self, train_speed_ms: float, wind_velocity_ms: ArrayLike
                                ) -> np.ndarray:
        """`component_forces` of many samples: wind (n, 3) [m/s] -> (n, 3, n_c)."""
        w = np.asarray(wind_velocity_ms, dtype=float)
        vx = w[:, 0] - train_speed_ms
        v2 = np.hypot(vx, w[:, 1]) ** 2
        out = self.coefficients.at_yaws(np.arctan2(w[:, 1], -vx))
        out *= (0.5 * self.rho * v2)[:, None, None]
        return out

    def wrenches(self, train_speed_ms: float, wind_velocity_ms: Sequence[float] | np.ndarray,
                 app_points_m: np.ndarray, com_m: np.ndarray,
                 out_force: np.ndarray | None = None,
                 out_moment: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """World-frame force and moment at each component's body centre of mass.

        No temporaries when out_force and out_moment are given (the per-step hot loop).

        Args:
            train_speed_ms: V [m/s].
            wind_velocity_ms: wind at the pantograph (v_x, v_y, v_z) [m/s], (3,).
            app_points_m: world positions of the application points [m], (n_c, 3).
            com_m: world positions of the bodies' centres of mass [m], (n_c, 3).
            out_force, out_moment: optional (n_c, 3) outputs.

        Returns:
            (force [N], moment [N m]), each (n_c, 3): the moment is the transport moment
            (r_app - r_com) x F plus the couple about +y.
        """
        drag, lift, couple = self.component_forces(train_speed_ms, wind_velocity_ms, self._coef)
        n = len(self.names)
        force = np.empty((n, 3)) if out_force is None else out_force
        moment = np.empty((n, 3)) if out_moment is None else out_moment
        np.negative(drag, out=force[:, 0])
        force[:, 1] = 0.0
        force[:, 2] = lift
        r = np.subtract(app_points_m, com_m, out=self._arm)
        # r x F with F_y = 0: (r_y F_z, r_z F_x - r_x F_z, -r_y F_x)
        np.multiply(r[:, 1], force[:, 2], out=moment[:, 0])
        np.multiply(r[:, 2], force[:, 0], out=moment[:, 1])
        moment[:, 1] -= r[:, 0] * force[:, 2]
        moment[:, 1] += couple
        np.multiply(r[:, 1], force[:, 0], out=moment[:, 2])
        np.negative(moment[:, 2], out=moment[:, 2])
        return force, moment

    def application_points(self, com_m: np.ndarray, rotation: np.ndarray,
                           out: np.ndarray | None = None) -> np.ndarray:
        """World positions of the application points from the bodies' poses.

        Args:
            com_m: each component's body centre of mass in the world [m], (n_c, 3)
                (MuJoCo: `data.xipos[body_id]`).
            rotation: each body's principal frame, body to world, (n_c, 3, 3) (MuJoCo:
                `data.ximat[body_id].reshape(3, 3)`, if the model's inertial frame is the
                paper's centre-of-mass frame of Table 1).
            out: optional (n_c, 3) output.

        Returns:
            com + R @ point_body_m per component [m], (n_c, 3).
        """
        points = np.array([c.point_body_m for c in self.coefficients.components])
        out = np.empty((len(self.names), 3)) if out is None else out
        np.einsum("nij,nj->ni", rotation, points, out=out)
        out += com_m
        return out

    def global_loads(self, train_speed_ms: float, wind_velocity_ms: Sequence[float] | np.ndarray,
                     points_xz: np.ndarray, balance_xz: Sequence[float] = (0.0, 0.0)
                     ) -> tuple[float, float, float]:
        """Global drag D [N] (aft +), lift L [N], pitch moment M_y [N m] about the balance.

        Args:
            points_xz: application points (x, z) in the pantograph frame [m], (n_c, 2).
            balance_xz: reduction point of the balance (x_B, z_B) [m].
        """
        drag, lift, couple = self.component_forces(train_speed_ms, wind_velocity_ms)
        return global_loads(drag, lift, couple, points_xz, balance_xz)

    def uplift(self, train_speed_ms: float, wind_velocity_ms: Sequence[float] | np.ndarray,
               jacobians: np.ndarray,
               contact_jacobian: float) -> float:
        """Aerodynamic uplift S [N] (Eq. 7) with Jacobians (n_c, 3) = (x', z', pitch')."""
        drag, lift, couple = self.component_forces(train_speed_ms, wind_velocity_ms)
        return aerodynamic_uplift(-drag, lift, couple, jacobians, contact_jacobian)


def global_loads(drag: np.ndarray, lift: np.ndarray, couple: np.ndarray, points_xz: ArrayLike,
                 balance_xz: Sequence[float] = (0.0, 0.0)) -> tuple[float, float, float]:
    """D [N], L [N], M_y [N m] from per-component drag, lift, couple (n_c,) (see module)."""
    p = np.asarray(points_xz, dtype=float)
    dx, dz = p[:, 0] - balance_xz[0], p[:, 1] - balance_xz[1]
    moment = float(np.sum(dz * (-drag) - dx * lift) + np.sum(couple))
    return float(np.sum(drag)), float(np.sum(lift)), moment


def aerodynamic_uplift(force_x: np.ndarray, force_z: np.ndarray, couple_y: np.ndarray,
                       jacobians: ArrayLike, contact_jacobian: float) -> float:
    """S = sum_i (F_x,i x_i' + F_z,i z_i' + M_y,i pitch_i') / z_C'  [N].

    Args:
        force_x, force_z, couple_y: per-component [N, N, N m], shape (n_c,).
        jacobians: (x_i', z_i', pitch_i') with respect to the raising angle, (n_c, 3)
            [m/rad, m/rad, -].
        contact_jacobian: z_C' of the contact point [m/rad], != 0.
    """
    j = np.asarray(jacobians, dtype=float)
    work = np.sum(force_x * j[:, 0] + force_z * j[:, 1] + couple_y * j[:, 2])
    return float(work / contact_jacobian)
