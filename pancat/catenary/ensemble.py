"""Many runs of one catenary model stepped together: `EnsembleIntegrator`.

N members share the model, the factor of the effective stiffness (LAPACK ``dpbtrf``, once)
and the slack-dropper precomputation; each has its own state, loads, slack set and
readouts. On the kernel path (`pancat.kernels.kernel_path`) the state of a plane is one
array (n + 1, N) per quantity in Fortran order (member-major: each member's column is
contiguous, so each member runs the one-member code at its speed, from cache, whatever N
is; members contiguous per DOF ran 1.5-2x slower per member from N = 16 on, once the
ensemble's rows left the L2 cache), and a step is one compiled call
per plane (`kernels.fe_step`) plus, only when a member has a slack or compressed dropper,
one call solving the small complementarity problems (`kernels.slack_droppers_step`). On
the reference path each member is a `ReferenceIntegrator` (today's LAPACK/BLAS code).

    ens = EnsembleIntegrator(model, dt=1e-3, statics=[state] * 16)
    for each step:
        ens.contact_wire(x, out)                 # x (N, P) -> out (N, P, 6)
        ens.set_contact_loads(x, fz, fy)         # (N, P) each, fy None for none
        ens.set_distributed_loads("contact", qz, qy)   # (N, n_s) [N/m] or None
        ens.step(active)                         # active (N,) bool or None (all)

Members that are not active are frozen (state, loads, time) and cost nothing: the running
members are kept in the first columns (`_arrange`). A member's arithmetic does not depend
on the other members: a member equals its single run (`CatenaryIntegrator`) bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, cast

import numpy as np

from pancat.catenary import assembly as asm
from pancat.catenary import kernels as kn
from pancat.catenary.droppers import _MAX_ACTIVE_SET_ITER, SlackDroppers
from pancat.catenary.equilibrium import StaticState
from pancat.catenary.loads import model_stencil
from pancat.catenary.member import MemberView
from pancat.catenary.model import CatenaryModel, PlaneModel
from pancat.catenary.reference import MAX_POINT_LOADS, WIRES, ReferenceIntegrator
from pancat.catenary.stepper import PlaneStepper
from pancat.errors import ModelError
from pancat.kernels import kernel_failed, kernel_path


class KernelPlane:
    """Shared matrices and per-member state of one plane on the kernel path.

    Args:
        mass_band, stiffness_band: lower band storage (kd + 1, n) (any half-bandwidth).
        dt, rayleigh, scheme, hht_alpha: as `stepper.PlaneStepper`.
        n_members: N.
    """

    def __init__(self, mass_band: np.ndarray, stiffness_band: np.ndarray, dt: float,
                 rayleigh: tuple[float, float], scheme: str, hht_alpha: float,
                 n_members: int) -> None:
        self.stepper = st = PlaneStepper(mass_band, stiffness_band, dt, rayleigh, scheme,
                                         hht_alpha)
        self.n = n = st.n
        self.lf, self.lb = kn.scaled_factor_rows(st.factor.factor)
        self.dinv = np.ascontiguousarray(self.lf[:, 0])
        self.md = np.ascontiguousarray(st.m_band)
        c = np.zeros(kn.N_COEF)
        c[kn.C_W:kn.C_W + 3] = st.c_w3
        c[kn.C_A:kn.C_A + 3] = st.c_anew
        c[kn.C_U:kn.C_U + 2] = st.c_u_old
        c[kn.C_U + 2] = st.c_u_new
        c[kn.C_V], c[kn.C_V + 1] = st.c_v_old, st.c_v_new
        c[kn.C_A0], c[kn.C_AL], c[kn.C_BR] = st.a0, st.al, rayleigh[1]
        self.coef = c
        N = n_members
        # member-major (Fortran order): each member's column is contiguous, so the
        # member-by-member kernel runs at one-member speed at any ensemble size
        self.u, self.v, self.a = (np.zeros((n + 1, N), order="F") for _ in range(3))
        self.f, self.fp = (np.zeros((n + 1, N), order="F") for _ in range(2))
        # work of two columns (two members share the substitutions' passes)
        self.y, self.w = (np.zeros((n + 1, 2), order="F") for _ in range(2))
        self.f_const = np.zeros((0, 0))  # constant nodal load per column, or none
        self.f0_all = np.zeros((N, 0))   # dropper preloads per column (readouts)
        self._point_buffers(N, 4 * MAX_POINT_LOADS)
        self.no_droppers()

    def _point_buffers(self, n_members: int, length: int) -> None:
        self.pl_dof = np.zeros((n_members, length), dtype=np.int64)
        self.pl_val = np.zeros((n_members, length))
        self.pl_save = np.zeros((n_members, length))
        self.pl_cnt = np.zeros(n_members, dtype=np.int64)

    def ensure_point_capacity(self, loads: int) -> None:
        """Room for `loads` point forces per member (4 nodal entries each)."""
        if 4 * loads > self.pl_dof.shape[1]:
            cnt = self.pl_cnt.copy()
            old = self.pl_dof, self.pl_val
            self._point_buffers(cnt.size, 4 * loads)
            self.pl_dof[:, : old[0].shape[1]] = old[0]
            self.pl_val[:, : old[1].shape[1]] = old[1]
            self.pl_cnt[:] = cnt

    def no_droppers(self) -> None:
        """No dropper test in this plane (lateral, or slack droppers off)."""
        N = self.u.shape[1]
        self.mdof = self.cdof = np.zeros(0, dtype=np.int64)
        self.k_d = np.zeros(0)
        self.f0 = np.zeros((N, 0))
        self.slack = np.zeros((N, 0), dtype=bool)
        self.q = np.zeros((N, 0))
        self.flags = np.zeros(N, dtype=np.int64)

    def step(self, m: int) -> int:
        """One step of columns 0..m-1; returns how many need the slack LCP."""
        n_lcp: int = kn.fe_step(self.lf, self.lb, self.dinv, self.md, self.coef,
                                self.u, self.v, self.a, self.f, self.fp, self.y, self.w,
                                self.pl_dof, self.pl_val, self.pl_cnt, self.pl_save,
                                m, self.mdof, self.cdof, self.k_d, self.f0, self.slack, self.q,
                                self.flags)
        return n_lcp

    def column_arrays(self) -> list[np.ndarray]:
        """Arrays with one column per member (last axis), permuted by `_arrange`."""
        out = [self.u, self.v, self.a, self.f, self.fp]
        return out + [self.f_const] if self.f_const.shape[1] else out

    def row_arrays(self) -> list[np.ndarray]:
        """Arrays with one row per member (first axis), permuted by `_arrange`."""
        out = [self.pl_dof, self.pl_val, self.pl_cnt, self.slack, self.f0_all]
        return out if self.f0 is self.f0_all else out + [self.f0]


class EnsembleIntegrator:
    """N runs of one catenary model (see module docstring and ENSEMBLE contract).

    Args:
        model: the built model (shared).
        dt: time step [s].
        statics: start state of each member (`static_state(...)`) or None (design state),
            about the model's design state.
        scheme, hht_alpha, slack_droppers, flush_interval: as `CatenaryIntegrator`.
        path: "auto" | "kernel" | "reference" (`pancat.kernels.kernel_path`).
        line_states: per member, a `pancat.catenary.line.MemberState` (a built line with
            this model's matrices: its constant nodal load and dropper preload offsets;
            its static state then includes the member's `u`) or None (the model's own
            line); kernel path only (ValueError on the reference path).
    """

    def __init__(self, model: CatenaryModel, dt: float, statics: Sequence[StaticState | None],
                 scheme: str = "newmark", hht_alpha: float = -0.05,
                 slack_droppers: bool | None = None, flush_interval: int = 100,
                 path: str = "auto", line_states: Sequence[Any] | None = None) -> None:
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        statics = list(statics)
        if not statics:
            raise ValueError("an ensemble needs at least one member (statics is empty)")
        self.model, self.dt, self.time_s = model, float(dt), 0.0
        self.n_members = N = len(statics)
        names = ["vertical"] + (["lateral"] if model.lateral is not None else [])
        self.planes = tuple(names)
        # only the names in self.planes are looked up ("lateral" only when it is not None)
        self._plane_models = cast(dict[str, PlaneModel],
                                  {"vertical": model.vertical, "lateral": model.lateral})
        x = model.geometry.station_x
        self.wire_x = x
        self._n_d = model.geometry.dropper_x.size
        use = model.spec.droppers.slack if slack_droppers is None else slack_droppers
        self._use_slack = bool(use and self._n_d)
        self.member_time_s = np.zeros(N)
        self.line_states = [None] * N if line_states is None else list(line_states)
        if len(self.line_states) != N:
            raise ValueError(f"{len(self.line_states)} line states for {N} members")
        self.path = kernel_path(path)
        if self.path == "kernel":
            try:
                self._build_kernel(statics, scheme, hht_alpha, flush_interval)
            except Exception as exc:  # a kernel that does not compile: reference instead
                if not _is_compile_error(exc):
                    raise
                kernel_failed("catenary.fe_step", exc)
                self.path = "reference"
        if self.path == "reference":
            if any(ls is not None for ls in self.line_states):
                raise ValueError("members on built lines over shared matrices need the "
                                 "kernel path (run them one by one on the reference path)")
            self._members = [ReferenceIntegrator(model, dt, scheme, hht_alpha, s, use,
                                                 flush_interval) for s in statics]
        self._views: dict[int, MemberView] = {}
        arm_station = model.geometry.support_station[model.arm_support]
        self.steady_arm_x = x[arm_station]

    # ---------------------------------------------------------------- set-up
    def _build_kernel(self, statics: Sequence[StaticState | None], scheme: str,
                      hht_alpha: float, flush_interval: int) -> None:
        model, N = self.model, self.n_members
        self.kplanes = {}
        for name in self.planes:
            p = self._plane_models[name]
            kp = KernelPlane(p.mass_band, p.stiffness_band, self.dt, model.rayleigh, scheme,
                             hht_alpha, N)
            for k, s in enumerate(statics):
                if s is not None:
                    kp.u[: kp.n, k] = s.u[name]
                    if kp.coef[kn.C_AL] != 0.0:  # HHT: the load before the start holds it
                        kp.fp[: kp.n, k] = p.stiffness @ s.u[name]
            self.kplanes[name] = kp
        self._init_line_states()
        self.slot = np.arange(N)
        self.running = N
        self._kp_list = list(self.kplanes.values())
        self._active_key: bytes | None = None
        self._all_active = True
        self.flush_interval = flush_interval  # the kernels flush in every step
        self._init_slack(statics)
        self._init_loads()
        self._init_readout()
        for kp in self.kplanes.values():  # compiles (or loads from the cache) every kernel
            kp.step(0)
        self._readout_check()

    def _init_line_states(self) -> None:
        """Constant nodal loads and dropper preloads of members on built lines."""
        kp, model, N = self.kplanes["vertical"], self.model, self.n_members
        f0 = np.tile(np.asarray(model.design.dropper_force_N, dtype=float), (N, 1))
        if any(ls is not None for ls in self.line_states):
            kp.f_const = np.zeros((kp.n + 1, N), order="F")
            for k, ls in enumerate(self.line_states):
                if ls is not None:
                    kp.f_const[: kp.n, k] = ls.f
                    kp.f[: kp.n, k] = ls.f  # the load with no distributed load set
                    f0[k] += ls.dropper_force_offset_N
        kp.f0_all = f0

    def _init_slack(self, statics: Sequence[StaticState | None]) -> None:
        kp, model = self.kplanes["vertical"], self.model
        self.slack_droppers = None
        if not self._use_slack:
            return
        mdof, cdof = self.dropper_dofs()
        st = kp.stepper
        sl = SlackDroppers(st.factor, mdof, cdof, model.design.dropper_force_N,
                           model.dropper_stiffness_N_per_m, st.s_k)
        self.slack_droppers = sl
        kp.mdof, kp.cdof = mdof.astype(np.int64), cdof.astype(np.int64)
        kp.k_d = np.ascontiguousarray(model.dropper_stiffness_N_per_m, dtype=float)
        kp.f0 = kp.f0_all
        kp.slack = np.zeros((self.n_members, mdof.size), dtype=bool)
        kp.q = np.zeros((self.n_members, mdof.size))
        for k, s in enumerate(statics):
            if s is not None:
                kp.slack[k] = s.slack
        windows = sl.windows
        lo = np.array([w[0] for w in windows], dtype=np.int64)
        hi = np.array([w[1] for w in windows], dtype=np.int64)
        self._win = (lo, hi, np.concatenate([[0], np.cumsum(hi - lo)]).astype(np.int64),
                     np.concatenate([w[2] for w in windows]))
        self._slack_weight = 1.0 + st.al
        nd = mdof.size
        self._lcp_work = np.zeros((2, nd))
        self._lcp_iwork = np.zeros((2, nd), dtype=np.int64)
        self._lcp_wss = np.zeros((nd, nd + 1))

    def dropper_dofs(self) -> tuple[np.ndarray, np.ndarray]:
        """Free vertical DOFs (messenger, contact) of each dropper, shape (n_d,) each."""
        st = self.model.geometry.dropper_station
        f = self.model.vertical.free_of_full
        return f[asm.full_dof(st, 1)], f[asm.full_dof(st, 0)]

    def _init_loads(self) -> None:
        n_s = self.wire_x.size
        self._dist: dict[str, list[Any]] = {}  # indptr, indices, data, q, dirty
        self._dist_rows = {}
        for name in self.planes:
            p = self._plane_models[name]
            indptr, indices, data = _stack_load_rows(p.load_matrix[0], p.load_matrix[1], n_s)
            q = np.zeros((2 * n_s, self.n_members), order="F")
            self._dist[name] = [indptr, indices, data, q, False]  # last: dirty
            self._dist_rows[name] = kn.padded_rows(indptr, indices, data)
        self._dirty: set[str] = set()  # planes whose distributed loads changed
        self.stencils = {}
        self._elem_dofs = {}
        for name in self.planes:
            for w in (0, 1):
                s = model_stencil(self.model, name, w)
                self.stencils[(name, w)] = s
                self._elem_dofs[(name, w)] = np.array(s.dofs, dtype=np.int64)

    def _init_readout(self) -> None:
        model = self.model
        x = self.wire_x
        self._read: dict[str, tuple[np.ndarray, np.ndarray, KernelPlane | None]] = {}
        lat = model_stencil(model, "lateral_design", 0)
        self._lateral_stencil = lat
        for name in ("vertical", "lateral"):
            if name in self.planes:
                s, n = self.stencils[(name, 0)], self.kplanes[name].n
                dofs = np.array(s.dofs, dtype=np.int64)
                dofs[dofs < 0] = n
                self._read[name] = (dofs, np.array(s.design), self.kplanes[name])
            else:
                self._read[name] = (np.zeros_like(self._read["vertical"][0]),
                                    np.array(lat.design), None)
        st = np.arange(x.size)
        self._wire_rows = {}
        for name in self.planes:
            p, n = self._plane_models[name], self.kplanes[name].n
            for wname, w in WIRES.items():
                rows = p.free_of_full[asm.full_dof(st, w)].astype(np.int64)
                rows[rows < 0] = n
                self._wire_rows[(name, wname)] = rows
        self._design = {}
        for wname, w in WIRES.items():
            self._design[("vertical", wname)] = model.vertical.design_full[asm.full_dof(st, w)]
            self._design[("lateral", wname)] = model.lateral_design_full[asm.full_dof(st, w)]
        arm = model.geometry.support_station[model.arm_support]
        rows = model.vertical.free_of_full[asm.full_dof(arm, 0)].astype(np.int64)
        rows[rows < 0] = self.kplanes["vertical"].n
        self._arm_rows = rows
        self._no_offset = np.zeros(0)

    def _readout_check(self) -> None:
        """Run the readout kernels once (compile / load them) on the start state."""
        N = self.n_members
        x = np.full((N, 1), self.wire_x[0])
        self.contact_wire(x, np.empty((N, 1, 6)))
        self.steady_arm_uplift(np.empty((N, self._arm_rows.size)))
        self.dropper_forces(np.empty((N, self._n_d)))
        self.set_contact_loads(x, np.zeros((N, 1)), None)
        kv = self.kplanes["vertical"]
        kn.distributed_nodal_rows(*self._dist_rows["vertical"], self._dist["vertical"][3],
                                  kv.f, 0, kv.f_const)
        kp = self.kplanes["vertical"]
        if self.slack_droppers is not None:
            kp.flags[:] = 0
            self._slack_lcp(kp, self.n_members)

    # ---------------------------------------------------------------- loads
    def set_contact_loads(self, x: np.ndarray, fz: np.ndarray, fy: np.ndarray | None) -> None:
        """Point forces [N] on the contact wire at x [m], each (N, P), replacing the last.

        A member/pantograph with fz = fy = 0 adds nothing (x may then be anything finite).
        """
        self.set_point_loads(x, fz, fy, "contact")

    def set_point_loads(self, x: np.ndarray, fz: np.ndarray, fy: np.ndarray | None = None,
                        wire: str = "contact") -> None:
        """As `set_contact_loads` on either wire ("contact" or "messenger")."""
        w = WIRES[wire]
        if fy is not None and "lateral" not in self.planes and np.any(fy):
            raise ValueError("lateral point loads need a model built with planes='both'")
        if self.path == "reference":
            self._reference_point_loads(x, fz, fy, wire)
            return
        x = np.asarray(x, dtype=float)
        self._fill_points("vertical", w, x, np.asarray(fz, dtype=float))
        if "lateral" in self.planes:
            if fy is None:
                self.kplanes["lateral"].pl_cnt[:] = 0
            else:
                self._fill_points("lateral", w, x, np.asarray(fy, dtype=float))

    def _fill_points(self, plane: str, wire: int, x: np.ndarray, f: np.ndarray) -> None:
        kp = self.kplanes[plane]
        kp.ensure_point_capacity(x.shape[1])
        bad = kn.point_load_entries(self.wire_x, x, f, self.slot, self.n_members,
                                    self._elem_dofs[(plane, wire)], kp.pl_dof, kp.pl_val,
                                    kp.pl_cnt)
        if bad >= 0:
            k, p = divmod(int(bad), x.shape[1])
            raise ValueError(f"x = {x[k, p]} m (member {k}, load {p}) is outside the line "
                             f"[{self.wire_x[0]}, {self.wire_x[-1]}] m")

    def _reference_point_loads(self, x: np.ndarray, fz: np.ndarray, fy: np.ndarray | None,
                               wire: str) -> None:
        for k, mem in enumerate(self._members):
            keep = [p for p in range(len(x[k]))
                    if fz[k][p] != 0.0 or (fy is not None and fy[k][p] != 0.0)]
            xs = [float(x[k][p]) for p in keep]
            mem.set_point_loads(xs, [float(fz[k][p]) for p in keep],
                                None if fy is None else [float(fy[k][p]) for p in keep], wire)

    def clear_point_loads(self) -> None:
        """Remove all point forces of all members."""
        if self.path == "reference":
            for mem in self._members:
                mem.clear_point_loads()
            return
        for kp in self.kplanes.values():
            kp.pl_cnt[:] = 0

    def set_distributed_loads(self, wire: str, qz: np.ndarray | None = None,
                              qy: np.ndarray | None = None) -> None:
        """Loads per length [N/m] at the stations, (N, n_s) each or None; they stay until set
        again (consistent nodal loads, linear between stations)."""
        if qy is not None and "lateral" not in self.planes and np.any(qy):
            raise ValueError("lateral loads need a model built with planes='both'")
        if self.path == "reference":
            for k, mem in enumerate(self._members):
                mem.set_distributed_loads(wire, None if qz is None else qz[k],
                                          None if qy is None else qy[k])
            return
        self._set_dist("vertical", WIRES[wire], qz)
        if "lateral" in self.planes:
            self._set_dist("lateral", WIRES[wire], qy)

    def _set_dist(self, plane: str, wire: int, q: np.ndarray | None) -> None:
        d = self._dist[plane]
        n_s = self.wire_x.size
        rows = d[3][wire * n_s:(wire + 1) * n_s]
        if q is None:
            rows.fill(0.0)
        else:
            rows[:, self.slot] = np.asarray(q, dtype=float).T
        d[4] = True
        self._dirty.add(plane)

    def wire_load_target(self, wire: str) -> tuple[Any, ...]:
        """Where a compiled load kernel reads the wire's velocity and writes its loads
        per length (`pancat.kernels.wind_loads.wire_loads_columns`), kernel path only:
        (v_lat, rows_lat, v_vert, rows_vert, slot, lateral, q_lat, q_vert, base).

        Call `distributed_loads_written` after writing (the nodal loads follow in the
        next step)."""
        w = WIRES[wire]
        base = w * self.wire_x.size
        kv, rv = self.kplanes["vertical"], self._wire_rows[("vertical", wire)]
        qv = self._dist["vertical"][3]
        if "lateral" in self.planes:
            kl, rl = self.kplanes["lateral"], self._wire_rows[("lateral", wire)]
            return kl.v, rl, kv.v, rv, self.slot, True, self._dist["lateral"][3], qv, base
        return kv.v, rv, kv.v, rv, self.slot, False, qv, qv, base

    def distributed_loads_written(self) -> None:
        """Loads per length were written through `wire_load_target`."""
        for name in self.planes:
            self._dist[name][4] = True
            self._dirty.add(name)

    def set_member_distributed_loads(self, k: int, wire: str, qz: np.ndarray | None,
                                     qy: np.ndarray | None) -> None:
        """Distributed loads of member k only, (n_s,) each or None (see
        `set_distributed_loads`)."""
        if self.path == "reference":
            self._members[k].set_distributed_loads(wire, qz, qy)
            return
        if qy is not None and "lateral" not in self.planes and np.any(qy):
            raise ValueError("lateral loads need a model built with planes='both'")
        n_s, col = self.wire_x.size, self.slot[k]
        for plane, q in (("vertical", qz), ("lateral", qy)):
            if plane not in self.planes:
                continue
            d = self._dist[plane]
            rows = d[3][WIRES[wire] * n_s:(WIRES[wire] + 1) * n_s, col]
            if q is None:
                rows.fill(0.0)
            else:
                rows[:] = q
            d[4] = True
            self._dirty.add(plane)

    # ---------------------------------------------------------------- step
    def step(self, active: np.ndarray | None = None) -> None:
        """Advance the active members (all if None) by dt; the others stay frozen."""
        if self.path == "reference":
            for k, mem in enumerate(self._members):
                if active is None or active[k]:
                    mem.step()
            self._advance_time(active)
            return
        if active is not None:
            if not isinstance(active, np.ndarray) or active.dtype != bool:
                active = np.asarray(active, dtype=bool)
            key = active.tobytes()  # the arrangement is redone only when the set changes
            if key != self._active_key:
                self._arrange(active)
                self._active_key = key
                self._all_active = bool(active.all())
            all_active = self._all_active
        else:
            if self.running != self.n_members:
                self._arrange(None)
            self._active_key, all_active = None, True
        m = self.running
        if self._dirty:
            self.update_distributed_loads()
        for kp in self._kp_list:
            if kp.step(m):
                self._slack_lcp(kp, m)
        self.time_s += self.dt
        if all_active:
            self.member_time_s += self.dt
        else:
            np.add(self.member_time_s, self.dt, out=self.member_time_s, where=active)

    def update_distributed_loads(self) -> None:
        """Nodal loads of the distributed loads set since the last step (all members)."""
        for name in tuple(self._dirty):
            self._nodal(name)

    def _nodal(self, name: str) -> None:
        d = self._dist[name]
        cols, coef = self._dist_rows[name]
        kp = self.kplanes[name]
        kn.distributed_nodal_rows(cols, coef, d[3], kp.f, self.n_members, kp.f_const)
        d[4] = False
        self._dirty.discard(name)

    def _advance_time(self, active: np.ndarray | None) -> None:
        self.time_s += self.dt
        if active is None:
            self.member_time_s += self.dt
        else:
            np.add(self.member_time_s, self.dt, out=self.member_time_s, where=active)

    def _arrange(self, active: np.ndarray | None) -> None:
        """Put the active members in the first columns (frozen ones after them)."""
        if active is None:
            want = self.n_members
            if self.running == want:
                return
            active = np.ones(self.n_members, dtype=bool)
        else:
            active = np.asarray(active, dtype=bool)
            want = int(active.sum())
            if want == self.running and bool(np.all(self.slot[active] < want)):
                return
        order = np.concatenate([np.flatnonzero(active), np.flatnonzero(~active)])
        old_col = self.slot[order]          # old column of each new column
        for kp in self.kplanes.values():
            for arr in kp.column_arrays():
                arr[:] = arr[:, old_col]
            for arr in kp.row_arrays():
                arr[:] = arr[old_col]
        for d in self._dist.values():
            d[3][:] = d[3][:, old_col]
        self.slot[order] = np.arange(self.n_members)
        self.running = want

    def _slack_lcp(self, kp: KernelPlane, m: int) -> None:
        sl = self.slack_droppers
        assert sl is not None  # called only with slack droppers on
        lo, hi, off, z = self._win
        done = kn.slack_droppers_step(
            kp.flags, m, kp.q, kp.slack, sl.g, sl.sk, sl._tol, _MAX_ACTIVE_SET_ITER,
            self._slack_weight, kp.coef[kn.C_A0], kp.stepper.cu, kp.coef[kn.C_AL] != 0.0,
            lo, hi, off, z, kp.mdof, kp.cdof, kp.u, kp.v, kp.a, kp.fp, self._lcp_work,
            self._lcp_iwork, self._lcp_wss)
        if done < 0:
            raise ModelError("slack droppers: complementarity pivoting did not terminate")

    # ---------------------------------------------------------------- readout
    def contact_wire(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Contact-wire kinematics at x (N, P) into out (N, P, 6): z, y (incl. stagger),
        dz/dt, dy/dt, dz/dx, dy/dx, as `CatenaryIntegrator.read_contact_wire`."""
        if self.path == "reference":
            for k, mem in enumerate(self._members):
                for p in range(x.shape[1]):
                    out[k, p] = mem.contact_wire_at(float(x[k, p]))
            return out
        dv, gv, kv = self._read["vertical"]
        dl, gl, kl = self._read["lateral"]
        assert kv is not None  # the vertical plane always has a kernel plane
        lat = kl is not None
        ul, vl = (kl.u, kl.v) if kl is not None else (kv.u, kv.v)
        bad = kn.contact_readout(self.wire_x, x, self.slot, dv, gv, kv.u, kv.v, lat, dl, gl,
                                 ul, vl, out)
        if bad >= 0:
            k, p = divmod(int(bad), x.shape[1])
            raise ValueError(f"x = {x[k, p]} m (member {k}, pantograph {p}) is outside the "
                             f"line [{self.wire_x[0]}, {self.wire_x[-1]}] m")
        return out

    def contact_pass_arrays(self, n_p: int) -> tuple[list[np.ndarray], bool, bool]:
        """What `pancat.kernels.contact_pass` reads and writes of this integrator (kernel
        path), for `n_p` pantographs per member, in its slot order from `S_WIRE_X` to
        `S_ARM_OFFSET`: stations, member columns, the read-out's DOFs, design and state per
        plane, the contact wire's element DOFs and point-load buffers per plane, the steady
        arms' rows and offset. With the lateral-read-out flag and the lateral-plane flag.

        The arrays stay in place for the integrator's life, except the point-load buffers,
        made large enough here (`ensure_point_capacity`); `contact_pass_current` says
        whether they are still the bound ones.
        """
        if self.path != "kernel":
            raise ValueError("the fused contact pass needs the kernel path")
        dv, gv, kv = self._read["vertical"]
        dl, gl, kl = self._read["lateral"]
        assert kv is not None  # the vertical plane always has a kernel plane
        lat = kl is not None
        ul, vl = (kl.u, kl.v) if kl is not None else (kv.u, kv.v)
        kv.ensure_point_capacity(n_p)
        kpl = self.kplanes.get("lateral")
        if kpl is not None:
            kpl.ensure_point_capacity(n_p)
        pl = kpl if kpl is not None else kv  # bound but not written without the plane
        w = WIRES["contact"]
        edofs_l = self._elem_dofs[("lateral", w)] if kpl is not None else \
            self._elem_dofs[("vertical", w)]
        arrays = [self.wire_x, self.slot, dv, gv, kv.u, kv.v, dl, gl, ul, vl,
                  self._elem_dofs[("vertical", w)], kv.pl_dof, kv.pl_val, kv.pl_cnt,
                  edofs_l, pl.pl_dof, pl.pl_val, pl.pl_cnt, self._arm_rows, self._no_offset]
        return arrays, lat, kpl is not None

    def contact_pass_current(self, bound: Sequence[np.ndarray]) -> bool:
        """True when the point-load buffers in `bound` (from `contact_pass_arrays`) are
        still this integrator's (not reallocated by a later `ensure_point_capacity`)."""
        kv = self.kplanes["vertical"]
        kpl = self.kplanes.get("lateral", kv)
        return bound[11] is kv.pl_dof and bound[15] is kpl.pl_dof

    def wire_state(self, wire: str, y: np.ndarray, z: np.ndarray, dy_dt: np.ndarray,
                   dz_dt: np.ndarray) -> None:
        """Absolute y, z [m] and rates [m/s] of a wire's nodes per member, (N, n_s) each."""
        if self.path == "reference":
            for k, mem in enumerate(self._members):
                mem.wire_state(wire, y[k], z[k], dy_dt[k], dz_dt[k])
            return
        for plane, pos, vel in (("vertical", z, dz_dt), ("lateral", y, dy_dt)):
            design = self._design[(plane, wire)]
            if plane not in self.planes:
                pos[:] = design
                vel.fill(0.0)
                continue
            kp, rows = self.kplanes[plane], self._wire_rows[(plane, wire)]
            kn.gather_rows(kp.u, rows, self.slot, design, pos)
            kn.gather_rows(kp.v, rows, self.slot, self._no_offset, vel)

    def steady_arm_uplift(self, out: np.ndarray) -> np.ndarray:
        """Vertical displacement of the contact wire at each steady arm [m], (N, n_arms)."""
        if self.path == "reference":
            for k, mem in enumerate(self._members):
                mem.steady_arm_uplift(out[k])
            return out
        kn.gather_rows(self.kplanes["vertical"].u, self._arm_rows, self.slot, self._no_offset,
                       out)
        return out

    def dropper_forces(self, out: np.ndarray) -> np.ndarray:
        """Dropper forces [N] per member, (N, n_d): taut value, 0 when slack."""
        if self.path == "reference":
            for k, mem in enumerate(self._members):
                mem.dropper_forces(out[k])
            return out
        self._dropper_forces(out, self.slot)
        return out

    def _dropper_forces(self, out: np.ndarray, slot: np.ndarray) -> None:
        kp, model = self.kplanes["vertical"], self.model
        mdof, cdof = kp.mdof, kp.cdof
        if self.slack_droppers is None:
            md, cd = self.dropper_dofs()
            mdof, cdof = md.astype(np.int64), cd.astype(np.int64)
        slack = kp.slack if self.slack_droppers is not None else np.zeros((1, 0), dtype=bool)
        kn.dropper_forces(kp.u, kp.v, slot, mdof, cdof, model.dropper_stiffness_N_per_m,
                          kp.f0_all, model.rayleigh[1], slack, self.slack_droppers is not None,
                          out)

    def member(self, k: int) -> MemberView | ReferenceIntegrator:
        """Read-only view of member k with `CatenaryIntegrator`'s readout API."""
        if not 0 <= k < self.n_members:
            raise IndexError(f"member {k} of an ensemble of {self.n_members}")
        if self.path == "reference":
            return self._members[k]
        if k not in self._views:
            self._views[k] = MemberView(self, k)
        return self._views[k]


def _stack_load_rows(contact: Any, messenger: Any, n_s: int
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One CSR (n, 2 n_s) of both wires' load matrices (columns: contact then messenger;
    per row the contact wire's entries first, each wire's in its CSR order)."""
    import scipy.sparse as sp
    c, m = sp.csr_matrix(contact), sp.csr_matrix(messenger)
    cnt_c, cnt_m = np.diff(c.indptr), np.diff(m.indptr)
    indptr = np.concatenate([[0], np.cumsum(cnt_c + cnt_m)]).astype(np.int64)
    # position of every entry in the stacked rows: contact entries of row i from indptr[i],
    # messenger entries after them
    rows_c = np.repeat(np.arange(cnt_c.size), cnt_c)
    rows_m = np.repeat(np.arange(cnt_m.size), cnt_m)
    pos_c = indptr[rows_c] + (np.arange(rows_c.size) - c.indptr[rows_c])
    pos_m = indptr[rows_m] + cnt_c[rows_m] + (np.arange(rows_m.size) - m.indptr[rows_m])
    indices = np.empty(indptr[-1], dtype=np.int64)
    data = np.empty(indptr[-1])
    indices[pos_c], data[pos_c] = c.indices, c.data
    indices[pos_m], data[pos_m] = m.indices.astype(np.int64) + n_s, m.data
    return indptr, indices, data


def _is_compile_error(exc: BaseException) -> bool:
    """True for numba's typing/lowering errors (a kernel that cannot compile here)."""
    try:
        from numba.core.errors import NumbaError
    except ImportError:  # pragma: no cover
        return False
    return isinstance(exc, NumbaError)
