"""Running Monte Carlo members: one scenario per seed, failures recorded, never dropped.

`run_members(scenarios)` builds each member's line first (`pancat.coupling.setup.
build_catenary`: the built line of its imperfections and climate); a member whose line
has no static solution (`ModelError`) is a failed member with that reason, and the others
go on. The rest run through `pancat.simulation.run_ensemble` when it exists (ensembles,
with each member's contact-surface offset), else one by one through `run_scenario` with
the member's built model (also when `run_ensemble` refuses the members: a ValueError,
e.g. members that do not share matrices). A run that stops (dewirement, divergence) is a
finished member whose status says so; the statistics count it as its status says (`member_value`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from pancat.errors import ModelError


@dataclass
class MemberResult:
    """One member: its scenario, status ("ok", "failed", or the run's stop), summary."""

    scenario: object
    status: str
    summary: dict | None = None
    reason: str | None = None

    @property
    def failed(self) -> bool:
        return self.status != "ok"


def member_value(member: MemberResult, key: str) -> float | None:
    """The member's statistic, or None (a failure) when it did not finish "ok"."""
    if member.failed or member.summary is None:
        return None
    v = member.summary.get(key)
    return None if v is None or not math.isfinite(v) else float(v)


def run_members(scenarios: Sequence, progress: Callable[[int, int], None] | None = None,
                workers: int = 1) -> list[MemberResult]:
    """Run every member (see module docstring); results in the order of `scenarios`.

    With workers > 1 the members are dealt round-robin to that many spawned processes,
    each running its share as above (one ensemble per process); the results are the same
    as in one process (a member does not depend on its ensemble), `progress` is called as
    each process finishes.
    """
    if workers > 1 and len(scenarios) > 1:
        return _in_processes(list(scenarios), min(int(workers), len(scenarios)), progress)
    from pancat.coupling.setup import build_catenary, scenario_planes

    out: list[MemberResult | None] = [None] * len(scenarios)
    built = []
    for i, sc in enumerate(scenarios):
        try:
            built.append((i, sc, build_catenary(sc, scenario_planes(sc))))
        except ModelError as exc:
            out[i] = MemberResult(sc, "failed", None, str(exc))
    try:
        from pancat.simulation import run_ensemble
    except ImportError:
        run_ensemble = None  # type: ignore[assignment]
    done = len(scenarios) - len(built)
    if run_ensemble is not None and built:
        try:
            results = run_ensemble([sc for _, sc, _ in built],
                                   surface_offsets=stacked_offsets([m for _, _, m in built]),
                                   line_models=[m for _, _, m in built])
        except (ValueError, TypeError, NotImplementedError):
            results = None  # members the ensemble cannot share: one by one below
        if results is not None:
            for (i, sc, _), res in zip(built, results, strict=True):
                out[i] = _result(sc, res)
            return _complete(out)
    from pancat.simulation import run_scenario

    for i, sc, model in built:
        try:
            out[i] = _result(sc, run_scenario(sc, model=model))
        except ModelError as exc:
            out[i] = MemberResult(sc, "failed", None, str(exc))
        done += 1
        if progress is not None:
            progress(done, len(scenarios))
    return _complete(out)


def _in_processes(scenarios: list, workers: int,
                  progress: Callable[[int, int], None] | None) -> list[MemberResult]:
    """`run_members` of round-robin shares of `scenarios` in `workers` spawned processes."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    shares = [list(range(i, len(scenarios), workers)) for i in range(workers)]
    out: list[MemberResult | None] = [None] * len(scenarios)
    done = 0
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        futures = {pool.submit(run_members, [scenarios[i] for i in share]): share
                   for share in shares}
        for fut in as_completed(futures):
            for i, res in zip(futures[fut], fut.result(), strict=True):
                out[i] = res
            done += len(futures[fut])
            if progress is not None:
                progress(done, len(scenarios))
    return _complete(out)


def _complete(out: list[MemberResult | None]) -> list[MemberResult]:
    """The members' results once every slot is filled."""
    missing = [i for i, r in enumerate(out) if r is None]
    if missing:
        raise RuntimeError(f"members {missing} have no result")
    return [r for r in out if r is not None]


def stacked_offsets(models: Sequence):
    """The members' contact-surface offsets on one grid, (N, m), or None if all None."""
    from pancat.catenary.profile import ContactSurfaceOffset

    offs = [m.surface_offset for m in models]
    given = [o for o in offs if o is not None]
    if not given:
        return None
    dx = min(o.dx_m for o in given)
    length = max(m.geometry.length_m for m in models)
    return ContactSurfaceOffset.stack(offs, 0.0, dx, int(math.ceil(length / dx)) + 1)


def _result(sc, res) -> MemberResult:
    status = "ok" if res.status == "ok" else res.status
    return MemberResult(sc, status, dict(res.summary), None if status == "ok" else status)
