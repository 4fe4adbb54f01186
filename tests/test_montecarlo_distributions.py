"""Order-statistic intervals, Wilks, failures in the percentiles, the stopping rule."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import binom

from pancat.montecarlo import distribution, percentile_interval, stopping_rule, wilks_count
from pancat.montecarlo.distributions import envelope_on_percentile


def test_wilks_95_95_is_59():
    assert wilks_count(0.95, 0.95) == 59
    assert wilks_count(0.99, 0.95) == 299


def test_interval_width_shrinks_like_one_over_sqrt_n():
    rng = np.random.default_rng(5)
    widths = {}
    for n in (100, 1600):
        w = [percentile_interval(rng.normal(size=n), 90.0).width for _ in range(60)]
        widths[n] = np.mean(w)
    assert widths[100] / widths[1600] == pytest.approx(4.0, rel=0.15)


def test_interval_coverage_is_at_least_the_confidence():
    rng = np.random.default_rng(2)
    true_q = 1.2815515655446004  # the 90 % quantile of N(0, 1)
    hits = [(lambda iv: iv.low <= true_q <= iv.high)(percentile_interval(rng.normal(size=80),
                                                                         90.0))
            for _ in range(400)]
    iv = percentile_interval(rng.normal(size=80), 90.0)
    assert iv.confidence >= 0.95
    # 400 trials: the hit rate's sampling sd is ~1.1 %
    assert np.mean(hits) > 0.95 - 3 * math.sqrt(0.95 * 0.05 / 400)
    x = np.sort(rng.normal(size=80))
    iv = percentile_interval(x, 90.0)
    lo_k, hi_k = int(binom.ppf(0.025, 80, 0.9)), int(binom.ppf(0.975, 80, 0.9)) + 1
    assert (iv.low, iv.high) == (x[lo_k - 1], x[hi_k - 1])


def test_failures_count_as_the_worst():
    vals = [1.0, 2.0, 3.0, None, float("nan")] + [2.5] * 15
    d = distribution("sigma", vals, percentiles=(50.0, 95.0))
    assert d.n == 20 and d.n_failed == 2
    assert d.percentiles[95.0].value == math.inf  # 2 failures of 20 sit above the 90 %
    assert d.percentiles[95.0].high == math.inf
    assert math.isfinite(d.percentiles[50.0].value)
    assert d.mean == pytest.approx(np.mean([1.0, 2.0, 3.0] + [2.5] * 15))
    assert envelope_on_percentile([5.0] * 18 + [None, None], 95.0) == -math.inf
    assert envelope_on_percentile([5.0] * 20, 95.0) == 5.0


def test_stopping_rule_stops_when_narrow_enough():
    rng = np.random.default_rng(0)
    draws = rng.normal(size=3000)
    values, iv, ok = stopping_rule(lambda s: float(draws[s]), range(3000), 50.0, 0.2,
                                   min_members=20, batch=20)
    assert ok and iv.width < 0.2 and len(values) < 3000
    values, iv, ok = stopping_rule(lambda s: float(draws[s]), range(40), 50.0, 1e-6)
    assert not ok and len(values) == 40


def test_members_in_processes_equal_members_in_one():
    """run_members(..., workers=2) deals the members to two spawned processes: each member's
    statistics are those of the one-process run (a member does not depend on its ensemble)."""
    from pancat.config import load_scenario
    from pancat.montecarlo.runner import member_value, run_members

    small = ["catenary.spans=3", "run.length_m=170", "analysis.spans=[2, 2]",
             "imperfections.dropper_length_sd_m=0.003"]
    scen = [load_scenario("en50318_300", [*small, f"imperfections.seed={s}"]) for s in (1, 2, 3)]
    one, two = run_members(scen), run_members(scen, workers=2)
    for a, b in zip(one, two, strict=True):
        assert a.status == b.status == "ok"
        for key in ("mean_force_N", "std_force_N", "max_uplift_support_mm"):
            assert member_value(a, key) == member_value(b, key)
