"""Sweeps with ensembles: compatible cases are grouped (and only those), a grouped sweep
records exactly what an ungrouped one does, a failing member fails alone, every record says
its compute path and a mixed sweep says so; the group-size key is validated."""

from __future__ import annotations

import json

import pytest

from pancat.errors import InputError
from pancat.resources import scenarios_dir
from pancat.sweep import load_sweep, run_sweep
from pancat.sweep.cache import wind_key
from pancat.sweep.cases import execute_case, run_scenario_case
from pancat.sweep.grouping import (
    SWEET_SPOT,
    default_group_size,
    ensemble_key,
    execute_group,
    plan_groups,
    run_ensemble_cases,
    wind_sharing_order,
)
from tests.sweep_runners import FailOn, synthetic_runner

GRID = """
title = "t"
base = "pombo2009_a"
set = ["wind.on_pantograph=true"]
seeds = [3, 5]
[grid]
speed_kmh = [250, 300]
wind_speed_ms = [0, 10, 20]
"""
MIXED = """
title = "two keys"
base = "pombo2009_a"
set = ["wind.on_pantograph=true"]
seeds = [1, 2, 3]
[[cases]]
speed_kmh = 300
wind_speed_ms = 10
[[cases]]
speed_kmh = 250
wind_speed_ms = 10
set = ["run.dt_s=0.0005"]
[[cases]]
speed_kmh = 200
wind_speed_ms = 10
"""
VOLATILE = ("wall_time_s", "worker", "finished_utc", "ensemble_size", "ensemble_index",
            "blas_env")


def _write(tmp_path, text, name="sweep.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _stable(rec: dict) -> dict:
    out = {k: v for k, v in rec.items() if k not in VOLATILE}
    if out.get("error"):
        out["error"] = {k: v for k, v in out["error"].items() if k != "traceback"}
    return out


def test_groups_hold_only_compatible_cases_evenly_in_sweep_order(tmp_path):
    cases = load_sweep(_write(tmp_path, MIXED)).cases
    groups = plan_groups(cases, group_size=4)
    keys = [{ensemble_key(c.scenario) for c in g} for g in groups]
    assert all(len(k) == 1 for k in keys)
    assert sorted(len(g) for g in groups) == [3, 3, 3]  # 6 of one key (3 + 3), 3 of dt/2
    flat = [c.case_id for g in groups for c in g]
    assert sorted(flat) == sorted(c.case_id for c in cases)
    order = [c.case_id for c in wind_sharing_order(cases)]
    for g in groups:  # the sweep order, the cases sharing a wind field together
        ids = [c.case_id for c in g]
        assert ids == sorted(ids, key=order.index)
    assert all(len(g) == 1 for g in plan_groups(cases, group_size=1))


def _share(case):
    return None if case.wind_field_duration_s is None else (
        wind_key(case.scenario), case.wind_field_duration_s)


def test_cases_sharing_a_wind_field_share_a_group(tmp_path):
    """The train speeds of a wind point come into one group, next to each other (the
    sweep order otherwise): the group generates their field once."""
    cases = load_sweep(_write(tmp_path, GRID)).cases
    groups = plan_groups(cases, group_size=4)
    shared = [_share(c) for c in cases if _share(c) is not None]
    assert len(shared) == 2 * len(set(shared))  # two train speeds per wind point
    where = {}
    for k, g in enumerate(groups):
        keys = [_share(c) for c in g]
        for key in set(keys) - {None}:
            at = [i for i, x in enumerate(keys) if x == key]
            assert at == list(range(at[0], at[0] + len(at)))  # adjacent
            assert where.setdefault(key, k) == k  # and in one group only
    ordered = wind_sharing_order(cases)
    assert sorted(c.case_id for c in ordered) == sorted(c.case_id for c in cases)
    speeds = [c.point[0] for c in ordered if _share(c) is not None]
    assert speeds[:4] == [250, 300, 250, 300]


def test_default_group_size_from_cores_and_memory():
    gib = 2**30
    assert default_group_size(64, 2, memory_bytes=64 * gib) == SWEET_SPOT
    assert default_group_size(200, 2, memory_bytes=64 * gib) == 15  # 14 groups, 7 each
    assert default_group_size(48, 2, memory_bytes=64 * gib) == 12  # 4 groups, 2 each
    assert default_group_size(10, 2, memory_bytes=64 * gib) == 5  # every worker gets work
    assert default_group_size(200, 2, memory_bytes=1 * gib) == 2  # 0.5 GiB per worker
    assert default_group_size(3, 8, memory_bytes=64 * gib) == 1


@pytest.mark.parametrize("value", ["0", "-2", "2.5", "'four'", "true"])
def test_bad_ensemble_size_names_file_and_field(tmp_path, value):
    text = GRID.replace("seeds = [3, 5]", f"seeds = [3, 5]\nensemble_size = {value}")
    with pytest.raises(InputError) as exc:
        load_sweep(_write(tmp_path, text))
    assert exc.value.field == "ensemble_size"
    assert exc.value.source.endswith("sweep.toml")


def test_ensemble_size_key_is_read(tmp_path):
    text = GRID.replace("seeds = [3, 5]", "seeds = [3, 5]\nensemble_size = 4")
    assert load_sweep(_write(tmp_path, text)).ensemble_size == 4
    assert load_sweep(_write(tmp_path, GRID)).ensemble_size is None


def test_group_records_equal_single_records_and_a_failure_stays_its_own(tmp_path):
    cases = load_sweep(_write(tmp_path, GRID)).cases[:6]
    runner = FailOn(250.0, 10.0)
    alone = [execute_case(c, runner, None) for c in cases]
    grouped = execute_group(cases, runner, [None] * len(cases))
    assert [_stable(r) | {"compute_path": None} for r in grouped] == \
        [_stable(r) | {"compute_path": None} for r in alone]
    status = {r["case_id"]: r["status"] for r in grouped}
    assert status["v250-w10-tu0.15-d90-s3"] == "failed"
    assert sum(s == "failed" for s in status.values()) == 2  # the two seeds of that point
    assert all(r["compute_path"] in ("kernel", "reference") for r in grouped)
    assert [r["ensemble_index"] for r in grouped] == list(range(6))


def test_ensemble_runner_gives_each_member_its_single_run():
    """The physics: two cases of the two-span demo as one group equal their single runs
    (the default case runner), summary for summary (wall times aside)."""
    spec = load_sweep(scenarios_dir() / "sweeps" / "two_span_demo.toml")
    cases = [c for c in spec.cases if c.wind_speed_ms > 0]
    grouped = execute_group(cases, run_scenario_case, [None, None], run_ensemble_cases)
    for case, rec in zip(cases, grouped, strict=True):
        single = execute_case(case, run_scenario_case, None)
        assert rec["status"] == single["status"] == "done"
        drop = ("wall_time_s", "setup_time_s", "sweep_catenary_cache", "sweep_wind_field",
                "ensemble_size", "ensemble_mujoco_models")  # how it ran, not what it gave
        a = {k: v for k, v in rec["summary"].items() if k not in drop}
        b = {k: v for k, v in single["summary"].items() if k not in drop}
        assert a == b
        assert rec["summary"]["sweep_wind_field"] in ("hit", "miss")
        assert rec["summary"]["ensemble_size"] == len(cases)


class PathRunner:
    """Synthetic summaries that claim the compute path 'reference' at one train speed."""

    def __call__(self, case, out_dir):
        summary = synthetic_runner(case, out_dir)
        summary["compute_path"] = "reference" if case.speed_kmh == 250.0 else "kernel"
        return summary


def test_dask_sweep_grouped_equals_ungrouped_and_mixed_paths_are_reported(tmp_path):
    """One grouped sweep on a local cluster: every record equals the ungrouped case's
    record (a group of one, what a sweep of single cases writes), groups of at most 4,
    and the cases claiming another compute path make the sweep say so everywhere."""
    sweep = _write(tmp_path, GRID)
    runner = PathRunner()
    alone = {c.case_id: execute_group([c], runner, [None])[0]
             for c in load_sweep(sweep).cases if c.same_as is None}
    grouped = run_sweep(sweep, tmp_path / "grouped", n_workers=2, progress=False,
                        runner=runner, ensemble_size=4)
    assert grouped.groups and max(len(g) for g in grouped.groups) <= 4
    assert sum(len(g) for g in grouped.groups) == len(alone)
    for cid, ref in alone.items():
        rec = grouped.records[cid]
        assert _stable(rec) | {"sweep_compute_paths": None} == \
            _stable(ref) | {"sweep_compute_paths": None}
        on_disk = json.loads((tmp_path / "grouped" / "cases" / f"{cid}.json").read_text())
        assert on_disk["compute_path"] == rec["compute_path"] == ref["compute_path"]
    assert grouped.compute_paths == ["kernel", "reference"]
    assert all(r["sweep_compute_paths"] == ["kernel", "reference"]
               for r in grouped.records.values())
    assert "different compute paths" in (tmp_path / "grouped" / "envelope.md").read_text()
