"""A small coupled sweep on Dask: tables and plot, interruption and resume, a failing case.

The sweep is the packaged two-span demo (2 train speeds x 2 wind speeds x 1 seed, LN5
spans, CX pantograph, wind on pantograph and catenary) on a local cluster of 2 worker
processes with one BLAS thread each. It is first interrupted with SIGINT (Ctrl-C) while
the 250 km/h cases run (they are held back, so the interruption is not a race), then
resumed with a runner that fails one case on purpose, then that case is retried.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from pancat.errors import InputError
from pancat.resources import scenarios_dir
from pancat.sweep import run_sweep
from pancat.sweep.cases import run_scenario_case
from tests.sweep_runners import FailOn, synthetic_runner

ROOT = Path(__file__).resolve().parents[1]
DEMO = scenarios_dir() / "sweeps" / "two_span_demo.toml"
FAIL_POINT = (250.0, 20.0)

_INTERRUPTED = """
    from pancat.sweep import run_sweep
    from pancat.sweep.cases import run_scenario_case
    from tests.sweep_runners import SlowOn
    if __name__ == "__main__":
        run_sweep({sweep!r}, {out!r}, n_workers=2, progress=False,
                  runner=SlowOn(250.0, 120.0, inner=run_scenario_case))
"""


def _terminal_sigint() -> None:
    """Ctrl-C as in a terminal for the child (a background shell job ignores SIGINT)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((folder / "cases").glob("*.json"))}


def _interrupt_after_first_records(sweep: Path, out: Path, tmp: Path) -> int:
    """Run the sweep in a child process, Ctrl-C it once the 200 km/h cases are recorded."""
    script = tmp / "interrupted.py"
    script.write_text(textwrap.dedent(_INTERRUPTED.format(sweep=str(sweep), out=str(out))))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, str(script)], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            preexec_fn=_terminal_sigint)
    deadline = time.monotonic() + 90.0
    while time.monotonic() < deadline and len(list((out / "cases").glob("v200-*.json"))) < 2:
        assert proc.poll() is None, proc.stdout.read().decode()
        time.sleep(0.05)
    time.sleep(0.5)  # the 250 km/h cases are running (held by SlowOn)
    proc.send_signal(signal.SIGINT)
    try:
        proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()  # do not leave the held cases running
        raise
    return proc.returncode


@pytest.fixture(scope="module")
def resumed(tmp_path_factory):
    """(records before the resume, the resume's SweepResult, the retry's SweepResult)."""
    tmp = tmp_path_factory.mktemp("sweep")
    out = tmp / "out"
    t0 = time.monotonic()
    code = _interrupt_after_first_records(DEMO, out, tmp)
    print(f"interrupted run {time.monotonic() - t0:.1f} s")
    before = _snapshot(out)
    partial_table = (out / "cases.csv").read_text()  # reports of what finished
    first = run_sweep(DEMO, out, n_workers=2, progress=False,
                      runner=FailOn(*FAIL_POINT, inner=run_scenario_case))
    after_first = _snapshot(out)
    print(f"resume {time.monotonic() - t0:.1f} s")
    retry = run_sweep(DEMO, out, n_workers=2, progress=False, retry_failed=True)
    return {"code": code, "before": before, "partial_table": partial_table,
            "first": first, "after_first": after_first,
            "retry": retry, "out": out}


def test_interrupted_sweep_keeps_finished_cases_and_resumes_without_recomputing(resumed):
    assert resumed["code"] != 0  # it was interrupted, not finished
    before = resumed["before"]
    assert sorted(before) == ["v200-w0-tu0.15-d90-s11.json", "v200-w20-tu0.15-d90-s11.json"]
    first = resumed["first"]
    assert sorted(first.reused) == ["v200-w0-tu0.15-d90-s11", "v200-w20-tu0.15-d90-s11"]
    assert sorted(first.computed) == ["v250-w0-tu0.15-d90-s11", "v250-w20-tu0.15-d90-s11"]
    for name, data in before.items():  # finished records untouched, byte for byte
        assert resumed["after_first"][name] == data
    assert not list((resumed["out"] / "cases").glob(".*.tmp"))  # no half-written record
    states = [line.split(",")[6] for line in resumed["partial_table"].splitlines()[1:]]
    assert sorted(states) == ["done", "done", "missing", "missing"]


def test_failing_case_is_recorded_and_the_others_are_kept(resumed):
    first = resumed["first"]
    bad = "v250-w20-tu0.15-d90-s11"
    assert first.failed == [bad]
    rec = json.loads(resumed["after_first"][f"{bad}.json"])
    assert rec["status"] == "failed" and rec["summary"] is None
    assert rec["error"]["type"] == "RuntimeError"
    assert "deliberate failure" in rec["error"]["message"]
    assert "Traceback" in rec["error"]["traceback"]
    done = [r for k, r in first.records.items() if k != bad]
    assert len(done) == 3 and all(r["status"] == "done" for r in done)
    assert all(r["summary"]["status"] == "ok" for r in done)
    point = next(p for p in first.points if p.point[:2] == FAIL_POINT)
    assert point.allowed is None and point.n_failed == 1  # unknown, not passed
    assert "unknown" in first.envelope_markdown


def test_workers_are_processes_with_one_blas_thread_and_reuse_the_catenary(resumed):
    recs = list(resumed["retry"].records.values())
    assert all(r["blas_env"] == {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                                 "MKL_NUM_THREADS": "1"} for r in recs)
    assert all(r["worker"].split(":")[1] != str(os.getpid()) for r in recs)
    first = resumed["first"]
    cache = [first.records[k]["summary"]["sweep_catenary_cache"] for k in first.computed
             if first.records[k]["status"] == "done"]
    assert cache and set(cache) <= {"hit", "miss"}


def test_retry_computes_only_the_failed_case_and_writes_table_and_plot(resumed):
    retry, out = resumed["retry"], resumed["out"]
    assert retry.computed == ["v250-w20-tu0.15-d90-s11"] and not retry.failed
    assert all(p.allowed is not None for p in retry.points)
    for key in ("cases", "margins", "envelope_csv", "envelope_md", "envelope.png"):
        assert retry.files[key].is_file()
    assert (out / "envelope.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len((out / "cases.csv").read_text().strip().splitlines()) == 1 + 4
    assert "Highest allowed train speed per wind speed" in (out / "envelope.md").read_text()
    assert "| unknown |" not in retry.envelope_markdown


def test_sweep_folder_of_a_different_sweep_file_is_refused(resumed, tmp_path):
    out = resumed["out"]
    other = tmp_path / "other.toml"
    other.write_text(DEMO.read_text().replace("seeds = [11]", "seeds = [12]"))
    snapshot = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    with pytest.raises(InputError, match="different sweep file"):
        run_sweep(other, out, n_workers=1, progress=False, runner=synthetic_runner)
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == snapshot


def test_non_empty_folder_that_is_not_a_sweep_folder_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not a sweep folder"):
        run_sweep(DEMO, tmp_path, n_workers=1, progress=False, runner=synthetic_runner)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_unreachable_scheduler_fails_clearly_within_the_timeout(tmp_path):
    t0 = time.monotonic()
    with pytest.raises(InputError, match="no Dask scheduler reachable within 2 s") as exc:
        run_sweep(DEMO, tmp_path / "out", scheduler="tcp://127.0.0.1:9", timeout_s=2.0,
                  progress=False, runner=synthetic_runner)
    assert time.monotonic() - t0 < 2.0 + 8.0  # + loading and preflight
    assert exc.value.source == "--scheduler"
    assert not list((tmp_path / "out").glob("cases/*.json"))
