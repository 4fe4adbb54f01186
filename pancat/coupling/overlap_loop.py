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

import numpy as np

from pancat.coupling.ensemble_loop import EnsembleLoop, Member
from pancat.kernels import contact as ck
from pancat.kernels import contact_wires as cw

STRIP_CENTRE = "strip_centre_height_m"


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

    def __init__(self, integrator, model, n_p: int):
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

    def contact_wire(self, x: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Read every wire spanning x (N, P) [m]; `out` (N, P, 6) gets the main block's
        reading (wire 0 where present) for callers that look at one wire."""
        n, n_p, w = x.shape[0], x.shape[1], self.n_w
        s = x[:, :, None] + self.shift
        pres = (s >= self.s_lo) & (s <= self.s_hi)
        self.present[:] = pres.reshape(-1)
        self.s_w[:] = np.clip(s, self.s_lo, self.s_hi).reshape(n, n_p * w)
        self._cat.contact_wire(self.s_w, self.wires)
        out[:] = self.wires.reshape(n, n_p, w, 6)[:, :, 0]
        return out

    def set_contact_loads(self, x, fz, fy) -> None:
        """The loads of every wire (from the contact pass; the arguments are the loop's
        per-pantograph totals, not used)."""
        self._cat.set_contact_loads(self.load_x, self.load_fz,
                                    None if fy is None else self.load_fy)

    def __getattr__(self, name):
        return getattr(self._cat, name)


class OverlapLoop(EnsembleLoop):
    """`EnsembleLoop` on an `OverlapModel`: catenary a `WireSet` (module docstring).

    Args: as `EnsembleLoop` (``catenary`` the model's ensemble integrator).
    """

    def __init__(self, catenary, members: Sequence[Member], record_interval: int = 1,
                 path: str = "auto", wind=None):
        n_p = len(members[0].pantographs)
        self.wireset = WireSet(catenary, catenary.model, n_p)
        self.wrec = np.full((cw.N_WIRE_CHANNELS, 1, self.wireset.present.size), np.nan)
        super().__init__(self.wireset, members, record_interval, path, wind)
        self._wires_apply, self._wires_first = cw.contact_apply_wires, True
        if self.contact_path == "reference":
            self._wires_apply = getattr(cw.contact_apply_wires, "py_func",
                                        cw.contact_apply_wires)
            self._wires_first = False
        self._contact_apply = self._apply_wires

    def start_recording(self, n_samples: int | None = None):
        store = super().start_recording(n_samples)
        self.wrec = np.full((cw.N_WIRE_CHANNELS, store.t_s.size, self.wireset.present.size),
                            np.nan)
        self.centre_rec = np.full((store.t_s.size, len(self.contacts)), np.nan)
        return store

    def _apply_wires(self, work, x_w, wire, params, n_p, frame, ids, ptr, static_x,
                     static_nodes, has_offset, off_par, off_dz, active, status, stops, load,
                     cur, rec, counts, t, i_rec):
        ws = self.wireset
        args = (work, x_w, ws.wires.reshape(-1, 6), ws.present, ws.s_w.reshape(-1), ws.s_lo,
                ws.s_hi, ws.n_w, params, n_p, frame, ids, ptr, static_x, static_nodes,
                active, status, stops, ws.load, cur, rec, counts, ws.wcur, self.wrec, t,
                i_rec)
        if self._wires_first:  # compiled on the first call, or its Python form
            self._wires_first = False
            fn, changed = ck.compiled_or_python(cw.contact_apply_wires, *args)
            self._wires_apply = fn
            if fn is not cw.contact_apply_wires:
                self.contact_path = "reference"
        else:
            changed = self._wires_apply(*args)
        if i_rec >= 0:
            self._record_centres(i_rec)
        return changed

    def _record_centres(self, i_rec: int) -> None:
        """World height of each running strip's centre of mass at sample i_rec."""
        n_p, row = self.n_p, self.centre_rec[i_rec]
        for j, c in enumerate(self.contacts):
            if self.active[j // n_p]:
                p, fr = c.panto.data.xipos[c.panto.strip_id], c.frame
                row[j] = (fr[ck.FR_ORIGIN + 2] + fr[ck.FR_ROT + 6] * p[0]
                          + fr[ck.FR_ROT + 7] * p[1] + fr[ck.FR_ROT + 8] * p[2])

    def wire_series(self, k: int) -> list[dict[str, np.ndarray]]:
        """Member k's per-wire channels per pantograph: {channel: (n_recorded,)}."""
        n = int(self.store.counts[k]) if self.store is not None else 0
        names = wire_channel_names(self.wireset.n_w)
        out = []
        for p in range(self.n_p):
            j = k * self.n_p + p
            cols = {}
            for w in range(self.wireset.n_w):
                jw = j * self.wireset.n_w + w
                for c in range(cw.N_WIRE_CHANNELS):
                    cols[names[w * cw.N_WIRE_CHANNELS + c]] = self.wrec[c, :n, jw].copy()
            cols[STRIP_CENTRE] = self.centre_rec[:n, j].copy()
            out.append(cols)
        return out
