"""Savings that keep results exact: a worker's catenary model and wind-field reuse.

Two train speeds of one wind point of the two-span demo sweep, run in this process by
the sweep's default runner: the second run, which reuses the first's catenary model and
wind field, equals bit for bit the same case run from empty caches.
"""

from __future__ import annotations

import numpy as np
import pytest

from pancat.resources import scenarios_dir
from pancat.sweep import load_sweep
from pancat.sweep.cache import cache_stats, clear_cache, field_prefix, plan_shared_wind
from pancat.sweep.cases import run_scenario_case

DEMO = scenarios_dir() / "sweeps" / "two_span_demo.toml"
TIMING_KEYS = {"wall_time_s", "setup_time_s", "sweep_catenary_cache", "sweep_wind_field"}
NOT_PHYSICS = TIMING_KEYS | {"provenance"}  # how the run was made (seed, command line)


def _physics(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in NOT_PHYSICS}


@pytest.fixture(scope="module")
def cases():
    spec = load_sweep(DEMO)
    return {c.case_id: c for c in spec.cases}


def test_wind_point_shares_one_field_duration_across_train_speeds(cases):
    slow, fast = cases["v200-w20-tu0.15-d90-s11"], cases["v250-w20-tu0.15-d90-s11"]
    # the slowest run lasts 36 m / (200 / 3.6) m/s; the field covers it plus the 1 s margin
    assert slow.wind_field_duration_s == pytest.approx(36.0 / (200 / 3.6) + 1.0)
    assert fast.wind_field_duration_s == slow.wind_field_duration_s
    other = cases["v200-w0-tu0.15-d90-s11"]  # another wind speed: its own field
    assert plan_shared_wind([other.scenario])[0] == other.wind_field_duration_s


def test_reused_model_and_field_give_the_same_run_as_empty_caches(cases):
    slow, fast = cases["v200-w20-tu0.15-d90-s11"], cases["v250-w20-tu0.15-d90-s11"]
    clear_cache()
    run_scenario_case(slow, None)
    warm = run_scenario_case(fast, None).summary
    assert cache_stats() == {"hits": 1, "misses": 1, "field_hits": 1, "field_misses": 1}
    assert (warm["sweep_catenary_cache"], warm["sweep_wind_field"]) == ("hit", "hit")
    clear_cache()
    cold = run_scenario_case(fast, None).summary
    assert (cold["sweep_catenary_cache"], cold["sweep_wind_field"]) == ("miss", "miss")
    assert _physics(warm) == _physics(cold)
    assert warm["status"] == "ok" and np.isfinite(warm["std_force_N"])


def test_field_prefix_is_the_start_of_the_same_realisation(cases):
    from pancat.coupling.setup import build_catenary
    from pancat.sweep.cache import shared_field

    slow, fast = cases["v200-w20-tu0.15-d90-s11"], cases["v250-w20-tu0.15-d90-s11"]
    geom = build_catenary(slow.scenario, "both").geometry
    clear_cache()
    f_slow, _ = shared_field(slow.scenario, geom, slow.wind_field_duration_s)
    f_fast, hit = shared_field(fast.scenario, geom, fast.wind_field_duration_s)
    assert hit and f_fast.t_s.size < f_slow.t_s.size
    n = f_fast.t_s.size
    # as many samples as a field generated for this run alone (floor(T / dt) + 1)
    assert n == int(np.floor((36.0 / (250 / 3.6) + 1.0) / 0.01 + 1e-9)) + 1
    np.testing.assert_array_equal(f_fast.u_ms, f_slow.u_ms[:n])
    np.testing.assert_array_equal(f_fast.w_ms, f_slow.w_ms[:n])
    assert field_prefix(f_slow, 1e9).t_s.size == f_slow.t_s.size


def test_the_seams_change_nothing_when_given_what_the_run_would_build(cases):
    """run_scenario(model=, wind_field=) with the scenario's own model and field is the
    plain run, so the sweep's savings add no physics of their own."""
    from pancat.coupling.setup import build_catenary, scenario_planes
    from pancat.coupling.wind_coupling import scenario_field
    from pancat.simulation import run_scenario

    sc = cases["v250-w20-tu0.15-d90-s11"].scenario
    model = build_catenary(sc, scenario_planes(sc))
    plain = run_scenario(sc).summary
    seamed = run_scenario(sc, model=model, wind_field=scenario_field(sc, model.geometry))
    assert _physics(seamed.summary) == _physics(plain)


def test_calm_air_runs_are_the_same_for_every_seed(cases):
    """Why a calm point's seeds are one run (`SweepCase.same_as`): at U = 0 two seeds give
    the same run, bit for bit."""
    from pancat.config import load_scenario
    from pancat.simulation import run_scenario

    calm = cases["v250-w0-tu0.15-d90-s11"].scenario
    other = load_scenario(calm.source, [*cases["v250-w0-tu0.15-d90-s11"].overrides,
                                        "wind.seed=12"])
    assert other.wind.seed == 12 and other.wind.any_on
    assert _physics(run_scenario(calm).summary) == _physics(run_scenario(other).summary)
