"""SWEEP.toml: a base scenario, the cases over train speed × wind, criteria, aggregation.

A sweep file names a base scenario (packaged name or a path, relative to the sweep file),
fixed overrides for every case, and either a grid (the Cartesian product of the lists) or
an explicit list of cases. Every grid point / listed case runs once per seed, and the
same seeds are used at every point, so margins at two points differ by the physics, not
by the realisation. Loading is strict (`pancat.strict`): an unknown key, an empty list,
an unknown criterion or a case whose scenario does not load fails with the file and the
dotted field before anything runs.

    title = "LN5 + CX service limits"
    base = "pombo2009_a"                         # scenario name or path
    set = ["wind.on_pantograph=true"]            # overrides for every case
    share_wind_across_speeds = true              # one realisation per wind point (default)
    ensemble_size = 16                           # optional: members per ensemble (1: none)
    seeds = [1, 2, 3]                            # wind.seed of each realisation
    imperfection_seeds = [1, 2]                  # optional: imperfections.seed of each
                                                 # built line (x the wind seeds)

    [grid]
    speed_kmh = [250, 300]                       # train speed [km/h]
    wind_speed_ms = [0, 10, 20]                  # mean cross-wind [m/s]
    turbulence_u = [0.15]                        # optional (default: the base's)
    direction_deg = [90]                         # optional (default: the base's)

    # or, instead of [grid]:  [[cases]]  speed_kmh = 300  wind_speed_ms = 20  set = [...]

    [aggregate]
    over_seeds = "worst"                         # or "percentile" (with percentile = 95)

    [criteria.stat_max]                          # criteria by name (`pancat.sweep.criteria`)
    limit_above_N = 350.0
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
from dataclasses import dataclass, field
from pathlib import Path

from pancat.config import Scenario, load_scenario
from pancat.errors import InputError
from pancat.resources import resolve_named_file, scenarios_dir
from pancat.strict import (
    checks,
    from_mapping,
    in_range,
    load_toml,
    nonempty,
    nonnegative,
    one_of,
    positive,
)
from pancat.sweep.cache import plan_shared_wind
from pancat.sweep.criteria import Criterion, criteria_from_table


@dataclass(frozen=True)
class GridSection:
    """Axes of a grid; the cases are their Cartesian product (× the seeds)."""

    speed_kmh: list[float] = field(metadata=checks(nonempty, positive))
    wind_speed_ms: list[float] = field(metadata=checks(nonempty, nonnegative))
    turbulence_u: list[float] | None = field(
        default=None, metadata=checks(nonempty, in_range(0.0, 1.0, hi_open=True)))
    direction_deg: list[float] | None = field(
        default=None, metadata=checks(nonempty, in_range(-360.0, 360.0)))


@dataclass(frozen=True)
class CaseSection:
    """One explicit grid point (run once per seed)."""

    speed_kmh: float = field(metadata=checks(positive))
    wind_speed_ms: float = field(metadata=checks(nonnegative))
    turbulence_u: float | None = field(default=None,
                                       metadata=checks(in_range(0.0, 1.0, hi_open=True)))
    direction_deg: float | None = field(default=None, metadata=checks(in_range(-360.0, 360.0)))
    set: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class AggregateSection:
    """How the seeds of one grid point combine into its margin.

    ``worst``: the smallest margin over the seeds. ``percentile``: the margin exceeded by
    `percentile` % of the realisations, i.e. ``numpy.percentile(margins, 100 - p)``.
    """

    over_seeds: str = field(default="worst", metadata=checks(one_of("worst", "percentile")))
    percentile: float = field(default=95.0, metadata=checks(in_range(0.0, 100.0)))


@dataclass(frozen=True)
class SweepFile:
    """The raw sweep file (criteria are parsed separately, by name)."""

    base: str
    title: str = ""
    set: list[str] = field(default_factory=list)
    share_wind_across_speeds: bool = True  # one wind realisation per wind point (`cache`)
    seeds: list[int] | None = field(default=None, metadata=checks(nonempty, nonnegative))
    imperfection_seeds: list[int] | None = field(default=None,
                                               metadata=checks(nonempty, nonnegative))
    grid: dict | None = None  # a GridSection (parsed by `_points`, for exact field names)
    cases: list[dict] | None = field(default=None, metadata=checks(nonempty))  # CaseSection
    aggregate: AggregateSection = field(default_factory=AggregateSection)
    criteria: dict | None = None
    # members per ensemble: compatible cases (`pancat.sweep.grouping.ensemble_key`) run
    # as one ensemble of at most this many; 1 = every case alone; unset = sized from the
    # machine's cores and memory (`grouping.default_group_size`, at most 16)
    ensemble_size: int | None = field(default=None, metadata=checks(positive))

    def cross_check(self) -> list[tuple[str, str]]:
        if (self.grid is None) == (self.cases is None):
            return [("grid", "give either [grid] or [[cases]] (exactly one)")]
        if self.seeds is not None and len(set(self.seeds)) != len(self.seeds):
            return [("seeds", "seeds must be distinct")]
        if (self.imperfection_seeds is not None
                and len(set(self.imperfection_seeds)) != len(self.imperfection_seeds)):
            return [("imperfection_seeds", "seeds must be distinct")]
        return []


@dataclass(frozen=True)
class SweepCase:
    """One run of the sweep: a grid point and a seed, and its scenario.

    Attributes:
        case_id: stable file-safe name (e.g. ``v300-w20-tu0.15-d90-s1``).
        point: (speed [km/h], wind speed [m/s], turbulence_u [-], direction [deg]).
        seed: wind seed [-].
        overrides: every override applied to the base scenario, in order.
        scenario: the validated scenario of this case.
        wind_field_duration_s: duration of the wind field shared by the train speeds of
            this wind point [s] (`pancat.sweep.cache.plan_shared_wind`), or None (the
            run generates its own field, or has no wind).
        same_as: id of the case this one repeats exactly, or None. In calm air (wind
            speed 0, turbulence σ = I·U = 0) or with the wind off, the seed acts on
            nothing: the seeds of such a point are one run, computed once and recorded
            for each seed (`copied_from` in the record).
    """

    case_id: str
    point: tuple[float, float, float, float]
    seed: int
    overrides: tuple[str, ...]
    scenario: Scenario
    wind_field_duration_s: float | None = None
    same_as: str | None = None
    imperfection_seed: int | None = None  # imperfections.seed of the built line, or None

    @property
    def speed_kmh(self) -> float:
        return self.point[0]

    @property
    def wind_speed_ms(self) -> float:
        return self.point[1]


@dataclass(frozen=True)
class SweepSpec:
    """A loaded sweep: every case validated, the criteria built.

    Attributes:
        source: the sweep file; sha256: hash of its bytes (hex); base_sha256: hash of the
            base scenario file's bytes.
        cases: every run, grid order (speed slowest, then wind, turbulence, direction,
            seed).
        criteria: the criteria, in file order (all defaults if the file has none).
        inputs: every file the cases' scenarios reach, "<role>: <path>" -> sha256 of its
            bytes (`reached_files`): the sweep's identity besides the code's.
    """

    source: str
    title: str
    sha256: str
    base_sha256: str
    cases: tuple[SweepCase, ...]
    criteria: tuple[Criterion, ...]
    aggregate: AggregateSection
    seeds: tuple[int, ...]
    ensemble_size: int | None = None
    inputs: dict[str, str] = field(default_factory=dict)


def load_sweep(path: str | Path) -> SweepSpec:
    """Load and validate a sweep file (every case's scenario is loaded and checked).

    Args:
        path: a sweep file, or the name of a packaged one (``pancat/scenarios/sweeps``).

    Raises:
        InputError: naming the sweep file (or the base scenario) and the field.
    """
    path = resolve_named_file(path, scenarios_dir() / "sweeps", ".toml", "sweep")
    raw = from_mapping(SweepFile, load_toml(path), source=str(path))
    src = str(path)
    criteria = criteria_from_table(raw.criteria, source=src)
    base = _base_path(raw.base, path)
    try:
        load_scenario(base)
    except InputError as exc:
        raise InputError(src, "base", str(exc)) from None
    try:
        base_scenario = load_scenario(base, list(raw.set))
    except InputError as exc:
        raise InputError(src, "set", str(exc)) from None
    seeds = tuple(raw.seeds) if raw.seeds is not None else (base_scenario.wind.seed,)
    points = _points(raw, base_scenario, src)
    iseeds = tuple(raw.imperfection_seeds) if raw.imperfection_seeds is not None else (None,)
    cases = tuple(_case(base, raw.set, extra, pt, seed, src, label, iseed)
                  for label, pt, extra in points for iseed in iseeds for seed in seeds)
    _check_unique(cases, src)
    _check_wind_on(cases, src)
    if raw.share_wind_across_speeds:
        durations = plan_shared_wind([c.scenario for c in cases])
        cases = tuple(dataclasses.replace(c, wind_field_duration_s=d)
                      for c, d in zip(cases, durations, strict=True))
    inputs = {label: _sha256(p) for label, p in reached_files(path, cases).items()}
    return SweepSpec(src, raw.title, _sha256(path), _sha256(Path(str(base_scenario.source))),
                     _calm_twins(cases), criteria, raw.aggregate, seeds, raw.ensemble_size,
                     inputs)


def reached_files(sweep_path: Path, cases: tuple[SweepCase, ...]) -> dict[str, Path]:
    """Every file the sweep reaches: the sweep file, and for each case's scenario its
    file, catenary file, pantograph MJCF files and wind force files ("<role>: <path>").

    Raises:
        InputError: a named file that does not exist (naming the sweep and the case).
    """
    from pancat.provenance import scenario_input_files

    out = {f"sweep file: {Path(sweep_path).resolve()}": Path(sweep_path)}
    seen: set[tuple] = set()
    for c in cases:
        sc = c.scenario
        key = (sc.source, sc.catenary.name, tuple(p.model for p in sc.pantographs),
               sc.wind.force_files if sc.wind.on_pantograph else None)
        if key in seen:
            continue
        seen.add(key)
        try:
            files = scenario_input_files(sc)
        except InputError as exc:
            raise InputError(str(sweep_path), c.case_id, str(exc)) from None
        for role, p in files:
            out.setdefault(f"{role}: {p.resolve()}", p)
    return out


def _calm_twins(cases: tuple[SweepCase, ...]) -> tuple[SweepCase, ...]:
    """Mark the seeds of a calm (or wind-off) point as repeats of its first seed."""
    first: dict[tuple, str] = {}
    out = []
    for c in cases:
        if c.wind_speed_ms == 0.0 or not c.scenario.wind.any_on:
            key = (c.point, tuple(o for o in c.overrides if not o.startswith("wind.seed=")))
            twin = first.setdefault(key, c.case_id)
            if twin != c.case_id:
                c = dataclasses.replace(c, same_as=twin)
        out.append(c)
    return tuple(out)


def _base_path(base: str, sweep_path: Path) -> str | Path:
    """A base given as a relative path is relative to the sweep file; a bare name is a
    packaged scenario."""
    candidate = sweep_path.parent / base
    return candidate if candidate.is_file() else base


def _points(raw: SweepFile, base: Scenario, source: str
            ) -> list[tuple[str, tuple, tuple[str, ...]]]:
    """(field label, (v, U, Iu, dir), extra overrides) of every grid point, in order."""
    tu0, dir0 = base.wind.turbulence_u, base.wind.direction_deg
    if raw.grid is not None:
        g = from_mapping(GridSection, raw.grid, source=source, path="grid")
        axes = (g.speed_kmh, g.wind_speed_ms, g.turbulence_u or [tu0], g.direction_deg or [dir0])
        return [("grid", tuple(float(a) for a in pt), ()) for pt in itertools.product(*axes)]
    out = []
    for i, table in enumerate(raw.cases or []):
        c = from_mapping(CaseSection, table, source=source, path=f"cases[{i}]")
        out.append((f"cases[{i}]", (c.speed_kmh, c.wind_speed_ms,
                                    tu0 if c.turbulence_u is None else c.turbulence_u,
                                    dir0 if c.direction_deg is None else c.direction_deg),
                    tuple(c.set)))
    return out


def _case(base, fixed, extra, point, seed, source, label, iseed=None) -> SweepCase:
    v, u, tu, d = point
    imp = () if iseed is None else (f"imperfections.seed={iseed}",)
    overrides = (*fixed, f"run.speed_kmh={v!r}", f"wind.speed_ms={u!r}",
                 f"wind.turbulence_u={tu!r}", f"wind.direction_deg={d!r}", f"wind.seed={seed}",
                 *imp, *extra)
    try:
        scenario = load_scenario(base, list(overrides))
    except InputError as exc:
        raise InputError(source, label, f"case v={v:g} km/h, U={u:g} m/s, seed {seed}: "
                                        f"{exc}") from None
    case_id = f"v{v:g}-w{u:g}-tu{tu:g}-d{d:g}-s{seed}" + ("" if iseed is None
                                                           else f"-i{iseed}")
    return SweepCase(case_id, (v, u, tu, d), seed, overrides, scenario,
                     imperfection_seed=iseed)


def _check_unique(cases: tuple[SweepCase, ...], source: str) -> None:
    seen: set[str] = set()
    for c in cases:
        if c.case_id in seen:
            raise InputError(source, "cases", f"case {c.case_id} is listed twice (same "
                             "speed, wind, turbulence, direction and seed; variants of "
                             "other keys belong in separate sweep files)")
        seen.add(c.case_id)


def _check_wind_on(cases: tuple[SweepCase, ...], source: str) -> None:
    """A wind speed > 0 with the wind switched off everywhere would silently do nothing."""
    for c in cases:
        if c.wind_speed_ms > 0.0 and not c.scenario.wind.any_on:
            raise InputError(source, "set", f"case {c.case_id}: wind speed > 0 but the wind "
                                            "acts on nothing (set wind.on_pantograph and/or "
                                            "wind.on_catenary = true)")


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()
