"""ln5 + CX at 300 km/h through a curve of the line's minimum radius, without and with
the Pombo (d) cross-wind (`pancat study curve`).

The packaged scenario ``ln5_curve`` runs from straight track through a 300 m clothoid
into a left-hand arc of R = 4000 m with 180 mm cant (`pancat/scenarios/ln5_curve.toml`
says why). Cases: (a) no wind, (d) the Pombo (d) turbulent cross-wind (20 m/s, 15 %) on
the catenary and the pantograph. Written in the output folder: one run folder per case,
``force.png`` (contact force over distance), ``contact_point.png`` (the contact point's
position on the strip over distance, with the strip's half-length), ``plan.png`` (the
line from above, and the contact wire's chord polygon along it in track coordinates and
in the canted frame), ``statistics.md`` / ``.csv`` and, with a rerun file, a recording of case (d).
``size="small"`` runs a 150 m piece of the same line (for tests).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pancat.config import load_scenario
from pancat.studies.pombo2009 import StudyResult

SCENARIO = "ln5_curve"
WIND_ON = ["wind.on_catenary=true", "wind.on_pantograph=true"]
CASES = {"a": ("no wind", []), "d": ("Pombo (d) cross-wind", WIND_ON)}
SMALL = ["run.length_m=150.0", "run.start_m=60.0", "analysis.window_m=[100.0, 200.0]",
         "catenary.spans=6", "track.segments.1.length_m=100.0",
         "output.plots=false", "output.timeseries=\"none\""]
"""The small size: 150 m from the straight into a 100 m transition and the arc."""


def run_curve(out_dir: str | Path, rerun: str | Path | None = None,
              overrides: Sequence[str] = (), quiet: bool = False, size: str = "full",
              cases: Sequence[str] | None = None) -> StudyResult:
    """Run the cases, draw the figures and write the statistics table.

    Args:
        out_dir: study folder (one sub-folder per case).
        rerun: .rrd file for a recording of case (d), or None.
        overrides: ``key=value`` overrides applied to every case.
        quiet: no progress bars.
        size: "full" (1000 m) or "small" (150 m, for tests).
        cases: subset of "a", "d" (default both).

    Raises:
        InputError: a bad override or scenario, before any case is simulated.
    """
    from pancat.recorders.provenance import ProvenanceRecorder
    from pancat.runs import progress_bar, rerun_recorder_for
    from pancat.simulation import run_scenario

    if size not in ("full", "small"):
        raise ValueError(f"size must be 'full' or 'small', got {size!r}")
    out = Path(out_dir)
    base = SMALL if size == "small" else []
    letters = list(cases) if cases else list(CASES)
    scenarios = {c: load_scenario(SCENARIO, base + CASES[c][1] + list(overrides))
                 for c in letters}
    result, series = StudyResult(), {}
    for c, sc in scenarios.items():
        recs: list = [ProvenanceRecorder(sc)]
        if rerun is not None and c == "d":
            recs.append(rerun_recorder_for(sc, Path(rerun)))
        label = f"({c}) {CASES[c][0]}"
        with progress_bar(label, sc.run.length_m / sc.run.speed_ms, quiet) as progress:
            run = run_scenario(sc, out_dir=out / f"case_{c}", recorders=recs,
                               progress=progress)
        result.summaries[label] = {**run.summary, "status": run.status}
        series[label] = run.series
    first = next(iter(scenarios.values()))
    result.files += _figures(out, first, series, result.summaries)
    result.table_markdown, tables = _tables(out, result.summaries)
    result.files += tables
    return result


def _figures(out: Path, scenario, series: dict, summaries: dict) -> list[Path]:
    import matplotlib.pyplot as plt

    from pancat.coupling.setup import build_catenary, track_alignment

    out.mkdir(parents=True, exist_ok=True)
    files = []
    half = next(iter(summaries.values())).get("strip_half_length_m")
    for name, channel, ylabel in (("force.png", "force_raw_N", "contact force [N]"),
                                  ("contact_point.png", "contact_offset_m",
                                   "contact point on the strip [m] (along P->Q)")):
        fig, ax = plt.subplots(figsize=(10, 4))
        for label, s in series.items():
            p = s.pantographs[0]
            ax.plot(p.x_m, getattr(p, channel), lw=0.7, label=label)
        if channel == "contact_offset_m" and half:
            for v in (-half, half):
                ax.axhline(v, color="k", lw=0.6, ls="--")
        ax.set_xlabel("x along the track [m]")
        ax.set_ylabel(ylabel)
        ax.legend()
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / name, dpi=120)
        plt.close(fig)
        files.append(out / name)
    files.append(_plan(out, scenario, build_catenary(scenario, "vertical"),
                       track_alignment(scenario)))
    return files


def _plan(out: Path, scenario, model, alignment) -> Path:
    """The line from above (true scale, supports marked) and the contact wire's design
    lateral position along it: in track coordinates and as the pantograph sees it
    (canted frame)."""
    import matplotlib.pyplot as plt

    from pancat.catenary import assembly as asm
    from pancat.catenary.curved import track_to_canted

    arc, pts, _ = alignment.path_points(1.0)
    g = model.geometry
    keep = arc <= g.length_m
    st = np.arange(g.station_x.size)
    y = model.lateral_design_full[asm.full_dof(st, asm.CONTACT)]
    z = model.vertical.design_full[asm.full_dof(st, asm.CONTACT)]
    _, phi = alignment.profiles(g.station_x)
    stagger, _ = track_to_canted(y, z, phi)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7))
    top.plot(pts[keep, 0], pts[keep, 1], "k-", lw=0.8, label="track centre line")
    top.plot(np.interp(g.support_x, arc, pts[:, 0]), np.interp(g.support_x, arc, pts[:, 1]),
             "|", ms=10, label="supports")
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.legend()
    top.set_title(scenario.title)
    bottom.plot(g.station_x, y, lw=0.8, label="contact wire, track coordinates (horizontal)")
    bottom.plot(g.station_x, stagger, lw=0.8, label="contact wire, canted frame (stagger)")
    bottom.plot(g.support_x, g.contact_support_y, "o", ms=3)
    bottom.set_xlabel("x along the track [m]")
    bottom.set_ylabel("lateral position [m] (left +)")
    bottom.legend()
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "plan.png", dpi=120)
    plt.close(fig)
    return out / "plan.png"


def _tables(out: Path, summaries: dict) -> tuple[str, list[Path]]:
    from pancat.results.plots import statistics_table, write_statistics_table

    ref = next(iter(summaries))
    md = statistics_table(summaries, reference=ref)
    return md, [write_statistics_table(summaries, out / "statistics.md", reference=ref),
                write_statistics_table(summaries, out / "statistics.csv", reference=ref)]
