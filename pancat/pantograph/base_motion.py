"""Base motion of the pantograph: path frame plus carbody perturbation, as inertial loads.

The MuJoCo model is fixed in the train frame T (docs/design.md: a mocap body's velocity is
invisible to the dynamics, position actuators and welds lag). T moves with the base:

    R_T = R_P Rx(phi),   o_T = g(L) + R_P p,   p = (0, y, z) + c - Rx(phi) c

with (R_P, g) the path frame at L(t) (`PathDatabase.state`), (y, z, phi) the carbody
perturbation (lateral sway, bounce, roll; Pombo et al. 2009 Sec. 1, the third wind effect)
and c = (0, 0, -h_rc) the roll centre in the path frame. In T every body feels
- the effective gravity g_T = R_T^T (g - a_T), exact for the base's translational
  acceleration a_T; the model keeps its own gravity g_0 and each body gets
  m (g_T - g_0) at its CoM;
- the rotating-frame forces -m (dw x r + w x (w x r) + 2 w x v) and torque -I dw at each
  CoM (w, dw the frame's angular velocity/acceleration in T). Gyroscopic terms of order
  |w|^2 I are left out (below 1e-3 N m for |w| < 0.2 rad/s).
Both are written as CoM wrenches into the Pantograph's `inertial_wrench` (summed into
`xfrc_applied`, so MuJoCo's body reactions `cfrc_int` include them), between `step1`
(current positions and velocities) and `step2`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from pancat.constants import GRAVITY_MS2
from pancat.errors import InputError
from pancat.kernels import kernel_failed, kernel_path
from pancat.kernels.inertial import inertial_wrenches
from pancat.pantograph.path import PathState

if TYPE_CHECKING:
    from pancat.pantograph.wrapper import Pantograph

GRAVITY_WORLD = np.array([0.0, 0.0, -GRAVITY_MS2])  # [m/s^2]
_EX = np.array([1.0, 0.0, 0.0])


@dataclass(frozen=True)
class FrameMotion:
    """Motion of the train frame T in the world.

    Attributes:
        rotation: R_T, columns = T axes in world, shape (3, 3).
        origin: o_T [m], shape (3,).
        velocity: d(o_T)/dt [m/s], world, shape (3,).
        acceleration: d2(o_T)/dt2 [m/s^2], world, shape (3,).
        omega, omega_dot: angular velocity [rad/s] and acceleration [rad/s^2] of T,
            world, shape (3,).
    """

    rotation: np.ndarray
    origin: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray

    def point_to_world(self, p: ArrayLike) -> np.ndarray:
        """World position of a train-frame point p [m], shape (3,)."""
        out: np.ndarray = self.origin + self.rotation @ np.asarray(p, dtype=float)
        return out

    def velocity_to_world(self, p: ArrayLike, v: ArrayLike) -> np.ndarray:
        """World velocity [m/s] of a point at p [m] moving at v [m/s] in the train frame."""
        rp = self.rotation @ np.asarray(p, dtype=float)
        out: np.ndarray = (self.velocity + _cross(self.omega, rp)
                           + self.rotation @ np.asarray(v, float))
        return out


class BasePerturbation:
    """Carbody motion at the pantograph base as time histories (cubic splines).

    Args:
        times: [s], shape (n,), increasing, n >= 2.
        lateral: sway y(t) [m], shape (n,); bounce: z(t) [m]; roll: phi(t) [rad].
        roll_centre_height: height of the roll axis below the base attachment point [m].
    """

    def __init__(self, times: ArrayLike, lateral: ArrayLike | None = None,
                 bounce: ArrayLike | None = None, roll: ArrayLike | None = None,
                 roll_centre_height: float = 0.0, source: str = "base perturbation") -> None:
        t = np.asarray(times, dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0):
            raise InputError(source, "times", "need >= 2 strictly increasing times [s]")
        series = []
        for name, v in (("lateral", lateral), ("bounce", bounce), ("roll", roll)):
            v = np.zeros_like(t) if v is None else np.asarray(v, dtype=float)
            if v.shape != t.shape or not np.all(np.isfinite(v)):
                raise InputError(source, name, f"need {t.size} finite values like times")
            series.append(v)
        if not np.isfinite(roll_centre_height):
            raise InputError(source, "roll_centre_height", "must be finite")
        self._spline = CubicSpline(t, np.column_stack(series))
        self.t_range = (float(t[0]), float(t[-1]))
        self.roll_centre = np.array([0.0, 0.0, -float(roll_centre_height)])

    def at(self, time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(y, z, phi), their rates and accelerations at `time` (held outside the range)."""
        if not self.t_range[0] <= time <= self.t_range[1]:
            return (self._spline(np.clip(time, *self.t_range)), np.zeros(3), np.zeros(3))
        return self._spline(time), self._spline(time, 1), self._spline(time, 2)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors (np.cross is slow on tiny arrays)."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _rx(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def frame_motion(path: PathState, perturbation: BasePerturbation | None = None,
                 time: float = 0.0) -> FrameMotion:
    """Train-frame motion from the path state and the perturbation at `time` [s]."""
    rp, wp, dwp = path.rotation, path.omega, path.omega_dot
    if perturbation is None:
        return FrameMotion(rp, path.position, path.velocity, path.acceleration, wp, dwp)
    (y, z, phi), (dy, dz, dphi), (ddy, ddz, ddphi) = perturbation.at(time)
    c = perturbation.roll_centre
    rc = _rx(phi) @ c
    p = np.array([0.0, y, z]) + c - rc
    ex_rc = _cross(_EX, rc)
    pd = np.array([0.0, dy, dz]) - dphi * ex_rc
    pdd = np.array([0.0, ddy, ddz]) - ddphi * ex_rc - dphi**2 * _cross(_EX, ex_rc)
    rpp, rpd, rpdd = rp @ p, rp @ pd, rp @ pdd
    acc = (path.acceleration + _cross(dwp, rpp) + _cross(wp, _cross(wp, rpp))
           + 2.0 * _cross(wp, rpd) + rpdd)
    w_rel = dphi * rp[:, 0]
    omega = wp + w_rel
    omega_dot = dwp + _cross(wp, w_rel) + ddphi * rp[:, 0]
    vel = path.velocity + _cross(wp, rpp) + rpd
    return FrameMotion(rp @ _rx(phi), path.position + rpp, vel, acc, omega, omega_dot)


class InertialLoading:
    """Writes the train frame's inertial loads into a Pantograph's model/data.

    Args:
        panto: a `pancat.pantograph.Pantograph`.
        gravity_world: [m/s^2], shape (3,).
    """

    def __init__(self, panto: Pantograph, gravity_world: ArrayLike = GRAVITY_WORLD) -> None:
        self.panto = panto
        self.g_world = np.asarray(gravity_world, dtype=float)
        m, d = panto.model, panto.data
        massive = [b for b in range(1, m.nbody) if m.body_mass[b] > 0]
        rows = slice(massive[0], massive[-1] + 1)  # massive bodies follow the base
        if len(massive) != rows.stop - rows.start or len(set(m.body_rootid[rows])) != 1:
            raise ValueError("InertialLoading expects one tree of bodies with mass")
        # live views into MjData (no copies per step)
        self._xipos, self._cvel = d.xipos[rows], d.cvel[rows]
        self._ximat = d.ximat[rows].reshape(-1, 3, 3)
        self._root = d.subtree_com[m.body_rootid[massive[0]]]
        self._mass = m.body_mass[rows][:, None].copy()
        self._inertia = m.body_inertia[rows].copy()
        self._out = panto.inertial_wrench[rows]
        self.compiled = (kernel_path("auto") == "kernel"
                         and hasattr(inertial_wrenches, "py_func"))  # numba compiled it

    def apply(self, motion: FrameMotion) -> None:
        """Write the inertial wrenches of `motion` (sum into xfrc_applied); after step1."""
        rt = motion.rotation.T
        dg = rt @ (self.g_world - motion.acceleration) - self.panto.model.opt.gravity
        self.apply_in_frame(np.asarray(dg, float), np.asarray(rt @ motion.omega, float),
                            np.asarray(rt @ motion.omega_dot, float))

    def apply_in_frame(self, dg: np.ndarray, w: np.ndarray, dw: np.ndarray,
                       loaded: bool | None = None) -> None:
        """Write the loads of a frame given in its own axes: the effective gravity's
        change dg = g_T - g_0 [m/s^2], the angular velocity w [rad/s] and acceleration
        dw [rad/s^2], float arrays of shape (3,); after step1. `loaded` says whether any
        of them is nonzero (None: tested here)."""
        panto = self.panto
        if loaded is None:
            loaded = bool(np.any(w) or np.any(dw) or np.any(np.abs(dg) > 1e-12))
        if not loaded:
            panto.inertial_wrench[:] = 0.0
        elif self.compiled:  # writes every row of the massive bodies; the rest stay 0
            self._compiled_fill(dg, w, dw)
        else:
            panto.inertial_wrench[:] = 0.0
            self._fill(dg, w, dw)
        panto.sync_wrenches()

    def _compiled_fill(self, dg: np.ndarray, w: np.ndarray, dw: np.ndarray) -> None:
        """`inertial_wrenches`; if numba cannot compile it, say so once and use `_fill`."""
        try:
            inertial_wrenches(dg, w, dw, self._xipos, self._cvel, self._ximat, self._root,
                              self._mass, self._inertia, self._out)
        except Exception as exc:
            from numba.core.errors import NumbaError

            if not isinstance(exc, NumbaError):
                raise
            kernel_failed("inertial_wrenches", exc)
            self.compiled = False
            self.panto.inertial_wrench[:] = 0.0
            self._fill(dg, w, dw)

    def _fill(self, dg: np.ndarray, w: np.ndarray, dw: np.ndarray) -> None:
        """Per-body CoM wrenches, vectorised: a_rel = r (dW + W^2)^T + v (2 W)^T."""
        r, cvel, rot = self._xipos, self._cvel, self._ximat
        v = cvel[:, 3:] + _cross_rows(cvel[:, :3], r - self._root)  # CoM velocities
        ww = _skew(w)
        acc = r @ (_skew(dw) + ww @ ww).T + v @ (2.0 * ww).T
        np.multiply(self._mass, dg - acc, out=self._out[:, :3])
        local = (rot.transpose(0, 2, 1) @ dw) * self._inertia  # body-axes I dw
        np.negative((rot @ local[:, :, None])[:, :, 0], out=self._out[:, 3:])


def _skew(v: np.ndarray) -> np.ndarray:
    """Matrix [v]x with [v]x u = v x u, shape (3, 3)."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a x b for shape (n, 3) arrays."""
    out = np.empty_like(b)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out
