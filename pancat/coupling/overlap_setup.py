"""Building and checking a run on a line of several tension lengths (overlaps).

`build_overlap_catenary` builds the `pancat.catenary.overlap.OverlapModel` of a scenario
whose catenary file has ``[tension_lengths]``; `check_overlap_run` checks, before
anything is simulated, what such a run needs: it starts on the first length's own wire
(one wire at the static start), every contact wire in running lies on the strip, and it
asks for nothing the overlap model does not do yet (a curved track, a built line with
imperfections or climate). Each failure is an `InputError` naming the
file and the field.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from pancat.catenary.overlap import OverlapModel, build_overlap_model
from pancat.coupling.start import strip_centre
from pancat.errors import InputError
from pancat.resources import data_dir, resolve_named_file

if TYPE_CHECKING:
    from pancat.catenary.spec import CatenarySpec
    from pancat.config import Scenario
    from pancat.coupling.cosim import CoupledPantograph


def build_overlap_catenary(scenario: Scenario, spec: CatenarySpec, planes: str
                           ) -> OverlapModel:
    """The `OverlapModel` of a scenario's catenary (a file with tension lengths).

    Raises:
        InputError: a spans override, a curved track, imperfections or climate (not
            supported with tension lengths), a bad element size.
    """
    sec, src = scenario.catenary, scenario.source
    if sec.spans is not None and sec.spans != spec.spans.count:
        raise InputError(src, "catenary.spans", f"a line of tension lengths has the "
                         f"{spec.spans.count} spans of its file; remove the override "
                         f"({sec.spans})")
    for name in ("track", "imperfections", "climate"):
        if getattr(scenario, name, None) is not None:
            raise InputError(src, name, f"[{name}] is not supported on a line of several "
                             "tension lengths yet (give one or the other)")
    try:
        model = build_overlap_model(spec, sec.element_size_m, planes)
    except ValueError as exc:
        raise InputError(src, "catenary.element_size_m", str(exc)) from None
    model.source = str(resolve_named_file(sec.name, data_dir("catenaries"), ".toml",
                                          "catenary"))
    return model


def check_overlap_run(scenario: Scenario, model: OverlapModel,
                      pans: list[CoupledPantograph]) -> None:
    """Start on one wire, every wire in running on the strip (see module docstring).

    Raises:
        InputError: naming the scenario's ``run.start_m`` or the catenary file's
            ``tension_lengths.lateral_distance_m`` / ``geometry.stagger_m``.
    """
    run, src = scenario.run, scenario.source
    first_overlap = float(model.extent_m[1, 0])
    for k, cp in enumerate(pans):
        x = run.start_m - cp.offset_m + strip_centre(cp.panto)[0]
        if x >= first_overlap:
            field = "run.start_m" if k == 0 else f"pantographs.{k}.offset_m"
            raise InputError(src, field, f"{cp.name} starts at x = {x:.1f} m: a run on a "
                             f"line of tension lengths starts on the first length's own "
                             f"wire, before the first overlap at x = {first_overlap:.1f} m")
    half = min(0.5 * math.dist(*(v.tolist() for v in cp.panto.contact_segment()))
               for cp in pans)
    base_y = min((cp.base_lateral_m for cp in pans), key=abs)
    check_staggers(model, half, base_y)


def check_staggers(model: OverlapModel, half_m: float, base_y_m: float = 0.0) -> None:
    """Every contact wire at running height lies within the strip's working half-length.

    Raises:
        InputError: (catenary file, ``tension_lengths.lateral_distance_m`` in an overlap
            or ``geometry.stagger_m`` elsewhere, where and how far out).
    """
    span = model.spec.spans.length_m
    running = model.spec.geometry.contact_wire_height_m
    for j, m in enumerate(model.lengths):
        g = m.geometry
        x = g.support_x + model.extent_m[j, 0]
        in_running = np.abs(g.contact_support_z - running) < 1e-9
        out = in_running & (np.abs(g.contact_support_y - base_y_m) > half_m)
        for i in np.flatnonzero(out):
            others = [w for w in model.wires_at(float(x[i])) if w != j]
            field = ("tension_lengths.lateral_distance_m" if others
                     else "geometry.stagger_m")
            raise InputError(getattr(model, "source", model.spec.name), field,
                             f"tension length {j}'s contact wire at the support "
                             f"x = {x[i]:.1f} m (support {round(x[i] / span)}) is at "
                             f"y = {g.contact_support_y[i]:+.3f} m, outside the strip's "
                             f"working half-length {half_m:.3f} m")
