"""Wind at the catenary's FE nodes at any time: the per-step feed of `WireLoads`.

Between the field's samples the velocity is interpolated linearly in time (dt = 0.01 s by
default, far below the periods that carry the wind's energy); between sections linearly
in x. Linear interpolation in x lowers the variance mid-section (to (1 + rho)/2): for the
wires this is a spatial average over a few metres, which the FE integrates anyway (the
loads of a span are the integral over it). The pantograph does NOT use this: it takes
`wind.moving_point`, which keeps the point variance.
"""

from __future__ import annotations

import math

import numpy as np

from wind.errors import WindInputError
from wind.field import WindField


class NodeWind:
    """Lateral (+y, normal to the wires) and vertical wind velocity at fixed nodes.

    Args:
        field: the generated field.
        x_nodes_m: node positions along the track [m], shape (n,), inside the sections.
    """

    def __init__(self, field: WindField, x_nodes_m: np.ndarray):
        x = np.asarray(x_nodes_m, dtype=float)
        xs = field.x_m
        if x.size and (x.min() < xs[0] or x.max() > xs[-1]):
            raise WindInputError(field.params.source, "nodes",
                                 f"nodes {x.min():.2f}..{x.max():.2f} m outside the sections "
                                 f"{xs[0]:.2f}..{xs[-1]:.2f} m")
        if xs.size == 1:
            self._left = np.zeros(x.size, dtype=np.intp)
            self._weight = np.zeros(x.size)
        else:
            self._left = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
            self._weight = (x - xs[self._left]) / (xs[self._left + 1] - xs[self._left])
        self._right = np.minimum(self._left + 1, xs.size - 1)
        self._lateral = field.u_ms * math.sin(field.params.direction_rad)
        self._vertical = field.w_ms
        self._dt = field.params.time_step_s
        self._n_t = field.t_s.size
        self._row = np.empty(xs.size)
        self._a, self._b = np.empty(x.size), np.empty(x.size)

    def __call__(self, t_s: float, out_y: np.ndarray, out_z: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Write the wind velocity [m/s] at time t_s [s] into out_y, out_z (shape (n,))."""
        s = t_s / self._dt
        last = self._n_t - 1
        if not -1e-9 <= s <= last + 1e-9:
            raise ValueError(f"t = {t_s} s is outside the wind field (0..{self._dt * last} s)")
        i = min(max(int(math.floor(s)), 0), max(last - 1, 0))
        theta = min(max(s - i, 0.0), 1.0)
        for series, out in ((self._lateral, out_y), (self._vertical, out_z)):
            self._time_row(series, i, theta)
            np.take(self._row, self._left, out=self._a)
            np.take(self._row, self._right, out=self._b)
            np.subtract(self._b, self._a, out=self._b)
            np.multiply(self._b, self._weight, out=self._b)
            np.add(self._a, self._b, out=out)
        return out_y, out_z

    def _time_row(self, series: np.ndarray, i: int, theta: float) -> None:
        row = self._row
        if series.shape[0] == 1:
            row[:] = series[0]
            return
        np.subtract(series[i + 1], series[i], out=row)
        row *= theta
        row += series[i]
