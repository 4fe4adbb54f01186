"""A catenary on curved and canted track, in the track's own coordinates.

The finite-element model stays on its along-track coordinate: x is the arc length s of
the track centre line, y the horizontal offset from the vertical through the centre line
(left positive), z the height above the track centre point at rail-top level (the point
about which the cant rolls the track), all in the plane normal to the centre line.

References (what the catenary file's numbers mean on canted track): the contact wire's
stagger and height at a support are given in the *canted track frame*, as the pantograph
of a vehicle standing on the track without suspension roll sees them: the stagger
parallel to the rail plane from the track-centre normal, the height along that normal.
In track coordinates a support's contact wire is then at

    y = stagger cos(phi) - height sin(phi),   z = stagger sin(phi) + height cos(phi)

(phi the cant angle, > 0 raising the left rail). At 180 mm cant a 5.08 m wire moves
0.61 m towards the inside of the curve: the pantograph's centre line leans with the
track. The messenger's position relative to the contact wire (encumbrance, messenger
minus contact stagger) stays vertical and horizontal in the world: droppers hang
vertically. Between supports the design heights follow the line through the supports'
heights less the file's pre-sag.

Curvature: in plan each wire runs straight between supports (a chord). In track
coordinates a straight wire has y'' = -kappa (kappa the centre line's curvature, > 0 to
the left), so the lateral equilibrium T y'' + q = 0 carries a fictitious load
q = T kappa per length [N/m] towards the centre of the curve; the lateral form-finding
solves it with the wires held at their support positions, and the registrations take
T times the change of the wire's direction in plan. Neglected: the change of the
element length by the offset (1 + y kappa, below 2e-4 for R > 4 km), the tension's
variation along the length (a balance-weight tensioner keeps it constant), the
curvature's coupling of the vertical and lateral planes (the planes stay linear and
independent about the design state), and the vertical rise of the centre point on
transitions (cant applied about the centre; the real track raises the outer rail).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from pancat.catenary import assembly as asm
from pancat.catenary.geometry import CatenaryGeometry
from pancat.catenary.statics import solve_prescribed
from pancat.errors import ModelError

if TYPE_CHECKING:
    from pancat.pantograph.track import TrackAlignment


def canted_to_track(y_c: np.ndarray, z_c: np.ndarray, phi: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Canted-frame (stagger, height) [m] to track coordinates (y, z) [m]."""
    c, s = np.cos(phi), np.sin(phi)
    return y_c * c - z_c * s, y_c * s + z_c * c


def track_to_canted(y: np.ndarray, z: np.ndarray, phi: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Track coordinates (y, z) [m] to the canted frame (stagger, height) [m]."""
    c, s = np.cos(phi), np.sin(phi)
    return y * c + z * s, -y * s + z * c


def curved_geometry(geom: CatenaryGeometry, track: TrackAlignment) -> CatenaryGeometry:
    """The design positions of `geom` on `track` (a `TrackAlignment`), track coordinates.

    The supports' contact-wire stagger comes from the track's segments where they give
    one (the messenger keeps its offset from the contact wire), else from the file.
    """
    sx = geom.support_x
    _, phi = track.profiles(sx)
    y_c = track.support_stagger(sx, geom.contact_support_y)
    y_m_c = y_c + (geom.messenger_support_y - geom.contact_support_y)
    y, z = canted_to_track(y_c, geom.contact_support_z, phi)
    ym = y + (y_m_c - y_c)
    zm = z + (geom.messenger_support_z - geom.contact_support_z)
    presag = np.interp(geom.dropper_x, sx, geom.contact_support_z) - geom.contact_dropper_z
    zd = np.interp(geom.dropper_x, sx, z) - presag
    return dataclasses.replace(geom, contact_support_z=z, contact_dropper_z=zd,
                               messenger_support_z=zm, contact_support_y=y,
                               messenger_support_y=ym)


def curvature_loads(geom: CatenaryGeometry, track: TrackAlignment, tensions: tuple[float, float],
                    load_matrix: sp.spmatrix) -> np.ndarray:
    """Fictitious lateral loads T kappa of both wires in the 4-DOF layout [N], (n_full,).

    Args:
        tensions: (contact, messenger) tensions [N].
        load_matrix: single-wire consistent load matrix (`assembly.wire_load_matrix`).
    """
    kappa, _ = track.profiles(geom.station_x)
    n_s = geom.station_x.size
    out = np.zeros(asm.DOFS_PER_STATION * n_s)
    for wire, tension in ((asm.CONTACT, tensions[0]), (asm.MESSENGER, tensions[1])):
        single = load_matrix @ (tension * kappa)
        out[asm.full_dof(np.arange(n_s), wire)] = single[0::2]
        out[asm.full_dof(np.arange(n_s), wire, slope=True)] = single[1::2]
    return out


def form_find_lateral_curved(k_lat_full: sp.spmatrix, geom: CatenaryGeometry,
                             constrained: np.ndarray, load_full: np.ndarray
                             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lateral static shape under the curvature loads, wires held at every support.

    As `statics.form_find_lateral` with a load: returns (y_full (n_full,) [m, rad],
    contact pull-off (n_spans+1,) [N], messenger pull-off (n_spans+1,) [N]), the pull-off
    being the lateral force each support applies to its wire.
    """
    st = geom.support_station
    idx = np.concatenate([asm.full_dof(st, asm.CONTACT), asm.full_dof(st, asm.MESSENGER)])
    val = np.concatenate([geom.contact_support_y, geom.messenger_support_y])
    if not set(constrained.tolist()) <= set(idx.tolist()):
        raise ModelError("lateral form-finding: a constrained DOF is not at a support")
    y, r = solve_prescribed(k_lat_full, load_full, idx, val)
    return y, r[: st.size], r[st.size:]
