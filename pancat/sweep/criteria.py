"""Service criteria of current collection, by name, each giving a signed margin per run.

A criterion compares one quantity of a run's summary (`summary.json`, docs/design.md output
contract) with a limit and returns the margin in the quantity's unit: ``limit - value``
for an upper bound, ``value - limit`` for a lower bound; with several pantographs, the
smallest margin of all (`pantograph_views`). A run passes a criterion when
its margin is >= 0 (> 0 for a strict bound); a missing or non-finite value fails.

Defaults (`docs/sources/service_criteria.md`, EN 50367 / EN 50119 / TSI Energy, tagged
[recalled] there, hence configurable):

| name | value | limit | bound |
|---|---|---|---|
| ``mean_force_upper`` | Fm [N] | a·v² + b, a = 0.00097 N/(km/h)², b = 70 N | upper |
| ``std_ratio`` | σ [N] | ratio·Fm, ratio = 0.3 | upper |
| ``stat_max`` | Fm + 3σ [N] | 350 N above 200 km/h, 300 N up to 200 km/h | upper |
| ``stat_min`` | Fm − 3σ [N] | 0 N | lower, strict |
| ``loss_of_contact`` | loss of contact [%] | 0 % (EN 50318 reference band) | upper |
| ``dewirement`` | contact offset on the strip + sway [m] | strip half length | upper, strict |
| ``steady_arm_uplift`` | max uplift at the supports [mm] | design room / 2 | upper |

``loss_of_contact`` is the alternative to ``stat_min`` ("Fm − 3σ > 0, or loss of contact
below a threshold") and is not in the default set. The strip half length is by default
the run's own (``strip_half_length_m`` in its summary: the shortest contact segment P–Q
of its pantographs, ±0.335 m for the CX of Pombo et al. 2009); ``half_length_m`` sets
another working length. The steady
arm's design room is line data that the reference does not give: the default 200 mm is a
placeholder order of magnitude (limit 100 mm against EN 50318's 48–65 mm simulated
uplift at 250–300 km/h) — set the line's value. A run that dewired fails ``dewirement``
whatever its recorded offset.

`monotone_in_wind` states what physics says for a cross-wind from the side (the wind
raises the pantograph's aerodynamic uplift and the force variation, and pushes the wire
sideways): "decreasing" (more wind, less margin) or None (no general statement: Fm − 3σ
can rise when the wind raises Fm; σ / Fm can go either way).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from pancat.errors import InputError
from pancat.strict import checks, from_mapping, nonnegative, positive


@dataclass(frozen=True)
class Criterion:
    """Base: subclasses define `value` and `limit`; the rest is shared."""

    name: ClassVar[str] = ""
    unit: ClassVar[str] = ""
    bound: ClassVar[str] = "upper"
    strict: ClassVar[bool] = False
    monotone_in_wind: ClassVar[str | None] = "decreasing"
    label: ClassVar[str] = ""

    def value(self, summary: Mapping[str, Any]) -> float:
        raise NotImplementedError

    def limit(self, summary: Mapping[str, Any]) -> float:
        raise NotImplementedError

    def view_margin(self, view: Mapping[str, Any]) -> float:
        """Margin of one pantograph's view of the summary (see `pantograph_views`)."""
        value, limit = self.value(view), self.limit(view)
        return limit - value if self.bound == "upper" else value - limit

    def evaluate(self, summary: Mapping[str, Any]) -> tuple[float, float, float]:
        """(value, limit, margin) of the pantograph with the smallest margin [unit].

        NaN margin if any pantograph's value is missing (a missing value is not a pass).
        """
        best: tuple[float, float, float] | None = None
        for view in pantograph_views(summary):
            m = self.view_margin(view)
            row = (self.value(view), self.limit(view), m)
            if math.isnan(m):
                return row
            if best is None or m < best[2]:
                best = row
        if best is None:
            raise ValueError("the summary has no pantograph")
        return best

    def margin(self, summary: Mapping[str, Any]) -> float:
        """Signed margin [unit] of the worst pantograph: >= 0 passes (> 0 if strict)."""
        return self.evaluate(summary)[2]

    def passes(self, margin: float) -> bool:
        """Whether a margin passes this criterion (NaN fails)."""
        if not math.isfinite(margin):
            return False
        return margin > 0.0 if self.strict else margin >= 0.0


def pantograph_views(summary: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    """The summary as seen by each pantograph: its own statistics over the run's keys.

    The contract keys describe the leading pantograph; ``summary["pantographs"]`` lists
    every pantograph's statistics (force statistics, loss of contact, lateral offset).
    A criterion judges every pantograph and keeps the worst; keys a pantograph entry
    lacks (the speed, the uplift at the supports) come from the run.
    """
    entries = summary.get("pantographs")
    if isinstance(entries, list) and entries and all(isinstance(p, Mapping) for p in entries):
        return [{**summary, **p} for p in entries]
    return [summary]


def _num(summary: Mapping[str, Any], key: str) -> float:
    """A summary number; None (a non-finite value written as null) or absent -> NaN."""
    v = summary.get(key)
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else math.nan


@dataclass(frozen=True)
class MeanForceUpper(Criterion):
    """Fm below the upper curve a·v² + b (v in km/h)."""

    name: ClassVar[str] = "mean_force_upper"
    unit: ClassVar[str] = "N"
    label: ClassVar[str] = "Fm ≤ a·v² + b"
    a_N_per_kmh2: float = field(default=0.00097, metadata=checks(nonnegative))
    b_N: float = field(default=70.0, metadata=checks(nonnegative))

    def value(self, summary):
        return _num(summary, "mean_force_N")

    def limit(self, summary):
        return self.a_N_per_kmh2 * _num(summary, "speed_kmh") ** 2 + self.b_N


@dataclass(frozen=True)
class StdRatio(Criterion):
    """σ at most `ratio` times Fm."""

    name: ClassVar[str] = "std_ratio"
    unit: ClassVar[str] = "N"
    label: ClassVar[str] = "σ ≤ 0.3·Fm"
    monotone_in_wind: ClassVar[str | None] = None
    ratio: float = field(default=0.3, metadata=checks(positive))

    def value(self, summary):
        return _num(summary, "std_force_N")

    def limit(self, summary):
        return self.ratio * _num(summary, "mean_force_N")


@dataclass(frozen=True)
class StatMax(Criterion):
    """Statistical maximum Fm + 3σ below a speed-dependent limit."""

    name: ClassVar[str] = "stat_max"
    unit: ClassVar[str] = "N"
    label: ClassVar[str] = "Fm + 3σ ≤ 350 N (300 N ≤ 200 km/h)"
    limit_above_N: float = field(default=350.0, metadata=checks(positive))
    limit_up_to_N: float = field(default=300.0, metadata=checks(positive))
    split_speed_kmh: float = field(default=200.0, metadata=checks(positive))

    def value(self, summary):
        return _num(summary, "stat_max_N")

    def limit(self, summary):
        above = _num(summary, "speed_kmh") > self.split_speed_kmh
        return self.limit_above_N if above else self.limit_up_to_N


@dataclass(frozen=True)
class StatMin(Criterion):
    """Statistical minimum Fm − 3σ above `min_N` (strict)."""

    name: ClassVar[str] = "stat_min"
    unit: ClassVar[str] = "N"
    bound: ClassVar[str] = "lower"
    strict: ClassVar[bool] = True
    label: ClassVar[str] = "Fm − 3σ > 0"
    monotone_in_wind: ClassVar[str | None] = None
    min_N: float = 0.0

    def value(self, summary):
        return _num(summary, "stat_min_N")

    def limit(self, summary):
        return self.min_N


@dataclass(frozen=True)
class LossOfContact(Criterion):
    """Percentage of the window's time without contact at most `max_pct`."""

    name: ClassVar[str] = "loss_of_contact"
    unit: ClassVar[str] = "%"
    label: ClassVar[str] = "loss of contact ≤ limit"
    monotone_in_wind: ClassVar[str | None] = None
    max_pct: float = field(default=0.0, metadata=checks(nonnegative))

    def value(self, summary):
        return _num(summary, "loss_of_contact_pct")

    def limit(self, summary):
        return self.max_pct


@dataclass(frozen=True)
class Dewirement(Criterion):
    """Contact point within the strip's working length, with carbody sway if given.

    `carbody_sway_m` adds a lateral carbody displacement that the runs do not simulate
    (a simulated sway, ``[base_perturbation]``, is already in the recorded offset).
    """

    name: ClassVar[str] = "dewirement"
    unit: ClassVar[str] = "m"
    strict: ClassVar[bool] = True
    label: ClassVar[str] = "offset + sway < strip half length"
    # None: the run's own strip (summary key strip_half_length_m, the shortest strip of
    # the run's pantographs, from the model's contact segment P–Q)
    half_length_m: float | None = field(default=None, metadata=checks(positive))
    carbody_sway_m: float = field(default=0.0, metadata=checks(nonnegative))

    def value(self, summary):
        return _num(summary, "max_lateral_offset_m") + self.carbody_sway_m

    def limit(self, summary):
        if self.half_length_m is not None:
            return self.half_length_m
        return _num(summary, "strip_half_length_m")

    def view_margin(self, view):
        m = self.limit(view) - self.value(view)
        return min(m, 0.0) if view.get("dewirement") is True else m


@dataclass(frozen=True)
class SteadyArmUplift(Criterion):
    """Uplift at the supports at most the design room divided by `safety_factor`."""

    name: ClassVar[str] = "steady_arm_uplift"
    unit: ClassVar[str] = "mm"
    label: ClassVar[str] = "uplift ≤ room / 2"
    design_room_mm: float = field(default=200.0, metadata=checks(positive))
    safety_factor: float = field(default=2.0, metadata=checks(positive))

    def value(self, summary):
        return _num(summary, "max_uplift_support_mm")

    def limit(self, summary):
        return self.design_room_mm / self.safety_factor


CRITERIA: dict[str, type[Criterion]] = {c.name: c for c in (
    MeanForceUpper, StdRatio, StatMax, StatMin, LossOfContact, Dewirement, SteadyArmUplift)}
"""Every criterion by name."""

DEFAULT_CRITERIA = ("mean_force_upper", "std_ratio", "stat_max", "stat_min", "dewirement",
                    "steady_arm_uplift")
"""The set used when a sweep file has no [criteria] table."""


def criteria_from_table(table: Mapping[str, Any] | None, *, source: str | None
                        ) -> tuple[Criterion, ...]:
    """Criteria of a ``[criteria]`` table: one sub-table per criterion (may be empty).

    Raises:
        InputError: unknown criterion name, bad limit, or an empty table.
    """
    if table is None:
        return tuple(CRITERIA[n]() for n in DEFAULT_CRITERIA)
    if not table:
        raise InputError(source, "criteria", "no criterion selected (omit [criteria] for "
                                             f"the defaults {list(DEFAULT_CRITERIA)})")
    out = []
    for name, params in table.items():
        if name not in CRITERIA:
            raise InputError(source, f"criteria.{name}",
                             f"unknown criterion (known: {', '.join(sorted(CRITERIA))})")
        out.append(from_mapping(CRITERIA[name], params, source=source, path=f"criteria.{name}"))
    return tuple(out)
