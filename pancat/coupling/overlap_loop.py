"""The coupled loop on a line of several tension lengths: the strip on every wire.

`OverlapLoop` is the `EnsembleLoop` of a `pancat.catenary.overlap.OverlapModel`. Its
catenary is a `WireSet`: the ensemble integrator of the whole (block-diagonal) model as
the loop sees it, where reading "the contact wire" at the strip's x reads every tension
length's contact wire that spans x (each at its own line coordinate s = x + shift_j),
and the contact loads go to each wire at its own contact point. The contact pass is
`pancat.kernels.contact_wires.contact_apply_wires` (each wire its own penalty law and
contact point, the pantograph the sum; the dewirement rule of that module). Everything
else (stepping, wind hooks, recording, stops) is the `EnsembleLoop`'s.

Per-wire record: `OverlapLoop.wire_series(k)` gives member k's per-wire channels
``contact_force_wire<w>_N`` and ``contact_offset_wire<w>_m`` per pantograph, and
``strip_centre_height_m``, the world height of the strip's centre of mass (the height of
the mechanism: with two contact points on a strip that rolls, the contact points' heights
differ from it).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from pancat.coupling.ensemble_loop import EnsembleLoop, Member
from pancat.kernels import contact as ck
from pancat.kernels import contact_wires as cw

if TYPE_CHECKING:
    from pancat.catenary.overlap import OverlapModel
    from pancat.recorders.base import SceneGeometry
    from pancat.recorders.series_store import SeriesStore

STRIP_CENTRE = "strip_centre_height_m"
"""Per-pantograph channel: world height of the strip's centre of mass [m]."""


def wire_channel_names(n_wires: int) -> list[str]:
    """Per-wire series channels, in `wcur` order per wire: force then offset."""
    return [name for w in range(n_wires)
            for name in (f"contact_force_wire{w}_N", f"contact_offset_wire{w}_m")]


class WireSet:
    """The integrator of an `OverlapModel` as the loop's catenary (module docstring).

    Args:
        integrator: an `EnsembleIntegrator` (or reference ensemble) of the model.
        model: the `OverlapModel`.
        n_p: pantographs per member P.
    """

    def __init__(self, integrator: Any, model: OverlapModel, n_p: int) -> None:
        self._cat, self.model = integrator, model
        n, w = integrator.n_members, model.n_wires
        self.n_w, self.n_p = w, n_p
        self.shift = np.ascontiguousarray(model.shift_m, dtype=float)
        ends = model.extent_m + model.shift_m[:, None]
        self.s_lo = np.ascontiguousarray(ends[:, 0])
        self.s_hi = np.ascontiguousarray(ends[:, 1])
        self.s_w = np.zeros((n, n_p * w))
        self.present = np.zeros(n * n_p * w, dtype=bool)
        self.wires = np.zeros((n, n_p * w, 6))
        self.load = np.zeros((3, n * n_p * w))
        self.load_x, self.load_fz, self.load_fy = (self.load[i].reshape(n, n_p * w)
                                                   for i in range(3))
        self.wcur = np.zeros((cw.N_WIRE_CHANNELS, n * n_p * w))
        self._positions = cw.wire_read_positions
        fn, _ = ck.compiled_or_python(self._positions, np.zeros(0), self.shift, self.s_lo,
                                      self.s_hi, np.zeros(0), np.zeros(0, dtype=bool))
        self._positions = fn
        self._members = getattr(integrator, "members", None)

    def contact_wire(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Read every wire spanning x (N, P) [m] into `wires` (N, P W, 6); `out` is the
        loop's one-wire buffer, which the wires' contact pass does not read (left as is)."""
        self._positions(x.reshape(-1), self.shift, self.s_lo, self.s_hi,
                        self.s_w.reshape(-1), self.present)
        self._cat.contact_wire(self.s_w, self.wires)
        return out

    def set_contact_loads(self, x: np.ndarray, fz: np.ndarray, fy: np.ndarray | None) -> None:
        """The loads of every wire (from the contact pass; the arguments are the loop's
        per-pantograph totals, not used)."""
        self._cat.set_contact_loads(self.load_x, self.load_fz,
                                    None if fy is None else self.load_fy)

    # the loop's per-step calls, forwarded without `__getattr__` (and its exception for an
    # attribute the integrator does not have)
    @property
    def members(self) -> list[Any] | None:
        """The reference ensemble's integrators, or None (the kernel path)."""
        return self._members

    def step(self, active: np.ndarray | None = None) -> None:
        self._cat.step(active)

    def steady_arm_uplift(self, out: np.ndarray) -> np.ndarray:
        uplift: np.ndarray = self._cat.steady_arm_uplift(out)
        return uplift

    def __getattr__(self, name: str) -> Any:
        return getattr(self._cat, name)


class OverlapLoop(EnsembleLoop):
    """`EnsembleLoop` on an `OverlapModel`: catenary a `WireSet` (module docstring).

    Args: as `EnsembleLoop` (``catenary`` the model's ensemble integrator).
    """

    FUSED_CONTACT = False  # its contact pass reads every wire (`contact_apply_wires`)

    def __init__(self, catenary: Any, members: Sequence[Member], record_interval: int = 1,
                 path: str = "auto", wind: Any = None) -> None:
        n_p = len(members[0].pantographs)
        self.wireset = WireSet(catenary, catenary.model, n_p)
        self._record_arrays(1)
        super().__init__(self.wireset, members, record_interval, path, wind)
        self._wires_apply, self._wires_first = cw.contact_apply_wires, True
        if self.contact_path == "reference":
            self._wires_apply = getattr(cw.contact_apply_wires, "py_func",
                                        cw.contact_apply_wires)
            self._wires_first = False
        self._contact_apply = self._apply_wires

    def _record_arrays(self, n_samples: int) -> None:
        n_jw = self.wireset.present.size
        self.wrec = np.full((cw.N_WIRE_CHANNELS, n_samples, n_jw), np.nan)
        self.centre_rec = np.full((n_samples, n_jw // self.wireset.n_w), np.nan)

    def start_recording(self, n_samples: int | None = None) -> SeriesStore:
        if n_samples is None:
            n_samples = max(m.n_steps for m in self.members) // self.record_interval + 1
        self._record_arrays(n_samples)
        return super().start_recording(n_samples)

    def _bind_args(self) -> None:
        super()._bind_args()
        ws, store = self.wireset, self.store
        rec = self.cur[:, None, :] if store is None else store.rec  # no record: never written
        counts = np.zeros(self.n_members, np.int64) if store is None else store.counts
        self._wire_args = (self.work, self.x_w, ws.wires.reshape(-1, 6), ws.present,
                           ws.s_w.reshape(-1), ws.s_lo, ws.s_hi, ws.n_w, self.params,
                           self.n_p, self.frame, self.ids, self.ptr, self.static_x,
                           self.static_nodes, self.active, self.status, self.stops, ws.load,
                           self.cur, rec, counts, ws.wcur, self.wrec, self.centre_rec)

    def _apply_wires(self, *args: Any) -> Any:
        """The contact pass on every wire (in place of `contact_apply`; its arguments but
        the last two, t and i_rec, are bound in `_wire_args`)."""
        if self._wires_first:  # compiled on the first call, or its Python form
            self._wires_first = False
            fn, changed = ck.compiled_or_python(cw.contact_apply_wires, *self._wire_args,
                                                *args[-2:])
            self._wires_apply = fn
            if fn is not cw.contact_apply_wires:
                self.contact_path = "reference"
            return changed
        return self._wires_apply(*self._wire_args, *args[-2:])

    def wire_series(self, k: int) -> list[dict[str, np.ndarray]]:
        """Member k's per-wire channels per pantograph: {channel: (n_recorded,)}."""
        n = int(self.store.counts[k]) if self.store is not None else 0
        names = wire_channel_names(self.wireset.n_w)
        out: list[dict[str, np.ndarray]] = []
        for p in range(self.n_p):
            j = k * self.n_p + p
            cols: dict[str, np.ndarray] = {}
            for w in range(self.wireset.n_w):
                jw = j * self.wireset.n_w + w
                for c in range(cw.N_WIRE_CHANNELS):
                    cols[names[w * cw.N_WIRE_CHANNELS + c]] = self.wrec[c, :n, jw].copy()
            cols[STRIP_CENTRE] = self.centre_rec[:n, j].copy()
            out.append(cols)
        return out


def world_scene(geo: SceneGeometry, model: OverlapModel) -> SceneGeometry:
    """A `SceneGeometry` of an `OverlapModel` at world x: each tension length's wires as
    their own line strips (``contact_wire_<j>``, ``messenger_wire_<j>``: no strip runs
    from one length's anchor to the next's), droppers and steady arms moved from the line
    coordinate to world x."""
    import dataclasses

    bounds = np.cumsum([0] + [m.geometry.station_x.size for m in model.lengths])
    wires: dict[str, np.ndarray] = {}
    for key, nodes in geo.wires.items():
        for j in range(model.n_wires):
            part = np.array(nodes[bounds[j]:bounds[j + 1]], float)
            part[:, 0] -= model.shift_m[j]
            wires[f"{key}_{j}"] = part
    segments: dict[str, np.ndarray] = {}
    for key, seg in geo.segments.items():
        seg = np.array(seg, float)
        if seg.size:
            seg[..., 0] = model.world_x(seg[..., 0])
        segments[key] = seg
    return dataclasses.replace(geo, wires=wires, segments=segments)
