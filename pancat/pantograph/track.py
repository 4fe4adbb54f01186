"""Track alignments from segments, for building path databases and exact references.

A horizontal alignment is a list of segments, each `Segment(kind, length, radius, cant)`:
"straight", "arc" (constant radius; > 0 turns left, < 0 right) or "transition" (a clothoid:
curvature linear from the previous segment's to 1/radius; radius = inf for a return to
straight). Cant [rad] is the value at the segment's end, reached linearly over the segment
(arcs normally keep the cant of their entry transition); cant is the roll angle of the
track frame about the direction of travel (> 0 raises the left rail, so left-hand curves
carry negative cant). The alignment starts at
`start` heading along +x, at height `height` (level track).

`alignment_points(segments, spacing)` gives exact points (closed form on straights and
arcs, a fine Simpson integral on transitions) to feed `build_path_database` and to check
its table against.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from pancat.errors import InputError

_KINDS = ("straight", "arc", "transition")


@dataclass(frozen=True)
class Segment:
    """One alignment element.

    Attributes:
        kind: "straight", "arc" or "transition".
        length: along the track [m], > 0.
        radius: signed radius at the segment's end [m] (> 0 left); inf for straight.
        cant: roll angle of the track frame at the segment's end [rad], right-handed
            about the direction of travel (> 0 raises the left rail): a left-hand curve
            (radius > 0) is banked by a negative cant, a right-hand curve by a positive.
    """

    kind: str
    length: float
    radius: float = math.inf
    cant: float = 0.0


def _curvature_at(seg: Segment, k0: float, s: np.ndarray) -> np.ndarray:
    k1 = 0.0 if math.isinf(seg.radius) else 1.0 / seg.radius
    if seg.kind == "straight":
        return np.zeros_like(s)
    if seg.kind == "arc":
        return np.full_like(s, k1)
    return k0 + (k1 - k0) * s / seg.length


def alignment_points(segments: Sequence[Segment], spacing: float,
                     start: tuple[float, float, float] = (0.0, 0.0, 0.0)
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Exact points along the alignment every `spacing` metres (plus the end point).

    Returns:
        arc: arc length [m], shape (n,); points [m], shape (n, 3); curvature [1/m],
        shape (n,); cant [rad], shape (n,).

    Raises:
        InputError: unknown segment kind, non-positive length or spacing.
    """
    if not (spacing > 0):
        raise InputError("alignment", "spacing", f"must be > 0 m, got {spacing!r}")
    total = 0.0
    for i, seg in enumerate(segments):
        if seg.kind not in _KINDS:
            raise InputError("alignment", f"segments[{i}].kind", f"must be one of {_KINDS}")
        if not seg.length > 0:
            raise InputError("alignment", f"segments[{i}].length", "must be > 0 m")
        total += seg.length
    arc = np.append(np.arange(0.0, total, spacing), total)
    fine = np.linspace(0.0, total, int(math.ceil(total / 0.05)) * 2 + 1)
    kappa_f, cant_f = _profiles(segments, fine)
    heading = _cumulative_simpson(kappa_f, fine)
    x = _cumulative_simpson(np.cos(heading), fine) + start[0]
    y = _cumulative_simpson(np.sin(heading), fine) + start[1]
    pts = np.column_stack((np.interp(arc, fine, x), np.interp(arc, fine, y),
                           np.full(arc.shape, start[2])))
    kappa, cant = _profiles(segments, arc)
    return arc, pts, kappa, cant


def _profiles(segments: Sequence[Segment], s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    kappa, cant = np.zeros_like(s), np.zeros_like(s)
    s0, k0, c0 = 0.0, 0.0, 0.0
    for seg in segments:
        mask = (s >= s0) & (s <= s0 + seg.length)
        local = s[mask] - s0
        kappa[mask] = _curvature_at(seg, k0, local)
        cant[mask] = c0 + (seg.cant - c0) * local / seg.length
        k0 = float(_curvature_at(seg, k0, np.array([float(seg.length)]))[0])
        s0, c0 = s0 + seg.length, seg.cant
    return kappa, cant


def _cumulative_simpson(f: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Cumulative integral on a uniform odd grid; exact for cubics at even nodes."""
    h = s[1] - s[0]
    out = np.zeros_like(f)
    out[2::2] = np.cumsum(h / 3.0 * (f[0:-2:2] + 4.0 * f[1:-1:2] + f[2::2]))
    # odd nodes: trapezoid half-step from the previous even node with a midpoint fix
    out[1::2] = out[0:-1:2] + h / 12.0 * (5.0 * f[0:-1:2] + 8.0 * f[1::2] - f[2::2])
    return out


RAIL_SPACING_M = 1.5
"""Distance between the rails' running circles [m] that turns a cant into an angle,
phi = arcsin(cant / 1.5 m) (standard gauge 1.435 m plus one rail head)."""


def cant_angle(cant_m: float, turn: str) -> float:
    """Track-frame roll angle [rad] of a cant [m] on a curve turning `turn` ("left"/"right").

    The outer rail is raised: a left-hand curve rolls the frame by a negative angle.
    """
    phi = math.asin(cant_m / RAIL_SPACING_M)
    return -phi if turn == "left" else phi


class TrackAlignment:
    """A track alignment as functions of the arc length s along the centre line.

    Args:
        segments: the `Segment`s, first starting at s = 0 heading along +x.
        staggers: per segment, the contact-wire stagger list of the supports standing on
            it [m] (left positive, cycled) or None for the catenary's own.
        source: file name for error messages.

    Beyond its end the alignment continues with the curvature and cant of its end (the
    line's last stations may lie past the run; they never carry a pantograph).
    """

    def __init__(self, segments: Sequence[Segment],
                 staggers: Sequence[Sequence[float] | None] | None = None,
                 source: str = "alignment") -> None:
        self.segments = list(segments)
        self.staggers: list[Sequence[float] | None] = (
            list(staggers) if staggers is not None else [None] * len(self.segments))
        self.source = source
        if not self.segments:
            raise InputError(source, "track.segments", "at least one segment")
        alignment_points(self.segments, 1.0)  # validates kinds and lengths
        self.ends = np.cumsum([seg.length for seg in self.segments])
        self.length = float(self.ends[-1])

    def profiles(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Curvature [1/m] (> 0 left) and cant angle [rad] at s [m], shapes like s."""
        return _profiles(self.segments, np.clip(np.asarray(s, dtype=float), 0.0, self.length))

    def segment_of(self, s: float) -> int:
        """Index of the segment s [m] lies on (the last one past the end)."""
        return min(int(np.searchsorted(self.ends, s, side="right")), len(self.segments) - 1)

    def support_stagger(self, support_x: np.ndarray, default: np.ndarray) -> np.ndarray:
        """Stagger at each support [m]: its segment's list (cycled), or `default`."""
        out = np.array(default, dtype=float)
        counts: dict[int, int] = {}
        for i, x in enumerate(support_x):
            seg = self.segment_of(float(x))
            lst = self.staggers[seg]
            if lst:
                n = counts.get(seg, 0)
                out[i] = lst[n % len(lst)]
                counts[seg] = n + 1
        return out

    def path_points(self, spacing: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(arc [m] (n,), centre-line points at rail level [m] (n, 3), cant angle [rad] (n,))."""
        arc, pts, _, cant = alignment_points(self.segments, spacing)
        return arc, pts, cant

    def heading(self, s: ArrayLike) -> np.ndarray:
        """Heading psi [rad] of the centre line at s [m] from +x (> 0 turned left)."""
        fine = np.linspace(0.0, self.length, int(math.ceil(self.length / 0.5)) + 1)
        kappa, _ = _profiles(self.segments, fine)
        psi = np.concatenate(([0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1])
                                               * np.diff(fine))))
        sa = np.asarray(s, dtype=float)
        beyond = np.maximum(sa - self.length, 0.0) * kappa[-1]
        return np.asarray(np.interp(sa, fine, psi) + beyond)
