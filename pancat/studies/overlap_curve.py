"""ln5 + CX at 300 km/h through an overlap and through a curve, without and with the
Pombo (d) cross-wind (`pancat study overlap_curve`).

Cases: the overlap of ``ln5_overlap`` (two tension lengths, a three-span overlap over
the supports at 486-648 m; scenario ``ln5_overlap``) and the curve of ``ln5_curve``
(R = 4000 m, the line's minimum radius at 300 km/h, 180 mm cant), each (a) without wind
and (d) with the Pombo (d) turbulent cross-wind (20 m/s, 15 %) on the wires and the
pantograph. Written in the output folder: one run folder per case,
``overlap_force.png`` (total contact force and each wire's over distance),
``overlap_contact_point.png`` (each wire's contact point on the strip, with the strip's
working half-length), ``curve_force.png``, ``curve_contact_point.png``,
``statistics.md`` / ``.csv`` and, with a rerun file ``<name>.rrd``, recordings of the
windy cases with a view from above beside the 3D one: ``<name>_overlap.rrd`` (both
wires of the overlap, one line strip per tension length) and ``<name>_curve.rrd`` (the
curved line). ``size="small"`` runs an 80-150 m piece of
each (for tests).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from pancat.config import load_scenario
from pancat.studies import curve
from pancat.studies.pombo2009 import StudyResult

WIND_ON = ["wind.on_catenary=true", "wind.on_pantograph=true"]
CASES = {
    "overlap_a": ("overlap, no wind", "ln5_overlap", []),
    "overlap_d": ("overlap, Pombo (d) cross-wind", "ln5_overlap", WIND_ON),
    "curve_a": ("curve, no wind", "ln5_curve", []),
    "curve_d": ("curve, Pombo (d) cross-wind", "ln5_curve", WIND_ON),
}
SMALL = {
    "ln5_overlap": ["run.length_m=80.0", "run.start_m=470.0",
                    "analysis.window_m=[480.0, 545.0]", "output.plots=false",
                    "output.timeseries=\"none\""],
    "ln5_curve": curve.SMALL,
}
"""The small size: 80 m into the overlap (past the incoming wire's touch-down near
540 m), and the curve study's small piece."""


def run_overlap_curve(out_dir: str | Path, rerun: str | Path | None = None,
                      overrides: Sequence[str] = (), quiet: bool = False,
                      size: str = "full", cases: Sequence[str] | None = None,
                      **_ignored) -> StudyResult:
    """Run the cases, draw the figures and write the statistics table.

    Args:
        out_dir: study folder (one sub-folder per case).
        rerun: .rrd file whose stem names the recordings of the windy cases, or None.
        overrides: ``key=value`` overrides applied to every case.
        quiet: no progress bars.
        size: "full" or "small" (for tests).
        cases: subset of `CASES` (default all).

    Raises:
        InputError: a bad override or scenario, before any case is simulated.
    """
    from pancat.recorders.provenance import ProvenanceRecorder
    from pancat.runs import progress_bar, rerun_recorder_for
    from pancat.simulation import run_scenario

    if size not in ("full", "small"):
        raise ValueError(f"size must be 'full' or 'small', got {size!r}")
    out = Path(out_dir)
    names = list(cases) if cases else list(CASES)
    unknown = [c for c in names if c not in CASES]
    if unknown:
        raise ValueError(f"unknown cases {unknown} (known: {list(CASES)})")
    scenarios = {}
    for c in names:
        _, scenario, extra = CASES[c]
        base = SMALL[scenario] if size == "small" else []
        scenarios[c] = load_scenario(scenario, base + extra + list(overrides))
    result, series = StudyResult(), {}
    for c, sc in scenarios.items():
        recs: list = [ProvenanceRecorder(sc)]
        if rerun is not None and c.endswith("_d"):
            path = Path(rerun)
            recs.append(rerun_recorder_for(sc, path.with_name(f"{path.stem}_{c[:-2]}.rrd"),
                                           plan_view=True))
        label = f"({c}) {CASES[c][0]}"
        with progress_bar(label, sc.run.length_m / sc.run.speed_ms, quiet) as progress:
            run = run_scenario(sc, out_dir=out / f"case_{c}", recorders=recs,
                               progress=progress)
        result.summaries[label] = {**run.summary, "status": run.status}
        series[c] = (label, run.series)
    result.files += _figures(out, series, result.summaries)
    result.table_markdown, tables = curve._tables(out, result.summaries)
    result.files += tables
    return result


def _figures(out: Path, series: dict, summaries: dict) -> list[Path]:
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    half = next(iter(summaries.values())).get("strip_half_length_m")
    files = []
    for part in ("overlap", "curve"):
        runs = [(label, s) for c, (label, s) in series.items() if c.startswith(part)]
        if not runs:
            continue
        fig, axes = plt.subplots(len(runs), 1, figsize=(10, 3.2 * len(runs)), squeeze=False)
        for ax, (label, s) in zip(axes[:, 0], runs, strict=True):
            p = s.pantographs[0]
            ax.plot(p.x_m, p.force_raw_N, "k", lw=0.6, label="total")
            for key in sorted(k for k in p.extra if k.startswith("contact_force_wire")):
                ax.plot(p.x_m, p.extra[key], lw=0.7, label=key.split("_")[2])
            ax.set_title(label)
            ax.set_ylabel("contact force [N]")
            ax.grid(alpha=0.3)
            ax.legend(loc="upper right")
        axes[-1, 0].set_xlabel("x along the track [m]")
        fig.tight_layout()
        fig.savefig(out / f"{part}_force.png", dpi=120)
        plt.close(fig)
        files.append(out / f"{part}_force.png")
        fig, ax = plt.subplots(figsize=(10, 4))
        for label, s in runs:
            p = s.pantographs[0]
            keys = sorted(k for k in p.extra if k.startswith("contact_offset_wire"))
            if not keys:
                ax.plot(p.x_m, p.contact_offset_m, lw=0.7, label=label)
            for key in keys:
                ax.plot(p.x_m, p.extra[key], lw=0.7, label=f"{label}: {key.split('_')[2]}")
        if half:
            for v in (-half, half):
                ax.axhline(v, color="k", lw=0.6, ls="--")
        ax.set_xlabel("x along the track [m]")
        ax.set_ylabel("contact point on the strip [m] (along P->Q)")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / f"{part}_contact_point.png", dpi=120)
        plt.close(fig)
        files.append(out / f"{part}_contact_point.png")
    return files
