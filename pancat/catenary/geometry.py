"""Design geometry of a catenary: supports, droppers, mesh stations and design heights.

Both wires share the same mesh stations (x positions), so that every dropper and
every support lies on a station of both wires and the DOFs can be interleaved station
by station (small bandwidth). Conventions: x along the line from the first support [m],
y lateral (left positive) [m], z height above the rail [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pancat.catenary.spec import CatenarySpec
from pancat.errors import ModelError

_SNAP = 1e-9  # [m] positions closer than this are one station


@dataclass(frozen=True)
class CatenaryGeometry:
    """Stations and design targets of a catenary.

    Attributes:
        station_x: mesh stations of both wires [m], shape (n_s,).
        support_x: supports (masts) [m], shape (n_spans + 1,).
        support_station: station index of each support, shape (n_spans + 1,).
        dropper_x: droppers [m], shape (n_d,).
        dropper_station: station index of each dropper, shape (n_d,).
        dropper_span: span index of each dropper, shape (n_d,).
        contact_support_z: contact-wire height at the supports [m], shape (n_spans + 1,).
        contact_dropper_z: design contact-wire height at the droppers (pre-sag) [m], (n_d,).
        messenger_support_z: messenger height at the supports [m], shape (n_spans + 1,).
        contact_support_y: contact-wire stagger at the supports [m], shape (n_spans + 1,).
        messenger_support_y: messenger stagger at the supports [m], shape (n_spans + 1,).
        contact_section_fraction: remaining contact-wire section per element (wear along
            the line) [-], shape (n_s - 1,), or None (unworn, or uniform wear in the spec).
    """

    station_x: np.ndarray
    support_x: np.ndarray
    support_station: np.ndarray
    dropper_x: np.ndarray
    dropper_station: np.ndarray
    dropper_span: np.ndarray
    contact_support_z: np.ndarray
    contact_dropper_z: np.ndarray
    messenger_support_z: np.ndarray
    contact_support_y: np.ndarray
    messenger_support_y: np.ndarray
    contact_section_fraction: np.ndarray | None = None

    @property
    def length_m(self) -> float:
        """Length of the line [m]."""
        return float(self.support_x[-1])

    def contact_design_z(self, x: np.ndarray) -> np.ndarray:
        """Design contact-wire height (pre-sag included) [m] at x [m], shape like x."""
        z: np.ndarray = np.interp(x, self._key_x, self._key_z)
        return z

    @property
    def _key_x(self) -> np.ndarray:
        key_x: np.ndarray = np.concatenate([self.support_x, self.dropper_x])[self._key_order]
        return key_x

    @property
    def _key_z(self) -> np.ndarray:
        key_z: np.ndarray = np.concatenate(
            [self.contact_support_z, self.contact_dropper_z])[self._key_order]
        return key_z

    @property
    def _key_order(self) -> np.ndarray:
        return np.argsort(np.concatenate([self.support_x, self.dropper_x]), kind="stable")


def presag_at(spec: CatenarySpec, s: np.ndarray) -> np.ndarray:
    """Pre-sag below the support height [m] at distance s [m] from the span's support."""
    g, span = spec.geometry, spec.spans.length_m
    if g.presag_m == 0.0:
        return np.zeros_like(s)
    if g.presag_shape == "end_droppers":
        a, b = g.dropper_positions_m[0], g.dropper_positions_m[-1]
    else:
        a, b = 0.0, span
    xi = np.clip((s - a) / (b - a), 0.0, 1.0)
    return 4.0 * g.presag_m * xi * (1.0 - xi)


def build_geometry(spec: CatenarySpec, element_size_m: float,
                   dropper_shift_m: np.ndarray | None = None) -> CatenaryGeometry:
    """Stations and design targets of ``spec`` meshed with elements <= element_size_m [m].

    Args:
        dropper_shift_m: displacement of each dropper from its design position [m], shape
            (n_d,) (a built line's position scatter), or None.
    """
    g, n, span = spec.geometry, spec.spans.count, spec.spans.length_m
    support_x = span * np.arange(n + 1, dtype=float)
    local = np.asarray(g.dropper_positions_m, dtype=float)
    if dropper_shift_m is not None:
        local = np.tile(local, n) + np.asarray(dropper_shift_m, dtype=float)
        local = local.reshape(n, -1)
    else:
        local = np.broadcast_to(local, (n, local.size))
    dropper_x = (support_x[:-1, None] + local).ravel()
    dropper_span = np.repeat(np.arange(n), local.shape[1])
    keys = np.unique(np.concatenate([support_x, dropper_x]))
    pieces = [keys[:1]]
    for a, b in zip(keys[:-1], keys[1:], strict=True):
        m = max(1, math.ceil((b - a) / element_size_m - 1e-9))
        pieces.append(a + (b - a) * np.arange(1, m + 1) / m)
    station_x = np.concatenate(pieces)
    h = g.contact_wire_height_m
    stag = np.array([g.stagger_m[i % len(g.stagger_m)] for i in range(n + 1)])
    mstag = np.array([g.messenger_stagger_m[i % len(g.messenger_stagger_m)]
                      for i in range(n + 1)])
    return CatenaryGeometry(
        station_x=station_x,
        support_x=support_x,
        support_station=_stations_of(station_x, support_x),
        dropper_x=dropper_x,
        dropper_station=_stations_of(station_x, dropper_x),
        dropper_span=dropper_span,
        contact_support_z=np.full(n + 1, h),
        contact_dropper_z=h - presag_at(spec, local.ravel()),
        messenger_support_z=np.full(n + 1, h + g.encumbrance_m),
        contact_support_y=stag,
        messenger_support_y=mstag,
    )


def _stations_of(station_x: np.ndarray, x: np.ndarray) -> np.ndarray:
    idx = np.searchsorted(station_x, x - _SNAP)
    if not np.all(np.abs(station_x[idx] - x) < 1e-6):
        raise ModelError("mesh: a support or dropper is not on a mesh station")
    return idx
