"""What the CLI commands do, as plain functions (the CLI only parses and prints).

`run_one` runs a scenario into a folder with a progress bar and an optional rerun
recording; `progress_bar` is the one progress display of every long command.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from contextlib import contextmanager
from pathlib import Path

from pancat.config import load_scenario
from pancat.errors import InputError


@contextmanager
def progress_bar(label: str, total_s: float, quiet: bool = False):
    """A tqdm bar over simulated time with ETA; yields a `progress(fraction, t)` callable.

    The bar appears at the first update, i.e. once the run is set up and checked, so an
    input error is printed alone.
    """
    if quiet:
        yield None
        return
    from tqdm import tqdm

    bars: list = []

    def update(fraction: float, t: float) -> None:
        if not bars:
            bars.append(tqdm(total=round(total_s, 3), desc=label, unit="sim s", leave=True,
                             bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.2f}"
                                        " sim s [{elapsed}<{remaining}]"))
        bar = bars[0]
        bar.update(max(round(fraction * total_s, 3) - bar.n, 0.0))

    try:
        yield update
    finally:
        for bar in bars:
            bar.close()


def rerun_recorder_for(scenario, path: Path, plan_view: bool = False):
    """A `RerunRecorder` at the scenario's display rate and magnification (with a view
    from above when `plan_view`)."""
    from pancat.recorders.rerun_recorder import RerunRecorder

    out = scenario.output
    return RerunRecorder(path, display_rate_hz=out.display_rate_hz,
                         magnification=out.deflection_magnification,
                         application_id=f"pancat {Path(str(scenario.source)).stem}",
                         plan_view=plan_view)


def run_one(scenario_name: str | Path, out_dir: str | Path, overrides: Sequence[str] = (),
            rerun: str | Path | None = None, csv: bool = False, quiet: bool = False,
            label: str | None = None, warn: Callable[[list[str]], None] | None = None) -> dict:
    """Load (strictly), check, run and write one scenario; returns its summary.

    The output folder and recording are checked, the scenario loaded and checked against
    the files it names (`pancat.prerun.check_scenario`) before anything is built;
    `warn` receives the numerical-health warning lines (settings outside what the
    convergence studies cover).

    Raises:
        InputError: bad scenario, option or destination, before anything is simulated.
    """
    from pancat.outputs import check_output_dir, check_output_file
    from pancat.prerun import check_scenario
    from pancat.simulation import run_scenario

    out = check_output_dir(out_dir, "--out", run_folder=True)
    rrd = None if rerun is None else check_output_file(rerun, "--rerun", ".rrd")
    extra = ["output.timeseries=\"both\""] if csv else []
    scenario = load_scenario(scenario_name, [*overrides, *extra])
    health = check_scenario(scenario)
    if warn is not None:
        warn(health.warning_lines(scenario.source))
    recorders = [rerun_recorder_for(scenario, rrd)] if rrd is not None else []
    duration = scenario.run.length_m / scenario.run.speed_ms
    with progress_bar(label or Path(str(scenario.source)).stem, duration, quiet) as progress:
        result = run_scenario(scenario, out_dir=out, recorders=recorders,
                              progress=progress)
    return result.summary


def write_json(path: Path, data: dict) -> Path:
    """Write `data` as indented JSON (folders created)."""
    from pancat.results.summary import atomic_write_text, json_ready

    return atomic_write_text(path, json.dumps(json_ready(data), indent=2, default=float,
                                              allow_nan=False) + "\n")


def wind_report(scenario_name: str | Path, out_dir: Path, overrides: Sequence[str] = (),
                quiet: bool = False) -> str:
    """`pancat wind`: generate the scenario's field, report its statistics vs the targets.

    Writes ``wind_report.json`` (`pancat.coupling.wind_coupling.field_for_scenario`) and
    ``wind_field.png`` into `out_dir`; returns the text printed by the CLI.
    """
    import numpy as np

    from pancat.coupling.wind_coupling import field_for_scenario
    from pancat.results.wind_plots import plot_wind_field

    scenario = load_scenario(scenario_name, list(overrides))
    if scenario.wind.speed_ms <= 0.0:
        raise InputError(scenario.source, "wind.speed_ms", "must be > 0 for a wind field")
    field, rep = field_for_scenario(scenario)
    lead = rep["pantographs"][0]
    seen = np.column_stack([np.zeros(len(lead["t_s"])), lead["lateral_ms"], lead["w_ms"]])
    out = Path(out_dir)
    write_json(out / "wind_report.json", rep)
    plot_wind_field(field, np.asarray(lead["t_s"]), seen, out / "wind_field.png")
    return _format_wind(rep)


def _format_wind(rep: dict) -> str:
    u, w, x = rep["u"], rep["w"], rep["sections_m"]
    lines = [
        f"sections      {len(x)} from {x[0]:.1f} to {x[-1]:.1f} m, "
        f"{rep['duration_s']:.1f} s, seed {rep['parameters']['seed']}",
        f"u             mean {u['mean']:.3f} m/s (target {u['mean_target']:.3f}), "
        f"sigma {u['std']:.3f} m/s (target {u['std_target']:.3f}), "
        f"PSD within {100 * u['psd_max_deviation']:.1f} % of target (0.02–5 Hz bands)",
        f"              the spectral model holds sigma {u['std_synthesised']:.3f} m/s; a record "
        f"of {rep['duration_s']:.1f} s samples only part of the slow (L_u/U) fluctuations",
        f"w             mean {w['mean']:.3f} m/s, sigma {w['std']:.3f} m/s "
        f"(target {w['std_target']:.3f}), PSD within {100 * w['psd_max_deviation']:.1f} %",
    ]
    c = rep.get("coherence") or {}
    if c:
        dev = max(abs(a - b) for a, b in zip(c["root_coherence"], c["davenport"], strict=True))
        lines.append(f"coherence     dx = {c['separation_m']:.2f} m ({c['pairs']} pairs): max "
                     f"|estimate − Davenport| = {dev:.3f} (root-coherence)")
    for k, p in enumerate(rep["pantographs"]):
        line = (f"pantograph {k}  u met: mean {p['u_mean_ms']:.2f} m/s, sigma "
                f"{p['u_std_ms']:.2f} m/s; mean yaw {p['yaw_mean_deg']:.1f}°")
        if "loads" in p:
            ld = p["loads"]
            line += (f"; CX uplift S {ld['uplift_mean_N']:.1f} ± {ld['uplift_std_N']:.1f} N, "
                     f"drag {ld['drag_mean_N']:.1f} N")
        lines.append(line)
    return "\n".join(lines)
