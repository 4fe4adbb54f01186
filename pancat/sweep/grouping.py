"""Sweep cases grouped into ensembles: cases that can step together run as one task.

Cases whose scenarios share the catenary model (file, spans, element size, planes), the
time step and the pantograph models (`ensemble_key`) can run as one ensemble
(`pancat.simulation.run_ensemble`: one catenary model, factor and static set-up per
group, the members stepped together). `plan_groups` cuts the pending cases of each key
into groups of at most `group_size` members, in sweep order; `group_size` comes from the
sweep file's ``ensemble_size`` or, by default, from the machine (`default_group_size`).

A group is one Dask task (`execute_group`) that returns one record per member; a member
that fails is recorded as that case's failure (its error), the others keep their results;
if the ensemble run raises as a whole, its members are run one by one so that the failure
lands on the case that caused it. Each record says its compute path (``compute_path``:
"kernel" or "reference", `pancat.kernels`) and its group (``ensemble_size``,
``ensemble_index``).

Until `pancat.simulation.run_ensemble` / `ensemble_key` exist in this tree, the stand-ins
below are used (`run_ensemble` = one `run_scenario` per member; the key of the contract).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from pancat.sweep.cases import execute_case
from pancat.sweep.spec import SweepCase

SWEET_SPOT = 16
"""Largest default group: the multi-right-hand-side FE solve gains little beyond ~16
members per ensemble (issue 10: ~16 µs per member at 16 members)."""
MEMBER_BYTES = 128 * 2**20
"""Memory budget of one Pombo-size member [bytes] (issue 10's target: 16 members of a
20-span two-plane line within 2 GB)."""
MEMORY_SHARE = 0.5
"""Share of the available memory the ensembles of all workers may take."""


def ensemble_key(scenario) -> tuple:
    """Which scenarios can step together (the contract's key; `pancat.simulation`'s when
    it has one): catenary name, spans, element size, planes, dt, pantograph models."""
    try:
        from pancat.simulation import ensemble_key as key
    except ImportError:
        key = None  # type: ignore[assignment]
    if key is not None:
        return key(scenario)
    from pancat.coupling.setup import scenario_planes

    sec = scenario.catenary
    return (sec.name, sec.spans, sec.element_size_m, scenario_planes(scenario),
            scenario.run.dt_s, tuple((p.model, p.orientation) for p in scenario.pantographs))


def _run_ensemble():
    """`pancat.simulation.run_ensemble`, or the stand-in (one run_scenario per member)."""
    try:
        from pancat.simulation import run_ensemble
    except ImportError:
        run_ensemble = None
    if run_ensemble is not None:
        return run_ensemble, True
    from pancat.simulation import run_scenario

    def stand_in(scenarios, out_dirs=None, model=None, wind_fields=None, **_):
        out_dirs = out_dirs or [None] * len(scenarios)
        wind_fields = wind_fields or [None] * len(scenarios)
        results = []
        for s, d, f in zip(scenarios, out_dirs, wind_fields, strict=True):
            try:
                results.append(run_scenario(s, out_dir=d, model=model, wind_field=f))
            except Exception as exc:  # this member's failure only
                results.append(exc)
        return results

    return stand_in, False


def available_memory_bytes() -> int | None:
    """Available physical memory [bytes] (Linux sysconf), or None if unknown."""
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def default_group_size(n_cases: int, n_workers: int, memory_bytes: int | None = None) -> int:
    """Members per ensemble for `n_cases` cases of one key on `n_workers` workers.

    The number of groups is a multiple of the workers (no worker left idle at the end)
    with at most `SWEET_SPOT` members each: ceil(n / (workers * ceil(n / (workers * 16))));
    and `n_workers` groups of that size fit in `MEMORY_SHARE` of the memory at
    `MEMBER_BYTES` each.
    """
    workers = max(1, int(n_workers))
    n = max(1, int(n_cases))
    n_groups = workers * math.ceil(n / (workers * SWEET_SPOT))
    size = math.ceil(n / n_groups)
    mem = available_memory_bytes() if memory_bytes is None else memory_bytes
    if mem is not None:
        size = min(size, max(1, int(MEMORY_SHARE * mem / (workers * MEMBER_BYTES))))
    return max(1, size)


def plan_groups(cases: Sequence[SweepCase], group_size: int | None,
                n_workers: int = 1) -> list[list[SweepCase]]:
    """Cut `cases` into ensembles: same `ensemble_key`, at most `group_size` each.

    Groups of a key are as even as possible (sizes differ by at most one) and keep the
    sweep order inside, except that the cases of a key that share a wind field (the train
    speeds of a wind point: `wind_sharing_order`) come next to each other, so one group
    generates their field once; keys come in order of their first case. group_size None:
    per key, `default_group_size`; 1: every case alone (today's sweep).
    """
    buckets: dict[tuple, list[SweepCase]] = {}
    for c in cases:
        buckets.setdefault(ensemble_key(c.scenario), []).append(c)
    groups = []
    for members in (wind_sharing_order(m) for m in buckets.values()):
        size = (default_group_size(len(members), n_workers) if group_size is None
                else int(group_size))
        n_groups = math.ceil(len(members) / size)
        base, extra = divmod(len(members), n_groups)
        start = 0
        for g in range(n_groups):
            stop = start + base + (g < extra)
            groups.append(members[start:stop])
            start = stop
    return groups


def _share_key(case: SweepCase, i: int) -> tuple:
    """What the case's wind field is shared by: `pancat.sweep.cache.wind_key` and the
    field duration; ("own", i) for a case without generated wind."""
    from pancat.sweep.cache import wind_key

    if case.wind_field_duration_s is None:
        return ("own", i)
    return (wind_key(case.scenario), case.wind_field_duration_s)


def wind_sharing_order(cases: Sequence[SweepCase]) -> list[SweepCase]:
    """`cases` with those that share a wind field next to each other (stable).

    Sharing: the same `pancat.sweep.cache.wind_key` and field duration (the cases of one
    wind point at every train speed). Groups come in order of their first case, each in
    sweep order; a case without generated wind keeps its place. The results do not
    depend on the order (every member's field is its part of one fixed realisation, and a
    member equals its single run); the order only lets a worker's field cache hit.
    """
    first: dict[tuple, int] = {}
    rank = [first.setdefault(_share_key(c, i), len(first)) for i, c in enumerate(cases)]
    order = sorted(range(len(cases)), key=rank.__getitem__)
    return [cases[i] for i in order]


def compute_path() -> str:
    """The compute path this process runs ("kernel" or "reference", `pancat.kernels`)."""
    try:
        from pancat.kernels import kernel_path
    except ImportError:  # pragma: no cover - pancat.kernels missing
        return "reference"
    return kernel_path("auto")


def run_ensemble_cases(cases: Sequence[SweepCase], out_dirs: Sequence[Path | None]) -> list:
    """The default group runner: the members as one ensemble (`run_ensemble`).

    The catenary model comes from the worker's cache (one per group), each member's wind
    field from the shared-field cache (`pancat.sweep.cache`). Returns per member a
    `RunResult` or the exception that stopped it; the summaries get the keys of
    `run_scenario_case` (``sweep_catenary_cache``, ``sweep_wind_field``).
    """
    from pancat.sweep.cache import cached_model, shared_field

    scenarios = [c.scenario for c in cases]
    model, hit = cached_model(scenarios[0])
    fields: list[Any] = []
    wind: list[str] = []
    for c in cases:
        if c.wind_field_duration_s is None:
            fields.append(None)
            wind.append("own")
            continue
        f, field_hit = shared_field(c.scenario, model.geometry, c.wind_field_duration_s)
        fields.append(f)
        wind.append("hit" if field_hit else "miss")
    run, _ = _run_ensemble()
    try:
        results = run(scenarios, out_dirs=list(out_dirs), model=model, wind_fields=fields,
                      recorders=[_provenance(c, f) for c, f in zip(cases, fields, strict=True)])
    except Exception:  # noqa: BLE001 - the whole ensemble failed: find the member
        if len(cases) == 1:
            raise
        results = [_alone(run, c, d, model, f) for c, d, f in
                   zip(cases, out_dirs, fields, strict=True)]
    for r, w in zip(results, wind, strict=True):
        summary = getattr(r, "summary", None)
        if isinstance(summary, dict):
            summary["sweep_catenary_cache"] = "hit" if hit else "miss"
            summary["sweep_wind_field"] = w
    return results


def _provenance(case: SweepCase, field) -> list:
    """The member's recorders: its provenance (`pancat.recorders.provenance`)."""
    from pancat.recorders.provenance import ProvenanceRecorder

    return [ProvenanceRecorder(case.scenario,
                               case.wind_field_duration_s if field is not None else None)]


def _alone(run, case, out_dir, model, field):
    try:
        return run([case.scenario], out_dirs=[out_dir], model=model, wind_fields=[field],
                   recorders=[_provenance(case, field)])[0]
    except Exception as exc:  # noqa: BLE001 - recorded for this member
        return exc


class CaseRunnerGroup:
    """A per-case runner run member after member (custom runners: same records)."""

    def __init__(self, runner: Callable):
        self.runner = runner

    def __call__(self, cases, out_dirs):
        out = []
        for c, d in zip(cases, out_dirs, strict=True):
            try:
                out.append(self.runner(c, d))
            except Exception as exc:  # noqa: BLE001 - this member's failure
                out.append(exc)
        return out


def execute_group(cases: Sequence[SweepCase], runner, run_dirs: Sequence[str | None],
                  group_runner: Callable | None = None) -> list[dict[str, Any]]:
    """Run one group and return one record per member (never raises for a failing run).

    Args:
        cases: the members (one `ensemble_key`).
        runner: the per-case runner (used for a group of one, and for every member when
            `group_runner` is None).
        run_dirs: each member's run folder, or None.
        group_runner: runner(cases, out_dirs) -> list of summaries / results /
            exceptions (e.g. `run_ensemble_cases`), or None.
    """
    if group_runner is None or len(cases) == 1:
        if group_runner is not None:  # an ensemble of one through the group runner
            records = [execute_case(cases[0], _FirstOf(group_runner), run_dirs[0])]
        else:
            records = [execute_case(c, runner, d) for c, d in
                       zip(cases, run_dirs, strict=True)]
        return _tag(records, len(cases))
    t0 = time.perf_counter()
    dirs = [None if d is None else Path(d) for d in run_dirs]
    try:
        results = group_runner(list(cases), dirs)
    except Exception as exc:  # noqa: BLE001 - every member fails with it
        results = [exc] * len(cases)
    wall = (time.perf_counter() - t0) / len(cases)
    records = [execute_case(c, _Given(r), d) for c, r, d in
               zip(cases, results, run_dirs, strict=True)]
    for rec in records:
        rec["wall_time_s"] = wall  # the group's time, shared by its members
    return _tag(records, len(cases))


class _Given:
    """A runner that returns (or raises) a result computed already."""

    def __init__(self, result):
        self.result = result

    def __call__(self, case, out_dir):
        if isinstance(self.result, BaseException):
            raise self.result
        return self.result


class _FirstOf:
    """A per-case runner from a group runner (an ensemble of one)."""

    def __init__(self, group_runner):
        self.group_runner = group_runner

    def __call__(self, case, out_dir):
        return _Given(self.group_runner([case], [out_dir])[0])(case, out_dir)


def _tag(records: list[dict], size: int) -> list[dict]:
    path = compute_path()
    for i, rec in enumerate(records):
        summary = rec.get("summary") or {}
        rec["compute_path"] = summary.get("compute_path", path)
        rec["ensemble_size"], rec["ensemble_index"] = size, i
    return records


def mixed_paths(records) -> list[str]:
    """The distinct compute paths of `records` (sorted); more than one means mixed."""
    return sorted({r.get("compute_path") for r in records if r.get("compute_path")})


__all__ = ["CaseRunnerGroup", "default_group_size", "ensemble_key", "execute_group",
           "mixed_paths", "plan_groups", "run_ensemble_cases", "wind_sharing_order"]
