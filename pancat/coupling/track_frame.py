"""The pantograph's train frame on curved, canted track (scenario ``[track]``).

The catenary and the contact work in track coordinates (`pancat.catenary.curved`): x the
arc length along the centre line, y horizontal (left), z up from the track centre point
at rail level. The pantograph's train frame T is, in those coordinates,

    R = Rx(phi + eta),   o = (s, 0, 0) + Rx(phi) p,   p = (0, y_b, h_b) + c - Rx(eta) c

with phi(s) the cant angle (roll of the track frame about the centre line, > 0 raising the
left rail), eta the carbody's quasi-static roll on its suspension about its roll centre
c = (0, 0, h_c - h_b) below the base (EN 15273 flexibility coefficient s_f):

    eta = s_f a_q / g,   a_q = V^2 kappa cos(phi) + g sin(phi)

a_q being the uncompensated lateral acceleration in the canted track plane (> 0 to the
left; a left-hand curve run above its balance speed has a_q > 0 and the body leans out,
to the right). The head's lateral position at the wire therefore includes its height
times the roll. Rates: the frame rolls at V d(phi + eta)/ds; the track coordinates
follow the curve, so the yaw V kappa does not appear in them.

The inertial loads of the curve act on the bodies through the *world* motion of the same
frame: the base follows the path database of the centre line (`pancat.pantograph.path`,
cant as its roll), and `InertialLoading` writes m (g_T - g_0) and the rotating-frame
loads (yaw rate V kappa, roll rate) on every body each step. Neglected: the track
frame's curvature over the pantograph's own extent (its strip ends are mapped with the
frame at the base; 1 m off the base the curved axis departs from the straight by
kappa/2 = 0.1 mm at R = 4 km).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from pancat.constants import GRAVITY_MS2
from pancat.pantograph.base_motion import FrameMotion, InertialLoading, frame_motion
from pancat.pantograph.path import PathState, build_path_database

if TYPE_CHECKING:
    from pancat.pantograph.track import TrackAlignment
    from pancat.pantograph.wrapper import Pantograph


GRAVITY = GRAVITY_MS2  # [m/s^2], the one gravity of pancat (pancat.constants)
"""Gravity of the inertial loading [m/s^2] (`base_motion.GRAVITY_WORLD`)."""
PATH_STEP_M = 0.25
"""Step of the centre line's path database [m] (`pancat.pantograph.path` default)."""
_EX = np.array([1.0, 0.0, 0.0])


class _Roll:
    """Pose of the base in the track frame, as `frame_motion`'s perturbation interface."""

    def __init__(self, lateral: float, height: float, roll_centre: np.ndarray):
        self.pos = np.array([lateral, height, 0.0])
        self.rate = np.zeros(3)
        self.acc = np.zeros(3)
        self.roll_centre = roll_centre

    def set(self, eta: float, deta: float, ddeta: float) -> None:
        self.pos[2], self.rate[2], self.acc[2] = eta, deta, ddeta

    def at(self, time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.pos, self.rate, self.acc


def uncompensated_acceleration(speed_m_per_s: float, kappa: ArrayLike, phi: ArrayLike
                               ) -> np.ndarray:
    """a_q = V^2 kappa cos(phi) + g sin(phi) [m/s^2] in the canted track plane (> 0 left)."""
    return np.asarray(speed_m_per_s**2 * np.asarray(kappa) * np.cos(phi)
                      + GRAVITY * np.sin(phi))


class TrackFrame:
    """Moving train frame of one pantograph on a `TrackAlignment` (module docstring).

    Args:
        panto: the `Pantograph`.
        alignment: the `pancat.pantograph.track.TrackAlignment`.
        speed_m_per_s: train speed V [m/s].
        base_height_m, base_lateral_m: the base point in the canted track frame [m].
        flexibility: EN 15273 flexibility coefficient s [-].
        roll_centre_height_m: carbody roll centre above the rail plane [m].
    """

    def __init__(self, panto: Pantograph, alignment: TrackAlignment, speed_m_per_s: float,
                 base_height_m: float,
                 base_lateral_m: float = 0.0, flexibility: float = 0.0,
                 roll_centre_height_m: float = 0.5) -> None:
        self.alignment, self.speed = alignment, float(speed_m_per_s)
        self.flexibility = float(flexibility)
        self.loading = InertialLoading(panto)
        arc, pts, cant = alignment.path_points(1.0)
        self.path = build_path_database(pts, cant, step=PATH_STEP_M, source=alignment.source)
        s = self.path.table[:, 0]
        kappa, _ = alignment.profiles(s)
        phi = self.path.table[:, 16]
        eta = self.flexibility * uncompensated_acceleration(self.speed, kappa, phi) / GRAVITY
        self._s, self._phi, self._eta = s, phi, eta
        self._dphi, self._deta = np.gradient(phi, s), np.gradient(eta, s)
        c = np.array([0.0, 0.0, roll_centre_height_m - base_height_m])
        self._pose = _Roll(base_lateral_m, base_height_m, c)
        self._zero = np.zeros(3)
        self._table = self._tabulate(base_lateral_m, base_height_m, c[2],
                                     panto.model.opt.gravity)
        self._s0, self._step = float(s[0]), self.path.step
        self._last = s.size - 2

    def _tabulate(self, y_b: float, h_b: float, c_z: float, g0: np.ndarray) -> np.ndarray:
        """Rows over the path's s: the frame in track coordinates (R, o - (s, 0, 0), v,
        omega) and its inertial loads in its own axes (dg, w, dw), and whether those are
        nonzero near the row, shape (n, 28)."""
        v, s, tab = self.speed, self._s, self.path.table
        phi, eta = self._phi, self._eta
        zero = np.zeros_like(s)
        p = np.column_stack((zero, y_b + c_z * np.sin(eta), h_b + (c_z - c_z * np.cos(eta))))
        dp = np.gradient(p, s, axis=0)
        ddp = np.gradient(dp, s, axis=0)
        # track coordinates
        off = _rx_rows(phi, p)
        vel = v * np.gradient(off, s, axis=0)
        vel[:, 0] += v
        omega = np.column_stack((v * (self._dphi + self._deta), zero, zero))
        rot = _rx_matrices(phi + eta)
        # world: the path frame R_P (columns t, n, b) and the base point g + R_P p
        r_p = np.stack((tab[:, 4:7], tab[:, 7:10], tab[:, 10:13]), axis=2)
        w_p = v * tab[:, 17:20]
        dw_p = v * v * np.gradient(tab[:, 17:20], s, axis=0)
        rp = np.einsum("nij,nj->ni", r_p, p)
        rpd = np.einsum("nij,nj->ni", r_p, v * dp)
        rpdd = np.einsum("nij,nj->ni", r_p, v * v * ddp)
        acc = (v * v * tab[:, 13:16] + np.cross(dw_p, rp) + np.cross(w_p, np.cross(w_p, rp))
               + 2.0 * np.cross(w_p, rpd) + rpdd)
        t_axis = tab[:, 4:7]
        w_rel = (v * self._deta)[:, None] * t_axis
        w_t = w_p + w_rel
        dw_t = dw_p + np.cross(w_p, w_rel) + (v * v * np.gradient(self._deta, s))[:, None] * t_axis
        r_t = r_p @ _rx_matrices(eta)
        to_t = r_t.transpose(0, 2, 1)
        g_world = np.array([0.0, 0.0, -GRAVITY])
        dg = np.einsum("nij,nj->ni", to_t, g_world - acc) - np.asarray(g0)
        w = np.einsum("nij,nj->ni", to_t, w_t)
        dw = np.einsum("nij,nj->ni", to_t, dw_t)
        dg[np.abs(dg) <= 1e-12] = 0.0  # spline round-off on straight track: no loads
        w[np.abs(w) <= 1e-15] = 0.0
        dw[np.abs(dw) <= 1e-15] = 0.0
        loaded = (np.any(np.abs(dg) > 1e-12, axis=1) | np.any(w != 0.0, axis=1)
                  | np.any(dw != 0.0, axis=1))
        loaded = loaded | np.roll(loaded, 1) | np.roll(loaded, -1)  # rows either side
        return np.column_stack((rot.reshape(-1, 9), off, vel, omega, dg, w, dw,
                                loaded.astype(float)))

    def _row(self, s: float) -> np.ndarray:
        u = (s - self._s0) / self._step
        i = min(max(int(u), 0), self._last)
        a, b = self._table[i], self._table[i + 1]
        return np.asarray(a + (u - i) * (b - a))

    def _interp(self, s: float, v: np.ndarray) -> float:
        return float(np.interp(s, self._s, v))

    def roll_angles(self, s: float) -> tuple[float, float]:
        """(cant angle phi, carbody roll eta) [rad] at the base position s [m]."""
        return self._interp(s, self._phi), self._interp(s, self._eta)

    def _track_and_world(self, s: float) -> tuple[PathState, Any]:
        v = self.speed
        phi, eta = self.roll_angles(s)
        dphi, deta = self._interp(s, self._dphi), self._interp(s, self._deta)
        self._pose.set(eta, v * deta, 0.0)
        c, sn = math.cos(phi), math.sin(phi)
        rot = np.array([[1.0, 0.0, 0.0], [0.0, c, -sn], [0.0, sn, c]])
        track = PathState(np.array([s, 0.0, 0.0]), rot, v * _EX, self._zero,
                          v * dphi * _EX, self._zero, phi)
        return track, self._pose

    def motion(self, t: float, x_base: float) -> FrameMotion:
        """Pose and motion of the train frame in track coordinates at base position x [m]."""
        track, pose = self._track_and_world(x_base)
        return frame_motion(track, pose, t)

    def world_motion(self, t: float, x_base: float) -> FrameMotion:
        """The same frame in the world (plan coordinates of the alignment) [m, s]."""
        _, pose = self._track_and_world(x_base)
        return frame_motion(self.path.state(x_base, self.speed), pose, t)

    def apply(self, t: float, x_base: float) -> FrameMotion:
        """The track-coordinate frame at t, with the world motion's inertial loads written
        (both from the tabulated rows, linear in s between rows 0.25 m apart)."""
        r = self._row(x_base)
        self.loading.apply_in_frame(r[18:21], r[21:24], r[24:27], r[27] > 0.0)
        origin = r[9:12]
        origin[0] += x_base
        return FrameMotion(r[0:9].reshape(3, 3), origin, r[12:15], self._zero, r[15:18],
                           self._zero)


def _rx_matrices(angle: np.ndarray) -> np.ndarray:
    """Rx(angle) for each angle, shape (n, 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((angle.size, 3, 3))
    out[:, 0, 0] = 1.0
    out[:, 1, 1], out[:, 1, 2], out[:, 2, 1], out[:, 2, 2] = c, -s, s, c
    return out


def _rx_rows(angle: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Rx(angle_i) p_i for each row, shape (n, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.column_stack((p[:, 0], c * p[:, 1] - s * p[:, 2], s * p[:, 1] + c * p[:, 2]))
