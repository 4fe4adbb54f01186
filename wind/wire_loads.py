"""Quasi-static wind loads per unit length on the wires (Eq. 4-5 of Pombo et al. 2009).

In the plane normal to a wire (the wires run along x: that plane is y-z) the air velocity
relative to the wire is
    v_rel = (v_y - ydot, v_z - zdot),
where (v_y, v_z) is the wind's velocity normal to the wire (v_y = (U + u) sin(beta) for
wind direction beta, see `wind.params`; v_z = w) and (ydot, zdot) the wire's own velocity
(its motion into the wind is the aerodynamic damping). Drag acts along v_rel, lift
normal to it (+90 deg: a horizontal wind towards +y lifts towards +z when C_L > 0):
    f = 1/2 rho d |v_rel| (C_D v_rel + C_L perp(v_rel)),  perp(a, b) = (-b, a)
so f_y = q (C_D r_y - C_L r_z), f_z = q (C_D r_z + C_L r_y), q = 1/2 rho d |v_rel| [N/m].
A steady wind U on a still wire gives exactly f_y = 1/2 rho C_D d U^2. Linearised about a
steady horizontal wind U the damping is c_yy = rho C_D d U (lateral) and
c_zz = 1/2 rho C_D d U (vertical) [N s/m^2] (`aerodynamic_damping`).

Defaults (documented, chosen): round wire C_D = 1.0 (1.0-1.2 in docs/sources/en50318.md,
Sec. 5), C_L = 0 (no lift on a round wire); the diameters belong to the catenary file.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

DEFAULT_DRAG_COEFFICIENT = 1.0
DEFAULT_LIFT_COEFFICIENT = 0.0


class WireLoads:
    """Per-step evaluator of drag and lift per unit length on n wire nodes.

    Allocates its scratch once; `__call__` writes into `out_fy`, `out_fz` with no
    temporaries (the per-step hot loop of the catenary).

    Args:
        n: number of nodes (several wires may be concatenated).
        drag_coefficient: C_D [-], scalar or shape (n,).
        lift_coefficient: C_L [-], scalar or shape (n,).
        diameter_m: wire diameter d [m], scalar or shape (n,).
        air_density_kg_m3: rho [kg/m^3].
    """

    def __init__(self, n: int, drag_coefficient: ArrayLike, lift_coefficient: ArrayLike,
                 diameter_m: ArrayLike, air_density_kg_m3: float = 1.225) -> None:
        self.n = int(n)
        self.drag = np.broadcast_to(np.asarray(drag_coefficient, float), (self.n,)).copy()
        self.lift = np.broadcast_to(np.asarray(lift_coefficient, float), (self.n,)).copy()
        d = np.broadcast_to(np.asarray(diameter_m, float), (self.n,))
        self.half_rho_d = 0.5 * air_density_kg_m3 * d
        self._ry, self._rz = np.empty(self.n), np.empty(self.n)
        self._q, self._tmp = np.empty(self.n), np.empty(self.n)

    def __call__(self, wind_y: np.ndarray, wind_z: np.ndarray, wire_vy: np.ndarray,
                 wire_vz: np.ndarray, out_fy: np.ndarray, out_fz: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Loads per unit length [N/m] from wind and wire velocities [m/s], each shape (n,).

        Args:
            wind_y, wind_z: wind velocity normal to the wire at the nodes [m/s].
            wire_vy, wire_vz: wire node velocities [m/s].
            out_fy, out_fz: written with f_y, f_z [N/m].

        Returns:
            (out_fy, out_fz).
        """
        ry, rz, q, tmp = self._ry, self._rz, self._q, self._tmp
        np.subtract(wind_y, wire_vy, out=ry)
        np.subtract(wind_z, wire_vz, out=rz)
        np.multiply(ry, ry, out=q)
        np.multiply(rz, rz, out=tmp)
        np.add(q, tmp, out=q)
        np.sqrt(q, out=q)
        np.multiply(q, self.half_rho_d, out=q)
        np.multiply(self.drag, ry, out=out_fy)
        np.multiply(self.lift, rz, out=tmp)
        np.subtract(out_fy, tmp, out=out_fy)
        np.multiply(out_fy, q, out=out_fy)
        np.multiply(self.drag, rz, out=out_fz)
        np.multiply(self.lift, ry, out=tmp)
        np.add(out_fz, tmp, out=out_fz)
        np.multiply(out_fz, q, out=out_fz)
        return out_fy, out_fz


def wire_loads_per_length(wind_y: ArrayLike, wind_z: ArrayLike, wire_vy: ArrayLike,
                          wire_vz: ArrayLike, drag_coefficient: ArrayLike,
                          lift_coefficient: ArrayLike, diameter_m: ArrayLike,
                          air_density_kg_m3: float = 1.225) -> tuple[np.ndarray, np.ndarray]:
    """Allocating convenience form of `WireLoads`: returns (f_y, f_z) [N/m], shape (n,)."""
    wy = np.atleast_1d(np.asarray(wind_y, float))
    n = wy.size
    loads = WireLoads(n, drag_coefficient, lift_coefficient, diameter_m, air_density_kg_m3)
    shape = (n,)
    args = [np.broadcast_to(np.asarray(a, float), shape) for a in (wind_z, wire_vy, wire_vz)]
    return loads(wy, args[0], args[1], args[2], np.empty(n), np.empty(n))


def aerodynamic_damping(mean_speed_ms: float, drag_coefficient: float, diameter_m: float,
                        air_density_kg_m3: float = 1.225) -> tuple[float, float]:
    """Linearised damping per unit length about a steady horizontal wind (C_L = 0).

    Returns:
        (c_yy, c_zz) [N s/m^2]: rho C_D d U and 1/2 rho C_D d U.
    """
    c_yy = air_density_kg_m3 * drag_coefficient * diameter_m * mean_speed_ms
    return c_yy, 0.5 * c_yy
