"""The four-case study of Pombo et al. (2009), Section 4, with an optional fifth case.

SNCF LN5-like catenary (`ln5`) and the Faiveley CX pantograph at 300 km/h over about
1000 m, statistics after the first 300 m (the paper drops the raising transient):
(a) no aerodynamic forces ("standard running conditions"); (b) 20 m/s cross-wind with
15 % turbulence on the catenary only; (c) on the pantograph only; (d) on both — (b)–(d)
with the same wind realisation (same seed); (e), with ``sway=True``, (d) plus the carbody
sway applied at the pantograph base. Each case is a packaged scenario
(``pancat/scenarios/pombo2009_<case>.toml``).

Writes, in the output folder: one run folder per case (summary.json, time series, the
contact force over distance as the paper's Figs. 16–19), ``detail.png`` (the filtered force
of every case between four registration arms, their Fig. 20), ``spectrum.png``,
``wind_seen.png`` (case d), ``statistics.md`` / ``statistics.csv`` (with the change of
Fm and σ from case a) and, with a rerun file, a recording of case (d).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pancat.config import load_scenario

CASES = {
    "a": "no wind",
    "b": "wind on the catenary",
    "c": "wind on the pantograph",
    "d": "wind on both",
    "e": "wind on both + carbody sway",
}
RECORDED_CASE = "d"
DETAIL_SPANS = 3  # the detail figure spans four registration arms (three spans)


@dataclass
class StudyResult:
    """What the study produced: per-case summaries, the table and the files written."""

    summaries: dict[str, dict] = field(default_factory=dict)
    table_markdown: str = ""
    files: list[Path] = field(default_factory=list)


def run_pombo2009(out_dir: str | Path, rerun: str | Path | None = None,
                  overrides: Sequence[str] = (), sway: bool = False,
                  quiet: bool = False, cases: Sequence[str] | None = None,
                  warn=None) -> StudyResult:
    """Run the study's cases, then draw the figures and write the statistics table.

    Args:
        out_dir: study folder (one sub-folder per case).
        rerun: .rrd file for a recording of case (d), or None.
        overrides: ``key=value`` overrides applied to every case (e.g. a shorter run).
        sway: add case (e).
        quiet: no progress bars.
        cases: explicit subset of case letters (default a–d, plus e with `sway`).
        warn: callable receiving numerical-health warning lines (`pancat.health`), or None.

    Raises:
        InputError: a bad override or scenario, before any case is simulated.
        KeyboardInterrupt: a case was interrupted (its partial results are kept).
    """
    from pancat.exit_codes import status_kind
    from pancat.prerun import check_scenario
    from pancat.recorders.provenance import ProvenanceRecorder
    from pancat.runs import progress_bar, rerun_recorder_for
    from pancat.simulation import run_scenario

    out = Path(out_dir)
    letters = list(cases) if cases else ["a", "b", "c", "d"] + (["e"] if sway else [])
    scenarios = {c: load_scenario(f"pombo2009_{c}", list(overrides)) for c in letters}
    for sc in scenarios.values():  # every case checked before the first runs
        lines = check_scenario(sc).warning_lines(sc.source)
        if warn is not None:
            warn(lines)
    result, series = StudyResult(), {}
    for c, sc in scenarios.items():
        recs: list = [ProvenanceRecorder(sc)]
        if rerun is not None and c == RECORDED_CASE:
            recs.append(rerun_recorder_for(sc, Path(rerun)))
        label = f"({c}) {CASES[c]}"
        with progress_bar(label, sc.run.length_m / sc.run.speed_ms, quiet) as progress:
            run = run_scenario(sc, out_dir=out / f"case_{c}", recorders=recs,
                               progress=progress)
        if status_kind(run.summary) == "interrupted":
            raise KeyboardInterrupt
        result.summaries[label] = run.summary
        series[label] = run.series
    result.files += _figures(out, scenarios, series, result.summaries)
    result.table_markdown, tables = _tables(out, result.summaries)
    result.files += tables
    return result


def _figures(out: Path, scenarios: dict, series: dict, summaries: dict) -> list[Path]:
    from pancat.catenary import load_catenary
    from pancat.results.plots import plot_force_spectrum, plot_overlay, plot_wind_seen

    first = next(iter(scenarios.values()))
    spec = load_catenary(first.catenary.name, first.catenary.spans)
    supports = np.arange(spec.spans.count + 1) * spec.spans.length_m  # first support x = 0
    window = next(iter(summaries.values()))["analysis_window_m"]
    inside = supports[(supports >= window[0]) & (supports <= window[1])]
    x0 = float(inside[0]) if inside.size else float(window[0])
    x1 = float(inside[min(DETAIL_SPANS, inside.size - 1)]) if inside.size > 1 \
        else float(window[1])
    files = [plot_overlay(series, out / "detail.png", x_range_m=(x0, x1),
                          support_x_m=supports.tolist(),
                          title="contact force between four registration arms"),
             plot_force_spectrum(series, out / "spectrum.png", window_m=window)]
    windy = [k for k in series if "both" in k]
    if windy:
        files.append(plot_wind_seen(series[windy[0]], out / "wind_seen.png"))
    return files


def _tables(out: Path, summaries: dict) -> tuple[str, list[Path]]:
    from pancat.results.plots import statistics_table, write_statistics_table

    ref = next(iter(summaries))
    md = statistics_table(summaries, reference=ref)
    return md, [write_statistics_table(summaries, out / "statistics.md", reference=ref),
                write_statistics_table(summaries, out / "statistics.csv", reference=ref)]
