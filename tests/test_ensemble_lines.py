"""Imperfect lines that keep the ideal line's matrices share one ensemble.

Members with dropper-length or support-height scatter or a profile deviation keep M and
K: they step over the ideal line's matrices with their own static state, constant nodal
load and dropper preloads (the slack-dropper test with each member's own preload). Each
member of a mixed-seed ensemble must equal its single run on its own built line. Small
case: 3 spans of the EN 50318 line, 170 m at 300 km/h (droppers go slack in most steps).
"""

from __future__ import annotations

import numpy as np
import pytest

from pancat.config import load_scenario
from pancat.coupling.setup import build_catenary
from pancat.simulation import ensemble_key, run_ensemble, run_scenario
from pancat.studies.imperfect_line import IMPERFECTIONS

SHORT = ["catenary.spans=3", "run.length_m=170", "analysis.spans=[2, 2]"]


def _scenario(*overrides: str):
    return load_scenario("en50318_300", [*SHORT, *overrides])


MEMBERS = {
    "ideal": (),
    "dropper scatter": ("imperfections.seed=1", "imperfections.dropper_length_sd_m=0.003"),
    "scatter + profile": (*IMPERFECTIONS, "imperfections.seed=2"),
    "support scatter": ("imperfections.seed=3", "imperfections.support_height_sd_m=0.01"),
}


def test_keys_put_scatter_together_and_matrix_changes_apart():
    keys = {ensemble_key(_scenario(*ov)) for ov in MEMBERS.values()}
    assert len(keys) == 1
    moved = _scenario("imperfections.seed=1", "imperfections.dropper_position_sd_m=0.05")
    iced = _scenario("climate.ice_thickness_mm=5")
    assert ensemble_key(moved) not in keys
    assert ensemble_key(iced) not in keys | {ensemble_key(moved)}


@pytest.fixture(scope="module")
def mixed():
    scenarios = [_scenario(*ov) for ov in MEMBERS.values()]
    return scenarios, run_ensemble(scenarios)


def test_each_imperfect_member_equals_its_single_run(mixed):
    scenarios, results = mixed
    sigmas = []
    for name, sc, res in zip(MEMBERS, scenarios, results, strict=True):
        one = run_scenario(sc, model=build_catenary(sc, "vertical"))
        assert res.status == one.status == "ok", name
        for key in ("mean_force_N", "std_force_N", "max_uplift_support_mm"):
            assert res.summary[key] == pytest.approx(one.summary[key], abs=1e-9), (name, key)
        np.testing.assert_allclose(res.series.pantographs[0].force_raw_N,
                                   one.series.pantographs[0].force_raw_N, rtol=0, atol=1e-9)
        sigmas.append(res.summary["std_force_N"])
    assert len(set(sigmas)) == len(sigmas)  # the members are different lines


def test_members_use_their_own_dropper_preloads(mixed):
    """The ensemble's per-member preloads are the built lines' design forces."""
    from pancat.catenary.line import ensemble_member_state
    from pancat.simulation import prepare_ensemble

    scenarios, _ = mixed
    prep = prepare_ensemble(scenarios[:2])
    cat, ideal = prep.loop.catenary, prep.model
    built = build_catenary(scenarios[1], "vertical")
    state = ensemble_member_state(ideal, built)
    f0 = cat.kplanes["vertical"].f0_all
    np.testing.assert_array_equal(f0[0], ideal.design.dropper_force_N)
    np.testing.assert_array_equal(f0[1], ideal.design.dropper_force_N
                                  + state.dropper_force_offset_N)
    assert np.max(np.abs(f0[1] - f0[0])) > 1.0  # a 3 mm scatter moves preloads by newtons
