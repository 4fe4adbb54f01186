"""Coupled runs from scenarios: `run_scenario` (one) and `run_ensemble` (several at once).

    from pancat.config import load_scenario
    from pancat.simulation import run_ensemble, run_scenario
    result = run_scenario(load_scenario("en50318_300"), out_dir="runs/en50318_300")
    result.summary["std_force_N"], result.status
    results = run_ensemble([load_scenario("en50318_250"), load_scenario("en50318_300")])

Steps, per member: checks of the scenario against the line (before anything is
simulated, errors name the file and field) -> pantographs -> contact law -> wind hooks (if
any wind is on; `pancat.coupling.wind_coupling.make_wind_hooks`) -> static start in
contact (`pancat.coupling.start`); once for the ensemble: the catenary model and the
ensemble integrator -> the loop (`pancat.coupling.ensemble_loop`), which records each
member once into preallocated arrays (and calls any extra recorders) -> per member:
EN 50317 statistics, `summary.json` and the run folder (`pancat.results`).

Members must be able to share the catenary (`ensemble_key`); each has its own status and
summary, and a member that stops (dewirement, divergence) never stops or changes the
others. `run_scenario` is an ensemble of one. `prepare_run` builds one run as a
`CoSimulation` to run or inspect step by step (benchmarks and tests).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from pancat.catenary import CatenaryIntegrator
from pancat.catenary.ensemble_reference import ReferenceEnsembleIntegrator
from pancat.coupling.contact import contact_law_from_section
from pancat.coupling.cosim import (
    CoSimulation,
    CoupledPantograph,
    LoopHooks,
    LoopOutcome,
    MemberHandle,
)
from pancat.coupling.ensemble_loop import EnsembleLoop, Member
from pancat.coupling.scene import pantograph_meshes, scene_geometry
from pancat.coupling.setup import (
    attach_sway,
    build_catenary,
    build_pantographs,
    check_run,
    pantograph_names,
    record_interval,
    run_window,
    scenario_planes,
    track_alignment,
)
from pancat.coupling.start import StaticStart, static_start
from pancat.errors import InputError
from pancat.health import assess, check_stable
from pancat.kernels import kernel_path
from pancat.outputs import RunFolderBuild, set_mujoco_log
from pancat.prerun import wave_speed_ms
from pancat.recorders import RunEnd, RunMeta
from pancat.results.run_folder import write_run_folder
from pancat.results.statistics import filter_from_section
from pancat.results.summary import summarize_run
from pancat.results.timeseries import RunTimeSeries

if TYPE_CHECKING:
    from pancat.config import Scenario
    from pancat.coupling.contact import ContactLaw
    from pancat.health import NumericalHealth
    from pancat.results.statistics import AnalysisWindow


@dataclass
class PreparedRun:
    """Everything built for a run, ready for `loop.run` (see `run_scenario`).

    Attributes:
        scenario: the scenario; loop: the `CoSimulation`; start: the `StaticStart`;
        n_steps: steps planned [-]; meta: the recorders' `RunMeta`;
        setup_time_s: wall time of the building [s].
    """

    scenario: object
    loop: CoSimulation
    start: StaticStart
    n_steps: int
    meta: RunMeta
    setup_time_s: float


@dataclass
class RunResult:
    """What a run produced.

    Attributes:
        summary: the summary dict (docs/design.md output contract + extra keys, among them
            ``status_kind`` and ``compute_path``).
        series: the recorded time series (leading pantograph first).
        status: "ok", "dewirement", "interrupted" or why the run stopped (diverged).
        outcome: the loop's `LoopOutcome`.
        out_dir: the run folder or None.
        support_uplift_m: steady-arm uplift history [m], shape (n, n_arms).
    """

    summary: dict
    series: RunTimeSeries
    status: str
    outcome: LoopOutcome
    out_dir: Path | None = None
    support_uplift_m: object = None
    extra: dict = field(default_factory=dict)


def _wind_hooks(scenario, model, pantographs: list[CoupledPantograph],
                wind_field=None) -> LoopHooks:
    if not scenario.wind.any_on:
        return LoopHooks()
    try:
        from pancat.coupling.wind_coupling import make_wind_hooks
    except ImportError as exc:
        raise InputError(scenario.source, "wind", f"wind coupling not available ({exc})") \
            from None
    hooks = make_wind_hooks(scenario, _wind_view(model), pantographs, field=wind_field)
    alignment = track_alignment(scenario) if getattr(scenario, "track", None) else None
    if alignment is not None:  # the wind's direction is fixed in the world: turn it
        from pancat.coupling.track_wind import curve_wind_hooks

        hooks = curve_wind_hooks(hooks, scenario, model, pantographs, alignment)
    return hooks


def _wind_view(model):
    """The model as the wind sees it: a line of tension lengths with its stations at their
    world x (`OverlapModel.wind_view`), any other model as it is."""
    view = getattr(model, "wind_view", None)
    return model if view is None else view()


def _strip_half_length(panto) -> float:
    """Half the strip's contact segment P–Q [m] (its working length on each side)."""
    p, q = panto.contact_segment()
    return 0.5 * float(math.dist(p.tolist(), q.tolist()))


def ensemble_key(scenario) -> tuple:
    """What members of one ensemble must share: catenary (name, spans, element size,
    planes), dt, the number of pantographs (the scheme is the same for every run) and
    the track, when there is one (the line's geometry depends on it).

    Built lines that keep the ideal line's mass and stiffness matrices (dropper-length,
    support- and steady-arm-height scatter, profile deviation: `line.keeps_matrices`)
    share the ideal line's key, whatever their seed: they step as members over the ideal
    matrices with their own static state and dropper preloads (`_line_states`). A line
    that changes the matrices (dropper-position scatter, wear, ice, fixed-termination
    temperature) is its own model: members share it only when they describe the same
    line. Scenarios with equal keys can run together in `run_ensemble`.
    """
    cat = scenario.catenary
    line: tuple = ("ideal matrices",)
    if _has_line(scenario) and not _keeps_matrices(scenario):
        line = (repr(getattr(scenario, "imperfections", None)),
                repr(getattr(scenario, "climate", None)))
    key = (str(cat.name), cat.spans, cat.element_size_m, scenario_planes(scenario),
           float(scenario.run.dt_s), len(scenario.pantographs), line)
    track = getattr(scenario, "track", None)
    return key if track is None else (*key, repr(track))


def _has_line(scenario) -> bool:
    """The scenario describes a built line (imperfections or climate, here or in its
    catenary file)."""
    if getattr(scenario, "imperfections", None) is not None \
            or getattr(scenario, "climate", None) is not None:
        return True
    return _file_has_imperfections(str(scenario.catenary.name))


@functools.lru_cache(maxsize=64)
def _file_has_imperfections(name: str) -> bool:
    """The catenary file carries an ``[imperfections]`` table (read once per name: a sweep
    keys every case)."""
    from pancat.catenary.spec import load_catenary

    try:
        return load_catenary(name).imperfections is not None
    except InputError:
        return False


def _keeps_matrices(scenario) -> bool:
    from pancat.catenary.line import scenario_keeps_matrices

    try:
        return scenario_keeps_matrices(scenario)
    except InputError:
        return False


@dataclass
class _MemberParts:
    """What one scenario contributes to an ensemble (built before anything is run)."""

    scenario: Scenario
    pans: list[CoupledPantograph]
    law: ContactLaw
    n_steps: int
    window: AnalysisWindow
    hooks: LoopHooks
    start: StaticStart
    health: NumericalHealth | None = None


def _member_parts(scenario, model, wind_field=None, per_member_wind: bool = True
                  ) -> _MemberParts:
    """Checks of one scenario and its pantographs, law and run length; with
    `per_member_wind`, its wind hooks and static start too (else `_start_member`)."""
    law = contact_law_from_section(scenario.contact)
    pans = build_pantographs(scenario, model, law)
    n_steps = check_run(scenario, model, pans)
    health = assess(scenario, [cp.panto.model for cp in pans], model.element_size_m, law,
                    wave_speed_ms(model.spec))
    check_stable(health, scenario.run.dt_s, scenario.source)
    window = run_window(scenario, model, pans)
    # the start is set by _start_member (here or, under an ensemble wind, by the caller)
    parts = _MemberParts(scenario, pans, law, n_steps, window, LoopHooks(),
                         cast(StaticStart, None), health)
    if per_member_wind:
        parts.hooks = _wind_hooks(scenario, model, pans, wind_field)
        _start_member(parts, model, parts.hooks.static_wire_loads,
                      parts.hooks.static_uplift_N)
    return parts


def _start_member(parts: _MemberParts, model, wire_loads, uplift_N) -> None:
    """The static start in contact (under the mean wind) and the carbody perturbation."""
    scenario, run = parts.scenario, parts.scenario.run
    parts.start = static_start(model, parts.pans, parts.law, run.start_m, wire_loads,
                               run.raising_transient, scenario.source, uplift_N)
    attach_sway(scenario, parts.pans)


def _ensemble_wind(scenarios, model, parts: list[_MemberParts], fields):
    """The ensemble's wind (`wind_ensemble.EnsembleWind`, ENSEMBLE_API section 4) when that
    module is there and some member has wind, else None (per-member hooks instead)."""
    if not any(s.wind.any_on for s in scenarios):
        return None
    try:
        from pancat.coupling.wind_ensemble import make_ensemble_wind
    except ImportError:
        return None
    try:
        return make_ensemble_wind(scenarios, _wind_view(model), [p.pans for p in parts],
                                  fields)
    except ImportError as exc:
        raise InputError(scenarios[0].source, "wind",
                         f"wind coupling not available ({exc})") from None


def _check_model(model, planes: str) -> None:
    if (model.lateral is not None) != (planes == "both"):
        raise ValueError(f"prebuilt catenary model has the wrong planes for {planes!r}")


def _meta(parts: _MemberParts, model, support_x) -> RunMeta:
    scenario, run, pans = parts.scenario, parts.scenario.run, parts.pans
    return RunMeta(
        dt_s=run.dt_s, n_steps=parts.n_steps, pantographs=pantograph_names(len(pans)),
        speed_kmh=run.speed_kmh, window=parts.window,
        filter=filter_from_section(scenario.analysis), support_x_m=np.array(support_x),
        extra={"title": scenario.title, "scenario": scenario.source,
               "catenary": model.spec.name, "element_size_m": model.element_size_m,
               "planes": scenario_planes(scenario), "dt_s": run.dt_s,
               "contact_law": scenario.contact.law, "n_dof": model.n_dof,
               "static_force_N": [cp.static_force_N for cp in pans],
               "start_force_N": list(parts.start.force_N),
               "raising_transient": run.raising_transient,
               "base_perturbation": any(cp.sway is not None for cp in pans),
               "strip_half_length_m": min(_strip_half_length(cp.panto) for cp in pans),
               "numerical_health": cast("NumericalHealth", parts.health).as_dict()},
    )


def prepare_run(scenario, model=None, wind_field=None) -> PreparedRun:
    """Check the scenario and build catenary, pantographs, contact, hooks and start state.

    Args:
        scenario: a `pancat.config.Scenario`.
        model: a prebuilt `CatenaryModel` of this scenario's catenary section and planes
            (reused across runs, e.g. by a sweep worker: the model is not modified by a
            run), or None to build it.
        wind_field: a `wind.WindField` of this scenario's wind over this line covering at
            least the run (e.g. one realisation shared by several train speeds), or None
            to generate it from the scenario.

    Raises:
        InputError: bad input (naming scenario.source and the field), before simulating.
        ValueError: `model` lacks the lateral plane the scenario needs.
    """
    t0 = time.perf_counter()
    planes = scenario_planes(scenario)
    if model is None:
        model = build_catenary(scenario, planes)
    _check_model(model, planes)
    if getattr(model, "lengths", None) is not None:
        raise ValueError("prepare_run builds a one-wire CoSimulation; a line of several "
                         "tension lengths runs with run_scenario / run_ensemble")
    parts = _member_parts(scenario, model, wind_field)
    run = scenario.run
    cat = CatenaryIntegrator(model, dt=run.dt_s, static=parts.start.state)
    loop = CoSimulation(cat, parts.pans, parts.law, run.speed_ms, run.start_m, parts.hooks,
                        static=parts.start.state)
    meta = _meta(parts, model, cat.steady_arm_x)
    return PreparedRun(scenario, loop, parts.start, parts.n_steps, meta,
                       time.perf_counter() - t0)


def _has_ensemble_wind() -> bool:
    """Whether the ensemble wind (`pancat.coupling.wind_ensemble`) is installed."""
    import importlib.util

    return importlib.util.find_spec("pancat.coupling.wind_ensemble") is not None


def ensemble_catenary(model, dt_s: float, statics: Sequence, path: str = "auto",
                      line_states: Sequence | None = None):
    """The ensemble integrator of N members: the compiled `EnsembleIntegrator` when it is
    there and the path allows it, else the reference (N `CatenaryIntegrator`s).

    Raises:
        ValueError: members on built lines (`line_states`) on the reference path (their
            callers run them one by one, each on its own built model).
    """
    try:
        from pancat.catenary.ensemble import EnsembleIntegrator
    except ImportError:
        # an optional module: None marks it missing
        EnsembleIntegrator = None  # type: ignore[misc, assignment]  # noqa: N806
    shared = line_states is not None and any(ls is not None for ls in line_states)
    if EnsembleIntegrator is None or kernel_path(path) == "reference":
        if shared:
            raise ValueError("members on built lines over shared matrices need the compiled "
                             "kernels (run them one by one on the reference path)")
        return ReferenceEnsembleIntegrator(model, dt_s, statics)
    return EnsembleIntegrator(model, dt_s, statics, path=path,
                              line_states=line_states if shared else None)


def _line_models(scenarios, ideal, planes: str, given: Sequence | None) -> list:
    """Per member, its built line (given, or built here) or None for the ideal line."""
    given = [None] * len(scenarios) if given is None else list(given)
    if len(given) != len(scenarios):
        raise ValueError("give one line model (or None) per member")
    out = []
    for s, m in zip(scenarios, given, strict=True):
        if m is None and _has_line(s):
            m = build_catenary(s, planes)
        out.append(None if m is None or getattr(m, "line", None) is None else m)
    return out


def _line_state(ideal, built):
    """`line.MemberState` of a built line over the ideal model (ValueError if it does not
    share the ideal line's matrices, in either plane)."""
    from pancat.catenary.line import ensemble_member_state

    if ideal.lateral is not None:
        li, lb = ideal.lateral, built.lateral
        if lb is None or li.n_dof != lb.n_dof or (li.stiffness != lb.stiffness).nnz \
                or (li.mass != lb.mass).nnz \
                or not np.array_equal(ideal.lateral_design_full, built.lateral_design_full):
            raise ValueError("the built line does not share the ideal line's lateral plane")
    return ensemble_member_state(ideal, built)


def _shifted(static, line_state):
    """A member's static state (about its built line's design) about the ideal design."""
    import dataclasses

    u = dict(static.u)
    u["vertical"] = static.u["vertical"] + line_state.u
    return dataclasses.replace(static, u=u)


def _own_offset(model):
    """A built line's own contact-surface offset as one member's row (or None)."""
    own = getattr(model, "surface_offset", None)
    if own is None:
        return None
    return _OneOffset(float(own.x0_m), float(own.dx_m), np.ravel(own.dz_m)
                      if np.ndim(own.dz_m) == 1 else own.dz_m[0])


@dataclass
class PreparedEnsemble:
    """Everything built for `run_ensemble`, ready for `loop.run` (see `prepare_ensemble`).

    Attributes:
        scenarios: the N scenarios; model: the shared `CatenaryModel`; loop: the
        `EnsembleLoop` (its record started); parts: per member, what it contributed;
        offsets: per member, its contact-surface offset or None; metas: per member, the
        recorders' `RunMeta`; setup_time_s: wall time of the building [s].
    """

    scenarios: list
    model: object
    loop: EnsembleLoop
    parts: list
    offsets: list
    metas: list
    setup_time_s: float


def prepare_ensemble(scenarios: Sequence, model=None, wind_fields: Sequence | None = None,
                     surface_offsets: Sequence | None = None,
                     line_models: Sequence | None = None) -> PreparedEnsemble:
    """Check N scenarios that share a catenary and build their `EnsembleLoop` (what
    `run_ensemble` runs; arguments as there). Raises as `run_ensemble`."""
    t0 = time.perf_counter()
    scenarios = list(scenarios)
    n = len(scenarios)
    if n == 0:
        raise ValueError("an ensemble needs at least one scenario")
    keys = {ensemble_key(s) for s in scenarios}
    if len(keys) > 1:
        raise ValueError(f"scenarios of one ensemble must share catenary, planes, dt and "
                         f"pantograph count; got {sorted(map(str, keys))}")
    fields = [None] * n if wind_fields is None else list(wind_fields)
    offsets = _member_offsets(surface_offsets, n)
    if not len(fields) == len(offsets) == n:
        raise ValueError("give one wind field and offset per member")
    first = scenarios[0]
    planes = scenario_planes(first)
    shared = ensemble_key(first)[6] == ("ideal matrices",) and any(map(_has_line, scenarios))
    if shared and model is not None and getattr(model, "line", None) is not None:
        model = None  # a member's built line: the ensemble steps over the ideal one
    if model is None:
        model = build_catenary(first, planes, ideal=shared)
    _check_model(model, planes)
    lines = [None] * n
    if shared:  # members on built lines over the ideal line's matrices
        lines = _line_models(scenarios, model, planes, line_models)
        offsets = [_own_offset(m) if o is None and m is not None else o
                   for o, m in zip(offsets, lines, strict=True)]
    own = getattr(model, "surface_offset", None)  # a built line's own contact-surface offset
    if own is not None:
        offsets = [_own_offset(model) if o is None else o for o in offsets]
    line_states = [None if m is None else _line_state(model, m) for m in lines]
    # the ensemble wind knows no curved track: members on one take their own hooks, which
    # turn the wind with the track heading (`pancat.coupling.track_wind`)
    wind_module = _has_ensemble_wind() and not any(
        getattr(s, "track", None) is not None for s in scenarios)
    parts = [_member_parts(s, model if m is None else m, f, not wind_module)
             for s, f, m in zip(scenarios, fields, lines, strict=True)]
    wind = _ensemble_wind(scenarios, model, parts, fields) if wind_module else None
    if wind_module:
        for k, p in enumerate(parts):
            loads = None if wind is None else wind.static_wire_loads[k]
            uplift = None if wind is None else wind.static_uplift_N[k]
            _start_member(p, model if lines[k] is None else lines[k], loads, uplift)
    # each member's static state about the ensemble model's design state
    statics = [p.start.state if ls is None else _shifted(p.start.state, ls)
               for p, ls in zip(parts, line_states, strict=True)]
    dt = first.run.dt_s
    cat = ensemble_catenary(model, dt, statics, line_states=line_states)
    members = [Member(p.pans, p.law, p.scenario.run.speed_ms, p.scenario.run.start_m,
                      p.n_steps, p.hooks, st, surface_offset=o)
               for p, st, o in zip(parts, statics, offsets, strict=True)]
    interval = record_interval(dt)
    loop = _loop_class(model)(cat, members, interval, wind=wind)
    loop.start_recording()
    arm_x = cat.steady_arm_x if not hasattr(model, "world_x") else model.world_x(cat.steady_arm_x)
    metas = [_meta(p, model, arm_x) for p in parts]
    return PreparedEnsemble(scenarios, model, loop, parts, offsets, metas,
                            time.perf_counter() - t0)


def run_ensemble(scenarios: Sequence, out_dirs: Sequence | None = None,
                 recorders: Sequence[Sequence] | None = None,
                 progress: Callable[[float, float], None] | None = None, model=None,
                 wind_fields: Sequence | None = None,
                 surface_offsets: Sequence | None = None,
                 line_models: Sequence | None = None) -> list[RunResult]:
    """Run several scenarios that share a catenary together (see module docstring).

    Args:
        scenarios: N `Scenario`s with one `ensemble_key`.
        out_dirs: per member, a run folder or None (None: nothing written).
        recorders: per member, a sequence of extra recorders (e.g. a `RerunRecorder`).
        progress: callable(fraction [0-1], simulated time [s]) of the longest member.
        model: a prebuilt catenary model to reuse (see `prepare_run`), or None.
        wind_fields: per member, a wind field to use instead of generating one, or None.
        surface_offsets: per member, a contact-surface offset
            (`ContactSurfaceOffset` of that member: dz_m of shape (m,) or (1, m)) or None.
        line_models: per member, its built line (`build_catenary` of its scenario) or None
            (built here when its scenario has imperfections); members whose lines keep the
            ideal line's matrices step over the ideal model (`ensemble_key`).

    Returns:
        One `RunResult` per member, in order; a diverged, dewired or interrupted member
        returns normally with its status (its summary keeps the results up to its stop).

    Raises:
        InputError: bad input of any member, before anything is simulated.
        ValueError: scenarios that cannot share a catenary (different `ensemble_key`),
            or a prebuilt model with the wrong planes.
    """
    t0 = time.perf_counter()
    scenarios = list(scenarios)
    n = len(scenarios)
    out_dirs = [None] * n if out_dirs is None else list(out_dirs)
    recorders = [()] * n if recorders is None else [list(r) for r in recorders]
    if not len(out_dirs) == len(recorders) == n:
        raise ValueError("give one out_dir and recorder list per member")
    recorders = [_with_provenance(s, r) for s, r in zip(scenarios, recorders, strict=True)]
    prep = prepare_ensemble(scenarios, model, wind_fields, surface_offsets, line_models)
    loop, parts, metas, model = prep.loop, prep.parts, prep.metas, prep.model
    store, interval = loop.store, loop.record_interval
    assert store is not None  # prepare_ensemble started the recording
    # fresh folders, started before any recorder writes into them (e.g. a .rrd)
    builds = [None if d is None else RunFolderBuild(d) for d in out_dirs]
    folders = [None if b is None else b.start() for b in builds]
    setup = time.perf_counter() - t0
    for k, (meta, recs) in enumerate(zip(metas, recorders, strict=True)):
        meta.extra["setup_time_s"] = setup
        if n > 1:
            meta.extra["ensemble_size"] = n
        if any(getattr(r, "wants_geometry", False) for r in recs):
            handle = MemberHandle(loop, k)
            scene = _scene_of(model)
            loop.states[k].geometry = lambda h=handle, scene=scene: scene(h)
            meta.static = scene(handle)
            meta.meshes = pantograph_meshes(handle)
        for r in recs:
            r.on_start(meta)
    set_mujoco_log(folders[0] if n == 1 else None)  # MuJoCo's log in the run folder or nowhere
    try:
        outcomes = loop.run([list(r) for r in recorders] if any(recorders) else None,
                            progress)
    finally:
        set_mujoco_log(None)
    results = []
    for k, (outcome, meta, recs) in enumerate(zip(outcomes, metas, recorders, strict=True)):
        extra = {**outcome.extra, "compute_path": loop.compute_path}
        if n > 1:
            extra["ensemble_mujoco_models"] = loop.n_models
        end = RunEnd(outcome.status, outcome.wall_time_s, outcome.simulated_time_s,
                     outcome.dewirement, extra)
        for r in recs:
            r.on_end(end)
        series = store.series(k, meta.pantographs)
        if hasattr(loop, "wire_series"):  # a line of tension lengths: per-wire channels
            for ps, cols in zip(series.pantographs, loop.wire_series(k), strict=True):
                ps.extra.update(cols)
        support = store.support_uplift(k)
        summary = summarize_run(series, meta, end, support, interval)
        out_dir = out_dirs[k]
        if out_dir is not None:  # fresh folder: built beside, then swapped in whole
            out = parts[k].scenario.output
            build, folder = builds[k], folders[k]
            assert build is not None and folder is not None  # built for every out_dir
            write_run_folder(folder, series, summary,
                             csv=out.timeseries in ("csv", "both"), plots=out.plots,
                             parquet=out.timeseries in ("parquet", "both"))
            build.commit()
        results.append(RunResult(summary, series, outcome.status, outcome,
                                 None if out_dir is None else Path(out_dir), support))
    return results


def _with_provenance(scenario, recorders) -> list:
    """The member's recorders, with a `ProvenanceRecorder` first unless the caller gave
    one (a sweep passes its own, with the field's synthesis length): every summary says
    how it was made, also from a direct Python call."""
    from pancat.recorders.provenance import ProvenanceRecorder

    recorders = list(recorders)
    if any(isinstance(r, ProvenanceRecorder) for r in recorders):
        return recorders
    return [ProvenanceRecorder(scenario), *recorders]


def _scene_of(model):
    """`scene_geometry`, at world x on a line of tension lengths."""
    if getattr(model, "lengths", None) is None:
        return scene_geometry
    from pancat.coupling.overlap_loop import world_scene

    return lambda handle: world_scene(scene_geometry(handle), model)


def _loop_class(model):
    """`EnsembleLoop`, or `OverlapLoop` on a line of several tension lengths."""
    if getattr(model, "lengths", None) is None:
        return EnsembleLoop
    from pancat.coupling.overlap_loop import OverlapLoop

    return OverlapLoop


def _member_offsets(offsets, n: int) -> list:
    """Per-member contact-surface offsets from a list (one per member, or None) or one
    `ContactSurfaceOffset` whose dz_m has a row per member, shape (N, m)."""
    if offsets is None:
        return [None] * n
    if hasattr(offsets, "dz_m"):
        dz = np.atleast_2d(np.asarray(offsets.dz_m, float))
        if dz.shape[0] != n:
            raise ValueError(f"surface offset has {dz.shape[0]} rows for {n} members")
        return [_OneOffset(float(offsets.x0_m), float(offsets.dx_m), dz[k]) for k in range(n)]
    return list(offsets)


@dataclass(frozen=True)
class _OneOffset:
    """One member's row of a `ContactSurfaceOffset` (x0 [m], dx [m], dz (m,) [m])."""

    x0_m: float
    dx_m: float
    dz_m: np.ndarray


def run_scenario(scenario, out_dir: str | Path | None = None, recorders: Sequence = (),
                 progress: Callable[[float, float], None] | None = None,
                 model=None, wind_field=None) -> RunResult:
    """Run one scenario: an ensemble of one (see `run_ensemble` and the module docstring).

    Args:
        scenario: a `pancat.config.Scenario`.
        out_dir: run folder for summary.json, time series and plots (None: nothing written).
        recorders: extra recorders (e.g. a `RerunRecorder`).
        progress: callable(fraction [0-1], simulated time [s]), called about 100 times.
        model: a prebuilt catenary model to reuse (see `prepare_run`), or None.
        wind_field: a wind field to use instead of generating one (see `prepare_run`).

    Returns:
        RunResult; a diverged, dewired or interrupted run returns normally with its
        status (the summary keeps the results up to the stop).

    Raises:
        InputError: bad input, before anything is simulated.
    """
    return run_ensemble([scenario], [out_dir], [list(recorders)], progress, model,
                        [wind_field])[0]
