"""Wind of every member of an ensemble, as array operations over the members.

    wind = make_ensemble_wind(scenarios, model, pantographs_per_member, fields=None)
    static_start(..., wire_loads=wind.static_wire_loads[k], uplift_N=wind.static_uplift_N[k])
    loop, each step: wind.on_pantographs(t_n, base_x, xfrc) after mj_step1
                     wind.on_catenary(t_n+1, cat, active) before the FE step
                     wind.wind_seen(t_n, out)

Each member's wind is built exactly as a single run's (`wind_coupling.WindCoupling`: its
seeded field, node interpolation weights, wire laws, pantograph wrench tables), then
stacked over the members so that the per-step work is a few compiled loops over all of
them (`pancat.kernels.wind_loads`): node wind, drag/lift with the wires' own velocity
(the aerodynamic damping, explicit: the integrator's factor never sees it, so members at
different wind speeds share one factor), pantograph wrenches interpolated in time. The
update rate is today's (`wind_catenary.UPDATE_INTERVAL_S`, loads held in between), so an
ensemble of one gives the loads and wrenches of `make_wind_hooks` bit for bit.

Members without wind (or with a part switched off) get nothing: their rows are zero.

`on_pantographs` WRITES the rows of the loaded bodies of `xfrc[k][p]` (other rows are
left as they are). With xfrc=None (default) these are each pantograph's `ext_wrench` (the
wind's own buffer), and `sync=True` (default) then calls its `sync_wrenches`, which writes
`MjData.xfrc_applied` = wind + inertial + contact, as the single run does. A loop that
passes `MjData.xfrc_applied` rows instead adds the contact wrench after this call.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from pancat.coupling.wind_catenary import WIRES, update_steps
from pancat.coupling.wind_coupling import WindCoupling
from pancat.kernels import kernel_path
from pancat.kernels import wind_loads as kern
from pancat.kernels.table import address

if TYPE_CHECKING:
    from pancat.catenary.model import CatenaryModel
    from pancat.config import Scenario
    from wind import WindField


class EnsembleWind:
    """Wind loads of all members of an ensemble; members without wind get nothing.

    Attributes:
        static_wire_loads: per member, {wire: (q_z, q_y)} [N/m] or None (as
            `LoopHooks.static_wire_loads`).
        static_uplift_N: per member, the mean aerodynamic uplift [N] of each pantograph,
            or None.
        couplings: per member, its `WindCoupling` or None (no wind).
        path: "kernel" (compiled loops) or "reference" (the single-run objects per member).
        n_members: N; n_pantographs: P (per member, the same for all).
    """

    def __init__(self, couplings: Sequence[WindCoupling | None], n_stations: int,
                 n_pantographs: int, update_every: int,
                 pantographs: Sequence[Sequence[Any]] | None = None,
                 path: str = "auto") -> None:
        self.couplings = list(couplings)
        self.n_members, self.n_pantographs = len(self.couplings), int(n_pantographs)
        self.update_every = int(update_every)
        self.path = kernel_path(path)
        self._pantographs = pantographs  # per member, list of Pantograph (for sync)
        self.static_wire_loads = [None if c is None else c.static_wire_loads()
                                  for c in self.couplings]
        self.static_uplift_N = [None if c is None else c.static_uplift_N()
                                for c in self.couplings]
        n, n_s = self.n_members, int(n_stations)
        self.on_wires = np.array([c is not None and c.catenary is not None
                                  for c in self.couplings])
        self._calls = 0
        self._posed = False
        # catenary: stacked fields and weights
        self._wind_y, self._wind_z = np.zeros((n, n_s)), np.zeros((n, n_s))
        self._pos_y, self._pos_z = np.zeros((n, n_s)), np.zeros((n, n_s))
        self._vel_y, self._vel_z = np.zeros((n, n_s)), np.zeros((n, n_s))
        self._q = {w: (np.zeros((n, n_s)), np.zeros((n, n_s))) for w in WIRES}  # (q_y, q_z)
        self._any_wires = bool(self.on_wires.any())
        if self._any_wires:
            self._stack_catenary(n_s)
        self._stack_pantographs()
        self._stack_seen()

    # ---------------------------------------------------------------- building
    def _stack_catenary(self, n_s: int) -> None:
        members = [c.catenary for c in self.couplings if c is not None and c.catenary]
        first = members[0]
        lat, vert, nt, dt, left, right, weight, hrd = [], [], [], [], [], [], [], []
        n_sec = max(cw.field.x_m.size for cw in members)
        for c, on in zip(self.couplings, self.on_wires, strict=True):
            if not on:
                lat.append(np.zeros((1, n_sec)))
                vert.append(np.zeros((1, n_sec)))
                nt.append(1)
                dt.append(1.0)
                left.append(np.zeros(n_s, dtype=np.intp))
                right.append(np.zeros(n_s, dtype=np.intp))
                weight.append(np.zeros(n_s))
                hrd.append({w: np.zeros(n_s) for w in WIRES})
                continue
            assert c is not None and c.catenary is not None  # on_wires says so
            cw = c.catenary
            nw = cw.node_wind
            lat.append(_pad_columns(nw._lateral, n_sec))
            vert.append(_pad_columns(nw._vertical, n_sec))
            nt.append(nw._n_t)
            dt.append(nw._dt)
            left.append(nw._left)
            right.append(nw._right)
            weight.append(nw._weight)
            hrd.append({w: cw.loads[w].half_rho_d for w in WIRES})
            for w in WIRES:  # the laws' coefficients come from the shared model
                if not (np.array_equal(cw.loads[w].drag, first.loads[w].drag)
                        and np.array_equal(cw.loads[w].lift, first.loads[w].lift)):
                    raise ValueError("ensemble members need the same wire coefficients")
        self._lat, self._nt = kern.stack_padded(lat)
        self._vert, _ = kern.stack_padded(vert)
        self._dt = np.array(dt, dtype=float)
        self._t_end = np.array([(m - 1) * d for m, d in zip(nt, dt, strict=True)])
        # below this time no member's field has ended (the per-step check is skipped)
        self._t_end_min = float(np.min(self._t_end[self.on_wires])) * (1.0 + 1e-12)
        self._left, self._right = np.array(left), np.array(right)
        self._weight = np.array(weight)
        self._drag = {w: first.loads[w].drag for w in WIRES}
        self._lift = {w: first.loads[w].lift for w in WIRES}
        self._hrd = {w: np.array([h[w] for h in hrd]) for w in WIRES}
        self._row = np.empty(n_sec)
        self._wire_velocity = all(c.catenary.wire_velocity for c in self.couplings
                                  if c is not None and c.catenary is not None)

    def _stack_pantographs(self) -> None:
        """Index the wrench tables (stacked at the first `on_pantographs`: poses)."""
        self._tables = []  # (member, pantograph, PantographWind)
        for k, c in enumerate(self.couplings):
            if c is None:
                continue
            for p, table in enumerate(c.pantographs):
                if table is not None:
                    self._tables.append((k, p, table))

    def _pose_tables(self) -> None:
        for _, _, table in self._tables:
            table.set_pose()
        self._posed = True
        if not self._tables:
            return
        tabs = [tb for _, _, tb in self._tables]
        shapes = {tb.body_wrench.shape[1:] for tb in tabs}
        self._w_tables: np.ndarray | None
        if len(shapes) == 1:
            self._w_tables, self._w_nt = kern.stack_padded([tb.body_wrench for tb in tabs])
            self._w_times, _ = kern.stack_padded([tb.times_s for tb in tabs])
            self._w_t0 = np.array([tb.times_s[0] for tb in tabs])
            self._w_step = np.array([tb._step for tb in tabs])
            self._w_uniform = np.array([tb._uniform for tb in tabs])
            self._w_out = np.empty((len(tabs), *shapes.pop()))
            self._w_active = np.ones(len(tabs), dtype=bool)
            self._bind_wrenches(tabs)
        else:  # pantographs with different loaded bodies: one table at a time
            self._w_tables = None

    def _bind_wrenches(self, tabs: list[Any]) -> None:
        """The pantographs' wrench buffers for `kern.pantograph_wrenches` (one call for
        every table: rows, external wrench, `sync_wrenches`), or None when a table's
        rows are not (r, 6) wrenches."""
        self._w_bind: tuple[np.ndarray, ...] | None = None
        if self._w_out.shape[2] != 6:
            return
        pantos = [tb.panto for tb in tabs]
        self._w_bodies = np.array([tb.body_ids for tb in tabs], dtype=np.int64)
        self._w_keep = [(p.ext_wrench, p.inertial_wrench, p.data.xfrc_applied,
                         p._strip_sum, p._contact) for p in pantos]  # kept alive
        ptr = np.array([[address(a) for a in arrays] for arrays in self._w_keep],
                       dtype=np.int64)
        strip = np.array([p.strip_id for p in pantos], dtype=np.int64)
        nbody = np.array([p.model.nbody for p in pantos], dtype=np.int64)
        self._w_bind = (self._w_bodies, ptr, strip, nbody)

    def _stack_seen(self) -> None:
        rows, times, self._seen_index = [], [], []
        for k, c in enumerate(self.couplings):
            if c is None:
                continue
            for p, seen in enumerate(c.seen_ms):
                rows.append(np.ascontiguousarray(seen[:, 1]))
                times.append(c.field.t_s)
                self._seen_index.append((k, p))
        if rows:
            self._seen_fp, self._seen_n = kern.stack_padded(rows)
            self._seen_xp, _ = kern.stack_padded(times)
            self._seen_out = np.empty(len(rows))

    # ---------------------------------------------------------------- per step
    def on_catenary(self, t_s: float, cat: Any, active: np.ndarray | None = None) -> None:
        """Set the wire loads of time t_s [s] on an ensemble integrator (every member).

        Recomputed every `update_every` calls (held in between, as a single run);
        `cat.wire_state(wire, y, z, dy_dt, dz_dt)` gives the wires' velocity (N, n_s),
        `cat.set_distributed_loads(wire, qz, qy)` takes the loads per length (N, n_s).
        """
        self._calls += 1
        if not self._any_wires or (self._calls - 1) % self.update_every:
            return
        act = self.on_wires if active is None else (self.on_wires & np.asarray(active, bool))
        if t_s > self._t_end_min:  # some field may end before t_s
            late = act & (t_s > self._t_end * (1.0 + 1e-12) + 1e-9)
            if late.any():
                k = int(np.flatnonzero(late)[0])
                raise ValueError(f"t = {t_s} s is outside the wind field of member {k} "
                                 f"(0..{self._t_end[k]} s)")
        lateral = "lateral" in _planes(cat)
        if self.path == "reference":
            self._catenary_reference(t_s, cat, act, lateral)
            return
        kern.node_wind(t_s, act, self._lat, self._vert, self._nt, self._dt, self._left,
                       self._right, self._weight, self._wind_y, self._wind_z, self._row)
        target = getattr(cat, "wire_load_target", None)
        if target is not None and getattr(cat, "path", None) == "kernel":
            # velocities read and loads written in the integrator's own arrays, one call
            for wire in WIRES:
                qy, qz = self._q[wire]
                into = target(wire)
                kern.wire_loads_columns(act, self._wind_y, self._wind_z, *into[:6],
                                        self._wire_velocity, self._drag[wire],
                                        self._lift[wire], self._hrd[wire], qy, qz, *into[6:])
            cat.distributed_loads_written()
            return
        for wire in WIRES:
            if self._wire_velocity:
                cat.wire_state(wire, self._pos_y, self._pos_z, self._vel_y, self._vel_z)
            qy, qz = self._q[wire]
            kern.wire_loads(act, self._wind_y, self._wind_z, self._vel_y, self._vel_z,
                            self._drag[wire], self._lift[wire], self._hrd[wire], qy, qz)
            cat.set_distributed_loads(wire, qz=qz, qy=qy if lateral else None)

    def _catenary_reference(self, t_s: float, cat: Any, act: np.ndarray,
                            lateral: bool) -> None:
        """Reference path: each member's own `NodeWind` and `WireLoads` (NumPy)."""
        for k in np.flatnonzero(act):
            c = self.couplings[k]
            assert c is not None and c.catenary is not None  # act: members with wire wind
            c.catenary.node_wind(t_s, self._wind_y[k], self._wind_z[k])
        for wire in WIRES:
            if self._wire_velocity:
                cat.wire_state(wire, self._pos_y, self._pos_z, self._vel_y, self._vel_z)
            qy, qz = self._q[wire]
            for k in np.flatnonzero(act):
                c = self.couplings[k]
                assert c is not None and c.catenary is not None  # as above
                c.catenary.loads[wire](
                    self._wind_y[k], self._wind_z[k], self._vel_y[k], self._vel_z[k],
                    qy[k], qz[k])
            cat.set_distributed_loads(wire, qz=qz, qy=qy if lateral else None)

    def on_pantographs(self, t_s: float, base_x: np.ndarray | None = None,
                       xfrc: np.ndarray | None = None,
                       sync: bool = True) -> None:
        """Write every member's aerodynamic wrenches of time t_s [s].

        Args:
            base_x: (N, P) base positions [m] (unused: the tables follow x0 + V t).
            xfrc: ``xfrc[k][p]``, the (nbody, 6) buffer of member k, pantograph p (see the
                module docstring); None: each pantograph's `ext_wrench`.
            sync: call `sync_wrenches` of the pantographs (when known) afterwards.
        The poses of the first call set the lever arms (as a single run).
        """
        if not self._posed:
            self._pose_tables()
        if not self._tables:
            return
        if (self._w_tables is not None and self.path == "kernel" and xfrc is None and sync
                and self._w_bind is not None):
            # rows, external wrenches and sync_wrenches of every pantograph in one call
            kern.pantograph_wrenches(t_s, self._w_active, self._w_t0, self._w_step,
                                     self._w_nt, self._w_times, self._w_uniform,
                                     self._w_tables, self._w_out, *self._w_bind)
            return
        if self._w_tables is not None and self.path == "kernel":
            kern.table_rows(t_s, self._w_active, self._w_t0, self._w_step, self._w_nt,
                            self._w_times, self._w_uniform, self._w_tables, self._w_out)
            rows = self._w_out
        else:
            rows = None
        for m, (k, p, table) in enumerate(self._tables):
            buf = table.panto.ext_wrench if xfrc is None else xfrc[k][p]
            if rows is None:
                table.apply(t_s)  # reference: the single run's own object
                if buf is not table.panto.ext_wrench:
                    buf[table.body_ids] = table.panto.ext_wrench[table.body_ids]
                continue
            buf[table.body_ids] = rows[m]
            if sync and buf is table.panto.ext_wrench:
                table.panto.sync_wrenches()

    def wind_seen(self, t_s: float, out: np.ndarray) -> np.ndarray:
        """Lateral wind [m/s] at each member's pantographs at t_s [s] into out (N, P)."""
        out.fill(0.0)
        if not self._seen_index:
            return out
        kern.interp_rows(float(t_s), self._seen_xp, self._seen_fp, self._seen_n,
                         self._seen_out)
        for m, (k, p) in enumerate(self._seen_index):
            out[k, p] = self._seen_out[m]
        return out


def make_ensemble_wind(scenarios: Sequence[Scenario], model: CatenaryModel,
                       pantographs_per_member: Sequence[Sequence[Any]],
                       fields: Sequence[WindField | None] | None = None,
                       path: str = "auto") -> EnsembleWind:
    """The `EnsembleWind` of the scenarios' [wind] sections (members without wind: None).

    Args:
        scenarios: the members' validated `Scenario`s (shared catenary model and dt).
        model: the shared built `CatenaryModel`.
        pantographs_per_member: per member, its pantographs (`CoupledPantograph`s or
            `Pantograph`s, leading first), assembled at the start pose.
        fields: per member a `wind.WindField` to reuse, or None (generated).
        path: "auto" | "kernel" | "reference" (`pancat.kernels.kernel_path`).
    """
    fields = list(fields) if fields is not None else [None] * len(scenarios)
    if len(fields) != len(scenarios) or len(pantographs_per_member) != len(scenarios):
        raise ValueError("one field and one pantograph list per scenario")
    dts = {s.run.dt_s for s in scenarios}
    if len(dts) != 1:
        raise ValueError("ensemble members need the same time step")
    n_p = {len(p) for p in pantographs_per_member}
    if len(n_p) != 1:
        raise ValueError("ensemble members need the same number of pantographs")
    every = update_steps(next(iter(dts)))
    couplings: list[WindCoupling | None] = []
    pantos = []
    for scenario, pans, field in zip(scenarios, pantographs_per_member, fields, strict=True):
        pl = [getattr(p, "panto", p) for p in pans]
        pantos.append(pl)
        if not scenario.wind.any_on:
            couplings.append(None)
            continue
        couplings.append(WindCoupling.from_scenario(scenario, model, pl, field=field,
                                                    update_every=every))
    return EnsembleWind(couplings, model.geometry.station_x.size, n_p.pop(), every, pantos,
                        path=path)


def _planes(cat: Any) -> tuple[str, ...]:
    planes = getattr(cat, "planes", None)
    if planes is None:
        planes = getattr(cat, "distributed", {})
    return tuple(planes)


def _pad_columns(series: np.ndarray, n: int) -> np.ndarray:
    if series.shape[1] == n:
        return series
    out = np.zeros((series.shape[0], n))
    out[:, : series.shape[1]] = series
    return out
