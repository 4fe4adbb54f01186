"""Catenary description as data: one strict TOML file per catenary.

A file has the tables ``[spans]``, ``[geometry]``, ``[contact_wire]``, ``[messenger_wire]``,
``[droppers]``, ``[steady_arm]``, ``[supports]``, ``[damping]`` and ``[mesh]`` plus the
top-level keys ``name`` and ``description`` (optional: ``[imperfections]``, and
``[tension_lengths]`` for a line of several tension lengths with overlaps); the shipped
files in ``pancat/data/catenaries`` comment every key. Unknown, missing or mistyped keys
and out-of-range values fail at load with an `InputError` naming the file, the dotted
field and the reason.

Public API:
    load_catenary(name_or_path, n_spans=None) -> CatenarySpec
    catenary_from_mapping(data, source="<mapping>") -> CatenarySpec
    shipped_catenaries() -> list[str]
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from pancat.catenary.imperfections import ImperfectionSection
from pancat.errors import InputError
from pancat.resources import data_dir, resolve_named_file
from pancat.strict import (
    checks,
    from_mapping,
    in_range,
    increasing,
    load_toml,
    nonempty,
    nonnegative,
    one_of,
    positive,
)


@dataclass(frozen=True)
class Spans:
    """Spans of the line (all of one length) [-], [m]."""

    count: int = field(metadata=checks(positive))
    length_m: float = field(metadata=checks(positive))


@dataclass(frozen=True)
class Geometry:
    """Design geometry of one span, repeated along the line.

    Heights are measured from the rail top; y is lateral (left positive).
    """

    contact_wire_height_m: float = field(metadata=checks(positive))
    encumbrance_m: float = field(metadata=checks(positive))
    stagger_m: list[float] = field(metadata=checks(nonempty, in_range(-0.6, 0.6)))
    messenger_stagger_m: list[float] = field(metadata=checks(nonempty, in_range(-0.6, 0.6)))
    presag_m: float = field(metadata=checks(nonnegative))
    presag_shape: str = field(metadata=checks(one_of("end_droppers", "supports")))
    dropper_positions_m: list[float] = field(metadata=checks(increasing))
    mast_side: str = field(metadata=checks(one_of("left", "right")))


@dataclass(frozen=True)
class Wire:
    """A tensioned wire (contact or messenger)."""

    tension_N: float = field(metadata=checks(positive))
    mass_per_length_kg_per_m: float = field(metadata=checks(positive))
    bending_stiffness_N_m2: float = field(metadata=checks(nonnegative))
    lateral_bending_stiffness_N_m2: float = field(metadata=checks(nonnegative))
    diameter_m: float = field(metadata=checks(positive))
    drag_coefficient: float = field(metadata=checks(positive))
    # termination: "balance_weight" (tension constant) or "fixed" (tension from the length
    # compatibility under temperature and ice: needs EA and the expansion coefficient)
    termination: str = field(default="balance_weight",
                             metadata=checks(one_of("balance_weight", "fixed")))
    axial_rigidity_N: float | None = field(default=None, metadata=checks(positive))
    thermal_expansion_per_K: float | None = field(default=None, metadata=checks(positive))


@dataclass(frozen=True)
class Droppers:
    """Droppers: axial bars that carry tension only.

    Exactly one of ``axial_stiffness_N_per_m`` (the same for every dropper) and
    ``axial_rigidity_N`` (EA; stiffness EA/L from each dropper's form-found length L).
    """

    mass_per_length_kg_per_m: float = field(metadata=checks(nonnegative))
    messenger_clamp_mass_kg: float = field(metadata=checks(nonnegative))
    contact_clamp_mass_kg: float = field(metadata=checks(nonnegative))
    axial_stiffness_N_per_m: float | None = field(default=None, metadata=checks(positive))
    axial_rigidity_N: float | None = field(default=None, metadata=checks(positive))
    slack: bool = True

    def cross_check(self) -> list[tuple[str, str]]:
        given = [self.axial_stiffness_N_per_m is not None, self.axial_rigidity_N is not None]
        if sum(given) != 1:
            return [("axial_stiffness_N_per_m", "give exactly one of axial_stiffness_N_per_m "
                     "and axial_rigidity_N")]
        return []


@dataclass(frozen=True)
class SteadyArm:
    """Steady (registration) arm holding the contact wire at each intermediate support."""

    mass_kg: float = field(metadata=checks(nonnegative))
    vertical_stiffness_N_per_m: float = field(metadata=checks(nonnegative))
    lateral_stiffness_N_per_m: float = field(metadata=checks(nonnegative))
    length_m: float = field(metadata=checks(positive))
    hinge_rise_m: float = field(metadata=checks(nonnegative))


@dataclass(frozen=True)
class Supports:
    """Messenger supports (cantilevers) and the line's ends."""

    messenger_vertical_stiffness_N_per_m: float = field(metadata=checks(nonnegative))
    messenger_lateral_stiffness_N_per_m: float = field(metadata=checks(nonnegative))
    line_ends: str = field(metadata=checks(one_of("pinned", "supported")))


@dataclass(frozen=True)
class Damping:
    """Rayleigh damping C = alpha M + beta K."""

    rayleigh_alpha_per_s: float = field(metadata=checks(nonnegative))
    rayleigh_beta_s: float = field(metadata=checks(nonnegative))


@dataclass(frozen=True)
class Mesh:
    """Default finite-element size (overridable when the model is built)."""

    element_size_m: float = field(metadata=checks(positive))


@dataclass(frozen=True)
class TensionLengths:
    """A line of several tension lengths joined by overlaps (`pancat.catenary.overlap`).

    Supports stand every ``spans.length_m`` along the whole line (``spans.count`` spans).
    Tension length j has ``spans[j]`` spans, its first and last support being its
    anchors (the wires pinned there, tension constant: balance weights); consecutive
    lengths share ``overlap_spans`` spans. In an overlap the two contact wires run
    ``lateral_distance_m`` apart (the earlier length on the left, +y), and the wire going
    out of running rises towards its anchor: ``rise_m[i]`` is its height above the
    running height at the i-th overlap support counted from its anchor (the incoming
    length mirrors it). Both wires are at running height where both rises are 0.
    """

    spans: list[int] = field(metadata=checks(nonempty, positive))
    overlap_spans: int = field(metadata=checks(positive))
    lateral_distance_m: float = field(metadata=checks(in_range(0.0, 1.2, hi_open=True),
                                                      positive))
    rise_m: list[float] = field(metadata=checks(nonempty, nonnegative))

    def cross_check(self) -> list[tuple[str, str]]:
        n_o, r = self.overlap_spans, self.rise_m
        if len(r) != n_o + 1:
            return [("rise_m", f"needs overlap_spans + 1 = {n_o + 1} values (one per overlap "
                     f"support, from the anchor inwards), got {len(r)}")]
        out = []
        if len(self.spans) > 1 and not any(
                r[i] == 0.0 and r[n_o - i] == 0.0 and r[i + 1] == 0.0 and r[n_o - i - 1] == 0.0
                for i in range(n_o)):
            out.append(("rise_m", f"the two contact wires never reach equal height in the "
                        f"overlap: {r} leaves no span where both wires' rise is 0 (the "
                        f"outgoing wire has rise_m reversed)"))
        for j, n in enumerate(self.spans):
            need = n_o * ((j > 0) + (j < len(self.spans) - 1)) + 1
            if len(self.spans) > 1 and n < need:
                out.append(("spans", f"tension length {j} has {n} spans; with its overlaps "
                            f"of {n_o} spans it needs at least {need}"))
        return out

    @property
    def total_spans(self) -> int:
        """Spans of the whole line [-]."""
        return sum(self.spans) - (len(self.spans) - 1) * self.overlap_spans


@dataclass(frozen=True)
class CatenarySpec:
    """A complete catenary description (see the module docstring)."""

    name: str
    description: str
    spans: Spans
    geometry: Geometry
    contact_wire: Wire
    messenger_wire: Wire
    droppers: Droppers
    steady_arm: SteadyArm
    supports: Supports
    damping: Damping
    mesh: Mesh
    imperfections: ImperfectionSection | None = None  # the built line's (optional)
    tension_lengths: TensionLengths | None = None  # several lengths with overlaps (optional)

    def cross_check(self) -> list[tuple[str, str]]:
        g, span = self.geometry, self.spans.length_m
        out = []
        if g.dropper_positions_m and not (
            0.0 < g.dropper_positions_m[0] and g.dropper_positions_m[-1] < span
        ):
            out.append(("geometry.dropper_positions_m",
                        f"every dropper must lie strictly inside its span (0, {span}) m"))
        if g.presag_m > 0 and g.presag_shape == "end_droppers" and len(g.dropper_positions_m) < 2:
            out.append(("geometry.presag_shape", "end_droppers needs at least two droppers"))
        if g.presag_m >= g.encumbrance_m:
            out.append(("geometry.presag_m", "pre-sag must be smaller than the encumbrance"))
        if self.mesh.element_size_m > span / 2:
            out.append(("mesh.element_size_m", "must be at most half a span"))
        tl = self.tension_lengths
        if tl is not None and len(tl.rise_m) == tl.overlap_spans + 1:
            if tl.total_spans != self.spans.count:
                out.append(("tension_lengths.spans", f"lengths of {tl.spans} spans with "
                            f"overlaps of {tl.overlap_spans} make {tl.total_spans} spans, "
                            f"but spans.count is {self.spans.count}"))
            if len(tl.spans) > 1 and self.supports.line_ends != "pinned":
                out.append(("supports.line_ends", "tension lengths end at their anchors: "
                            "line_ends must be \"pinned\""))
        return out


def shipped_catenaries() -> list[str]:
    """Names of the catenary files shipped with pancat."""
    return sorted(p.stem for p in data_dir("catenaries").glob("*.toml"))


def catenary_from_mapping(data: dict[str, Any], source: str = "<mapping>") -> CatenarySpec:
    """Build a CatenarySpec strictly from a parsed TOML mapping (raises InputError)."""
    return cast(CatenarySpec, from_mapping(CatenarySpec, data, source=source))


def load_catenary(name_or_path: str | Path, n_spans: int | None = None) -> CatenarySpec:
    """Load a catenary by shipped name (``"ln5"``) or path to a TOML file.

    Args:
        name_or_path: shipped name or file path.
        n_spans: override of ``spans.count`` (>= 1), or None to keep the file's.

    Raises:
        InputError: unreadable file, unknown/missing/mistyped key, out-of-range value.
    """
    path = resolve_named_file(name_or_path, data_dir("catenaries"), ".toml", "catenary")
    spec = catenary_from_mapping(load_toml(path), source=str(path))
    if n_spans is not None:
        if isinstance(n_spans, bool) or not isinstance(n_spans, int) or n_spans < 1:
            raise InputError(str(path), "spans.count", f"override must be an integer >= 1, "
                             f"got {n_spans!r}")
        spec = dataclasses.replace(spec, spans=dataclasses.replace(spec.spans, count=n_spans))
    return spec
