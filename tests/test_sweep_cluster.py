"""An existing Dask cluster (--scheduler ADDRESS), and a case that kills its worker.

The sweep machinery only, with the closed-form `synthetic_runner` (no simulation).
"""

from __future__ import annotations

import json

import dask
import pytest
from distributed import LocalCluster

from pancat.resources import scenarios_dir
from pancat.sweep import run_sweep
from tests.sweep_runners import CrashOn, synthetic_runner

DEMO = scenarios_dir() / "sweeps" / "two_span_demo.toml"


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as c:
        yield c


def test_existing_scheduler_runs_the_sweep_and_stays_up(cluster, tmp_path):
    res = run_sweep(DEMO, tmp_path / "out", scheduler=cluster.scheduler_address,
                    progress=False, runner=synthetic_runner)
    assert sorted(res.computed) == sorted(c.case_id for c in res.spec.cases)
    assert not res.failed
    workers = {r["worker"] for r in res.records.values()}
    assert 1 <= len(workers) <= 2
    assert len(cluster.scheduler_info["workers"]) == 2  # the client left the cluster running
    # envelope of the closed form: Fm = 100 + 0.0005 v^2 + 0.1 U^2 exceeds the upper curve
    # 0.00097 v^2 + 70 at 200 km/h (120 > 108.8 N): no speed is allowed
    assert all(r["binding"] == "mean_force_upper" for r in res.speed_limits)


def test_a_case_that_kills_its_worker_is_recorded_and_the_sweep_goes_on(tmp_path):
    # Dask reschedules the tasks of a dead worker; a task that kills `allowed-failures`
    # + 1 workers is given up as KilledWorker. (With 0, innocent cases that were on the
    # same worker would be lost with it: the default, 3, reruns them elsewhere.)
    assert dask.config.get("distributed.scheduler.allowed-failures") == 3
    res = run_sweep(DEMO, tmp_path / "out", n_workers=2, progress=False,
                    runner=CrashOn(250.0, 20.0))
    assert res.failed == ["v250-w20-tu0.15-d90-s11"]
    rec = res.records["v250-w20-tu0.15-d90-s11"]
    assert rec["error"]["type"] == "KilledWorker" and rec["worker"] is None
    assert sum(r["status"] == "done" for r in res.records.values()) == 3


def test_calm_repeats_are_copied_and_resume_copies_only_what_is_missing(cluster, tmp_path):
    sweep = tmp_path / "two_seeds.toml"
    sweep.write_text(DEMO.read_text().replace("seeds = [11]", "seeds = [11, 12]"))
    kw = {"scheduler": cluster.scheduler_address, "progress": False,
          "runner": synthetic_runner}
    first = run_sweep(sweep, tmp_path / "out", **kw)
    assert sorted(first.copied) == ["v200-w0-tu0.15-d90-s12", "v250-w0-tu0.15-d90-s12"]
    assert len(first.computed) == 6 and len(first.records) == 8
    (tmp_path / "out" / "cases" / "v200-w0-tu0.15-d90-s12.json").unlink()
    again = run_sweep(sweep, tmp_path / "out", **kw)
    assert again.computed == [] and again.copied == ["v200-w0-tu0.15-d90-s12"]
    assert again.records["v200-w0-tu0.15-d90-s12"]["seed"] == 12


def _cluster_pids(cluster) -> set[int]:
    import os

    from distributed import Client

    with Client(cluster) as client:
        return set(client.run(os.getpid).values())


def _record_pids(res) -> set[int]:
    return {int(r["worker"].rsplit(":", 1)[1]) for r in res.records.values()}


def test_a_client_or_a_cluster_object_plugs_in(cluster, tmp_path):
    from distributed import Client

    with Client(cluster) as client:  # e.g. a client of a dask-jobqueue cluster
        res = run_sweep(DEMO, tmp_path / "client", scheduler=client, progress=False,
                        runner=synthetic_runner)
        assert client.status == "running"  # the caller's client is left open
    assert not res.failed and _record_pids(res) <= _cluster_pids(cluster)
    res = run_sweep(DEMO, tmp_path / "cluster", scheduler=cluster, progress=False,
                    runner=synthetic_runner)  # a cluster object (anything with an address)
    assert not res.failed and _record_pids(res) <= _cluster_pids(cluster)
    assert len(cluster.scheduler_info["workers"]) == 2  # the cluster stays up


def test_dask_scheduler_address_is_honoured_and_the_dashboard_printed(cluster, tmp_path,
                                                                      monkeypatch, capsys):
    from pancat.sweep.execution import scheduler_from_env

    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", cluster.scheduler_address)
    assert scheduler_from_env(None) == cluster.scheduler_address
    assert scheduler_from_env("tcp://other:8786") == "tcp://other:8786"  # given wins
    res = run_sweep(DEMO, tmp_path / "env", progress=True, runner=synthetic_runner)
    assert not res.failed and _record_pids(res) <= _cluster_pids(cluster)
    err = capsys.readouterr().err
    assert f"pancat: Dask dashboard at {cluster.dashboard_link}" in err
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "  ")
    assert scheduler_from_env(None) is None  # blank: a local cluster


def test_sweep_records_carry_their_provenance(cluster, tmp_path):
    from pancat.provenance import code_identity

    res = run_sweep(DEMO, tmp_path / "out", scheduler=cluster, progress=False,
                    runner=synthetic_runner)
    cases = {c.case_id: c for c in res.spec.cases}
    for case_id, rec in res.records.items():
        prov = json.loads((tmp_path / "out" / "cases" / f"{case_id}.json").read_text()
                          )["provenance"]
        sc = prov["scenario"]
        v, u, _, _ = cases[case_id].point
        assert sc["run"]["speed_kmh"] == v and sc["wind"]["speed_ms"] == u
        assert prov["seeds"]["wind"] == cases[case_id].seed  # the wind is on, also calm
        assert prov["wind_synthesis_s"] == rec["wind_field_duration_s"] or (
            rec["wind_field_duration_s"] is None)
        assert prov["code"] == code_identity()
        assert prov["command_line"] == rec["provenance"]["command_line"]
