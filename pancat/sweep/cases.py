"""One sweep case on a worker: run the scenario, catch a failure, return a record.

A case runner is any callable ``runner(case, out_dir) -> summary`` where `case` is a
`pancat.sweep.spec.SweepCase` (its ``scenario`` is the `pancat.config.Scenario` to run),
`out_dir` a folder for the run's own files (or None) and the result either the summary
dict (docs/design.md output contract) or an object with a ``summary`` attribute
(`pancat.simulation.RunResult`). It must be picklable (a module
level function) to travel to Dask workers. The default runner is `run_scenario_case`.

`execute_case` never raises for a failing run: the record says ``status = "failed"``
with the error's type, text and traceback, and the sweep goes on. (A run that stops on
dewirement or divergence is not a failure: it is "done", its summary's ``status`` says
why it stopped, and the criteria judge it.)
"""

from __future__ import annotations

import os
import socket
import time
import traceback
from collections.abc import Callable, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from pancat.provenance import PROVENANCE_KEY, run_provenance
from pancat.sweep.spec import SweepCase
from pancat.sweep.store import STATUS_DONE, STATUS_FAILED

CaseRunner = Callable[[Any, Path | None], Any]
BLAS_ENV_KEYS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def run_scenario_case(case: SweepCase, out_dir: Path | None):
    """The default runner: the coupled simulation, `pancat.simulation.run_scenario`.

    The catenary model and the wind field shared by the train speeds come from the
    worker's caches (`pancat.sweep.cache`); the summary gets the keys
    ``sweep_catenary_cache`` and ``sweep_wind_field`` ("hit", "miss" or "own").
    """
    from pancat.recorders.provenance import ProvenanceRecorder
    from pancat.simulation import run_scenario
    from pancat.sweep.cache import cached_model, shared_field

    scenario = case.scenario
    if scenario.imperfections is not None or scenario.climate is not None:
        # a built line of its own (`pancat.catenary.line`): not the shared ideal model
        result = run_scenario(scenario, out_dir=out_dir,
                              recorders=[ProvenanceRecorder(scenario)])
        result.summary["sweep_catenary_cache"] = "own"
        result.summary["sweep_wind_field"] = "own"
        return result
    model, hit = cached_model(scenario)
    field, wind = None, "own"
    if case.wind_field_duration_s is not None:
        field, field_hit = shared_field(scenario, model.geometry, case.wind_field_duration_s)
        wind = "hit" if field_hit else "miss"
    recorders = [ProvenanceRecorder(scenario, case.wind_field_duration_s if field is not None
                                    else None)]
    result = run_scenario(scenario, out_dir=out_dir, model=model, wind_field=field,
                          recorders=recorders)
    result.summary["sweep_catenary_cache"] = "hit" if hit else "miss"
    result.summary["sweep_wind_field"] = wind
    return result


def case_fields(case: SweepCase) -> dict[str, Any]:
    """The identifying fields of a case record."""
    v, u, tu, d = case.point
    out = {"case_id": case.case_id, "speed_kmh": v, "wind_speed_ms": u, "turbulence_u": tu,
           "direction_deg": d, "seed": case.seed, "overrides": list(case.overrides)}
    if getattr(case, "imperfection_seed", None) is not None:
        out["imperfection_seed"] = case.imperfection_seed
    return out


def execute_case(case: SweepCase, runner: CaseRunner, run_dir: str | None) -> dict[str, Any]:
    """Run one case and return its record (never raises for a failing run).

    Args:
        case: the case (its scenario is already validated).
        runner: the case runner (see module docstring).
        run_dir: folder for the run's own files, or None.

    Returns:
        The record: `case_fields` plus status ("done" | "failed"), summary (dict | None),
        error (dict | None), provenance (`pancat.provenance.run_provenance`, moved out of
        the summary; the sweep sets its ``command_line``), wall_time_s [s], worker,
        finished_utc.
    """
    t0 = time.perf_counter()
    record = case_fields(case)
    record["wind_field_duration_s"] = case.wind_field_duration_s
    try:
        result = runner(case, None if run_dir is None else Path(run_dir))
        summary = getattr(result, "summary", result)
        if not isinstance(summary, Mapping):
            raise TypeError(f"case runner returned {type(summary).__name__}, not a summary")
        summary = dict(summary)
        record.update(status=STATUS_DONE, summary=summary, error=None,
                      provenance=summary.pop(PROVENANCE_KEY, None))
    except Exception as exc:  # recorded, the sweep goes on
        record.update(status=STATUS_FAILED, summary=None, error=error_record(exc))
    if record.get("provenance") is None:  # a failed case, or a runner that records none
        record["provenance"] = run_provenance(case.scenario, case.wind_field_duration_s)
    record.update(wall_time_s=time.perf_counter() - t0, worker=worker_name(),
                  blas_env={k: os.environ.get(k) for k in BLAS_ENV_KEYS},
                  finished_utc=datetime.now(UTC).isoformat(timespec="seconds"))
    return record


def error_record(exc: BaseException) -> dict[str, str]:
    """Type, text and traceback of an exception, as plain strings."""
    return {"type": type(exc).__name__, "message": str(exc),
            "traceback": "".join(traceback.format_exception(exc))}


def lost_case_record(case: SweepCase, exc: BaseException) -> dict[str, Any]:
    """Record of a case whose worker was lost (the task itself raised nothing)."""
    record = case_fields(case)
    record.update(status=STATUS_FAILED, summary=None, error=error_record(exc),
                  wall_time_s=None, worker=None,
                  finished_utc=datetime.now(UTC).isoformat(timespec="seconds"))
    return record


def worker_name() -> str:
    """host:pid of the process running the case."""
    return f"{socket.gethostname()}:{os.getpid()}"
