"""Exit codes, interruption, fresh run folders, numerical health, sweep identity, TLS.

Runs are tiny (a 4-span EN 50318 line, 130 m; a 5-span LN5 line, 120 m); the sweep tests
use the closed-form `synthetic_runner` (the sweep machinery, not the physics).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pancat.cli import main
from pancat.config import load_scenario
from pancat.errors import InputError, SimulationDiverged
from pancat.resources import data_dir, models_dir, scenarios_dir
from tests.sweep_runners import synthetic_runner

ROOT = Path(__file__).resolve().parents[1]
SMALL_EN = ["--set", "catenary.spans=4", "--set", "run.length_m=130", "--set", "run.start_m=30",
            "--set", "analysis.spans=[2, 2]"]
SMALL_POMBO = ["--set", "catenary.spans=5", "--set", "run.length_m=120", "--set",
               "run.start_m=60", "--set", "analysis.skip_m=30"]


def _terminal_sigint() -> None:
    """Ctrl-C as in a terminal for the child (a background shell job ignores SIGINT)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _entry_point() -> list[str]:
    exe = Path(sys.executable).with_name("pancat")
    return [str(exe)] if exe.is_file() else [sys.executable, "-m", "pancat.cli"]


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1",
            "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}


@pytest.fixture
def no_plots(monkeypatch):
    """The sweep identity tests need no envelope figure (seconds each on a loaded machine)."""
    from pancat.sweep import runner

    monkeypatch.setattr(runner, "_write_plots", lambda result: None)


@pytest.fixture(scope="module")
def cluster():
    """An in-process cluster for the sweep-machinery tests (no worker start-up per sweep)."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=":0") as c:
        yield c.scheduler_address


# ------------------------------------------------------------------ exit codes
def test_strict_failure_exits_1_through_the_installed_entry_point(tmp_path):
    # a two-mass model whose head cannot reach its working height (a joint limit holds it):
    # the settled force misses the static force by 8 %, the check fails
    src = (models_dir() / "en50318_2002_pantograph.xml").read_text()
    bad = src.replace('stiffness="4200" damping="10"/>',
                      'stiffness="4200" damping="10" limited="true" range="-0.3 -0.2"/>')
    assert bad != src
    model = tmp_path / "limited.xml"
    model.write_text(bad)
    proc = subprocess.run([*_entry_point(), "model", "check", str(model), "--strict"],
                          capture_output=True, text=True, env=_env(), cwd=tmp_path, timeout=300)
    assert proc.returncode == 1, proc.stderr
    assert "verdict      FAILED" in proc.stdout
    ok = subprocess.run([*_entry_point(), "model", "check", str(model)], capture_output=True,
                        text=True, env=_env(), cwd=tmp_path, timeout=300)
    assert ok.returncode == 0  # without --strict a failed check is a report, not an error
    assert sorted(p.name for p in tmp_path.iterdir()) == ["limited.xml"]  # no MuJoCo log


def test_validate_strict_returns_1_when_a_band_is_missed(tmp_path, monkeypatch, capsys):
    """main() keeps the code of --strict (it used to drop it): bands no run can meet."""
    from pancat.validation import en50318

    monkeypatch.setattr(en50318, "BANDS", {v: {k: (1e6, 2e6) for k in b}
                                           for v, b in en50318.BANDS.items()})
    monkeypatch.setattr(en50318, "validation_scenarios",
                        lambda speeds, overrides, **kw: {v: load_scenario(
                            f"en50318_{v}", ["catenary.spans=4", "run.length_m=130",
                                             "run.start_m=30", "analysis.spans=[2, 2]",
                                             "output.plots=false"]) for v in speeds})
    code = main(["validate", "en50318", "--out", str(tmp_path / "v"), "--strict", "--quiet"])
    assert code == 1
    assert "0/16 quantities in band" in capsys.readouterr().out
    assert not json.loads((tmp_path / "v" / "validation.json").read_text())["passed"]


def test_diverged_run_exits_3_and_keeps_its_results(tmp_path, monkeypatch, capsys):
    from pancat.coupling import ensemble_loop

    def diverge(self, k):  # the loop's whole-line check (every 100 steps) reports one
        loop = self.loop
        if loop.step_index >= 500:
            return SimulationDiverged(loop.time_s, float(loop.base_x[k * loop.n_p]),
                                      "catenary", "test divergence")
        return None
    monkeypatch.setattr(ensemble_loop.DivergenceMonitor, "check_catenary", diverge)
    out = tmp_path / "run"
    assert main(["run", "en50318_300", "--out", str(out), "--quiet", *SMALL_EN]) == 3
    line = json.loads(capsys.readouterr().out.strip().splitlines()[-1])  # strict JSON
    assert line["status"].startswith("diverged: catenary diverged")
    assert line["mean_force_N"] is None  # the window was not reached: null, not NaN
    summary = json.loads((out / "summary.json").read_text())
    assert summary["diverged_subsystem"] == "catenary"
    assert summary["simulated_time_s"] == pytest.approx(0.5, abs=2e-3)
    assert (out / "timeseries.parquet").is_file()


def test_status_kind_mapping_falls_back_on_the_status_text():
    from pancat.exit_codes import cases_exit_code, run_exit_code, status_kind

    assert [status_kind({"status": s}) for s in ("ok", "dewirement", "interrupted",
                                                 "diverged: x", "???")] == [
        "ok", "dewirement", "interrupted", "diverged", "diverged"]
    assert status_kind({"status": "whatever", "status_kind": "ok"}) == "ok"
    assert [run_exit_code({"status": s}) for s in ("ok", "dewirement", "diverged: x",
                                                   "interrupted")] == [0, 3, 3, 130]
    assert cases_exit_code({"a": {"status": "ok"}, "b": {"status": "dewirement"}}) == 0
    assert cases_exit_code({"a": {"status": "ok"}, "b": {"status": "diverged: x"}}) == 3


def test_sweep_exit_3_when_a_case_failed_and_0_otherwise(cluster, no_plots, tmp_path,
                                                          monkeypatch, capsys):
    from pancat.sweep import runner
    from tests.sweep_runners import FailOn

    monkeypatch.setattr(runner, "run_scenario_case", FailOn(250.0, 20.0))
    # one case per task, so the patched case runner runs (not the ensemble group runner)
    monkeypatch.setattr(runner, "plan_groups", lambda cases, size, workers: [[c] for c in cases])
    monkeypatch.setattr(runner, "run_ensemble_cases", None)
    demo = scenarios_dir() / "sweeps" / "two_span_demo.toml"
    out = tmp_path / "s"
    assert main(["sweep", str(demo), "--out", str(out), "--scheduler", cluster,
                 "--quiet"]) == 3
    assert "1 failed" in capsys.readouterr().out
    monkeypatch.setattr(runner, "run_scenario_case", synthetic_runner)
    assert main(["sweep", str(demo), "--out", str(out), "--scheduler", cluster, "--quiet",
                 "--retry-failed"]) == 0


# ------------------------------------------------------------------ interruption
def test_sigint_keeps_partial_results_and_exits_130(tmp_path):
    out = tmp_path / "run"
    out.mkdir()  # a previous run's folder: its CSV must not survive beside the new files
    (out / "summary.json").write_text("{}")
    (out / "timeseries.csv").write_text("old")
    proc = subprocess.Popen([*_entry_point(), "run", "en50318_300", "--out", str(out),
                             "--quiet", "--set", "run.dt_s=5e-4"], env=_env(), cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_terminal_sigint)
    deadline = time.monotonic() + 120.0
    building = tmp_path / f".run.pancat-build-{proc.pid}"
    while time.monotonic() < deadline and not building.is_dir():
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    time.sleep(1.0)  # the loop is running
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    assert 0.0 < summary["simulated_time_s"] < 597.0 / (300 / 3.6)
    assert json.loads(stdout.strip().splitlines()[-1])["status"] == "interrupted"
    names = sorted(p.name for p in out.iterdir())
    assert names == ["contact_force.png", "summary.json", "timeseries.parquet"]
    assert not building.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["run"]


# ------------------------------------------------------------------ fresh folders
def test_second_run_into_a_used_folder_leaves_no_file_of_the_first(tmp_path, capsys,
                                                                 monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "run"
    assert main(["run", "en50318_300", "--out", str(out), "--quiet", "--csv", *SMALL_EN]) == 0
    first = json.loads((out / "summary.json").read_text())
    assert {"timeseries.csv", "contact_force.png"} <= {p.name for p in out.iterdir()}
    assert main(["run", "en50318_300", "--out", str(out), "--quiet", *SMALL_EN,
                 "--set", "output.plots=false", "--set", "run.speed_kmh=250"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["summary.json", "timeseries.parquet"]
    second = json.loads((out / "summary.json").read_text())
    assert (first["speed_kmh"], second["speed_kmh"]) == (300.0, 250.0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no MUJOCO_LOG.TXT, no tmp
    health = second["numerical_health"]
    assert health["grade"] == "validated" and health["covered"]


def test_stale_build_folder_of_a_dead_process_is_removed(tmp_path):
    from pancat.outputs import RunFolderBuild

    stale = tmp_path / ".run.pancat-build-999999999"
    stale.mkdir()
    (stale / "summary.json").write_text("{}")
    build = RunFolderBuild(tmp_path / "run")
    build.start()
    assert not stale.exists() and build.build_dir.is_dir()
    (build.build_dir / "summary.json").write_text("{}")
    build.commit()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


# ------------------------------------------------------------------ numerical health
def test_health_of_the_validation_settings_and_the_covered_penalty_period():
    from pancat.coupling.contact import contact_law_from_section
    from pancat.health import CONVERGED_STEPS_PER_PERIOD
    from pancat.prerun import check_scenario

    health = check_scenario(load_scenario("en50318_300"))
    assert health.grade == "validated"
    period = next(i for i in health.items if i.name == "contact_period")
    assert period.value == pytest.approx(2 * math.pi * math.sqrt(7.2 / 5e4), rel=1e-12)
    assert CONVERGED_STEPS_PER_PERIOD == pytest.approx(period.value / 1.25e-3)
    # the Hertz law is matched to the penalty at 120 N: the same tangent stiffness there
    hertz = load_scenario("en50318_300", ['contact.law="hertz_hunt_crossley"'])
    from pancat.health import tangent_at_force

    assert tangent_at_force(contact_law_from_section(hertz.contact), 120.0) == pytest.approx(
        5e4, rel=1e-6)
    assert check_scenario(load_scenario("pombo2009_a")).grade == "converged"  # h = 1 m


@pytest.mark.parametrize(("override", "fields"), [
    ("run.dt_s=0.005", {"run.dt_s", "contact.stiffness_N_per_m", "pantographs.0.model"}),
    ("contact.stiffness_N_per_m=3e6", {"contact.stiffness_N_per_m"}),
])
def test_pombo_run_outside_the_covered_settings_warns(override, fields, tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["run", "pombo2009_a", "--out", str(out), "--quiet", *SMALL_POMBO,
                 "--set", override, "--set", "output.plots=false"])
    assert code in (0, 3)  # the run is not refused, it is flagged
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("pancat: warning")]
    assert err and all("outside what the convergence studies cover" in ln for ln in err)
    assert fields <= {ln.split(": ")[3] for ln in err}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["numerical_health"]["grade"] == "outside"
    assert not summary["numerical_health"]["covered"]


def test_validate_refuses_settings_outside_the_validated_range(tmp_path, capsys):
    assert main(["validate", "en50318", "--out", str(tmp_path / "v"), "--set",
                 "run.dt_s=0.005"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "run.dt_s" in err[0] and "validated range" in err[0]
    assert not (tmp_path / "v").exists()
    from pancat.validation.en50318 import validation_scenarios

    finer = validation_scenarios((300,), ["run.dt_s=5e-4"])  # finer than validated: accepted
    assert finer[300].run.dt_s == 5e-4


# ------------------------------------------------------------------ provenance
def test_code_identity_is_cached_and_tracks_the_sources():
    from pancat import __version__
    from pancat.provenance import code_identity, source_sha256

    ident = code_identity()
    assert ident is code_identity()  # cached per process
    assert ident["version"] == __version__ and len(ident["source_sha256"]) == 64
    assert ident["source_sha256"] == source_sha256()
    if ident["git_commit"] is not None:
        assert len(ident["git_commit"]) == 40 and isinstance(ident["git_dirty"], bool)


# ------------------------------------------------------------------ sweep identity
def _edited_sweep(tmp_path: Path) -> tuple[Path, Path]:
    line = tmp_path / "line.toml"
    line.write_text((data_dir("catenaries") / "ln5.toml").read_text())
    base = tmp_path / "base.toml"
    base.write_text((scenarios_dir() / "pombo2009_a.toml").read_text().replace(
        'name = "ln5"', f'name = "{line}"'))
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('base = "base.toml"\nset = ["catenary.spans=2", "run.start_m=2.0", '
                     '"run.length_m=36.0", "analysis.skip_m=5.0"]\n'
                     '[grid]\nspeed_kmh = [200.0]\nwind_speed_ms = [0.0]\n')
    return sweep, line


def test_resume_after_editing_the_catenary_file_refuses_and_the_flag_recomputes(
        cluster, no_plots, tmp_path, capsys):
    from pancat.sweep import run_sweep

    sweep, line = _edited_sweep(tmp_path)
    out = tmp_path / "out"
    first = run_sweep(sweep, out, scheduler=cluster, progress=False, runner=synthetic_runner)
    assert len(first.computed) == 1
    again = run_sweep(sweep, out, scheduler=cluster, progress=False, runner=synthetic_runner)
    assert again.reused == first.computed and not again.computed
    manifest = json.loads((out / "sweep.json").read_text())
    assert {k.split(":")[0] for k in manifest["inputs"]} == {
        "sweep file", "scenario", "catenary", "pantograph model"}
    line.write_text(line.read_text().replace("tension_N = 20000.0", "tension_N = 21000.0", 1))
    snapshot = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert main(["sweep", str(sweep), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"catenary: {line.resolve()} changed" in err[0]
    assert "--accept-changes" in err[0]
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == snapshot
    redo = run_sweep(sweep, out, scheduler=cluster, progress=False, runner=synthetic_runner,
                     accept_changes=True)
    assert redo.computed == first.computed and not redo.reused
    aside = list(out.glob("superseded-*/cases/*.json"))
    assert len(aside) == 1  # the old record is kept aside, never reused


def test_resume_with_other_code_refuses(cluster, no_plots, tmp_path, monkeypatch):
    from pancat.sweep import run_sweep, runner

    sweep, _ = _edited_sweep(tmp_path)
    out = tmp_path / "out"
    run_sweep(sweep, out, scheduler=cluster, progress=False, runner=synthetic_runner)
    (out / ".cases.csv.tmp").write_text("stray")
    other = {"version": "0.1.0", "git_commit": "0" * 40, "git_dirty": True,
             "source_sha256": "f" * 64}
    real = runner.code_identity
    monkeypatch.setattr(runner, "code_identity", lambda: other)
    with pytest.raises(InputError, match="the code changed"):
        run_sweep(sweep, out, scheduler=cluster, progress=False, runner=synthetic_runner)
    monkeypatch.setattr(runner, "code_identity", real)
    run_sweep(sweep, out, scheduler=cluster, progress=False, runner=synthetic_runner)
    assert not (out / ".cases.csv.tmp").exists()  # stray temporary files are cleaned


# ------------------------------------------------------------------ scheduler security
@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "localhost:8786",
                                     "tcp://[::1]:8786", "tls://10.1.2.3:8786",
                                     "inproc://10.1.2.3/1/2"])
def test_loopback_and_tls_addresses_are_accepted(address):
    from pancat.sweep.security import check_scheduler_address

    check_scheduler_address(address)


def test_remote_plain_tcp_is_refused_before_connecting(tmp_path, monkeypatch):
    import distributed

    from pancat.sweep import run_sweep
    from pancat.sweep.security import check_scheduler_address

    def no_connection(*args, **kwargs):
        raise AssertionError("tried to connect")
    monkeypatch.setattr(distributed, "Client", no_connection)
    with pytest.raises(InputError, match="allow-insecure-tcp"):
        run_sweep(scenarios_dir() / "sweeps" / "two_span_demo.toml", tmp_path / "o",
                  scheduler="tcp://192.0.2.1:8786", runner=synthetic_runner, progress=False)
    assert not (tmp_path / "o").exists()
    check_scheduler_address("tcp://192.0.2.1:8786", allow_insecure_tcp=True)


def test_tls_scheduler_runs_the_sweep(no_plots, tmp_path):
    from distributed import LocalCluster, Security

    from pancat.sweep import run_sweep

    sec = Security.temporary()
    sweep, _ = _edited_sweep(tmp_path)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tls://",
                      security=sec, dashboard_address=":0") as cluster:
        assert cluster.scheduler_address.startswith("tls://")
        res = run_sweep(sweep, tmp_path / "out", scheduler=cluster.scheduler_address,
                        security=sec, progress=False, runner=synthetic_runner)
    assert len(res.computed) == 1 and not res.failed
