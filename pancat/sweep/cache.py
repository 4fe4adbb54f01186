"""Per-worker reuse across sweep cases: catenary models and wind fields (results exact).

Catenary models. Building a catenary (meshing, form-finding, assembly of the plane
matrices) depends only on the scenario's ``[catenary]`` section and the simulated
planes, not on the train speed, the wind or the seed, and a run does not modify the
model (`pancat.simulation.prepare_run`). Each worker keeps the last few models it built,
keyed by the catenary file (path and modification time), spans, element size and planes.
The time integrator (its factorisation depends on dt) and the static start (it depends
on the pantograph and the mean wind) are built per run.

Wind fields. The turbulent field along the line does not depend on the train speed (the
pantograph samples it along x0 + V t; the wires feel it at fixed nodes), so one
realisation can serve every train speed of a wind point. `plan_shared_wind` gives each
case the duration of the field of its wind point: the longest run among the cases that
share the wind (same wind section, seed and line) plus the loop's margin — fixed by the
sweep file, so a case's result does not depend on which worker ran what before it. A
worker generates that field once (`shared_field`) and gives each run its first
``T_run + margin`` seconds: the restriction of one stationary realisation to the run's
interval. (A stand-alone ``pancat run`` of the same scenario draws a field of its own
length, i.e. another realisation of the same process.)
"""

from __future__ import annotations

import dataclasses
import math
from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

from pancat.resources import data_dir, resolve_named_file

MAX_MODELS = 4
"""Models kept per worker (a 20-span, two-plane line holds about 17 000 DOF)."""
MAX_FIELDS = 4
"""Wind fields kept per worker (20 spans, 13 s: about 2 x 1300 x 400 floats)."""

_MODELS: OrderedDict[tuple, object] = OrderedDict()
_FIELDS: OrderedDict[tuple, object] = OrderedDict()
_STATS = {"hits": 0, "misses": 0, "field_hits": 0, "field_misses": 0}


def _lru_get(cache: OrderedDict, key: tuple, build, limit: int, stat: str) -> tuple[Any, bool]:
    if key in cache:
        cache.move_to_end(key)
        _STATS[f"{stat}hits"] += 1
        return cache[key], True
    value = build()
    cache[key] = value
    while len(cache) > limit:
        cache.popitem(last=False)
    _STATS[f"{stat}misses"] += 1
    return value, False


def line_key(scenario) -> tuple:
    """The line's identity: catenary file (resolved path, mtime) and span count."""
    sec = scenario.catenary
    path = resolve_named_file(sec.name, data_dir("catenaries"), ".toml", "catenary")
    return (str(path.resolve()), path.stat().st_mtime_ns, sec.spans)


def cached_model(scenario) -> tuple[Any, bool]:
    """The scenario's catenary model from this process's cache (built on a miss).

    Returns:
        (model, hit): the `CatenaryModel` and whether it came from the cache.
    """
    from pancat.coupling.setup import build_catenary, scenario_planes

    planes = scenario_planes(scenario)
    key = (*line_key(scenario), scenario.catenary.element_size_m, planes)
    return _lru_get(_MODELS, key, lambda: build_catenary(scenario, planes), MAX_MODELS, "")


def wind_key(scenario) -> tuple:
    """What the generated wind field depends on: the line and the wind (not its targets)."""
    wind = dataclasses.replace(scenario.wind, on_catenary=False, on_pantograph=False)
    return (line_key(scenario), wind)


def plan_shared_wind(scenarios: Sequence) -> list[float | None]:
    """Field duration [s] of each scenario's shared wind (None: no generated wind).

    The longest ``length / speed`` among the scenarios with the same `wind_key`, plus the
    wind coupling's margin (`pancat.coupling.wind_coupling.DURATION_MARGIN_S`).
    """
    from pancat.coupling.wind_coupling import DURATION_MARGIN_S, run_duration_s

    longest: dict[tuple, float] = {}
    keys = []
    for sc in scenarios:
        key = wind_key(sc) if sc.wind.any_on else None
        keys.append(key)
        if key is not None:
            longest[key] = max(longest.get(key, 0.0), run_duration_s(sc))
    return [None if k is None else longest[k] + DURATION_MARGIN_S for k in keys]


def shared_field(scenario, geometry, duration_s: float) -> tuple[Any, bool]:
    """The run's part of the shared field of `duration_s` [s] (generated on a miss).

    Returns:
        (field, hit): a `wind.WindField` covering ``T_run + margin`` and whether the full
        field came from the cache.
    """
    from pancat.coupling.wind_coupling import (
        DURATION_MARGIN_S,
        field_sections,
        run_duration_s,
        wind_params,
    )
    from wind import generate_field

    def build():
        x = field_sections(geometry, scenario.wind.section_step_m)
        return generate_field(wind_params(scenario.wind, scenario.source), x, duration_s)

    full, hit = _lru_get(_FIELDS, (wind_key(scenario), duration_s), build, MAX_FIELDS,
                         "field_")
    return field_prefix(full, run_duration_s(scenario) + DURATION_MARGIN_S), hit


def field_prefix(field, duration_s: float):
    """The first `duration_s` [s] of a field (same sections, amplitudes and spectra)."""
    n = min(field.t_s.size, int(math.floor(duration_s / field.params.time_step_s + 1e-9)) + 1)
    return dataclasses.replace(field, t_s=field.t_s[:n], u_ms=field.u_ms[:n],
                               w_ms=field.w_ms[:n])


def cache_stats() -> dict[str, int]:
    """Hits and misses of this process's caches."""
    return dict(_STATS)


def clear_cache() -> None:
    """Forget every cached model and field (and the counters)."""
    _MODELS.clear()
    _FIELDS.clear()
    _STATS.update(hits=0, misses=0, field_hits=0, field_misses=0)
