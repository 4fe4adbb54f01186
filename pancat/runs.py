"""Running scenarios as the commands do, without the CLI: progress, recordings, reruns.

`run_one` loads, checks, runs and writes one scenario (what ``pancat run`` does);
`rerun_from` reruns what produced a ``summary.json`` (``pancat run --from``);
`progress_bar` is the one progress display of every long command and `rerun_recorder_for`
the rerun recording of a scenario. Studies and the validation use these too; none of it
imports the CLI.

Every run started here carries its provenance (`pancat.recorders.provenance`): the
summary and the Parquet file say which scenario (resolved, every default filled in),
seeds, wind synthesis length, compute path, code and libraries made them, so
`rerun_from` can run it again:

    from pancat.runs import rerun_from
    summary = rerun_from("runs/en50318_300/summary.json", "runs/again")
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pancat.config import load_scenario
from pancat.errors import InputError
from pancat.log import get_logger

_log = get_logger(__name__)

ProgressFn = Callable[[float, float], None]


@contextmanager
def progress_bar(label: str, total_s: float, quiet: bool = False
                 ) -> Iterator[ProgressFn | None]:
    """A tqdm bar over simulated time with ETA; yields a `progress(fraction, t)` callable.

    The bar appears at the first update, i.e. once the run is set up and checked, so an
    input error is printed alone. `quiet`: no bar (yields None).
    """
    if quiet:
        yield None
        return
    from tqdm import tqdm

    bars: list[Any] = []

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


def rerun_recorder_for(scenario: Any, path: Path, plan_view: bool = False) -> Any:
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
            label: str | None = None, warn: Callable[[list[str]], None] | None = None,
            ) -> dict[str, Any]:
    """Load (strictly), check, run and write one scenario; returns its summary.

    The output folder and recording are checked, the scenario loaded and checked against
    the files it names (`pancat.prerun.check_scenario`) before anything is built;
    `warn` receives the numerical-health warning lines (settings outside what the
    convergence studies cover).

    Raises:
        InputError: bad scenario, option or destination, before anything is simulated.
    """
    from pancat.outputs import check_output_dir, check_output_file

    check_output_dir(out_dir, "--out", run_folder=True)  # destinations first, as before
    if rerun is not None:
        check_output_file(rerun, "--rerun", ".rrd")
    extra = ["output.timeseries=\"both\""] if csv else []
    scenario = load_scenario(scenario_name, [*overrides, *extra])
    return _run(scenario, out_dir, rerun, quiet, label, warn)


def _run(scenario: Any, out_dir: str | Path, rerun: str | Path | None, quiet: bool,
         label: str | None, warn: Callable[[list[str]], None] | None,
         wind_synthesis_s: float | None = None, extra: Mapping[str, Any] | None = None,
         ) -> dict[str, Any]:
    from pancat.outputs import check_output_dir, check_output_file
    from pancat.prerun import check_scenario
    from pancat.recorders.provenance import ProvenanceRecorder
    from pancat.simulation import run_scenario

    out = check_output_dir(out_dir, "--out", run_folder=True)
    rrd = None if rerun is None else check_output_file(rerun, "--rerun", ".rrd")
    health = check_scenario(scenario)
    if warn is not None:
        warn(health.warning_lines(scenario.source))
    model, field = (None, None) if wind_synthesis_s is None else \
        _shared_wind(scenario, wind_synthesis_s)
    recorders: list[Any] = [ProvenanceRecorder(scenario, wind_synthesis_s, dict(extra or {}))]
    if rrd is not None:
        recorders.append(rerun_recorder_for(scenario, rrd))
    duration = scenario.run.length_m / scenario.run.speed_ms
    with progress_bar(label or Path(str(scenario.source)).stem, duration, quiet) as progress:
        result = run_scenario(scenario, out_dir=out, recorders=recorders,
                              progress=progress, model=model, wind_field=field)
    return result.summary


def _shared_wind(scenario: Any, duration_s: float) -> tuple[Any, Any]:
    """The catenary model and the run's part of a wind field of `duration_s` [s] (what a
    sweep case with a shared field ran on, `pancat.sweep.cache.shared_field`)."""
    from pancat.sweep.cache import cached_model, shared_field

    model, _ = cached_model(scenario)
    field, _ = shared_field(scenario, model.geometry, duration_s)
    return model, field


# ------------------------------------------------------------------ pancat run --from
def version_mismatch(recorded: Mapping[str, Any]) -> str | None:
    """What differs between the code that made a summary and this code, or None.

    Compares the package version and the source hash (`pancat.provenance.code_identity`);
    the text names both sides, e.g. ``version 0.0.9 (summary) vs 0.1.0 (this pancat)``.
    """
    from pancat.provenance import code_identity, describe

    here = code_identity()
    if recorded.get("version") != here["version"]:
        return (f"made by pancat {recorded.get('version')}, this is pancat {here['version']}"
                f" ({describe(dict(recorded))} vs {describe(here)})")
    if recorded.get("source_sha256") != here["source_sha256"]:
        return (f"made by other sources of pancat {here['version']} "
                f"({describe(dict(recorded))} vs {describe(here)})")
    return None


def scenario_from_summary(path: str | Path, accept_version_mismatch: bool = False
                          ) -> tuple[Any, dict[str, Any]]:
    """The `Scenario` that produced a ``summary.json`` and its provenance block.

    Args:
        path: the summary file or its run folder.
        accept_version_mismatch: go on (with a warning on the log) when the summary was
            made by another pancat version or other sources; else refuse.

    Raises:
        InputError: no provenance or scenario in the summary, a scenario that no longer
            loads, or (unless accepted) another pancat version.
    """
    from pancat.provenance import PROVENANCE_KEY, scenario_from_record
    from pancat.results.summary import SUMMARY_FILE, read_summary

    path = Path(path)
    src = str(path / SUMMARY_FILE if path.is_dir() else path)
    summary = read_summary(path)
    prov = summary.get(PROVENANCE_KEY)
    if not isinstance(prov, dict) or not isinstance(prov.get("scenario"), dict):
        raise InputError(src, PROVENANCE_KEY, "holds no resolved scenario (the run was not "
                         "started by pancat run / a study / a sweep of this version)")
    diff = version_mismatch(prov.get("code") or {})
    if diff is not None:
        if not accept_version_mismatch:
            raise InputError(src, f"{PROVENANCE_KEY}.code", f"{diff}; the rerun would not be "
                             "exact: pass --accept-version-mismatch to run it anyway")
        _log.warning("%s: %s; running anyway (--accept-version-mismatch)", src, diff)
    data = _absolute_inputs(dict(prov["scenario"]), prov.get("working_directory"))
    scenario = scenario_from_record(data, src)
    _check_inputs(src, prov.get("inputs") or {}, scenario, accept_version_mismatch)
    return scenario, prov


def _absolute_inputs(data: dict[str, Any], cwd: str | None) -> dict[str, Any]:
    """Relative file paths of the scenario (catenary, pantograph models) made absolute
    against the run's working directory, so a rerun from elsewhere finds them."""
    if not cwd:
        return data

    def fix(value: Any) -> Any:
        if isinstance(value, str) and Path(value).suffix in (".toml", ".xml") \
                and not Path(value).is_absolute() and (Path(cwd) / value).is_file():
            return str(Path(cwd) / value)
        return value

    cat = dict(data.get("catenary") or {})
    if "name" in cat:
        cat["name"] = fix(cat["name"])
        data["catenary"] = cat
    data["pantographs"] = [{**p, "model": fix(p.get("model"))} if isinstance(p, dict) else p
                           for p in data.get("pantographs") or []]
    return data


def _check_inputs(src: str, recorded: Mapping[str, str], scenario: Any, accept: bool) -> None:
    """The files the scenario reaches must be the ones the run read (same sha256)."""
    from pancat.provenance import file_sha256, scenario_input_files

    now = {f"{role}: {p.resolve()}": file_sha256(p) for role, p in scenario_input_files(scenario)}
    changed = [k for k, h in recorded.items() if k in now and now[k] != h
               and not k.startswith("scenario: ")]  # the scenario itself is in the record
    if changed and not accept:
        raise InputError(src, "provenance.inputs", f"{changed[0]} changed since the run; the "
                         "rerun would not be exact: pass --accept-version-mismatch to run "
                         "it anyway")
    for k in changed:
        _log.warning("%s: %s changed since the run", src, k)


def rerun_from(summary_path: str | Path, out_dir: str | Path, rerun: str | Path | None = None,
               quiet: bool = True, accept_version_mismatch: bool = False,
               warn: Callable[[list[str]], None] | None = None) -> dict[str, Any]:
    """Run again exactly what produced a ``summary.json``; returns the new summary.

    The scenario comes from the summary's provenance (resolved: every ``--set`` and
    default in it), with the same wind synthesis length and compute path
    (``PANCAT_COMPUTE_PATH`` is set for the run when the recorded path differs from what
    this process would choose). The new summary's provenance says ``rerun_of``.

    Raises:
        InputError: see `scenario_from_summary`; a bad destination.
    """
    from pancat.kernels import ENV_VAR, kernel_path

    scenario, prov = scenario_from_summary(summary_path, accept_version_mismatch)
    path = prov.get("compute_path")
    synth = prov.get("wind_synthesis_s")
    from pancat.provenance import default_wind_synthesis_s

    own = default_wind_synthesis_s(scenario)
    shared = None if synth is None or own is None or abs(synth - own) < 1e-12 else synth
    old = os.environ.get(ENV_VAR)
    if path in ("kernel", "reference") and kernel_path("auto") != path:
        os.environ[ENV_VAR] = path
    try:
        return _run(scenario, out_dir, rerun, quiet, None, warn, shared,
                    {"rerun_of": str(Path(summary_path).resolve())})
    finally:
        if old is None:
            os.environ.pop(ENV_VAR, None)
        else:
            os.environ[ENV_VAR] = old
