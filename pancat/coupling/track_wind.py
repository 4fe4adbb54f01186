"""Wind on curved track: the wind's direction is fixed in the world, the line turns.

`pancat.coupling.wind_coupling` describes the wind relative to a straight line: direction
beta from the line's x axis, lateral component (U + u) sin(beta) on the wires, and the
wind (u cos(beta), u sin(beta), w) met by each pantograph in its train frame. On a
`[track]` the line's heading psi(s) turns (`TrackAlignment.heading`; the alignment starts
along +x, so beta is measured in the world from the start's direction), so:

- wires: the lateral (normal) wind at each station becomes (U + u) sin(beta - psi(s)),
  i.e. the field's lateral wind times sin(beta - psi) / sin(beta); the static start's mean
  drag scales with the square of that factor (drag ~ |v| v);
- pantographs: the wind met along the run is turned into the train frame, by the heading
  (about z) and by the roll phi + eta of the canted, rolled carbody (about x), and the
  aerodynamic tables are rebuilt from it.

The turbulence keeps the field's along-line correlation (the distance along the curve
is the chord's to 1e-5 at R = 4 km over the field's 50 m scale). A wind along the
track's start direction (sin(beta) = 0) has no lateral field to turn and is refused.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pancat.coupling.track_frame import GRAVITY, uncompensated_acceleration
from pancat.errors import InputError


class _TurnedLateral:
    """A `wind.NodeWind` whose lateral component is scaled per station."""

    def __init__(self, node_wind: Any, factor: np.ndarray) -> None:
        self._node_wind, self.factor = node_wind, factor

    def __call__(self, t_s: float, out_y: np.ndarray, out_z: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        self._node_wind(t_s, out_y, out_z)
        out_y *= self.factor
        return out_y, out_z

    def __getattr__(self, name: str) -> Any:  # the field's grid, for the compiled wind path
        if name.startswith("__") or name == "_node_wind":
            raise AttributeError(name)
        return getattr(self._node_wind, name)


def curve_wind_hooks(hooks: Any, scenario: Any, model: Any, pantographs: Any,
                     alignment: Any) -> Any:
    """The wind hooks of `make_wind_hooks` turned to the track's heading (module doc).

    Args:
        hooks: the `LoopHooks` of the straight-line wind (their `wind` a `WindCoupling`).
        pantographs: the run's `CoupledPantograph`s.
        alignment: the scenario's `TrackAlignment`.

    Returns:
        New `LoopHooks` (the coupling is changed in place).

    Raises:
        InputError: wind along the track's start direction.
    """
    coupling = hooks.wind
    beta = coupling.field.params.direction_rad
    if abs(math.sin(beta)) < 1e-9:
        raise InputError(scenario.source, "wind.direction_deg", "on a [track] the wind "
                         "needs a component across the line's start direction")
    x = model.geometry.station_x
    factor = np.sin(beta - alignment.heading(x)) / math.sin(beta)
    static = coupling.static_wire_loads()
    if coupling.catenary is not None:
        coupling.catenary.node_wind = _TurnedLateral(coupling.catenary.node_wind, factor)
        static = {w: (qz, qy * factor * np.abs(factor)) for w, (qz, qy) in static.items()}
    _turn_pantograph_wind(coupling, scenario, pantographs, alignment)
    out = coupling.hooks()
    out.static_wire_loads = static
    return out


def _turn_pantograph_wind(coupling: Any, scenario: Any, pantographs: Any,
                          alignment: Any) -> None:
    from pancat.coupling.wind_coupling import pantograph_positions
    from pancat.coupling.wind_pantograph import PantographWind
    from wind.cx_coefficients import load_cx_coefficients
    from wind.pantograph_aero import PantographAero

    run, track = scenario.run, scenario.track
    t = coupling.field.t_s
    aero = None
    for i, (x0, cp) in enumerate(zip(pantograph_positions(scenario), pantographs,
                                     strict=True)):
        s = np.clip(x0 + run.speed_ms * t, 0.0, alignment.length)
        psi = alignment.heading(s)
        kappa, phi = alignment.profiles(s)
        eta = (track.flexibility_coefficient
               * uncompensated_acceleration(run.speed_ms, kappa, phi) / GRAVITY)
        seen = coupling.seen_ms[i]
        vx = np.cos(psi) * seen[:, 0] + np.sin(psi) * seen[:, 1]  # world -> track, Rz(-psi)
        vy = -np.sin(psi) * seen[:, 0] + np.cos(psi) * seen[:, 1]
        roll = phi + eta  # track -> train frame, Rx(-roll)
        turned = np.column_stack((vx, np.cos(roll) * vy + np.sin(roll) * seen[:, 2],
                                  -np.sin(roll) * vy + np.cos(roll) * seen[:, 2]))
        coupling.seen_ms[i] = turned
        if coupling.pantographs[i] is not None and scenario.wind.force_files is None:
            if aero is None:
                aero = PantographAero(load_cx_coefficients(),
                                      coupling.field.params.air_density_kg_m3)
            coupling.pantographs[i] = PantographWind.from_aero(cp.panto, aero, run.speed_ms,
                                                               t, turned)
