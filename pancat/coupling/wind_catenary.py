"""Wind on the catenary: the turbulent field turned into FE loads on both wires, per step.

Per step (`CatenaryWind.apply`), for each wire (contact, messenger) at the mesh stations:

1. the wind velocity normal to the wire, lateral v_y = (U + u) sin(beta) and vertical
   v_z = w, from the seeded field (`wind.NodeWind`: linear in time between the field's
   samples and in x between its sections; both wires share the stations and the wind);
2. the wire's own velocity (dy/dt, dz/dt) from the running integrator, so the loads see
   the relative flow (aerodynamic damping);
3. drag and lift per unit length (`wind.WireLoads`, Eq. 4-5, out= arrays) with the wire's
   diameter and drag coefficient from the catenary file, C_L = 0 by default (round wire,
   `wind.wire_loads`);
4. consistent Hermite nodal loads by the integrator's precomputed load matrix, one sparse
   product per wire and plane (`CatenaryIntegrator.set_distributed_loads`; a vertical-only
   model takes the vertical loads alone).

No temporaries: every array is allocated once. The messenger (1.4 m higher) sees the same
wind as the contact wire: the field has no height profile (documented choice).

`mean_wire_loads` gives the loads of the steady mean wind on still wires, to put into the
catenary's static state before the run (`pancat.catenary.static_state(model,
wire_loads=...)`): mean lateral deflection and, with C_L != 0, mean lift. It is the same
law as the per-step loads with u = w = 0 and a still wire, so a run without turbulence
starts exactly at rest. With turbulence the time mean of the drag is slightly larger
(E[(U + u)^2] = U^2 (1 + I_u^2), +2.3 % at I_u = 0.15): the run starts a little off its
mean state; `initial_wire_loads` (the loads at t = 0 on still wires) is the alternative
start that removes the initial jump of the quasi-static part.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from pancat.kernels import kernel_path
from pancat.kernels import wind_loads as kern
from wind import NodeWind, WindField, WireLoads

if TYPE_CHECKING:
    from pancat.catenary.model import CatenaryModel
    from pancat.catenary.spec import Wire
    from wind import WindParams

WireLoadPair = tuple[np.ndarray, np.ndarray]
"""(q_z, q_y) [N/m] of one wire at the stations, (n_s,) each."""

WIRES = ("contact", "messenger")
UPDATE_INTERVAL_S = 2e-3
"""Default interval between recomputations of the wire loads in coupled runs [s]: 1/5 of
the field's 0.01 s sampling; the loads are held in between (4 steps at dt = 5e-4 s).
Against every step it changes Fm by < 0.01 N and sigma by < 0.1 % on Pombo (b)
(tests/test_windcoupling_pombo.py, benchmarks/bench_windcoupling.py) and saves ~75 % of
the wind's per-step cost."""


def update_steps(dt_s: float, interval_s: float = UPDATE_INTERVAL_S) -> int:
    """Steps between load updates for a step dt_s [s] (>= 1)."""
    return max(1, int(round(interval_s / dt_s)))


class CatenaryWind:
    """Per-step wind loads on the wires of a running `CatenaryIntegrator`.

    Args:
        field: the generated wind field; its sections cover the catenary's stations.
        model: the built `CatenaryModel` (its stations, wire diameters, drag coefficients).
        lift_coefficient: C_L of both wires [-] (default 0: round wires).
        wire_velocity: include the wires' velocity in the relative flow (aerodynamic
            damping); False gives loads of the wind alone.
        update_every: recompute the loads every this many calls of `apply` (1: every
            step); the loads in between stay as last set.
        path: "auto" | "kernel" | "reference": node wind and wire loads by the compiled
            loops of `pancat.kernels.wind_loads` (bit-identical) or by `wind.NodeWind` and
            `wind.WireLoads` (NumPy). `path` says what runs.
    """

    def __init__(self, field: WindField, model: CatenaryModel, lift_coefficient: float = 0.0,
                 wire_velocity: bool = True, update_every: int = 1,
                 path: str = "auto") -> None:
        if update_every < 1:
            raise ValueError(f"update_every must be >= 1, got {update_every}")
        x = model.geometry.station_x
        n = x.size
        self.field, self.model = field, model
        self.node_wind = NodeWind(field, x)
        rho = field.params.air_density_kg_m3
        self.loads = {w: WireLoads(n, _wire(model, w).drag_coefficient, lift_coefficient,
                                   _wire(model, w).diameter_m, rho) for w in WIRES}
        self.wire_velocity, self.update_every = bool(wire_velocity), int(update_every)
        self._wind_y, self._wind_z = np.empty(n), np.empty(n)
        self._pos_y, self._pos_z = np.empty(n), np.empty(n)
        self._vel_y, self._vel_z = np.zeros(n), np.zeros(n)
        self._q = {w: (np.zeros(n), np.zeros(n)) for w in WIRES}  # (q_y, q_z) [N/m]
        self._calls = 0
        self.path = kernel_path(path)
        if self.path == "kernel":  # the kernels' (1, ...) views of the same buffers
            nw = self.node_wind
            self._k = (np.ones(1, dtype=bool), nw._lateral[None], nw._vertical[None],
                       np.array([nw._n_t]), np.array([nw._dt]), nw._left[None],
                       nw._right[None], nw._weight[None], self._wind_y[None],
                       self._wind_z[None], np.empty(field.x_m.size))
            self._k_hrd = {w: self.loads[w].half_rho_d[None] for w in WIRES}
            self._k_q = {w: (q[0][None], q[1][None]) for w, q in self._q.items()}
            self._k_vel = (self._vel_y[None], self._vel_z[None])

    def apply(self, cat: Any, t_s: float) -> None:
        """Set the wind loads of time t_s [s] on `cat` (a `CatenaryIntegrator`).

        Through `cat.set_distributed_loads` (a copy into the integrator's buffers; the
        integrator turns them into nodal loads once per plane in its next step).
        """
        self._calls += 1
        if (self._calls - 1) % self.update_every:
            return
        lateral = "lateral" in cat.distributed
        if self.path == "kernel":
            self._apply_kernel(cat, t_s, lateral)
            return
        self.node_wind(t_s, self._wind_y, self._wind_z)
        for wire in WIRES:
            if self.wire_velocity:
                cat.wire_state(wire, self._pos_y, self._pos_z, self._vel_y, self._vel_z)
            qy, qz = self._q[wire]
            self.loads[wire](self._wind_y, self._wind_z, self._vel_y, self._vel_z, qy, qz)
            cat.set_distributed_loads(wire, qz=qz, qy=qy if lateral else None)

    def _apply_kernel(self, cat: Any, t_s: float, lateral: bool) -> None:
        nw = self.node_wind
        if not -1e-9 <= t_s / nw._dt <= nw._n_t - 1 + 1e-9:
            raise ValueError(f"t = {t_s} s is outside the wind field "
                             f"(0..{nw._dt * (nw._n_t - 1)} s)")
        kern.node_wind(t_s, *self._k)
        one, wy, wz = self._k[0], self._k[8], self._k[9]
        turned = getattr(nw, "factor", None)  # wind turned by a curved track (track_wind)
        if turned is not None:
            wy *= turned
        vy, vz = self._k_vel
        for wire in WIRES:
            if self.wire_velocity:
                cat.wire_state(wire, self._pos_y, self._pos_z, self._vel_y, self._vel_z)
            law = self.loads[wire]
            qy, qz = self._k_q[wire]
            kern.wire_loads(one, wy, wz, vy, vz, law.drag, law.lift, self._k_hrd[wire], qy, qz)
            q_y, q_z = self._q[wire]
            cat.set_distributed_loads(wire, qz=q_z, qy=q_y if lateral else None)

    def loads_at(self, t_s: float, wire: str, wire_vy: np.ndarray | None = None,
                 wire_vz: np.ndarray | None = None) -> WireLoadPair:
        """Loads per length [N/m] on one wire at t_s [s]: (q_z, q_y), shape (n_s,) each.

        Allocating form for checks and reports; wire velocities [m/s] default to 0.
        """
        n = self._wind_y.size
        wy, wz = np.empty(n), np.empty(n)
        self.node_wind(t_s, wy, wz)
        vy = np.zeros(n) if wire_vy is None else np.asarray(wire_vy, float)
        vz = np.zeros(n) if wire_vz is None else np.asarray(wire_vz, float)
        fy, fz = np.empty(n), np.empty(n)
        self.loads[wire](wy, wz, vy, vz, fy, fz)
        return fz, fy

    def initial_wire_loads(self) -> dict[str, WireLoadPair]:
        """Loads at t = 0 on still wires, {wire: (q_z, q_y)} [N/m] (a static-state start)."""
        return {w: self.loads_at(0.0, w) for w in WIRES}

    def mean_wire_loads(self) -> dict[str, WireLoadPair]:
        """Loads of the steady mean wind on still wires, {wire: (q_z, q_y)} [N/m], (n_s,)."""
        return mean_wire_loads(self.field.params, self.model, self.loads)


def mean_wire_loads(params: WindParams, model: CatenaryModel,
                    loads: dict[str, WireLoads] | None = None,
                    lift_coefficient: float = 0.0) -> dict[str, WireLoadPair]:
    """Steady-wind loads per length on still wires, {wire: (q_z, q_y)} [N/m], (n_s,) each.

    Args:
        params: `wind.WindParams` (mean speed, direction, air density).
        model: the built catenary model.
        loads: per-wire `WireLoads` to use (default: built from the catenary file).
    """
    n = model.geometry.station_x.size
    rho = params.air_density_kg_m3
    normal = params.mean_speed_ms * math.sin(params.direction_rad)
    out: dict[str, WireLoadPair] = {}
    for wire in WIRES:
        law = (loads or {}).get(wire) or WireLoads(n, _wire(model, wire).drag_coefficient,
                                                   lift_coefficient, _wire(model, wire).diameter_m,
                                                   rho)
        fy, fz = np.empty(n), np.empty(n)
        zero = np.zeros(n)
        law(np.full(n, normal), zero, zero, zero, fy, fz)
        out[wire] = (fz, fy)
    return out


def _wire(model: CatenaryModel, wire: str) -> Wire:
    return model.spec.contact_wire if wire == "contact" else model.spec.messenger_wire
