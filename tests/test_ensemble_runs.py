"""Ensembles: members stepped together equal their single runs, and stop independently.

Small cases: 3 spans of the EN 50318 line (180 m), runs of 100 m; a member that dewires
(a +-0.15 m strip under the +-0.2 m stagger) and one that diverges (a contact stiffness of
1e9 N/m) run beside members that finish, and must not change them.
"""

from __future__ import annotations

import json
import os
import signal

import numpy as np
import pytest
from coupling_cases import narrow_strip_pantograph, scenario_with

from pancat.simulation import ensemble_key, prepare_run, run_ensemble, run_scenario


def _small(speed_kmh: float = 300.0, stiffness: float | None = None, model: str | None = None):
    def edit(data):
        data["catenary"]["spans"] = 3
        data["run"].update(start_m=10.0, length_m=100.0, speed_kmh=speed_kmh)
        del data["analysis"]["spans"]
        data["analysis"]["window_m"] = [30.0, 100.0]
        if stiffness is not None:
            data["contact"]["stiffness_N_per_m"] = stiffness
        if model is not None:
            data["pantographs"][0]["model"] = model
    return scenario_with(edit)


def _same_series(a, b, tol: float = 1e-9) -> None:
    assert a.t_s.size == b.t_s.size
    for pa, pb in zip(a.pantographs, b.pantographs, strict=True):
        for ch in ("force_raw_N", "strip_height_m", "wire_uplift_m", "contact_offset_m"):
            np.testing.assert_allclose(getattr(pa, ch), getattr(pb, ch), rtol=0, atol=tol)


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    """Four members: 250 and 300 km/h (ok), a narrow strip (dewires), a stiff contact
    (diverges); and each one's single run."""
    narrow = narrow_strip_pantograph(tmp_path_factory.mktemp("narrow"))
    scenarios = [_small(250.0), _small(300.0), _small(300.0, model=narrow),
                 _small(280.0, stiffness=1e9)]
    out = tmp_path_factory.mktemp("ens")
    dirs = [out / f"m{k}" for k in range(len(scenarios))]
    # the stiff contact is refused as input (`pancat.health.check_stable`, tested in
    # test_coupling_loop.py); past that check the loop must stop that member alone
    import pancat.simulation

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(pancat.simulation, "check_stable", lambda *args: None)
        ensemble = run_ensemble(scenarios, out_dirs=dirs)
        singles = [run_scenario(s) for s in scenarios]
    return scenarios, ensemble, singles, dirs


def test_members_share_a_key_and_a_wrong_mix_is_refused():
    assert ensemble_key(_small(250.0)) == ensemble_key(_small(300.0, stiffness=1e9))
    other = scenario_with(lambda d: d["catenary"].update(spans=4))
    with pytest.raises(ValueError, match="share catenary"):
        run_ensemble([_small(), other])


def test_each_member_equals_its_single_run(mixed):
    _, ensemble, singles, _ = mixed
    statuses = [r.status for r in ensemble]
    assert statuses[:3] == ["ok", "ok", "dewirement"] and statuses[3].startswith("diverged")
    for ens, one in zip(ensemble, singles, strict=True):
        assert ens.status == one.status
        _same_series(ens.series, one.series)
        for key in ("mean_force_N", "std_force_N"):
            a, b = ens.summary[key], one.summary[key]
            assert (np.isnan(a) and np.isnan(b)) or abs(a - b) <= 1e-9, key
    # the slower train ran longer: its own number of steps
    assert ensemble[0].outcome.steps == round(100.0 / (250 / 3.6) / 1e-3)
    assert ensemble[1].outcome.steps == round(100.0 / (300 / 3.6) / 1e-3)


def test_stopped_members_keep_their_own_status_and_summary(mixed):
    _, ensemble, _, dirs = mixed
    kinds = [r.summary["status_kind"] for r in ensemble]
    assert kinds == ["ok", "ok", "dewirement", "diverged"]
    dew, div = ensemble[2].summary, ensemble[3].summary
    # the wire crosses y = -0.15 m where 0.2 - 0.4 x / 60 = -0.15: x = 52.5 m
    assert dew["dewirement"] is True and dew["dewirement_position_m"] == pytest.approx(52.5,
                                                                                        abs=0.2)
    assert div["diverged_subsystem"] in ("contact", "catenary", "pantograph")
    assert ensemble[3].outcome.steps < 200 < ensemble[2].outcome.steps < ensemble[1].outcome.steps
    for k, d in enumerate(dirs):
        written = json.loads((d / "summary.json").read_text())
        assert written["status"] == ensemble[k].status
        assert written["compute_path"] in ("kernel", "reference")
        assert written["ensemble_size"] == 4
        # one MjModel per distinct assembled model: 250 and 300 km/h share one; the narrow
        # strip is another file, the stiff contact assembles at another working height
        assert written["ensemble_mujoco_models"] == 3
    # both finished members cover the window: statistics of a physical run
    for r in ensemble[:2]:
        assert 100.0 < r.summary["mean_force_N"] < 140.0 and r.summary["std_force_N"] > 1.0


def test_an_ensemble_of_one_is_the_single_run():
    scenario = _small(300.0)
    one = run_ensemble([scenario])[0]
    single = run_scenario(scenario)
    _same_series(one.series, single.series, tol=0.0)
    assert one.summary["std_force_N"] == single.summary["std_force_N"]
    # and the step-by-step loop (`prepare_run`) gives the same record
    prep = prepare_run(scenario)
    from pancat.recorders import MemoryRecorder

    memory = MemoryRecorder(1)
    prep.loop.run(prep.n_steps, [memory], prep.meta)
    _same_series(memory.series, single.series, tol=0.0)
    assert memory.summary["std_force_N"] == single.summary["std_force_N"]


class _SigInt:
    """A recorder that sends SIGINT to this process at one step (as Ctrl-C would)."""

    interval_steps = 1

    def __init__(self, at_step: int):
        self.at_step, self.ended = at_step, None

    def on_start(self, meta):
        pass

    def on_step(self, i, t, state):
        if i == self.at_step:
            os.kill(os.getpid(), signal.SIGINT)

    def on_end(self, result):
        self.ended = result


@pytest.fixture
def interactive_sigint():
    """The KeyboardInterrupt handler an interactive run has.

    A shell starts background jobs with SIGINT ignored, and Python then installs no
    handler: Ctrl-C would not reach the loop as it does in a terminal.
    """
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.mark.usefixtures("interactive_sigint")
def test_ctrl_c_keeps_what_was_computed(tmp_path):
    rec = _SigInt(300)
    result = run_ensemble([_small(300.0), _small(250.0)], out_dirs=[tmp_path / "a", None],
                          recorders=[[rec], []])
    for r in result:
        assert r.status == "interrupted" and r.summary["status_kind"] == "interrupted"
        assert 300 <= r.series.t_s.size <= 302   # the steps done before Ctrl-C
        assert np.all(np.isfinite(r.series.pantographs[0].force_raw_N))
    assert rec.ended is not None and rec.ended.status == "interrupted"
    written = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert written["status"] == "interrupted"
    assert (tmp_path / "a" / "timeseries.parquet").is_file()


class _BadVelocity:
    """Puts a NaN into the pantograph's velocities at one step (an unstable MuJoCo state)."""

    interval_steps = 1

    def __init__(self, panto, at_step: int):
        self.panto, self.at_step = panto, at_step

    def on_start(self, meta):
        pass

    def on_step(self, i, t, state):
        if i == self.at_step:
            self.panto.data.qvel[:] = np.nan

    def on_end(self, result):
        pass


def test_a_mujoco_instability_is_blamed_on_the_pantograph():
    prep = prepare_run(_small(300.0))
    bad = _BadVelocity(prep.loop.pantographs[0].panto, 50)
    outcome = prep.loop.run(prep.n_steps, [bad], prep.meta)
    assert outcome.status.startswith("diverged")
    # NaN velocities integrate into NaN positions, which MuJoCo reports at the next step
    assert outcome.error.subsystem in ("pantograph (MuJoCo: mjWARN_BADQVEL)",
                                       "pantograph (MuJoCo: mjWARN_BADQPOS)")
    assert 50 * 1e-3 <= outcome.error.time_s <= 0.15 + 1e-9  # within one poll interval


def test_wind_members_equal_their_single_runs_with_the_same_field():
    """Pombo (d) cut to 4 spans: 250 and 300 km/h sharing one wind field, and a 90 m/s
    gale (its own field) that blows the wire off the strip."""
    from pancat.config import load_scenario
    from pancat.coupling.setup import build_catenary
    from pancat.coupling.wind_coupling import scenario_field

    short = ["catenary.spans=4", "run.start_m=60", "run.length_m=80", "analysis.skip_m=20"]
    slow = load_scenario("pombo2009_d", short + ["run.speed_kmh=250"])
    fast = load_scenario("pombo2009_d", short)
    gale = load_scenario("pombo2009_d", short + ["wind.speed_ms=90"])
    field = scenario_field(slow, build_catenary(slow, "both").geometry)  # covers the slowest
    ensemble = run_ensemble([slow, fast, gale], wind_fields=[field, field, None])
    singles = [run_scenario(slow, wind_field=field), run_scenario(fast, wind_field=field),
               run_scenario(gale)]
    assert [r.status for r in ensemble] == ["ok", "ok", "dewirement"]
    for ens, one in zip(ensemble, singles, strict=True):
        assert ens.status == one.status
        _same_series(ens.series, one.series)
        np.testing.assert_allclose(ens.series.pantographs[0].wind_m_per_s,
                                   one.series.pantographs[0].wind_m_per_s, rtol=0, atol=1e-12)
    for ens, one in zip(ensemble[:2], singles[:2], strict=True):
        for key in ("mean_force_N", "std_force_N"):
            assert abs(ens.summary[key] - one.summary[key]) <= 1e-9
    # the wind is on: the pantograph met a cross-wind of about 20 m/s
    assert 15.0 < np.mean(ensemble[1].series.pantographs[0].wind_m_per_s) < 25.0


def test_contact_surface_offset_acts_where_it_is_and_nowhere_else():
    """A zero offset changes nothing; a 1 mm step of the contact surface from x = 50 m
    changes the force only once the strip has reached it (causality), and one member's
    offset leaves its neighbour alone."""
    from types import SimpleNamespace

    scenario = _small(300.0)
    grid = np.arange(0.0, 180.0, 0.5)
    zero = SimpleNamespace(x0_m=0.0, dx_m=0.5, dz_m=np.zeros(grid.size))
    step = SimpleNamespace(x0_m=0.0, dx_m=0.5, dz_m=np.where(grid >= 50.0, 1e-3, 0.0))
    plain, flat, bumped = run_ensemble([scenario] * 3, surface_offsets=[None, zero, step])
    _same_series(plain.series, flat.series, tol=0.0)
    x = bumped.series.pantographs[0].x_m
    f_plain = plain.series.pantographs[0].force_raw_N
    f_bump = bumped.series.pantographs[0].force_raw_N
    before = x < 49.0   # the strip's contact point is within a few cm of the base x
    np.testing.assert_array_equal(f_bump[before], f_plain[before])
    # the wire surface stands 1 mm higher: at 50 kN/m the penetration drops by up to 1 mm
    after = (x > 50.5) & (x < 52.0)
    assert np.max(np.abs(f_bump[after] - f_plain[after])) > 5.0
    single = run_ensemble([scenario], surface_offsets=[step])[0]
    _same_series(single.series, bumped.series, tol=1e-9)
