"""`run_sweep`: load a sweep file, compute the missing cases on Dask, write the reports.

    from pancat.sweep import run_sweep
    result = run_sweep("pancat/scenarios/sweeps/ln5_cx_service.toml", "out/sweep")
    print(result.envelope_markdown)

Order of work: the sweep file and every case's scenario are validated (also against the
built line, `pancat.sweep.preflight`), and the folder is checked (a folder of a different
sweep is refused) before a cluster starts. Cases whose record is already in the folder
are not recomputed (failed ones neither, unless ``retry_failed``); the others run on Dask
and each record is written as it arrives. The reports (`pancat.sweep.report`,
`pancat.sweep.plots`) are rewritten from all records at the end, so a resumed sweep
reports every case.
"""

from __future__ import annotations

import sys
import uuid
from dataclasses import dataclass, field
from pathlib import Path

from pancat import __version__
from pancat.errors import InputError
from pancat.exit_codes import status_kind
from pancat.provenance import code_identity, command_line
from pancat.results.summary import atomic_write_text
from pancat.sweep import envelope as env
from pancat.sweep import report
from pancat.sweep.cases import CaseRunner, case_fields, run_scenario_case
from pancat.sweep.envelope import PointResult
from pancat.sweep.execution import (
    SCHEDULER_TIMEOUT_S,
    dask_client,
    default_n_workers,
    run_cases,
    scheduler_from_env,
)
from pancat.sweep.grouping import mixed_paths, plan_groups, run_ensemble_cases
from pancat.sweep.preflight import preflight
from pancat.sweep.spec import SweepCase, SweepSpec, load_sweep
from pancat.sweep.store import RUNS_DIR, STATUS_FAILED, open_sweep_folder, read_cases, write_case


@dataclass
class SweepResult:
    """What a sweep produced (everything is also in its folder).

    Attributes:
        spec: the loaded sweep; out_dir: its folder.
        records: case id -> record (`pancat.sweep.cases.execute_case`).
        points: per grid point results; speed_limits, wind_alarms: envelope rows.
        computed, reused: case ids computed by this call / found in the folder.
        copied: case ids recorded from an identical case (`SweepCase.same_as`).
        files: report name -> path.
    """

    spec: SweepSpec
    out_dir: Path
    records: dict[str, dict]
    points: list[PointResult]
    speed_limits: list[dict]
    wind_alarms: list[dict]
    computed: list[str] = field(default_factory=list)
    reused: list[str] = field(default_factory=list)
    copied: list[str] = field(default_factory=list)
    files: dict[str, Path] = field(default_factory=dict)
    envelope_markdown: str = ""
    groups: list[list[str]] = field(default_factory=list)
    compute_paths: list[str] = field(default_factory=list)

    @property
    def failed(self) -> list[str]:
        """Ids of the cases recorded as failed."""
        return [k for k, r in self.records.items() if r["status"] == STATUS_FAILED]


def run_sweep(sweep_file: str | Path, out_dir: str | Path, scheduler: str | None = None,
              n_workers: int | None = None, progress: bool = True,
              runner: CaseRunner | None = None, retry_failed: bool = False,
              keep_runs: bool = False, timeout_s: float = SCHEDULER_TIMEOUT_S,
              ensemble_size: int | None = None, accept_changes: bool = False,
              security=None, allow_insecure_tcp: bool = False) -> SweepResult:
    """Run (or resume) a sweep and write its reports.

    Args:
        sweep_file: the SWEEP.toml (`pancat.sweep.spec`).
        out_dir: the sweep folder (created; reopened to resume).
        scheduler: address of an existing Dask scheduler, a connected
            `distributed.Client` or a cluster object (dask-jobqueue, dask-kubernetes,
            `LocalCluster`: anything with a ``scheduler_address``); None:
            ``$DASK_SCHEDULER_ADDRESS`` if set, else a local cluster
            (`pancat.sweep.execution`).
        n_workers: local worker processes (default: one per usable core).
        progress: show a progress bar (tqdm, on stderr).
        runner: case runner (default `run_scenario_case`, the coupled simulation).
        retry_failed: recompute cases recorded as failed.
        keep_runs: give each run its folder ``runs/<case_id>`` (summary, series, plots).
        timeout_s: time allowed to reach `scheduler` [s].
        ensemble_size: members per ensemble, overriding the sweep file's
            ``ensemble_size`` (1: every case alone). Unset in both, the default runner
            groups compatible cases by the machine's size (`pancat.sweep.grouping`); a
            custom `runner` runs every case alone unless a size is given (its members
            then run one after another in one task).
        accept_changes: reuse the folder although an input file or the code changed
            (the old records are set aside, every case is recomputed;
            `pancat.sweep.store.open_sweep_folder`).
        security: a `distributed.Security` for a tls:// scheduler (None: Dask's config).
        allow_insecure_tcp: accept a plain tcp:// scheduler off the loopback
            (`pancat.sweep.security`).

    Raises:
        InputError: bad sweep file or case, a folder of another sweep or of other
            inputs or code, a refused or unreachable scheduler.
    """
    from pancat.sweep.security import check_scheduler_address

    scheduler = scheduler_from_env(scheduler)
    if isinstance(scheduler, str):
        check_scheduler_address(scheduler, allow_insecure_tcp)
    spec = load_sweep(sweep_file)
    preflight(spec.cases, spec.source)  # line checks of every set-up, before any folder
    out = open_sweep_folder(out_dir, _manifest(spec), accept_changes)  # refuses mixing
    ids = [c.case_id for c in spec.cases]
    records = read_cases(out, ids)
    pending = [c for c in spec.cases if c.case_id not in records
               or (retry_failed and records[c.case_id]["status"] == STATUS_FAILED)]
    reused = [i for i in ids if i in records and i not in {c.case_id for c in pending}]
    to_run = [c for c in pending if c.same_as is None]
    computed: list[str] = []
    result = SweepResult(spec, out, records, [], [], [], computed, reused)
    write_reports(result, plots=False)  # tables match the records from the start
    if to_run:
        # a local cluster needs no more workers than cases left
        workers = min(default_n_workers() if n_workers is None else int(n_workers),
                      len(to_run))
        size = ensemble_size if ensemble_size is not None else spec.ensemble_size
        if ensemble_size is not None and int(ensemble_size) < 1:
            raise InputError("ensemble_size", None, f"must be >= 1, got {ensemble_size}")
        groups = None
        if runner is None or size is not None:
            planned = plan_groups(to_run, size, workers)
            if any(len(g) > 1 for g in planned):
                index = {c.case_id: i for i, c in enumerate(to_run)}
                groups = [[index[c.case_id] for c in g] for g in planned]
                result.groups = [[c.case_id for c in g] for g in planned]
        try:
            _compute(spec, out, to_run, records, computed, runner or run_scenario_case,
                     scheduler, workers, progress, keep_runs, timeout_s, groups,
                     run_ensemble_cases if runner is None else None, security)
        except KeyboardInterrupt:
            result.copied = _copy_twins(out, pending, records)
            write_reports(result, plots=False)  # tables of what is finished; figures at the
            # end of the next run (drawing takes seconds: Ctrl-C stays responsive)
            raise
    result.copied = _copy_twins(out, pending, records)
    _flag_mixed_paths(out, records, result)
    write_reports(result)
    return result


def _flag_mixed_paths(out: Path, records: dict, result: SweepResult) -> None:
    """If the cases ran on different compute paths, say so in every record."""
    result.compute_paths = mixed_paths(records.values())
    if len(result.compute_paths) < 2:
        return
    for rec in records.values():
        if rec.get("sweep_compute_paths") != result.compute_paths:
            rec["sweep_compute_paths"] = result.compute_paths
            write_case(out, rec)


def _copy_twins(out: Path, pending: list[SweepCase], records: dict) -> list[str]:
    """Record each pending repeat (`SweepCase.same_as`) from its computed twin."""
    copied = []
    for c in pending:
        src = records.get(c.same_as) if c.same_as is not None else None
        if src is None:
            continue
        rec = {**src, **case_fields(c), "copied_from": c.same_as}
        write_case(out, rec)
        records[c.case_id] = rec
        copied.append(c.case_id)
    return copied


def _compute(spec: SweepSpec, out: Path, pending: list[SweepCase], records: dict,
             computed: list[str], runner, scheduler, n_workers, progress, keep_runs,
             timeout_s, groups=None, group_runner=None, security=None) -> None:
    bar = _progress_bar(len(spec.cases), len(spec.cases) - len(pending), progress)

    failed = [sum(r["status"] == STATUS_FAILED for r in records.values())]

    command = command_line()

    def on_record(rec: dict) -> None:
        if status_kind(rec.get("summary") or {"status": "ok"}) == "interrupted":
            return  # a case cut short by Ctrl-C is not a result: a resume recomputes it
        if isinstance(rec.get("provenance"), dict):  # the worker's argv is not the command
            rec["provenance"]["command_line"] = command
        write_case(out, rec)
        old = records.get(rec["case_id"])
        failed[0] += (rec["status"] == STATUS_FAILED) - (
            old is not None and old["status"] == STATUS_FAILED)
        records[rec["case_id"]] = rec
        if old is not None and rec["case_id"] in computed:  # rerun alone (`_retry_killed_alone`)
            return
        computed.append(rec["case_id"])
        if bar is not None:
            bar.update(1)
            bar.set_postfix(failed=failed[0])

    run_dirs = [str(out / RUNS_DIR / c.case_id) if keep_runs else None for c in pending]
    key = f"pancat-sweep-{spec.sha256[:8]}-{uuid.uuid4().hex[:6]}"
    try:
        with dask_client(scheduler, n_workers, timeout_s, security) as client:
            link = getattr(client, "pancat_dashboard", None)
            if progress and link is not None:
                print(f"pancat: Dask dashboard at {link}", file=sys.stderr, flush=True)
            if pending:  # the envelope's matplotlib while the workers compute (not while
                # the cluster starts: the client's scheduler would share the GIL with it)
                from pancat.sweep.plots import import_meanwhile

                import_meanwhile()
            run_cases(client, pending, runner, run_dirs, on_record, key, groups, group_runner)
            _retry_killed_alone(client, pending, run_dirs, records, runner, on_record, key)
    finally:
        if bar is not None:
            bar.close()


def _retry_killed_alone(client, pending, run_dirs, records, runner, on_record, key) -> None:
    """Rerun, one at a time, cases lost with a worker that died (KilledWorker).

    When a case kills its worker process, Dask may count cases that were running or
    waiting beside it as suspects too; alone on the cluster, an innocent case then runs,
    and the culprit is recorded failed again. Only when several cases were lost.
    """
    lost = [(c, d) for c, d in zip(pending, run_dirs, strict=True)
            if ((records.get(c.case_id) or {}).get("error") or {}).get("type") == "KilledWorker"]
    if len(lost) < 2:
        return
    for i, (case, run_dir) in enumerate(lost):
        run_cases(client, [case], runner, [run_dir], on_record, f"{key}-alone{i}")


def _progress_bar(total: int, done: int, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="case", desc="sweep")


def _manifest(spec: SweepSpec) -> dict:
    return {"sweep_file": spec.source, "sha256": spec.sha256, "base_sha256": spec.base_sha256,
            "title": spec.title, "n_cases": len(spec.cases), "seeds": list(spec.seeds),
            "case_ids": [c.case_id for c in spec.cases], "pancat_version": __version__,
            "inputs": dict(spec.inputs), "code": code_identity()}


def write_reports(result: SweepResult, plots: bool = True) -> None:
    """Compute margins and envelope from the records and write every report file.

    With ``plots=False`` (at the start of a run) the tables are written and the envelope
    figures of an earlier run removed (they are drawn again at the end), so no report in
    the folder ever describes other records than the folder's.
    """
    spec, out = result.spec, result.out_dir
    crit, agg = spec.criteria, spec.aggregate
    result.points = env.point_results(spec.cases, result.records, crit, agg)
    result.speed_limits = env.speed_limits(result.points)
    result.wind_alarms = env.wind_alarms(result.points)
    f = result.files
    f["cases"] = report.write_csv(out / "cases.csv",
                                  env.case_rows(spec.cases, result.records, crit))
    f["margins"] = report.write_csv(out / "margins.csv", report.point_rows(result.points, crit))
    f["envelope_csv"] = report.write_csv(
        out / "envelope.csv", report.envelope_rows(result.speed_limits, result.wind_alarms))
    agg_text = agg.over_seeds if agg.over_seeds == "worst" else f"{agg.percentile:g}th " \
        "percentile (margin exceeded by that share of the seeds)"
    result.envelope_markdown = report.envelope_markdown(
        spec.title, result.speed_limits, result.wind_alarms, crit, agg_text)
    if len(result.compute_paths) > 1:
        result.envelope_markdown += (
            f"\n> The cases ran on different compute paths ({', '.join(result.compute_paths)}):"
            " see `compute_path` in each case record.\n")
    f["envelope_md"] = atomic_write_text(out / "envelope.md", result.envelope_markdown)
    if plots:
        _write_plots(result)
    else:
        for old in out.glob("envelope*.png"):
            old.unlink(missing_ok=True)


def _write_plots(result: SweepResult) -> None:
    from pancat.sweep.plots import plot_envelope

    slices = env.slices(result.points)
    for (tu, d), pts in slices.items():
        name = "envelope.png" if len(slices) == 1 else f"envelope_tu{tu:g}_d{d:g}.png"
        title = f"{result.spec.title} (turbulence {tu:g}, direction {d:g}°)".strip()
        result.files[name] = plot_envelope(pts, result.spec.criteria,
                                           _in_slice(result.speed_limits, tu, d),
                                           result.out_dir / name, title,
                                           _in_slice(result.wind_alarms, tu, d))


def _in_slice(rows: list[dict], tu: float, d: float) -> list[dict]:
    return [r for r in rows if (r["turbulence_u"], r["direction_deg"]) == (tu, d)]
