"""Building a coupled run from a scenario, with the input checks that come before it.

Every check raises `InputError(scenario.source, field, reason)` before anything is
simulated: a run longer than the line, a pantograph starting off the catenary (before
the line's start or laterally off its strip), an analysis window outside the run, a
speed <= 0.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, cast

import numpy as np

from pancat.catenary import assembly as asm
from pancat.catenary import build_model, load_catenary
from pancat.catenary.curved import track_to_canted
from pancat.coupling.base_sway import BaseSway, section_is_on, sinusoidal_perturbation
from pancat.coupling.cosim import CoupledPantograph
from pancat.coupling.start import default_base_height, design_wire_y, strip_centre
from pancat.coupling.track_frame import TrackFrame
from pancat.errors import InputError
from pancat.pantograph import load_pantograph
from pancat.pantograph.track import Segment, TrackAlignment, cant_angle
from pancat.results.statistics import window_from_section

if TYPE_CHECKING:
    from pancat.catenary.model import CatenaryModel
    from pancat.catenary.overlap import OverlapModel
    from pancat.config import Scenario
    from pancat.coupling.contact import ContactLaw
    from pancat.results.statistics import AnalysisWindow

RECORD_RATE_HZ = 1000.0
"""Minimum recording rate of the time series [Hz]: 50x the 20 Hz band of EN 50317, so the
filtered maximum and minimum are resolved."""


def scenario_planes(scenario: Scenario) -> str:
    """Catenary planes to simulate: "auto" -> "both" if wind loads the catenary laterally."""
    planes = scenario.catenary.planes
    if planes == "auto":
        return "both" if scenario.wind.on_catenary else "vertical"
    return planes


def build_catenary(scenario: Scenario, planes: str, ideal: bool = False) -> CatenaryModel:
    """The catenary model of the scenario (spans and element size overrides applied), on
    the scenario's track (`track_alignment`) when it has one; with `ideal`, the line as
    designed (no imperfections, no climate)."""
    sec, source = scenario.catenary, scenario.source
    try:
        spec = load_catenary(sec.name)
    except InputError as exc:
        raise InputError(source, "catenary.name", str(exc)) from None
    if spec.tension_lengths is not None and len(spec.tension_lengths.spans) > 1:
        from pancat.coupling.overlap_setup import build_overlap_catenary

        return build_overlap_catenary(scenario, spec, planes)
    if sec.spans is not None:
        spec = dataclasses.replace(spec, spans=dataclasses.replace(spec.spans, count=sec.spans))
    try:
        imp = scenario.imperfections or spec.imperfections
        track = track_alignment(scenario)
        if not ideal and (imp is not None or scenario.climate is not None):  # the built line
            if track is not None:
                raise InputError(source, "track", "imperfections and climate loads are not "
                                 "supported on a curved track yet (give one or the other)")
            from pancat.catenary.line import build_line_model

            return build_line_model(spec, sec.element_size_m, planes, imp,
                                    scenario.climate, source)
        return build_model(spec, element_size_m=sec.element_size_m, planes=planes,
                           track=track)
    except ValueError as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(source, "catenary.element_size_m", str(exc)) from None


def pantograph_names(n: int) -> list[str]:
    """"leading", then "trailing" (or "trailing_1", "trailing_2", ... for several)."""
    if n == 1:
        return ["leading"]
    if n == 2:
        return ["leading", "trailing"]
    return ["leading"] + [f"trailing_{k}" for k in range(1, n)]


def build_pantographs(scenario: Scenario, model: CatenaryModel, law: ContactLaw
                      ) -> list[CoupledPantograph]:
    """Load each pantograph (timestep = the run's dt) with its offset and base height."""
    out = []
    names = pantograph_names(len(scenario.pantographs))
    for k, sec in enumerate(scenario.pantographs):
        try:
            panto = load_pantograph(sec.model, orientation=sec.orientation,
                                    timestep=scenario.run.dt_s)
        except InputError as exc:
            raise InputError(scenario.source, f"pantographs.{k}.model", str(exc)) from None
        force = panto.static_force_N if sec.static_force_N is None else sec.static_force_N
        x = scenario.run.start_m - sec.offset_m + strip_centre(panto)[0]
        base = default_base_height(panto, model, min(max(x, 0.0), model.geometry.length_m),
                                   law, force)
        out.append(CoupledPantograph(names[k], panto, sec.offset_m, base, 0.0, force))
    return out


def track_alignment(scenario: Scenario) -> TrackAlignment | None:
    """The scenario's `[track]` as a `TrackAlignment` (None without a track section)."""
    sec = scenario.track
    if sec is None:
        return None
    segments = []
    for seg in sec.segments:
        if seg.radius_m is None:
            radius, cant = math.inf, 0.0
        else:
            sign = 1.0 if seg.turn == "left" else -1.0
            radius, cant = sign * seg.radius_m, cant_angle(seg.cant_mm / 1000.0, seg.turn)
        segments.append(Segment(seg.kind, seg.length_m, radius, cant))
    return TrackAlignment(segments, [seg.stagger_m for seg in sec.segments],
                          source=scenario.source or "track")


def attach_sway(scenario: Scenario, pans: list[CoupledPantograph]) -> None:
    """Give every pantograph the scenario's moving train frame, if any: the track's
    (`track_frame`) or the carbody perturbation's (`base_sway`)."""
    section = scenario.base_perturbation
    alignment = track_alignment(scenario)
    if alignment is not None:
        if section_is_on(section):
            raise InputError(scenario.source, "base_perturbation", "a carbody perturbation "
                             "on a [track] is not supported (give one or the other)")
        tr = scenario.track
        assert tr is not None  # the alignment is built from it
        for cp in pans:
            cp.sway = TrackFrame(cp.panto, alignment, scenario.run.speed_ms,
                                 cp.base_height_m, cp.base_lateral_m,
                                 tr.flexibility_coefficient, tr.roll_centre_height_m)
        return
    if not section_is_on(section):
        return
    duration = scenario.run.length_m / scenario.run.speed_ms
    for k, cp in enumerate(pans):
        try:
            cp.sway = BaseSway(cp.panto, sinusoidal_perturbation(section, duration,
                                                                 scenario.source),
                               scenario.run.speed_ms, cp.base_height_m, cp.base_lateral_m)
        except ValueError as exc:
            raise InputError(scenario.source, f"pantographs.{k}.model",
                             f"carbody perturbation: {exc}") from None


def n_steps_of(scenario: Scenario) -> int:
    """Steps of the run: distance / speed / dt, rounded [-]."""
    run = scenario.run
    return int(round(run.length_m / run.speed_ms / run.dt_s))


def check_run(scenario: Scenario, model: CatenaryModel, pans: list[CoupledPantograph]) -> int:
    """Check speed, line coverage and strip coverage; returns the number of steps."""
    run, src = scenario.run, scenario.source
    if not (math.isfinite(run.speed_kmh) and run.speed_kmh > 0):
        raise InputError(src, "run.speed_kmh", f"must be > 0, got {run.speed_kmh}")
    x0, x1 = float(model.geometry.support_x[0]), model.geometry.length_m
    extent = getattr(model, "extent_m", None)  # a line of tension lengths: world x
    if extent is not None:
        x0, x1 = float(extent[0, 0]), float(extent[-1, 1])
    for k, cp in enumerate(pans):
        sx = strip_centre(cp.panto)[0]
        start = run.start_m - cp.offset_m + sx
        if start < x0:
            field = "run.start_m" if k == 0 else f"pantographs.{k}.offset_m"
            raise InputError(src, field, f"pantograph {cp.name} starts at x = {start:.2f} m, "
                             f"off the catenary [{x0:.1f}, {x1:.1f}] m")
        if start >= x1:
            field = "run.start_m" if k == 0 else f"pantographs.{k}.offset_m"
            raise InputError(src, field, f"pantograph {cp.name} starts at x = {start:.2f} m, "
                             f"beyond the line's end {x1:.1f} m")
        if start + run.length_m > x1:
            raise InputError(src, "run.length_m", f"the run ends at x = "
                             f"{start + run.length_m:.2f} m, beyond the line's end {x1:.1f} m")
        _check_on_strip(cp, model, start, src, k)
    if scenario.track is not None:
        check_track(scenario, model, pans)
    if extent is not None:
        from pancat.coupling.overlap_setup import check_overlap_run

        check_overlap_run(scenario, cast("OverlapModel", model), pans)  # it has extent_m
    return n_steps_of(scenario)


def check_track(scenario: Scenario, model: CatenaryModel,
                pans: list[CoupledPantograph]) -> None:
    """The track covers the run, the run starts on straight level track, and the contact
    wire's stagger at the supports and its chord at mid-span lie within the strip.

    Raises:
        InputError: naming `track.segments...` (or `run.start_m`) and what is wrong.
    """
    run, src, alignment = scenario.run, scenario.source, track_alignment(scenario)
    assert alignment is not None  # called only for a scenario on a [track]
    for k, cp in enumerate(pans):
        start = run.start_m - cp.offset_m
        end = start + strip_centre(cp.panto)[0] + run.length_m
        if end > alignment.length + 1e-9:
            raise InputError(src, "track.segments", f"the alignment is "
                             f"{alignment.length:.1f} m long, shorter than the run of "
                             f"{cp.name} (to x = {end:.1f} m)")
        kappa, phi = alignment.profiles(np.array([start]))
        if kappa[0] != 0.0 or phi[0] != 0.0:
            field = "run.start_m" if k == 0 else f"pantographs.{k}.offset_m"
            raise InputError(src, field, f"{cp.name} starts at x = {start:.1f} m on a curve "
                             "or on cant: a run on a [track] must start on straight, level "
                             "track")
    half = min(0.5 * math.dist(*(v.tolist() for v in cp.panto.contact_segment()))
               for cp in pans)
    _check_track_stagger(model, alignment, half, src)


def _check_track_stagger(model: CatenaryModel, alignment: TrackAlignment, half: float,
                         src: str | None) -> None:
    g = model.geometry
    sx, station = g.support_x, g.station_x
    design = model.lateral_design_full[asm.full_dof(np.arange(station.size), asm.CONTACT)]
    z_design = model.vertical.design_full[asm.full_dof(np.arange(station.size), asm.CONTACT)]
    _, phi = alignment.profiles(station)
    stagger, _ = track_to_canted(design, z_design, phi)
    inside = sx <= alignment.length + 1e-9
    for i_s in np.flatnonzero(inside):
        seg = alignment.segment_of(float(sx[i_s]))
        y = float(stagger[g.support_station[i_s]])
        if abs(y) > half and alignment.staggers[seg]:
            raise InputError(src, f"track.segments.{seg}.stagger_m", f"stagger {y:+.3f} m at "
                             f"the support x = {sx[i_s]:.1f} m is outside the strip's working "
                             f"half-length {half:.3f} m")
    for i in range(sx.size - 1):
        if not (inside[i] and inside[i + 1]):
            continue
        a, b = g.support_station[i], g.support_station[i + 1]
        j = a + int(np.argmax(np.abs(stagger[a:b + 1])))
        y = float(stagger[j])
        if abs(y) > half:
            seg = alignment.segment_of(float(station[j]))
            span = float(sx[i + 1] - sx[i])
            ends = 0.5 * (stagger[a] + stagger[b])
            sag = abs(y - ends)
            r_min = span**2 / (8.0 * max(half - abs(ends) * np.sign(y) * np.sign(ends), 1e-9))
            field = (f"track.segments.{seg}.radius_m" if sag > 1e-3
                     else f"track.segments.{seg}.stagger_m")
            raise InputError(src, field, f"the contact wire reaches y = {y:+.3f} m at "
                             f"x = {station[j]:.1f} m, outside the strip's working "
                             f"half-length {half:.3f} m: the {span:.0f} m spans need a "
                             f"radius of at least {r_min:.0f} m here")


def _check_on_strip(cp: CoupledPantograph, model: CatenaryModel, x: float, src: str | None,
                    k: int) -> None:
    p, q = cp.panto.contact_segment()
    half = 0.5 * math.dist(p.tolist(), q.tolist())
    y = design_wire_y(model, x)
    if abs(y - cp.base_lateral_m) > half:
        raise InputError(src, f"pantographs.{k}", f"the contact wire at the start (y = "
                         f"{y:.3f} m) is off the strip (half-length {half:.3f} m)")


def run_window(scenario: Scenario, model: CatenaryModel,
               pans: list[CoupledPantograph]) -> AnalysisWindow:
    """The analysis window; must lie inside every pantograph's run [m]."""
    a, run, src = scenario.analysis, scenario.run, scenario.source
    field = ("analysis.window_m" if a.window_m is not None else
             "analysis.spans" if a.spans is not None else "analysis.skip_m")
    try:
        window = window_from_section(a, getattr(model, "line_support_x",
                                                model.geometry.support_x), run.start_m)
    except InputError as exc:
        raise InputError(src, field, exc.reason) from None
    for cp in pans:
        lo = run.start_m - cp.offset_m
        hi = lo + run.length_m
        end = window.end_m if math.isfinite(window.end_m) else hi
        if window.start_m < lo - 1e-9 or end > hi + 1e-9 or window.start_m >= hi:
            raise InputError(src, field, f"window [{window.start_m:.1f}, {end:.1f}] m is "
                             f"outside the run of {cp.name} [{lo:.1f}, {hi:.1f}] m")
    return window


def record_interval(dt_s: float) -> int:
    """Steps between recorded samples so the rate stays >= `RECORD_RATE_HZ` [-]."""
    return max(1, int(math.floor(1.0 / (dt_s * RECORD_RATE_HZ) + 1e-9)))
