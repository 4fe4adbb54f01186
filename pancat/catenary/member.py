"""One member of a kernel-path `EnsembleIntegrator`, seen through today's single-run API.

`MemberView` (read-only: `EnsembleIntegrator.member(k)`) gives the readouts of
`CatenaryIntegrator` for member k: contact_wire_at, read_contact_wire, node_positions,
dropper_endpoints, steady_arm_points, steady_arm_uplift, dropper_forces, wire_state,
time_s, wire_x, steady_arm_x, model, dt, planes (dict), and the plane states in
``steppers[plane]`` (u, v, a, u_full, v_full of the member, views into the ensemble).
`KernelMember` adds the writers of a single run (loads, step, set_state) for the member of
an ensemble of one; `CatenaryIntegrator` is that facade.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from pancat.catenary.banded import BandedCholesky
from pancat.catenary.reference import MAX_POINT_LOADS, WIRES, WireKinematics
from pancat.catenary.wireview import WireView

if TYPE_CHECKING:  # the ensemble imports this module
    from pancat.catenary.ensemble import EnsembleIntegrator


class ColumnState:
    """The state of one member in one plane: views of its column (padded, see `kernels`)."""

    def __init__(self, ens: EnsembleIntegrator, plane: str, k: int) -> None:
        self._ens, self._kp, self._k = ens, ens.kplanes[plane], k
        self.n = self._kp.n
        st = self._kp.stepper
        self.factor, self.s_k, self.al, self.a0, self.cu = st.factor, st.s_k, st.al, st.a0, st.cu

    @property
    def col(self) -> int:
        return int(self._ens.slot[self._k])

    @property
    def u_full(self) -> np.ndarray:
        out: np.ndarray = self._kp.u[:, self.col]
        return out

    @property
    def v_full(self) -> np.ndarray:
        out: np.ndarray = self._kp.v[:, self.col]
        return out

    @property
    def a_full(self) -> np.ndarray:
        out: np.ndarray = self._kp.a[:, self.col]
        return out

    @property
    def u(self) -> np.ndarray:
        out: np.ndarray = self._kp.u[: self.n, self.col]
        return out

    @property
    def v(self) -> np.ndarray:
        out: np.ndarray = self._kp.v[: self.n, self.col]
        return out

    @property
    def a(self) -> np.ndarray:
        out: np.ndarray = self._kp.a[: self.n, self.col]
        return out

    @property
    def f_ext(self) -> np.ndarray:
        """Distributed nodal loads [N] (as of the last step or set_state), (n,)."""
        out: np.ndarray = self._kp.f[: self.n, self.col]
        return out

    @property
    def f_prev(self) -> np.ndarray:
        out: np.ndarray = self._kp.fp[: self.n, self.col]
        return out


class _SlackView:
    """``slack`` of a member: ``.slack`` its slack set (n_d,) bool."""

    def __init__(self, ens: EnsembleIntegrator, k: int) -> None:
        self._ens, self._k = ens, k

    @property
    def slack(self) -> np.ndarray:
        out: np.ndarray = self._ens.kplanes["vertical"].slack[self._ens.slot[self._k]]
        return out


class _DistributedView:
    """``distributed[plane]`` of a member: ``.q[wire]`` (n_s,) loads, ``.out`` nodal loads."""

    def __init__(self, ens: EnsembleIntegrator, plane: str, k: int) -> None:
        self._ens, self._plane, self._k = ens, plane, k

    @property
    def out(self) -> np.ndarray:
        out: np.ndarray = self._ens.member(self._k).steppers[self._plane].f_ext
        return out

    @property
    def q(self) -> dict[int, np.ndarray]:
        n_s, q = self._ens.wire_x.size, self._ens._dist[self._plane][3]
        col = self._ens.slot[self._k]
        return {w: q[w * n_s:(w + 1) * n_s, col] for w in (0, 1)}


class MemberView(WireView):
    """Read-only readouts of member k of a kernel-path ensemble (see module docstring)."""

    def __init__(self, ens: EnsembleIntegrator, k: int) -> None:
        self._ens, self._k = ens, k
        self.model, self.dt = ens.model, ens.dt
        self.planes = {name: ens._plane_models[name] for name in ens.planes}
        self.steppers = {name: ColumnState(ens, name, k) for name in ens.planes}
        self.stencils = ens.stencils
        self.slack = None if ens.slack_droppers is None else _SlackView(ens, k)
        self._slot = np.zeros(1, dtype=np.int64)
        self._lat_design = ens._read["lateral"]
        WireView.__init__(self, ens.model, self.steppers)

    @property
    def time_s(self) -> float:
        return float(self._ens.member_time_s[self._k])

    def dropper_dofs(self) -> tuple[np.ndarray, np.ndarray]:
        """Free vertical DOFs (messenger, contact) of each dropper, shape (n_d,) each."""
        return self._ens.dropper_dofs()

    def contact_wire_at(self, x: float) -> WireKinematics:
        """Contact-wire kinematics at x [m] (absolute z, y incl. stagger, rates, slopes)."""
        st = self.steppers["vertical"]
        z, dzdx, dzdt = self.stencils[("vertical", 0)].evaluate(x, st.u_full, st.v_full)
        if "lateral" in self.steppers:
            lat = self.steppers["lateral"]
            y, dydx, dydt = self.stencils[("lateral", 0)].evaluate(x, lat.u_full, lat.v_full)
        else:
            y, dydx, dydt = self._ens._lateral_stencil.evaluate(x, None, None)
        return WireKinematics(z, y, dzdt, dydt, dzdx, dydx)

    def read_contact_wire(self, x: float, out: np.ndarray) -> np.ndarray:
        """As `contact_wire_at`, into out (6,): z, y, dz/dt, dy/dt, dz/dx, dy/dx."""
        out[:] = self.contact_wire_at(x)
        return out

    def dropper_forces(self, out: np.ndarray | None = None) -> np.ndarray:
        """Dropper forces [N], shape (n_d,): F0 + k (e + beta_R de/dt), 0 when slack."""
        out = np.empty(self._ens._n_d) if out is None else out
        self._slot[0] = self._ens.slot[self._k]
        self._ens._dropper_forces(out.reshape(1, -1), self._slot)
        return out

    def energy(self) -> float:
        """Kinetic + strain energy of the motion about the static state [J] (taut model)."""
        total = 0.0
        for name, st in self.steppers.items():
            p = self.planes[name]
            u, v = np.ascontiguousarray(st.u), np.ascontiguousarray(st.v)
            total += 0.5 * (v @ (p.mass @ v) + u @ (p.stiffness @ u))
        return float(total)


class KernelMember(MemberView):
    """Member 0 of a kernel-path ensemble of one, with the writers of a single run."""

    def __init__(self, ens: EnsembleIntegrator) -> None:
        super().__init__(ens, 0)
        self.distributed = {name: _DistributedView(ens, name, 0) for name in ens.planes}
        self._x = np.zeros((1, MAX_POINT_LOADS))
        self._fz = np.zeros((1, MAX_POINT_LOADS))
        self._fy = np.zeros((1, MAX_POINT_LOADS))

    @property
    def _pl(self) -> dict[str, tuple[Any, Any, list[int]]]:
        """Point loads per plane as (free DOFs, values [N], [count]) (as the reference)."""
        out: dict[str, tuple[Any, Any, list[int]]] = {}
        for name, kp in self._ens.kplanes.items():
            col = self._ens.slot[0]
            out[name] = (kp.pl_dof[col], kp.pl_val[col], [int(kp.pl_cnt[col])])
        return out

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
        n = len(x)
        if n > MAX_POINT_LOADS or len(fz) != n or (fy is not None and len(fy) != n):
            raise ValueError(f"give up to {MAX_POINT_LOADS} positions and as many forces")
        x0, x1 = float(self.wire_x[0]), float(self.wire_x[-1])
        for xp in x:
            if not x0 <= xp <= x1:
                raise ValueError(f"x = {xp} m is outside the line [{x0}, {x1}] m")
        xs, fzs, fys = self._x[:, :n], self._fz[:, :n], self._fy[:, :n]
        xs[0] = x
        fzs[0] = fz
        if fy is not None:
            fys[0] = fy
        self._ens.set_point_loads(xs, fzs, None if fy is None else fys, wire)

    def clear_point_loads(self) -> None:
        """Remove all point forces."""
        self._ens.clear_point_loads()

    def set_distributed_loads(self, wire: str, qz: np.ndarray | None = None,
                              qy: np.ndarray | None = None) -> None:
        """Loads per length [N/m] at the wire's stations (shape (n_s,)), or None for none."""
        if wire not in WIRES:
            raise KeyError(wire)
        self._ens.set_member_distributed_loads(0, wire, qz, qy)

    def step(self) -> None:
        """Advance one time step dt."""
        self._ens.step()

    def set_state(self, plane: str, u: np.ndarray, v: np.ndarray | None = None) -> None:
        """Set displacement u [m, rad] and velocity v of a plane's free DOFs, shape (n,).

        The acceleration is made consistent with the loads currently set (taut droppers):
        M a = f - C v - K u.
        """
        ens, st, p = self._ens, self.steppers[plane], self.planes[plane]
        ens.update_distributed_loads()
        st.u[:] = u
        st.v[:] = 0.0 if v is None else v
        alpha_r, beta_r = self.model.rayleigh
        f = st.f_ext.copy()
        dofs, vals, count = self._pl[plane]
        for i in range(count[0]):
            f[dofs[i]] += vals[i]
        st.f_prev[:] = f
        uu, vv = st.u.copy(), st.v.copy()
        f -= p.stiffness @ (uu + beta_r * vv) + alpha_r * (p.mass @ vv)
        st.a[:] = BandedCholesky(p.mass_band, "mass matrix").solve(f)
