"""A run's outputs, determinism, progress and the raising transient (short EN 50318 runs)."""

from __future__ import annotations

import numpy as np
import pytest
from coupling_cases import scenario_with, short_run

from pancat.recorders.rerun_recorder import RerunRecorder, recording_entities
from pancat.results.summary import CONTRACT_KEYS, read_summary
from pancat.results.timeseries import read_parquet
from pancat.simulation import prepare_run, run_scenario


def test_run_folder_summary_series_plot_and_recording(tmp_path):
    calls = []
    rrd = tmp_path / "run.rrd"
    result = run_scenario(scenario_with(short_run), out_dir=tmp_path,
                          recorders=[RerunRecorder(rrd)],
                          progress=lambda f, t: calls.append((f, t)))
    assert result.status == "ok"
    summary = read_summary(tmp_path)  # checks every contract key and its type
    assert set(CONTRACT_KEYS) <= set(summary)
    assert summary["status"] == "ok" and summary["dewirement"] is False
    assert summary["analysis_window_m"] == [5.0, 35.0] and summary["speed_kmh"] == 300.0
    assert summary["simulated_time_s"] == pytest.approx(40.0 / (300 / 3.6), abs=1e-3)
    series = read_parquet(tmp_path)
    lead = series.pantographs[0]
    np.testing.assert_allclose(lead.force_raw_N, result.series.pantographs[0].force_raw_N)
    # the strip starts at x = 1 m and moves at the train speed
    np.testing.assert_allclose(lead.x_m, 1.0 + 300 / 3.6 * series.t_s, atol=1e-9)
    assert (tmp_path / "contact_force.png").stat().st_size > 0
    # uplifts are from the static state: zero at t = 0, the wire rises under the strip
    assert lead.wire_uplift_m[0] == pytest.approx(0.0, abs=1e-12)
    assert np.all(result.support_uplift_m[0] == 0.0)
    assert 0.01 < np.mean(lead.wire_uplift_m) < 0.2
    entities = recording_entities(rrd)
    for path in ("/world/pantographs/leading/strip", "/world/catenary/contact_wire",
                 "/world/contact_force", "/series/leading/force_raw_N"):
        assert entities.get(path, 0) > 0, path
    fractions = [f for f, _ in calls]
    assert fractions == sorted(fractions) and fractions[-1] == pytest.approx(1.0)
    assert len(calls) >= 50


def test_same_scenario_same_result():
    a = run_scenario(scenario_with(short_run)).series.pantographs[0].force_raw_N
    b = run_scenario(scenario_with(short_run)).series.pantographs[0].force_raw_N
    assert np.array_equal(a, b)


def test_start_is_static_equilibrium_in_contact():
    """At t = 0 the strip presses the static wire with the pantograph's static force at
    that height, F0 + dF/dh (h - h_nominal), everything at rest."""

    def crawl(data):  # 1 cm/s: the wire under the strip does not change in 0.2 s
        short_run(data, length_m=0.01, window=(1.0, 1.01))
        data["run"]["speed_kmh"] = 0.036

    prep = prepare_run(scenario_with(crawl))
    cp = prep.loop.pantographs[0]
    start = prep.start
    slope = -1.0 / (1.0 / 50.0 + 1.0 / 4200.0)  # two-mass: k2 in series with k1 [N/m]
    h = start.wire_z_m[0] + start.penetration_m[0] - cp.base_height_m
    assert h - start.nominal_height_m[0] == pytest.approx(3.8e-3, abs=0.2e-3)
    force = 120.0 + slope * (h - start.nominal_height_m[0])
    assert start.force_N[0] == pytest.approx(force, abs=1e-6)
    assert start.penetration_m[0] == pytest.approx(force / 50_000.0, rel=1e-9)
    prep.loop.step()
    assert prep.loop.state.force_raw_N[0] == pytest.approx(force, abs=1e-3)  # 20 nm
    for _ in range(200):
        prep.loop.step()
    assert np.abs(cp.panto.data.qvel).max() < 1e-4  # [m/s]
    assert np.abs(prep.loop.catenary.steppers["vertical"].v).max() < 1e-3  # load moved 2 mm
    assert prep.loop.state.force_raw_N[0] == pytest.approx(force, abs=1e-2)


def test_raising_transient_reaches_the_wire():
    def raising(data):
        short_run(data, length_m=80.0, window=(40.0, 80.0))
        data["run"]["raising_transient"] = True

    result = run_scenario(scenario_with(raising))
    p = result.series.pantographs[0]
    assert result.status == "ok"
    assert p.force_raw_N[0] == 0.0  # starts 5 cm below the wire
    touch = int(np.argmax(p.force_raw_N > 0.0))
    assert 0 < touch and result.series.t_s[touch] < 0.5
    # after the transient the mean force settles close to the static force
    assert result.summary["mean_force_N"] == pytest.approx(120.0, abs=15.0)


def test_contact_point_follows_the_stagger_and_the_lateral_plane_is_consistent():
    """The contact point sits where the staggered wire crosses the strip; simulating the
    lateral plane too (forces on it from the strip's normal) leaves the vertical result."""
    vertical = run_scenario(scenario_with(short_run))
    both = run_scenario(scenario_with(lambda d: (short_run(d), d["catenary"].update(
        planes="both"))))
    assert both.summary["planes"] == "both" and vertical.summary["planes"] == "vertical"
    p = vertical.series.pantographs[0]
    # stagger +0.2 m at x = 0 and -0.2 m at x = 60 m: nearly straight between supports
    y_wire = 0.2 - 0.4 * p.x_m / 60.0
    np.testing.assert_allclose(np.abs(p.contact_offset_m), np.abs(y_wire), atol=5e-3)
    q = both.series.pantographs[0]
    np.testing.assert_allclose(q.force_raw_N, p.force_raw_N, atol=0.05)
    np.testing.assert_allclose(q.contact_offset_m, p.contact_offset_m, atol=1e-4)


def test_cx_linkage_starts_at_rest_with_its_nominal_characteristic():
    """The CX (closed linkage) assembled at the static wire with F0 + dF/dh (h - h_nom)."""

    def crawl(data):
        data["run"].update(speed_kmh=0.036, length_m=0.01)
        data["analysis"]["skip_m"] = 0.0

    prep = prepare_run(scenario_with(crawl, "pombo2009_a"))
    start, cp = prep.start, prep.loop.pantographs[0]
    rise = start.wire_z_m[0] + start.penetration_m[0] - cp.base_height_m \
        - start.nominal_height_m[0]
    assert 0.0 < rise < 0.05  # the static wire under the strip sits above its design height
    # the CX's static slope is about -186 N/m (pancat.pantograph README)
    assert (start.force_N[0] - 70.0) / rise == pytest.approx(-186.0, rel=0.05)
    for _ in range(200):
        prep.loop.step()
    assert np.abs(cp.panto.data.qvel).max() < 1e-3
    # settled with its strip rolled under the off-centre wire: within 0.5 N of the force
    # the catenary was loaded with
    assert prep.loop.state.force_raw_N[0] == pytest.approx(start.force_N[0], abs=0.5)


def test_a_slide_only_pantograph_is_not_stepped_to_settle(monkeypatch):
    """The EN 50318 two-mass model (slide joints only) cannot roll under the off-centre
    wire: its assembly is already at rest in contact, so the start skips the settling. The
    settling, forced on it, ends where it started (< 1e-12 m in qpos), and the run is the
    same (Fm and sigma within 1e-9 N); the CX (hinges and balls) is still settled."""
    import pancat.coupling.start as start

    sc = scenario_with(lambda d: short_run(d, 60.0, (10.0, 55.0)))
    skipped = prepare_run(sc)
    assert not start.strip_can_rotate(skipped.loop.pantographs[0].panto)
    monkeypatch.setattr(start, "strip_can_rotate", lambda panto: True)
    stepped = prepare_run(sc)
    monkeypatch.undo()
    q = [p.loop.pantographs[0].panto.data.qpos for p in (skipped, stepped)]
    assert np.abs(q[0] - q[1]).max() < 1e-12
    a = run_scenario(sc).summary
    monkeypatch.setattr(start, "strip_can_rotate", lambda panto: True)
    b = run_scenario(sc).summary
    monkeypatch.undo()
    for key in ("mean_force_N", "std_force_N"):
        assert a[key] == pytest.approx(b[key], abs=1e-9)

    def crawl(data):
        data["run"].update(speed_kmh=0.036, length_m=0.01)
        data["analysis"]["skip_m"] = 0.0

    cx = prepare_run(scenario_with(crawl, "pombo2009_a"))
    assert start.strip_can_rotate(cx.loop.pantographs[0].panto)


def test_the_start_settles_each_pantograph_once(monkeypatch):
    """The CX's start runs its static fixed point twice (the strip's x moves with the
    assembly height) but settles each pantograph once, in the last pass's equilibrium: a
    settling is 2 000 MuJoCo steps, and one in the first pass only nudged the x of the
    second (5e-6 N on Fm and sigma of Pombo (d)). The start is still at rest in contact."""
    import pancat.coupling.start as start

    stepped = []
    real = start._settle_compiled
    monkeypatch.setattr(start, "_settle_compiled",
                        lambda *args: stepped.append(args[0]) or real(*args))

    def crawl(data):
        data["run"].update(speed_kmh=0.036, length_m=0.01)
        data["analysis"]["skip_m"] = 0.0

    prep = prepare_run(scenario_with(crawl, "pombo2009_a"))
    panto = prep.loop.pantographs[0].panto
    assert stepped == [panto]
    assert np.abs(panto.data.qvel).max() == 0.0  # at rest after the settling
    # the start's x is the strip's after the settling (its roll moves it slightly)
    cp = prep.loop.pantographs[0]
    assert prep.start.strip_x_m[0] == prep.scenario.run.start_m - cp.offset_m + start.strip_centre(
        panto)[0]


def test_the_compiled_settling_ends_where_the_python_settling_ends(monkeypatch):
    """The CX settles against the wire with its contact compiled
    (`kernels.contact.settle_contact`): the same formulas in the same order as the Python
    loop, so the settled state is the same to the bit."""
    import pancat.coupling.start as start

    def crawl(data):
        data["run"].update(speed_kmh=0.036, length_m=0.01)
        data["analysis"]["skip_m"] = 0.0

    sc = scenario_with(crawl, "pombo2009_a")
    compiled = prepare_run(sc).loop.pantographs[0].panto.data
    monkeypatch.setattr(start, "_settle_compiled", lambda *args: None)
    python = prepare_run(sc).loop.pantographs[0].panto.data
    assert np.array_equal(compiled.qpos, python.qpos)
    monkeypatch.setattr(start, "settle_in_contact", lambda *args: True)
    assembled = prepare_run(sc).loop.pantographs[0].panto.data
    assert np.abs(assembled.qpos - compiled.qpos).max() > 1e-7  # the settling moved it
