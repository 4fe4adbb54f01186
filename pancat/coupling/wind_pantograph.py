"""Wind on the pantograph: aerodynamic wrenches on its bodies, tabulated before the run.

The wind the pantograph meets along x0 + V t is known before the run (`wind.moving_point`),
so everything is computed once on the field's time grid (0.01 s by default) and the hot
loop only interpolates linearly in time (`PantographWind.apply`, a few small in-place
operations).

Per sample, from the train speed V and the wind (v_x, v_y, v_z) at the pantograph (track
frame): the air velocity relative to the pantograph, v_rel = wind - (V, 0, 0), is turned
into the pantograph's own frame (the CX tables are over the yaw from the knee side: a
"knee_trailing" pantograph is turned by pi about z and sees the flow from behind), and
`wind.pantograph_aero.PantographAero` gives each component's drag, lift and pitch couple
(Eq. 6, coefficients over yaw; the default tables are the documented CX stand-in of
`wind/data/cx_coefficients.toml`). In the train frame each component's force F_i acts at
its application point r_i; at the body's centre of mass c_b (MuJoCo's `xfrc_applied`) it
is F_i plus the transport moment (r_i - c_b) x F_i plus the couple. The pantograph's own
motion (a few cm/s against 85 m/s of relative flow) is left out of v_rel.

Application points are the model's own: the MJCF sites `load_<component>` (Table 4,
`pancat.pantograph.cx_geometry.TABLE4_LOADS`); a component without a site (the "fixed
frame" of Section 2.2) takes the coefficient file's point in its body frame. The lever
arms (r_i - c_b) are those of the pose at the first step, as the paper's force files hold
the transport moments at the nominal working geometry (Sec. 2.3): when the arms turn by
~0.01 rad (2 cm of head motion) the knee drag's moment changes by 135 N x 0.82 m x 0.01
= 1.1 N m, about 0.5 N at the contact; left out. Loads on the base (low lever, fixed frame)
do nothing to the dynamics of a prescribed base; they are kept in the tables and in the
reports (global drag and lift).

The aerodynamic uplift S (Eq. 7) of every sample uses the MuJoCo model's Jacobians at the
assembled pose (`pancat.pantograph.uplift.generalised_uplift`, unit wrenches per
component): S(t) = sum_i a_i . F_i(t) + b_i . M_i(t) with F_i, M_i the force and moment
about the body's CoM and a_i, b_i the uplift of a unit force and torque there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from pancat.errors import InputError
from pancat.pantograph.uplift import generalised_uplift, raising_direction
from wind.errors import WindInputError
from wind.force_files import TABLE4_FILES, read_force_file, refine

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from pancat.pantograph import Pantograph
    from wind.cx_coefficients import CXCoefficients
    from wind.pantograph_aero import PantographAero


class PantographWind:
    """Tabulated aerodynamic wrenches of one pantograph and their per-step application.

    Build with `from_aero` (generator) or `from_component_series` (force files). The
    pose-dependent parts (lever arms, Jacobians) are those of the pantograph's current
    state; call `set_pose` again after the pantograph is re-assembled.

    Attributes:
        panto: the `Pantograph` the wrenches go to.
        times_s: table times [s], shape (n_t,), increasing, from the run's start.
        names: component names, (n_c,); bodies: body name of each component, (n_c,).
        forces_N: component forces, train frame, shape (n_t, n_c, 3).
        couples_Nm: pure couples (about the application point's body), (n_t, n_c, 3).
        moments_Nm: component moments about their body's CoM, train frame, (n_t, n_c, 3).
        body_ids: loaded bodies (MuJoCo ids), shape (n_b,).
        body_wrench: wrench at each loaded body's CoM, (n_t, n_b, 6) = (force, moment).
        uplift_N: aerodynamic uplift S of each sample (Eq. 7), shape (n_t,).
    """

    def __init__(self, panto: Pantograph, times_s: ArrayLike, names: Sequence[str],
                 bodies: Sequence[str], forces_N: np.ndarray, couples_Nm: np.ndarray,
                 aero: PantographAero | None = None) -> None:
        t = np.asarray(times_s, dtype=float)
        if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("wind tables need >= 2 strictly increasing times")
        self.panto, self.times_s, self._aero = panto, t, aero
        self.names, self.bodies = tuple(names), tuple(bodies)
        self.forces_N = np.asarray(forces_N, dtype=float)
        self.couples_Nm = np.asarray(couples_Nm, dtype=float)
        self._ids = [panto.body_id(b) for b in self.bodies]
        self.body_ids = np.array(sorted(set(self._ids)), dtype=np.intp)
        self._buf = np.empty((self.body_ids.size, 6))
        self._step = float(t[1] - t[0])
        self._uniform = bool(np.allclose(np.diff(t), self._step, rtol=1e-9, atol=0.0))
        self.set_pose()

    def set_pose(self) -> None:
        """Lever arms, body tables and uplift from the pantograph's current pose."""
        f = self.forces_N
        if self._aero is not None:
            points, coms = application_points(self.panto, self._aero)
            self.moments_Nm = np.cross((points - coms)[None, :, :], f) + self.couples_Nm
        else:
            self.moments_Nm = self.couples_Nm
        self.body_wrench = np.zeros((self.times_s.size, self.body_ids.size, 6))
        for c, b in enumerate(self._ids):
            row = int(np.searchsorted(self.body_ids, b))
            self.body_wrench[:, row, :3] += f[:, c]
            self.body_wrench[:, row, 3:] += self.moments_Nm[:, c]
        coms = np.array([self.panto.data.xipos[b] for b in self._ids])
        a, b_torque = uplift_coefficients(self.panto, self.bodies, coms)
        self.uplift_N = (np.einsum("tci,ci->t", f, a)
                         + np.einsum("tci,ci->t", self.moments_Nm, b_torque))

    # ---------------------------------------------------------------- building
    @classmethod
    def from_aero(cls, panto: Pantograph, aero: PantographAero, train_speed_ms: float,
                  times_s: ArrayLike, wind_velocity_ms: ArrayLike) -> PantographWind:
        """Tables from the wind at the pantograph and the component coefficients.

        Args:
            panto: an assembled `Pantograph` (its pose sets the lever arms and Jacobians).
            aero: `wind.pantograph_aero.PantographAero`.
            train_speed_ms: V [m/s], > 0.
            times_s: sample times [s], shape (n_t,).
            wind_velocity_ms: wind at the pantograph (v_x, v_y, v_z), track frame [m/s],
                shape (n_t, 3).
        """
        rot = pantograph_rotation(panto.orientation)
        wind = np.asarray(wind_velocity_ms, dtype=float)
        rel_panto = (wind - np.array([train_speed_ms, 0.0, 0.0])) @ rot  # rows R^T v
        n_t, n_c = wind.shape[0], len(aero.names)
        forces, couples = np.zeros((n_t, n_c, 3)), np.zeros((n_t, n_c, 3))
        drag_lift_couple = aero.component_forces_series(0.0, rel_panto)  # (n_t, 3, n_c)
        forces[:, :, 0] = -drag_lift_couple[:, 0]
        forces[:, :, 2] = drag_lift_couple[:, 1]
        couples[:, :, 1] = drag_lift_couple[:, 2]
        return cls(panto, times_s, aero.names, aero.bodies, forces @ rot.T, couples @ rot.T,
                   aero)

    @classmethod
    def from_component_series(cls, panto: Pantograph, times_s: ArrayLike, names: Sequence[str],
                              bodies: Sequence[str], forces_N: np.ndarray,
                              moments_Nm: np.ndarray) -> PantographWind:
        """Tables given directly (force files): forces and moments about each body's CoM.

        Args:
            times_s: (n_t,) [s]; forces_N, moments_Nm: (n_t, n_c, 3) train frame [N, N m].
        """
        return cls(panto, times_s, names, bodies, forces_N, moments_Nm)

    # ---------------------------------------------------------------- per step
    def apply(self, t_s: float) -> None:
        """Write the wrenches of time t_s [s] into the pantograph (held beyond the table)."""
        t = self.times_s
        if self._uniform:
            s = (t_s - t[0]) / self._step
            k = min(max(int(math.floor(s)), 0), t.size - 2)
            theta = min(max(s - k, 0.0), 1.0)
        else:
            k = min(max(int(np.searchsorted(t, t_s, side="right")) - 1, 0), t.size - 2)
            theta = min(max((t_s - t[k]) / (t[k + 1] - t[k]), 0.0), 1.0)
        buf, w = self._buf, self.body_wrench
        np.subtract(w[k + 1], w[k], out=buf)
        buf *= theta
        buf += w[k]
        self.panto.ext_wrench[self.body_ids] = buf
        self.panto.sync_wrenches()

    def uplift_at(self, t_s: float | np.ndarray) -> np.ndarray:
        """Aerodynamic uplift S [N] at times t_s [s] (linear in time), shape like t_s."""
        s: np.ndarray = np.interp(t_s, self.times_s, self.uplift_N)
        return s

    def global_loads(self) -> dict[str, np.ndarray]:
        """Sums over all components per sample: drag (aft +), side and lift [N], (n_t,)."""
        f = self.forces_N.sum(axis=1)
        return {"drag_N": -f[:, 0], "side_N": f[:, 1], "lift_N": f[:, 2]}


def pantograph_rotation(orientation: str) -> np.ndarray:
    """Rotation R [-] (3, 3) from the pantograph's own frame to the train frame."""
    if orientation == "knee_trailing":
        return np.diag([-1.0, -1.0, 1.0])
    return np.eye(3)


def application_points(panto: Pantograph, aero: PantographAero
                       ) -> tuple[np.ndarray, np.ndarray]:
    """(application points, their bodies' CoMs) in the train frame [m], each (n_c, 3)."""
    m, d = panto.model, panto.data
    points, coms = [], []
    for comp in aero.coefficients.components:
        b = panto.body_id(comp.body)
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"load_{comp.name}")
        if site >= 0:
            points.append(d.site_xpos[site].copy())
        else:
            points.append(d.xpos[b] + d.xmat[b].reshape(3, 3) @ comp.point_body_m)
        coms.append(d.xipos[b].copy())
    return np.array(points), np.array(coms)


def uplift_coefficients(panto: Pantograph, bodies: Sequence[str], points: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Uplift per unit force and per unit torque of each component, each (n_c, 3) [-, 1/m].

    a_i[k] = S of a unit force along axis k at points[i] on bodies[i], b_i[k] = S of a
    unit torque about axis k (`generalised_uplift`, the MuJoCo model's Jacobians).
    """
    eye = np.eye(3)
    zero = np.zeros(3)
    v = raising_direction(panto)  # one state: one raising direction for all
    a = np.array([[generalised_uplift(panto, [(b, eye[k], zero, p)], v) for k in range(3)]
                  for b, p in zip(bodies, points, strict=True)])
    b_ = np.array([[generalised_uplift(panto, [(b, zero, eye[k], p)], v) for k in range(3)]
                   for b, p in zip(bodies, points, strict=True)])
    return a, b_


def from_force_files(panto: Pantograph, directory: str | Path, time_step_s: float,
                     coefficients: CXCoefficients,
                     source: str | None = None) -> PantographWind:
    """Tables from a folder of Table 4 force files (`wind.force_files` format).

    Each file found (`wind.force_files.TABLE4_FILES`) is refined with the wind package's
    shape-preserving spline (PCHIP) on a constant step; all must start at the same
    instant (t = 0 is the run's start). A file's body is its `# body =` line, else the
    coefficient file's body of that component. Forces and moments are in the inertial
    (track) frame, at and about the body's CoM.

    Raises:
        InputError: no force file in the folder, or files on different time grids.
    """
    folder = Path(directory)
    default_body = {c.name: c.body for c in coefficients.components}
    histories = []
    try:
        for name, file in TABLE4_FILES.items():
            if (folder / file).is_file():
                h = refine(read_force_file(folder / file), time_step_s)
                histories.append((name, h.body or default_body[name], h))
    except WindInputError as exc:
        raise InputError(exc.source, exc.field, exc.reason) from None
    if not histories:
        raise InputError(source, "wind.force_files",
                         f"no Table 4 force file ({', '.join(TABLE4_FILES.values())}) in "
                         f"{folder}")
    t = histories[0][2].t_s
    n = min(h.t_s.size for _, _, h in histories)
    if any(abs(h.t_s[0] - t[0]) > 1e-12 for _, _, h in histories):
        raise InputError(source, "wind.force_files", "the force files must start together")
    forces = np.stack([h.force_N[:n] for _, _, h in histories], axis=1)
    moments = np.stack([h.moment_Nm[:n] for _, _, h in histories], axis=1)
    return PantographWind.from_component_series(panto, t[:n], [n_ for n_, _, _ in histories],
                                                [b for _, b, _ in histories], forces, moments)
