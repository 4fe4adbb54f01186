"""Node-level readouts of a running catenary: wire nodes, droppers, steady arms.

Mixed into `CatenaryIntegrator`. Positions are absolute [m] (x along the line, y lateral
including stagger, z above rail); velocities [m/s]. Methods taking ``out`` fill it in place
(no allocation, for per-step use); the others return new arrays (recordings).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pancat.catenary import assembly as asm

_WIRE = {"contact": asm.CONTACT, "messenger": asm.MESSENGER}


class WireView:
    """Readouts of wire nodes, droppers and steady arms (see module docstring)."""

    def __init__(self, model: Any, steppers: dict[str, Any]) -> None:
        self._model, self._steppers = model, steppers
        n_s = model.geometry.station_x.size
        st = np.arange(n_s)
        self._disp: dict[tuple[str, str], np.ndarray] = {}
        for plane, p in (("vertical", model.vertical), ("lateral", model.lateral)):
            if p is None:
                continue
            for name, w in _WIRE.items():
                self._disp[(plane, name)] = p.free_of_full[asm.full_dof(st, w)]
        self._design: dict[tuple[str, str], np.ndarray] = {}
        for name, w in _WIRE.items():
            self._design[("vertical", name)] = model.vertical.design_full[asm.full_dof(st, w)]
            self._design[("lateral", name)] = model.lateral_design_full[asm.full_dof(st, w)]
        geom = model.geometry
        self._arm_station = geom.support_station[model.arm_support]
        self._arm_dof = model.vertical.free_of_full[asm.full_dof(self._arm_station, 0)]

    @property
    def wire_x(self) -> np.ndarray:
        """x of the wire nodes (stations, both wires) [m], shape (n_s,)."""
        return np.asarray(self._model.geometry.station_x)

    @property
    def steady_arm_x(self) -> np.ndarray:
        """x of the steady arms [m], shape (n_arms,)."""
        return np.asarray(self._model.geometry.station_x[self._arm_station])

    def wire_state(self, wire: str, y: np.ndarray, z: np.ndarray, dy_dt: np.ndarray,
                   dz_dt: np.ndarray) -> None:
        """Fill absolute y, z [m] and their rates [m/s] of a wire's nodes, each (n_s,)."""
        self._plane_state("vertical", wire, z, dz_dt)
        self._plane_state("lateral", wire, y, dy_dt)

    def _plane_state(self, plane: str, wire: str, pos: np.ndarray, vel: np.ndarray) -> None:
        design = self._design[(plane, wire)]
        st = self._steppers.get(plane)
        if st is None:
            np.copyto(pos, design)
            vel.fill(0.0)
            return
        idx = self._disp[(plane, wire)]
        np.take(st.u_full, idx, out=pos)
        pos += design
        np.take(st.v_full, idx, out=vel)

    def node_positions(self, wire: str) -> np.ndarray:
        """Absolute node positions of a wire [m], shape (n_s, 3) as (x, y, z)."""
        n = self.wire_x.size
        y, z, vy, vz = (np.empty(n) for _ in range(4))
        self.wire_state(wire, y, z, vy, vz)
        return np.column_stack([self.wire_x, y, z])

    def dropper_endpoints(self) -> np.ndarray:
        """Dropper ends [m], shape (n_d, 2, 3): [:, 0] on the messenger, [:, 1] on the wire."""
        st = self._model.geometry.dropper_station
        return np.stack([self.node_positions("messenger")[st],
                         self.node_positions("contact")[st]], axis=1)

    def steady_arm_points(self) -> np.ndarray:
        """Steady arms [m], shape (n_arms, 2, 3): [:, 0] hinge (fixed), [:, 1] wire end."""
        spec = self._model.spec
        tip = self.node_positions("contact")[self._arm_station]
        side = -1.0 if spec.geometry.mast_side == "right" else 1.0
        hinge = tip.copy()
        hinge[:, 1] = self._design[("lateral", "contact")][self._arm_station] \
            + side * spec.steady_arm.length_m
        hinge[:, 2] = self._design[("vertical", "contact")][self._arm_station] \
            + spec.steady_arm.hinge_rise_m
        return np.stack([hinge, tip], axis=1)

    def steady_arm_uplift(self, out: np.ndarray | None = None) -> np.ndarray:
        """Vertical displacement of the contact wire at each steady arm [m], (n_arms,)."""
        out = np.empty(self._arm_dof.size) if out is None else out
        return np.take(self._steppers["vertical"].u_full, self._arm_dof, out=out)
