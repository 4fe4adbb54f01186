"""The `pancat` command: parses, calls the package, prints. No physics here.

    pancat run SCENARIO.toml --out DIR [--set key=value ...] [--rerun FILE.rrd]
    pancat run --from DIR/summary.json --out DIR2 [--accept-version-mismatch]
    pancat study pombo2009 --out DIR [--rerun FILE.rrd]
    pancat validate en50318 --out DIR [--strict] [--set run.dt_s=5e-4]
    pancat wind SCENARIO.toml --out DIR
    pancat model check FILE.xml
    pancat sweep SWEEP.toml --out DIR [--scheduler ADDRESS] [--workers N]

Exit codes: 0 done; 1 criteria failed (--strict); 2 bad input (one line on stderr, no
traceback, nothing written); 3 the physics stopped the run (run: diverged or dewired,
results kept; study, validate: a case diverged; sweep: a case failed for another reason
— diverged or dewired cases are results there); 130 interrupted (Ctrl-C; a run keeps
what it computed, status "interrupted").

Every command takes ``-v``/``--verbose`` (repeat for debug) and ``-q``/``--quiet`` (no
progress bar, errors only) for the package's log (`pancat.log`).
"""

from __future__ import annotations

import enum
import json
import sys

import typer

from pancat import __version__
from pancat.errors import InputError

# rich_markup_mode=None: help texts are printed as written (with rich markup, the unit
# "[m]" of a help text would be read as a style tag and vanish)
app = typer.Typer(add_completion=False, no_args_is_help=True, help=__doc__,
                  pretty_exceptions_enable=False, rich_markup_mode=None)
model_app = typer.Typer(no_args_is_help=True, help="Pantograph model tools.",
                        rich_markup_mode=None)
app.add_typer(model_app, name="model")


class Study(enum.StrEnum):
    """Packaged studies (`pancat.studies`)."""

    pombo2009 = "pombo2009"
    imperfect_line = "imperfect_line"
    curve = "curve"
    overlap_curve = "overlap_curve"


class Validation(enum.StrEnum):
    """Packaged validations (`pancat.validation`)."""

    en50318 = "en50318"


class Orientation(enum.StrEnum):
    """Which way the pantograph's knee points (`pancat.config.PantographSection`)."""

    knee_leading = "knee_leading"
    knee_trailing = "knee_trailing"


_OUT = typer.Option(..., "--out", help="Output folder (created; a previous run folder is "
                                        "replaced whole).")
_QUIET = typer.Option(False, "--quiet", "-q", help="No progress bar; log errors only.")
_VERBOSE = typer.Option(0, "--verbose", "-v", count=True,
                        help="Log more: -v info, -vv debug (on stderr).")
_SET = typer.Option([], "--set", help="Override a scenario key: --set run.speed_kmh=250.")
_RERUN = typer.Option(None, "--rerun", help="Also write a rerun recording (.rrd).")


def _logging(verbose: int, quiet: bool) -> None:
    """Configure the package log (`pancat.log`) from -v/--verbose and -q/--quiet."""
    from pancat.log import configure_logging

    configure_logging(-1 if quiet else verbose)


@app.callback(invoke_without_command=True)
def _root(version: bool = typer.Option(False, "--version", help="Print the version."),
          verbose: int = _VERBOSE, quiet: bool = _QUIET) -> None:
    if version:
        typer.echo(f"pancat {__version__}")
        raise typer.Exit(0)
    _logging(verbose, quiet)


def _command_logging(verbose: int, quiet: bool) -> None:
    """A command's own -v/-q; given after the command, they override the root's."""
    if verbose or quiet:
        _logging(verbose, quiet)


def _warn(lines: list[str]) -> None:
    for line in lines:
        typer.echo(line, err=True)


@app.command()
def run(scenario: str | None = typer.Argument(None, help="Scenario file or packaged name "
                                                        "(not with --from)."),
        out: str | None = typer.Option(None, "--out", help="Output folder (required; "
                                                           "created; a previous run folder "
                                                           "is replaced whole)."),
        set_: list[str] = _SET, rerun: str | None = _RERUN,
        csv: bool = typer.Option(False, "--csv", help="Also write the time series as CSV."),
        from_: str | None = typer.Option(
            None, "--from", help="Rerun exactly what produced this summary.json (or run "
                                 "folder): its resolved scenario, seeds, wind synthesis "
                                 "length and compute path."),
        accept_version_mismatch: bool = typer.Option(
            False, "--accept-version-mismatch", help="With --from: run although the summary "
                                                     "was made by another pancat version or "
                                                     "other sources (or input files changed)."),
        verbose: int = _VERBOSE, quiet: bool = _QUIET) -> None:
    """Run one scenario; write summary.json, time series and plots to --out.

    Exit 0 done, 2 bad input, 3 diverged or dewired (results kept), 130 interrupted
    (partial results kept).
    """
    from pancat.exit_codes import run_exit_code
    from pancat.runs import rerun_from, run_one

    _command_logging(verbose, quiet)
    if scenario is None and from_ is None:
        raise InputError("SCENARIO", None, "Missing argument: give a scenario file or a "
                         "packaged name (or --from SUMMARY.json)")
    if out is None:
        raise InputError("--out", None, "Missing option: give the output folder")
    if from_ is not None:
        if scenario is not None or set_ or csv:
            raise InputError("--from", from_, "reruns the recorded scenario as it was: give "
                             "no SCENARIO, --set or --csv with it")
        summary = rerun_from(from_, out, rerun, quiet=quiet,
                             accept_version_mismatch=accept_version_mismatch, warn=_warn)
    else:
        summary = run_one(str(scenario), out, set_, rerun, csv=csv, quiet=quiet, warn=_warn)
    typer.echo(_summary_line(summary))
    code = run_exit_code(summary)
    if code:
        raise typer.Exit(code)


@app.command()
def study(name: Study = typer.Argument(..., help="Study name."),
          out: str = _OUT, rerun: str | None = _RERUN, set_: list[str] = _SET,
          sway: bool = typer.Option(False, "--sway", help="Add the carbody-sway case (e)."),
          verbose: int = _VERBOSE, quiet: bool = _QUIET) -> None:
    """Run a packaged study: its cases, figures and statistics table.

    Exit 0 done, 2 bad input, 3 a case diverged, 130 interrupted.
    """
    from pancat.exit_codes import cases_exit_code
    from pancat.outputs import check_output_dir, check_output_file
    from pancat.studies import run_study

    _command_logging(verbose, quiet)
    folder = check_output_dir(out)
    rrd = None if rerun is None else check_output_file(rerun, "--rerun", ".rrd")
    result = run_study(name.value, folder, rerun=rrd, overrides=set_, sway=sway, quiet=quiet,
                       warn=_warn)
    typer.echo(result.table_markdown)
    typer.echo(f"figures and table in {out}")
    code = cases_exit_code(result.summaries)
    if code:
        raise typer.Exit(code)


@app.command()
def validate(name: Validation = typer.Argument(..., help="Validation name."),
             out: str = _OUT,
             strict: bool = typer.Option(False, "--strict", help="Exit 1 if a band is missed."),
             set_: list[str] = typer.Option(
                 [], "--set", help="Numerical setting only, at or finer than the validated "
                                   "ones: --set run.dt_s=5e-4, catenary.element_size_m, "
                                   "output.*."),
             verbose: int = _VERBOSE, quiet: bool = _QUIET) -> None:
    """Validate against a standard's reference model and acceptance bands.

    Exit 0 done, 1 a band missed (--strict), 2 bad input (also settings outside the
    validated range), 3 a case diverged, 130 interrupted.
    """
    from pancat.exit_codes import CRITERIA_FAILED, cases_exit_code
    from pancat.outputs import check_output_dir
    from pancat.validation import run_validation

    _command_logging(verbose, quiet)
    folder = check_output_dir(out)
    report = run_validation(name.value, folder, quiet=quiet, overrides=set_)
    typer.echo(report.table())
    failed = [c for c in report.checks if not c.passed]
    typer.echo(f"{name.value}: {len(report.checks) - len(failed)}/{len(report.checks)} quantities "
               f"in band; report in {out}")
    code = cases_exit_code(report.summaries)
    if code:
        raise typer.Exit(code)
    if strict and not report.passed:
        raise typer.Exit(CRITERIA_FAILED)


@app.command()
def wind(scenario: str = typer.Argument(..., help="Scenario file or packaged name."),
         out: str = _OUT, set_: list[str] = _SET, verbose: int = _VERBOSE,
         quiet: bool = _QUIET) -> None:
    """Generate the scenario's wind field and report its statistics against the targets."""
    from pancat.cli_support import wind_report
    from pancat.outputs import check_output_dir

    _command_logging(verbose, quiet)
    report = wind_report(scenario, check_output_dir(out), set_, quiet=quiet)
    typer.echo(report)


@app.command()
def sweep(sweep_file: str = typer.Argument(..., help="Sweep file or packaged sweep name."),
          out: str = _OUT,
          scheduler: str | None = typer.Option(
              None, "--scheduler", help="Address of a running Dask scheduler (default: "
                                        "$DASK_SCHEDULER_ADDRESS if set, else a local "
                                        "cluster). tls:// uses Dask's TLS settings "
                                        "or --tls-*; a plain tcp:// address off this "
                                        "machine's loopback needs --allow-insecure-tcp."),
          workers: int | None = typer.Option(None, "--workers",
                                             help="Local worker processes (default: cores)."),
          retry_failed: bool = typer.Option(False, "--retry-failed",
                                            help="Recompute the cases recorded as failed."),
          keep_runs: bool = typer.Option(False, "--keep-runs",
                                         help="Keep each run's folder under OUT/runs."),
          accept_changes: bool = typer.Option(
              False, "--accept-changes", help="Resume although an input file or the code "
                                              "changed: the old records are set aside "
                                              "and every case is recomputed."),
          allow_insecure_tcp: bool = typer.Option(
              False, "--allow-insecure-tcp", help="Accept a plain tcp:// scheduler off the "
                                                  "loopback (it runs the code it is sent)."),
          tls_ca_file: str | None = typer.Option(None, "--tls-ca-file",
                                                 help="CA certificate (PEM) for tls://."),
          tls_cert: str | None = typer.Option(None, "--tls-cert",
                                              help="Client certificate (PEM) for tls://."),
          tls_key: str | None = typer.Option(None, "--tls-key",
                                             help="Client private key (PEM) for tls://."),
          verbose: int = _VERBOSE, quiet: bool = _QUIET) -> None:
    """Service limits over train speed x wind speed: cases on Dask, envelope tables, plot.

    Exit 0 every case recorded (diverged or dewired cases are results), 2 bad input,
    3 a case failed for another reason, 130 interrupted (finished cases kept).
    """
    from pancat.exit_codes import INTERRUPTED, PHYSICS_STOPPED
    from pancat.outputs import check_output_dir
    from pancat.sweep import run_sweep
    from pancat.sweep.execution import scheduler_from_env
    from pancat.sweep.security import scheduler_security

    _command_logging(verbose, quiet)
    scheduler = scheduler_from_env(scheduler)
    folder = check_output_dir(out)
    security = scheduler_security(scheduler, allow_insecure_tcp, tls_ca_file, tls_cert,
                                  tls_key)
    try:
        result = run_sweep(sweep_file, folder, scheduler=scheduler, n_workers=workers,
                           progress=not quiet, retry_failed=retry_failed,
                           keep_runs=keep_runs, accept_changes=accept_changes,
                           security=security, allow_insecure_tcp=allow_insecure_tcp)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: finished cases are kept in {out}; run the same command "
                   "to resume", err=True)
        raise typer.Exit(INTERRUPTED) from None
    typer.echo(result.envelope_markdown)
    typer.echo(f"{len(result.records)} of {len(result.spec.cases)} cases recorded "
               f"({len(result.computed)} computed, {len(result.reused)} reused, "
               f"{len(result.failed)} failed); reports in {out}")
    if result.failed:
        raise typer.Exit(PHYSICS_STOPPED)


@model_app.command("check")
def model_check(model: str = typer.Argument(..., help="MJCF file or shipped name."),
                orientation: Orientation = typer.Option(Orientation.knee_leading,
                                                        help="Which way the knee points."),
                height: float | None = typer.Option(None, "--height",
                                                    help="Working height [m]."),
                out: str | None = typer.Option(None, "--out", help="Also write the static "
                                               "curve and receptance plots here."),
                strict: bool = typer.Option(False, "--strict", help="Exit 1 if not ok.")) -> None:
    """Compile, assemble and check the statics of a pantograph model.

    Exit 0 done, 1 not ok (--strict), 2 bad input.
    """
    from pancat.exit_codes import CRITERIA_FAILED
    from pancat.outputs import check_output_dir
    from pancat.pantograph.check import check_model, format_check, write_characteristics

    folder = None if out is None else check_output_dir(out)
    rep = check_model(model, orientation=orientation.value, working_height_m=height)
    typer.echo(format_check(rep))
    if folder is not None:
        write_characteristics(model, folder, orientation=orientation.value)
        typer.echo(f"static curve and receptance in {out}")
    if strict and not rep["ok"]:
        raise typer.Exit(CRITERIA_FAILED)


def _summary_line(summary: dict) -> str:
    """The run's key results as one line of strict JSON (NaN and inf as null)."""
    from pancat.results.summary import json_ready

    keys = ("status", "mean_force_N", "std_force_N", "stat_max_N", "stat_min_N",
            "loss_of_contact_pct", "max_uplift_support_mm", "wall_time_s")
    return json.dumps(json_ready({k: summary.get(k) for k in keys}), allow_nan=False)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit code (`pancat.exit_codes`)."""
    from pancat.errors import one_line
    from pancat.outputs import set_mujoco_log
    from pancat.provenance import set_command_line
    from wind.errors import WindInputError

    set_mujoco_log(None)  # MuJoCo's log goes into a run folder (FileRecorder) or nowhere
    set_command_line(list(sys.argv[1:] if argv is None else argv))
    try:
        code = app(args=argv, prog_name="pancat", standalone_mode=False)
    except (InputError, WindInputError) as exc:
        print(f"pancat: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except typer.Exit as exc:
        return exc.exit_code
    except (typer.Abort, KeyboardInterrupt):
        print("pancat: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        # click usage errors (typer vendors click, so match by behaviour, not by class)
        if getattr(exc, "exit_code", None) == 2 and hasattr(exc, "format_message"):
            print(f"pancat: error: {one_line(exc.format_message())}", file=sys.stderr)
            return 2
        raise
    return code if isinstance(code, int) else 0


if __name__ == "__main__":
    sys.exit(main())
