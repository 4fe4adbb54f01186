"""The reference integrator: today's LAPACK/BLAS time stepping of one catenary run.

`CatenaryIntegrator` (module `integrator`) runs this code with ``path="reference"``; the
compiled path (`ensemble`, `kernels`) is checked against it. The API below is the one of
`CatenaryIntegrator`.

    model = build_model(load_catenary("en50318_2002"), element_size_m=0.5, planes="vertical")
    cat = ReferenceIntegrator(model, dt=2e-4, scheme="newmark", static=static_state(model))
    for each step:
        z, y, zdot, ydot, dzdx, dydx = cat.contact_wire_at(x_contact)   # or read_contact_wire
        cat.set_point_loads([x_contact], [f_up])                        # replaces the last ones
        cat.set_distributed_loads("contact", qz=None, qy=q_lateral)     # optional, [N/m] (n_s,)
        cat.step()

Per-step API (cheap, no array allocation):
    contact_wire_at(x) -> WireKinematics(z, y, dz_dt, dy_dt, dz_dx, dy_dx)
    read_contact_wire(x, out (6,))
    set_point_loads(xs, fz, fy=None, wire="contact"), clear_point_loads()
    set_distributed_loads(wire, qz=None, qy=None)      # one sparse product per plane
    step()
    steady_arm_uplift(out (n_arms,)), dropper_forces(out (n_d,))
    wire_state(wire, y, z, dy_dt, dz_dt)               # node arrays (n_s,) for the wind
Other readouts: time_s, wire_x (n_s,), steady_arm_x (n_arms,), node_positions(wire)
(n_s, 3), dropper_endpoints() (n_d, 2, 3), steady_arm_points() (n_arms, 2, 3),
set_state(plane, u, v), energy(), slack.slack (n_d,) bool.

Units: x, y, z [m] absolute (z above rail, y lateral including stagger), forces [N] (z up,
y left), loads per length [N/m]. The state is the displacement about the design state;
`static` (an `equilibrium.StaticState`) sets the start (e.g. under a mean wind load, which
the caller must then keep applying). Slack droppers: see `droppers.SlackDroppers`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from pancat.catenary import assembly as asm
from pancat.catenary.banded import BandedCholesky
from pancat.catenary.droppers import SlackDroppers
from pancat.catenary.equilibrium import StaticState
from pancat.catenary.loads import DistributedLoad, model_stencil
from pancat.catenary.model import CatenaryModel
from pancat.catenary.stepper import PlaneStepper
from pancat.catenary.wireview import WireView

WIRES = {"contact": asm.CONTACT, "messenger": asm.MESSENGER}
MAX_POINT_LOADS = 16


class WireKinematics(NamedTuple):
    """Contact-wire kinematics at one x: heights [m], velocities [m/s], slopes [-]."""

    z: float
    y: float
    dz_dt: float
    dy_dt: float
    dz_dx: float
    dy_dx: float


class ReferenceIntegrator(WireView):
    """Newmark / HHT-alpha integrator of a built catenary (see module docstring).

    Args:
        model: the built model.
        dt: time step [s].
        scheme: "newmark" (average acceleration) or "hht".
        hht_alpha: HHT parameter in [-1/3, 0] (used with scheme="hht").
        static: start state (`static_state(model, ...)`); None starts at the design state.
        slack_droppers: droppers go slack (None: as the catenary file says).
        flush_interval: steps between flushes of subnormal floats.
    """

    def __init__(self, model: CatenaryModel, dt: float, scheme: str = "newmark",
                 hht_alpha: float = -0.05, static: StaticState | None = None,
                 slack_droppers: bool | None = None, flush_interval: int = 100) -> None:
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.model, self.dt, self.time_s = model, float(dt), 0.0
        self.planes = {"vertical": model.vertical}
        if model.lateral is not None:
            self.planes["lateral"] = model.lateral
        self.steppers = {
            name: PlaneStepper(p.mass_band, p.stiffness_band, dt, model.rayleigh, scheme,
                               hht_alpha, None if static is None else static.u[name],
                               flush_interval)
            for name, p in self.planes.items()}
        if static is not None:  # HHT: the load of the step before the start holds it there
            for name, st in self.steppers.items():
                np.copyto(st.f_prev, self.planes[name].stiffness @ st.u)
        self._init_slack(slack_droppers, static)
        self.stencils = {(name, w): model_stencil(model, name, w)
                         for name in self.planes for w in (0, 1)}
        self._lateral_design = {w: model_stencil(model, "lateral_design", w) for w in (0, 1)}
        self.distributed = {name: DistributedLoad(p.load_matrix, self.steppers[name].f_ext)
                            for name, p in self.planes.items()}
        self._pl = {name: ([0] * 4 * MAX_POINT_LOADS, [0.0] * 4 * MAX_POINT_LOADS, [0])
                    for name in self.planes}
        WireView.__init__(self, model, self.steppers)

    def _init_slack(self, slack_droppers: bool | None, static: StaticState | None) -> None:
        model, st = self.model, self.steppers["vertical"]
        use = model.spec.droppers.slack if slack_droppers is None else slack_droppers
        self.slack = None
        if use and model.geometry.dropper_x.size:
            mdof, cdof = self.dropper_dofs()
            self.slack = SlackDroppers(st.factor, mdof, cdof, model.design.dropper_force_N,
                                       model.dropper_stiffness_N_per_m, st.s_k)
            self._force_buf = np.empty(mdof.size)
            if static is not None:
                self.slack.slack[:] = static.slack

    def dropper_dofs(self) -> tuple[np.ndarray, np.ndarray]:
        """Free vertical DOFs (messenger, contact) of each dropper, shape (n_d,) each."""
        st = self.model.geometry.dropper_station
        f = self.model.vertical.free_of_full
        return f[asm.full_dof(st, 1)], f[asm.full_dof(st, 0)]

    def set_state(self, plane: str, u: np.ndarray, v: np.ndarray | None = None) -> None:
        """Set displacement u [m, rad] and velocity v of a plane's free DOFs, shape (n,).

        The acceleration is made consistent with the loads currently set (taut droppers):
        M a = f - C v - K u.
        """
        st, p = self.steppers[plane], self.planes[plane]
        self.distributed[plane].apply()
        st.u[:] = u
        st.v[:] = 0.0 if v is None else v
        alpha_r, beta_r = self.model.rayleigh
        f = st.begin().copy()
        dofs, vals, count = self._pl[plane]
        for i in range(count[0]):
            f[dofs[i]] += vals[i]
        np.copyto(st.f_prev, f)
        f -= p.stiffness @ (st.u + beta_r * st.v) + alpha_r * (p.mass @ st.v)
        st.a[:] = BandedCholesky(p.mass_band, "mass matrix").solve(f)

    # ---------------------------------------------------------------- loads
    def set_point_loads(self, x: Sequence[float] | np.ndarray, fz: Sequence[float] | np.ndarray,
                        fy: Sequence[float] | np.ndarray | None = None,
                        wire: str = "contact") -> None:
        """Point forces at positions x [m] along a wire, replacing the previous ones.

        Args:
            x: positions [m], sequence of up to 16 floats.
            fz: vertical forces [N] (up positive), same length.
            fy: lateral forces [N] (left positive) or None; needs the lateral plane.
            wire: "contact" or "messenger".
        """
        w = WIRES[wire]
        self._fill_point_loads("vertical", w, x, fz)
        if fy is not None:
            if "lateral" not in self.planes:
                if any(f != 0.0 for f in fy):
                    raise ValueError("lateral point loads need a model built with planes='both'")
            else:
                self._fill_point_loads("lateral", w, x, fy)
        elif "lateral" in self.planes:
            self._pl["lateral"][2][0] = 0

    def _fill_point_loads(self, plane: str, wire: int, xs: Sequence[float] | np.ndarray,
                          fs: Sequence[float] | np.ndarray) -> None:
        if len(xs) > MAX_POINT_LOADS or len(fs) != len(xs):
            raise ValueError(f"give up to {MAX_POINT_LOADS} positions and as many forces")
        dofs, vals, count = self._pl[plane]
        stencil, k = self.stencils[(plane, wire)], 0
        for x, f in zip(xs, fs, strict=True):
            k = stencil.point_load(x, f, dofs, vals, k)
        count[0] = k

    def clear_point_loads(self) -> None:
        """Remove all point forces."""
        for _, _, count in self._pl.values():
            count[0] = 0

    def set_distributed_loads(self, wire: str, qz: np.ndarray | None = None,
                              qy: np.ndarray | None = None) -> None:
        """Loads per length [N/m] at the wire's stations (shape (n_s,)), or None for none.

        Consistent nodal loads (linear between stations) through a precomputed sparse
        matrix; they stay until set again.
        """
        w = WIRES[wire]
        self.distributed["vertical"].set(w, qz)
        if "lateral" in self.planes:
            self.distributed["lateral"].set(w, qy)
        elif qy is not None and np.any(qy):
            raise ValueError("lateral loads need a model built with planes='both'")

    # ---------------------------------------------------------------- step
    def step(self) -> None:
        """Advance one time step dt."""
        for name, st in self.steppers.items():
            self.distributed[name].apply()
            rhs = st.begin()
            dofs, vals, count = self._pl[name]
            for i in range(count[0]):
                rhs[dofs[i]] += vals[i]
            st.finish()
        if self.slack is not None:
            self._slack_step(self.steppers["vertical"])
        for st in self.steppers.values():
            st.end()
        self.time_s += self.dt

    def _slack_step(self, st: PlaneStepper) -> None:
        sl, q = self.slack, self._force_buf
        assert sl is not None  # called only with slack droppers on
        self._taut_forces(st, q)
        if not sl.slack.any() and q.min() >= 0.0:
            return
        idx, mu = sl.active_set(q)
        sl.slack[:] = False
        sl.slack[idx] = True
        weight = 1.0 + st.al
        for j, mj in zip(idx.tolist(), mu.tolist(), strict=True):
            st.correct(*sl.window(j), -weight * mj)
            if st.al != 0.0:  # HHT: the slack force is part of the load of this step
                st.f_prev[sl.mdof[j]] -= mj
                st.f_prev[sl.cdof[j]] += mj

    def _taut_forces(self, st: PlaneStepper, out: np.ndarray) -> np.ndarray:
        """Taut-model dropper forces F0 + k (e + beta_R de/dt) [N] into out, (n_d,)."""
        sl = self.slack
        assert sl is not None  # called only with slack droppers on
        sl.elongation(st.v_full, out)
        out *= self.model.rayleigh[1]
        np.take(st.u_full, sl.mdof, out=sl._gather)
        out += sl._gather
        np.take(st.u_full, sl.cdof, out=sl._gather)
        out -= sl._gather
        out *= sl.k
        out += sl.f0
        return out

    # ---------------------------------------------------------------- readout
    def contact_wire_at(self, x: float) -> WireKinematics:
        """Contact-wire kinematics at x [m] (absolute z, y incl. stagger, rates, slopes)."""
        z, dzdx, dzdt = self.stencils[("vertical", 0)].evaluate(
            x, self.steppers["vertical"].u_full, self.steppers["vertical"].v_full)
        if "lateral" in self.steppers:
            lat = self.steppers["lateral"]
            y, dydx, dydt = self.stencils[("lateral", 0)].evaluate(x, lat.u_full, lat.v_full)
        else:
            y, dydx, dydt = self._lateral_design[0].evaluate(x, None, None)
        return WireKinematics(z, y, dzdt, dydt, dzdx, dydx)

    def read_contact_wire(self, x: float, out: np.ndarray) -> np.ndarray:
        """As `contact_wire_at`, into out (6,): z, y, dz/dt, dy/dt, dz/dx, dy/dx."""
        out[:] = self.contact_wire_at(x)
        return out

    def dropper_forces(self, out: np.ndarray | None = None) -> np.ndarray:
        """Dropper forces [N], shape (n_d,): F0 + k (e + beta_R de/dt), 0 when slack.

        With slack droppers disabled the taut value is returned (it may be negative).
        """
        st = self.steppers["vertical"]
        nd = self.model.geometry.dropper_x.size
        out = np.empty(nd) if out is None else out
        if self.slack is not None:
            self._taut_forces(st, out)
            out[self.slack.slack] = 0.0
            return out
        mdof, cdof = self.dropper_dofs()
        beta_r = self.model.rayleigh[1]
        e = st.u_full[mdof] - st.u_full[cdof] + beta_r * (st.v_full[mdof] - st.v_full[cdof])
        np.multiply(e, self.model.dropper_stiffness_N_per_m, out=out)
        out += self.model.design.dropper_force_N
        return out

    def energy(self) -> float:
        """Kinetic + strain energy of the motion about the static state [J] (taut model)."""
        total = 0.0
        for name, st in self.steppers.items():
            p = self.planes[name]
            total += 0.5 * (st.v @ (p.mass @ st.v) + st.u @ (p.stiffness @ st.u))
        return float(total)
