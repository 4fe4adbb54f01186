"""A line of several tension lengths joined by overlaps: `build_overlap_model`.

A catenary file with a ``[tension_lengths]`` table (`spec.TensionLengths`) describes
supports every span along the whole line and, on them, tension lengths that each have
their own contact wire, messenger, droppers, steady arms and anchors. Tension length j
spans supports a_j ... b_j of the line (global x = support index x span); consecutive
lengths share ``overlap_spans`` spans. Each length is a complete `CatenaryModel` built by
today's builder (`model.build_model_from`) on its own geometry:

- heights: running height everywhere, except in an overlap, where the wire going out of
  running rises towards its anchor by ``rise_m`` (from its anchor inwards) and the
  incoming wire mirrors it; the messenger keeps the encumbrance above the contact wire,
  the droppers' design heights follow the supports' heights (no pre-sag on a rise);
- stagger: the file's zig-zag by global support index, except at the overlap's supports,
  where the earlier length's contact wire is at +d/2 and the later one's at -d/2 (d =
  ``lateral_distance_m``; the messengers keep their file offset from the contact wire);
- anchors: the first and last support of a length pin both wires (``line_ends`` must be
  "pinned"): the tension stays the file's (balance weights).

The lengths are mechanically independent: in a real overlap each has its own
registrations and supports, and the only coupling between them is the pantograph
(through the contact). The finite-element system is therefore block diagonal, one block
per length, the blocks one after the other. To reuse the integrators unchanged, the
blocks are laid end to end on a *line coordinate* s: length j's stations sit at
s = x + shift_j (`OverlapModel.shift_m`), a gap of one element between blocks (no element
joins them: the gap is never read or loaded). The half-bandwidth stays that of one
length (interleaving the lengths' DOFs by x would widen it and couple nothing). Contact
with length j's wire at the world position x reads and loads the block at s = x + shift_j
(`pancat.coupling.overlap_loop`).

Neglected: the anchor span's real geometry (the wire here ends pinned at its last
support, raised by ``rise_m[0]``: the anchor mast's pull-down and the balance weight's
inertia are not modelled), the registration arms' interaction in the overlap (each
length's arm holds only its own wire), and electrical effects (current sharing).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import cast

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from pancat.catenary import assembly as asm
from pancat.catenary.geometry import CatenaryGeometry, build_geometry
from pancat.catenary.model import CatenaryModel, PlaneModel, build_model_from
from pancat.catenary.spec import CatenarySpec
from pancat.catenary.statics import VerticalDesign


@dataclass
class OverlapModel(CatenaryModel):
    """A `CatenaryModel` of several tension lengths on the line coordinate s (module doc).

    The inherited arrays (geometry, planes, design) are those of all lengths, block by
    block; positions in them are line coordinates s. Extra attributes:

    Attributes:
        lengths: each tension length's own `CatenaryModel` (local x from its first
            support), in order along the line.
        shift_m: s - x of each length's stations [m], shape (W,).
        extent_m: world x of each length's first and last support [m], shape (W, 2).
        first_support: line support index a_j of each length's first support, (W,).
        source: the catenary file (for input errors), or None.
    """

    # Set by build_overlap_model: the None defaults only satisfy the dataclass's field
    # order (fields with defaults in the base), so they are typed as always set.
    lengths: list[CatenaryModel] = cast("list[CatenaryModel]", None)
    shift_m: np.ndarray = cast(np.ndarray, None)
    extent_m: np.ndarray = cast(np.ndarray, None)
    first_support: np.ndarray = cast(np.ndarray, None)
    source: str | None = None

    @property
    def n_wires(self) -> int:
        """Contact wires (tension lengths) W."""
        return len(self.lengths)

    @property
    def line_support_x(self) -> np.ndarray:
        """World x of the line's supports [m], shape (spans.count + 1,)."""
        spec = self.spec
        return spec.spans.length_m * np.arange(spec.spans.count + 1, dtype=float)

    def wires_at(self, x: float) -> list[int]:
        """Tension lengths whose span covers the world position x [m]."""
        return [j for j, (a, b) in enumerate(self.extent_m) if a <= x <= b]

    def line_coordinate(self, wire: int, x: ArrayLike) -> np.ndarray:
        """Line coordinate s [m] of length `wire`'s wire at world x [m]."""
        s: np.ndarray = np.asarray(x, dtype=float) + self.shift_m[wire]
        return s

    def wind_view(self) -> CatenaryModel:
        """This model with its geometry's positions at world x (stations, droppers,
        supports: the same order and count), for the wind, which samples its field at the
        stations' positions and loads them station by station."""
        g = self.geometry
        geom = dataclasses.replace(g, station_x=self.world_x(g.station_x),
                                   support_x=self.world_x(g.support_x),
                                   dropper_x=self.world_x(g.dropper_x))
        return dataclasses.replace(self, geometry=geom)

    def world_x(self, s: ArrayLike) -> np.ndarray:
        """World x [m] of line coordinates s [m] (each s in its own block)."""
        s = np.asarray(s, dtype=float)
        starts = self.extent_m[:, 0] + self.shift_m
        block = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, self.n_wires - 1)
        x: np.ndarray = s - self.shift_m[block]
        return x


def length_layout(spec: CatenarySpec) -> list[tuple[int, int]]:
    """(first, last) line support index of each tension length."""
    tl = spec.tension_lengths
    assert tl is not None  # only lines of several tension lengths come here
    out, a = [], 0
    for n in tl.spans:
        out.append((a, a + n))
        a += n - tl.overlap_spans
    return out


def length_geometry(spec: CatenarySpec, j: int, element_size_m: float) -> CatenaryGeometry:
    """Design geometry of tension length j in its local x (module docstring)."""
    tl, g = spec.tension_lengths, spec.geometry
    assert tl is not None  # only lines of several tension lengths come here
    a, b = length_layout(spec)[j]
    n, n_o, last = b - a, tl.overlap_spans, len(tl.spans) - 1
    local = dataclasses.replace(spec, spans=dataclasses.replace(spec.spans, count=n))
    geom = build_geometry(local, element_size_m)
    glob = a + np.arange(n + 1)
    rise = np.zeros(n + 1)
    y = np.array([g.stagger_m[i % len(g.stagger_m)] for i in glob])
    r = np.asarray(tl.rise_m, dtype=float)
    d = 0.5 * tl.lateral_distance_m
    if j > 0:  # incoming in the overlap with j - 1: anchor first, on the right
        rise[: n_o + 1] = r
        y[: n_o + 1] = -d
    if j < last:  # outgoing in the overlap with j + 1: anchor last, on the left
        rise[n - n_o:] = np.maximum(rise[n - n_o:], r[::-1])
        y[n - n_o:] = d
    z = geom.contact_support_z + rise
    presag = np.interp(geom.dropper_x, geom.support_x, geom.contact_support_z) \
        - geom.contact_dropper_z
    zd = np.interp(geom.dropper_x, geom.support_x, z) - presag
    return dataclasses.replace(
        geom, contact_support_z=z, contact_dropper_z=zd,
        messenger_support_z=geom.messenger_support_z + rise, contact_support_y=y,
        messenger_support_y=y + (geom.messenger_support_y - geom.contact_support_y))


def build_overlap_model(spec: CatenarySpec, element_size_m: float | None = None,
                        planes: str = "vertical") -> OverlapModel:
    """Build every tension length of ``spec`` and join them block-diagonally.

    Args:
        spec: a catenary with ``tension_lengths`` (two or more).
        element_size_m: maximum element size [m]; default the file's.
        planes: "vertical" or "both".

    Raises:
        ValueError: ``spec`` has no tension lengths, bad planes or element size.
        ModelError: a length's design state does not exist.
    """
    if spec.tension_lengths is None:
        raise ValueError("build_overlap_model needs a catenary with [tension_lengths]")
    h = spec.mesh.element_size_m if element_size_m is None else float(element_size_m)
    layout = length_layout(spec)
    models = []
    for j, (a, b) in enumerate(layout):
        local = dataclasses.replace(spec, spans=dataclasses.replace(spec.spans, count=b - a))
        models.append(build_model_from(local, h, planes,
                                       geometry=length_geometry(spec, j, h)))
    span = spec.spans.length_m
    starts = [0.0]
    for m in models[:-1]:
        starts.append(starts[-1] + m.geometry.length_m + h)
    extent = np.array([(a * span, b * span) for a, b in layout])
    shift = np.array(starts) - extent[:, 0]
    return _join(spec, h, models, np.array(starts), shift, extent,
                 np.array([a for a, _ in layout]))


def _join(spec: CatenarySpec, h: float, models: list[CatenaryModel], starts: np.ndarray,
          shift: np.ndarray, extent: np.ndarray, first: np.ndarray) -> OverlapModel:
    geoms = [m.geometry for m in models]
    n_st = np.cumsum([0] + [g.station_x.size for g in geoms])
    n_sup = np.cumsum([0] + [g.support_x.size for g in geoms])
    n_sp = np.cumsum([0] + [g.support_x.size - 1 for g in geoms])

    def cat(name: str, offsets: np.ndarray | None = None) -> np.ndarray:
        parts = [getattr(g, name) for g in geoms]
        if offsets is not None:
            parts = [p + o for p, o in zip(parts, offsets, strict=True)]
        return np.concatenate(parts)

    geom = CatenaryGeometry(
        station_x=cat("station_x", starts), support_x=cat("support_x", starts),
        support_station=cat("support_station", n_st[:-1]), dropper_x=cat("dropper_x", starts),
        dropper_station=cat("dropper_station", n_st[:-1]),
        dropper_span=cat("dropper_span", n_sp[:-1]),
        contact_support_z=cat("contact_support_z"), contact_dropper_z=cat("contact_dropper_z"),
        messenger_support_z=cat("messenger_support_z"),
        contact_support_y=cat("contact_support_y"),
        messenger_support_y=cat("messenger_support_y"))
    vertical = _join_planes([m.vertical for m in models], n_st)
    lateral = (None if models[0].lateral is None  # every length has the same planes
               else _join_planes(cast(list[PlaneModel], [m.lateral for m in models]), n_st))
    ds = [m.design for m in models]

    def joined(f: str) -> np.ndarray:
        return np.concatenate([getattr(d, f) for d in ds])

    design = VerticalDesign(joined("contact"), joined("messenger"), joined("dropper_force_N"),
                            joined("dropper_length_m"), joined("contact_support_force_N"),
                            joined("messenger_support_force_N"), max(d.iterations for d in ds))
    arm = np.concatenate([m.arm_support + o for m, o in zip(models, n_sup[:-1], strict=True)])
    return OverlapModel(
        spec, geom, h, vertical, lateral,
        np.concatenate([m.lateral_design_full for m in models]), design,
        np.concatenate([m.dropper_stiffness_N_per_m for m in models]), arm,
        np.concatenate([m.contact_pull_off_N for m in models]),
        np.concatenate([m.messenger_pull_off_N for m in models]),
        max(m.static_residual for m in models), max(m.design_error_m for m in models),
        lengths=models, shift_m=shift, extent_m=extent, first_support=first)


def _join_planes(planes: list[PlaneModel], n_st: np.ndarray) -> PlaneModel:
    """Block-diagonal plane of the lengths' planes (stations n_st[j] ... n_st[j+1])."""
    n_full = asm.DOFS_PER_STATION * n_st
    n_free = np.cumsum([0] + [p.n_dof for p in planes])
    free_of_full = np.concatenate([np.where(p.free_of_full < 0, -1, p.free_of_full + o)
                                   for p, o in zip(planes, n_free[:-1], strict=True)])
    full_of_free = np.concatenate([p.full_of_free + o
                                   for p, o in zip(planes, n_full[:-1], strict=True)])
    mass = sp.block_diag([p.mass for p in planes], format="csr")
    stiffness = sp.block_diag([p.stiffness for p in planes], format="csr")
    loads = {w: sp.block_diag([p.load_matrix[w] for p in planes], format="csr")
             for w in planes[0].load_matrix}
    return PlaneModel(planes[0].plane, free_of_full, full_of_free, mass, stiffness,
                      asm.lower_banded(mass), asm.lower_banded(stiffness),
                      np.concatenate([p.design_full for p in planes]), loads)
