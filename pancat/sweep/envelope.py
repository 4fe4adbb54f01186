"""Margins per case, per grid point (over the seeds), and the operating envelope.

Per case: each criterion's value, limit and margin (`pancat.sweep.criteria`). Per grid
point (speed, wind speed, turbulence, direction): each criterion's margin over the seeds
(the worst, or a percentile, `AggregateSection`), and whether the point is allowed (every
criterion passes) — or unknown (None) while a seed is missing or failed.

The envelope, per (turbulence, direction) slice of the grid:
- the highest allowed train speed per wind speed: the highest grid speed up to which
  every speed from the lowest one is allowed, and the interpolated limit — the first
  zero crossing of a failing criterion's margin between that speed and the next one
  (linear in the margin), with that (binding) criterion's name;
- the wind alarm speed per train speed: the same along the wind axis.
A limit beyond the grid is reported as the last grid value with ``beyond_grid = True``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from pancat.sweep.criteria import Criterion
from pancat.sweep.spec import AggregateSection, SweepCase
from pancat.sweep.store import STATUS_DONE


@dataclass(frozen=True)
class PointResult:
    """One grid point over its seeds.

    Attributes:
        point: (speed [km/h], wind speed [m/s], turbulence_u [-], direction [deg]).
        margins: criterion name -> aggregated margin [criterion unit] (NaN if unknown).
        passed: criterion name -> True / False / None (a seed missing or failed).
        allowed: every criterion passed (None if any is unknown and none failed).
        n_done, n_failed, n_missing: seeds finished, failed, not computed.
        stopped: run statuses other than "ok" among the seeds (dewirement, divergence).
    """

    point: tuple[float, float, float, float]
    margins: dict[str, float]
    passed: dict[str, bool | None]
    allowed: bool | None
    n_done: int
    n_failed: int
    n_missing: int
    stopped: tuple[str, ...]


def case_rows(cases: Sequence[SweepCase], records: Mapping[str, dict],
              criteria: Sequence[Criterion]) -> list[dict]:
    """One row per case: its fields, state, summary numbers and each criterion's margin."""
    rows = []
    for c in cases:
        rec = records.get(c.case_id)
        v, u, tu, d = c.point
        row = {"case_id": c.case_id, "speed_kmh": v, "wind_speed_ms": u, "turbulence_u": tu,
               "direction_deg": d, "seed": c.seed,
               "state": rec["status"] if rec else "missing"}
        summary = rec.get("summary") if rec else None
        row["run_status"] = summary.get("status") if summary else ""
        row["error"] = (rec.get("error") or {}).get("message", "") if rec else ""
        for crit in criteria:
            value, limit, m = crit.evaluate(summary) if summary is not None else (math.nan,) * 3
            row[f"{crit.name}_value"], row[f"{crit.name}_limit"] = value, limit
            row[f"{crit.name}_margin"] = m
            row[f"{crit.name}_pass"] = crit.passes(m) if summary is not None else None
        rows.append(row)
    return rows


def aggregate_margin(margins: Sequence[float], agg: AggregateSection) -> float:
    """Margin of a point from its seeds' margins (NaN if any is NaN)."""
    m = np.asarray(margins, dtype=float)
    if m.size == 0 or not np.all(np.isfinite(m)):
        return math.nan
    if agg.over_seeds == "worst":
        return float(m.min())
    return float(np.percentile(m, 100.0 - agg.percentile))


def point_results(cases: Sequence[SweepCase], records: Mapping[str, dict],
                  criteria: Sequence[Criterion], agg: AggregateSection) -> list[PointResult]:
    """Results per grid point, in the order the points first appear in `cases`."""
    groups: dict[tuple, list[SweepCase]] = {}
    for c in cases:
        groups.setdefault(c.point, []).append(c)
    return [_point(pt, members, records, criteria, agg) for pt, members in groups.items()]


def _point(pt, members, records, criteria, agg) -> PointResult:
    recs = [records.get(c.case_id) for c in members]
    done = [r for r in recs if r is not None and r["status"] == STATUS_DONE]
    n_failed = sum(1 for r in recs if r is not None and r["status"] != STATUS_DONE)
    complete = len(done) == len(members)
    margins, passed = {}, {}
    for crit in criteria:
        seeds_m = [crit.margin(r["summary"]) for r in done]
        per_seed = [crit.passes(m) for m in seeds_m]
        m = aggregate_margin(seeds_m, agg) if complete else math.nan
        if agg.over_seeds == "worst":
            verdict = all(per_seed) if complete else (False if not all(per_seed) else None)
        else:
            verdict = crit.passes(m) if complete else None
        margins[crit.name], passed[crit.name] = m, verdict
    verdicts = list(passed.values())
    allowed = False if False in verdicts else (None if None in verdicts else True)
    stopped = tuple(sorted({str(r["summary"].get("status")) for r in done
                            if r["summary"].get("status") != "ok"}))
    return PointResult(pt, margins, passed, allowed, len(done), n_failed,
                       len(members) - len(done) - n_failed, stopped)


def slices(points: Sequence[PointResult]) -> dict[tuple[float, float], list[PointResult]]:
    """Points grouped by (turbulence_u, direction_deg)."""
    out: dict[tuple[float, float], list[PointResult]] = {}
    for p in points:
        out.setdefault((p.point[2], p.point[3]), []).append(p)
    return out


def speed_limits(points: Sequence[PointResult]) -> list[dict]:
    """Highest allowed train speed per wind speed (all slices)."""
    return _limits(points, along=0, across=1, names=("speed_kmh", "wind_speed_ms"))


def wind_alarms(points: Sequence[PointResult]) -> list[dict]:
    """Wind alarm speed per train speed (all slices)."""
    return _limits(points, along=1, across=0, names=("wind_speed_ms", "speed_kmh"))


def _limits(points, along: int, across: int, names: tuple[str, str]) -> list[dict]:
    rows = []
    for (tu, d), members in slices(points).items():
        for fixed in sorted({p.point[across] for p in members}):
            line = sorted((p for p in members if p.point[across] == fixed),
                          key=lambda p: p.point[along])
            row = {"turbulence_u": tu, "direction_deg": d, names[1]: fixed}
            row.update(_scan(line, along, names[0]))
            rows.append(row)
    return rows


def _scan(line: Sequence[PointResult], along: int, name: str) -> dict:
    """Limit along one line of points (sorted by the varying coordinate)."""
    out = {f"max_allowed_{name}": math.nan, f"limit_{name}": math.nan,
           "binding": "", "beyond_grid": False, "unknown": False}
    for k, p in enumerate(line):
        if p.allowed is None:
            out["unknown"] = True
            return out
        if p.allowed:
            out[f"max_allowed_{name}"] = p.point[along]
            continue
        if k == 0:
            out["binding"] = _first_failing(p)
            return out
        lim, binding = _crossing(line[k - 1], p, along)
        out[f"limit_{name}"], out["binding"] = lim, binding
        return out
    out[f"limit_{name}"] = line[-1].point[along]
    out["beyond_grid"] = True
    return out


def _first_failing(p: PointResult) -> str:
    failing = [n for n, ok in p.passed.items() if ok is False]
    return min(failing, key=lambda n: _or_inf(p.margins[n])) if failing else ""


def _crossing(prev: PointResult, cur: PointResult, along: int) -> tuple[float, str]:
    """Smallest zero crossing of the margins failing at `cur`, linear from `prev`."""
    x0, x1 = prev.point[along], cur.point[along]
    best, binding = math.inf, ""
    for name, ok in cur.passed.items():
        if ok is not False:
            continue
        m0, m1 = prev.margins[name], cur.margins[name]
        if math.isfinite(m0) and math.isfinite(m1) and m0 > m1:
            x = x0 + (x1 - x0) * m0 / (m0 - m1)
        else:  # no usable margin (a stopped run): the last allowed value
            x = x0
        if x < best:
            best, binding = x, name
    return best, binding


def _or_inf(v: float) -> float:
    return v if math.isfinite(v) else -math.inf
