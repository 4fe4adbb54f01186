"""Form-finding, static states with slack droppers, and the design indicators."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from catenary_cases import en50318
from scipy.sparse.linalg import spsolve

from pancat.catenary import CatenaryIntegrator, StaticSolver, build_model, load_catenary
from pancat.catenary.indicators import elasticity_curve, wave_indicators
from pancat.catenary.statics import GRAVITY


@pytest.fixture(scope="module")
def en_model():
    return build_model(load_catenary("en50318_2002"), planes="both")


@pytest.mark.parametrize("name", ["en50318_2002", "benchmark_2015", "ln5"])
def test_contact_wire_at_design_height_at_droppers_and_arms(name):
    """Independent solve of the assembled model and the readout API: within 1 mm."""
    model = build_model(load_catenary(name, n_spans=4))
    geom = model.geometry
    assert model.design_error_m < 1e-3
    assert model.static_residual < 1e-10
    cat = CatenaryIntegrator(model, dt=1e-3)
    for x, z in zip(geom.dropper_x, geom.contact_dropper_z, strict=True):
        assert abs(cat.contact_wire_at(x).z - z) < 1e-3
    for x, z in zip(geom.support_x, geom.contact_support_z, strict=True):
        assert abs(cat.contact_wire_at(x).z - z) < 1e-3
    assert np.all(model.design.dropper_force_N > 0)  # every dropper in tension


def test_contact_wire_sags_between_droppers_as_a_string(en_model):
    """Between droppers 6.5 m apart the wire sags rho g d^2 / (8 T) (a few mm)."""
    cat = CatenaryIntegrator(en_model, dt=1e-3)
    a, b = 300.0 + 23.5, 300.0 + 30.0
    sag = 5.3 - cat.contact_wire_at(0.5 * (a + b)).z
    expected = 1.35 * GRAVITY * (b - a) ** 2 / (8 * 20000.0)
    assert 1e-3 < sag < 1e-2
    assert sag == pytest.approx(expected, rel=0.1)


def test_no_dip_at_the_masts(en_model):
    """Steady arms carry the wire at the masts: design height there, the arm force equal to
    the weight of the wire between the neighbouring droppers' mid-points and their pull."""
    cat = CatenaryIntegrator(en_model, dt=1e-3)
    arms = en_model.arm_support
    for x in en_model.geometry.support_x[arms]:
        k = cat.contact_wire_at(x)
        assert abs(k.z - 5.3) < 1e-3
        left, right = cat.contact_wire_at(x - 2.5).z, cat.contact_wire_at(x + 2.5).z
        assert left < 5.3 + 1e-3 and right < 5.3 + 1e-3  # no peak pulled down: wire hangs
    force = en_model.design.contact_support_force_N[arms]
    assert np.all(force > 0)
    # a 10 m stretch (5 m to each first dropper) weighs 132 N; the arm takes roughly half
    assert np.all((force > 0.3 * 132.4) & (force < 0.8 * 132.4))


def test_presag_of_benchmark_catenary():
    model = build_model(load_catenary("benchmark_2015", n_spans=3))
    cat = CatenaryIntegrator(model, dt=1e-3)
    assert cat.contact_wire_at(55.0 + 27.5).z == pytest.approx(5.3 - 0.055, abs=1e-3)


def test_lateral_stagger_held_by_steady_arms(en_model):
    """Pull-off of the zig-zag: T * (change of slope) at each steady arm, alternating."""
    pull = en_model.contact_pull_off_N[en_model.arm_support]
    expected = 20000.0 * 2 * 0.4 / 60.0
    np.testing.assert_allclose(np.abs(pull), expected, rtol=0.01)
    assert np.all(np.sign(pull[1:]) == -np.sign(pull[:-1]))
    cat = CatenaryIntegrator(en_model, dt=1e-3)
    assert cat.contact_wire_at(60.0).y == pytest.approx(-0.2, abs=1e-6)
    assert cat.contact_wire_at(90.0).y == pytest.approx(0.0, abs=1e-3)


def test_slack_dropper_carries_no_compression():
    """An 800 N upward force at a dropper slackens droppers: those carry exactly 0 N, and
    the state equals the solution of the model with those droppers removed."""
    model = build_model(en50318(spans=3))
    solver = StaticSolver(model)
    x_force = 60.0 + 30.0
    f = solver.load_vectors(point_loads=[(x_force, 800.0, 0.0)])
    state = solver.solve(f)
    assert state.slack.sum() >= 1
    assert np.all(state.dropper_force_N >= 0.0)
    assert np.all(state.dropper_force_N[state.slack] == 0.0)
    taut = build_model(en50318(spans=3, slack=False))
    linear = StaticSolver(taut).solve(f)
    assert linear.dropper_force_N.min() < -50.0  # the linear model would push
    # reference: remove the slack droppers' stiffness and preload explicitly
    k = model.vertical.stiffness.tolil()
    rhs = f["vertical"].copy()
    for j in np.nonzero(state.slack)[0]:
        m, c = solver.mdof[j], solver.cdof[j]
        kd = model.dropper_stiffness_N_per_m[j]
        k[m, m] -= kd
        k[c, c] -= kd
        k[m, c] += kd
        k[c, m] += kd
        rhs[m] += model.design.dropper_force_N[j]  # its design tension no longer acts
        rhs[c] -= model.design.dropper_force_N[j]
    ref = spsolve(sp.csc_matrix(k), rhs)
    np.testing.assert_allclose(state.u["vertical"], ref, atol=1e-9 * np.abs(ref).max())
    assert state.residual < 1e-10


def test_dropper_solves_are_made_when_needed_and_are_the_same_bits():
    """A static state solves the unit-load columns of its slack droppers only (every
    dropper taut: none); columns solved one by one, in any order, are the bits of the
    whole G solved at once (LAPACK solves each right-hand side on its own)."""
    model = build_model(en50318(spans=3))
    solver = StaticSolver(model)
    taut = solver.solve(solver.load_vectors(point_loads=[(90.0, 100.0, 0.0)]))
    assert not taut.slack.any() and not solver.slack._solved.any()
    slack = solver.solve(solver.load_vectors(point_loads=[(90.0, 800.0, 0.0)]))
    assert 1 <= solver.slack._solved.sum() < solver.slack.n
    assert solver.slack._solved[slack.slack].all()
    whole = StaticSolver(model).slack
    n = whole.n
    piecewise = StaticSolver(model).slack
    for j in (n - 1, 0, n // 2):
        piecewise.columns(np.array([j]))
    assert np.array_equal(piecewise.g, whole.g)
    for (lo, hi, z), (lo2, hi2, z2) in zip(piecewise.windows, whole.windows, strict=True):
        assert (lo, hi) == (lo2, hi2) and np.array_equal(z, z2)


def test_a_models_shared_static_solver_solves_as_a_fresh_one():
    """`model_static_solver` is made once per model, and a solve leaves it as it was: a
    case with slack droppers after a case with other slack droppers and one without any
    gives the bits of a fresh solver (the static starts of an ensemble share one)."""
    from pancat.catenary.equilibrium import model_static_solver

    model = build_model(en50318(spans=3))
    shared = model_static_solver(model)
    assert model_static_solver(model) is shared
    cases = [[(90.0, 800.0, 0.0)], [], [(123.0, 650.0, 0.0), (70.0, 300.0, 0.0)],
             [(90.0, 800.0, 0.0)]]
    states = [shared.solve(shared.load_vectors(point_loads=c)) for c in cases]
    assert states[0].slack.sum() >= 1 and not states[1].slack.any()
    assert not np.array_equal(states[0].slack, states[2].slack)
    for c, state in zip(cases, states, strict=True):
        fresh = StaticSolver(model)
        ref = fresh.solve(fresh.load_vectors(point_loads=c))
        assert np.array_equal(state.u["vertical"], ref.u["vertical"])
        assert np.array_equal(state.dropper_force_N, ref.dropper_force_N)
        assert np.array_equal(state.slack, ref.slack)
    assert model_static_solver(build_model(en50318(spans=3))) is not shared


def test_mean_wind_static_state_residual(en_model):
    n = en_model.geometry.station_x.size
    solver = StaticSolver(en_model)
    f = solver.load_vectors({"contact": (None, np.full(n, 8.0)),
                             "messenger": (None, np.full(n, 9.0))})
    state = solver.solve(f)
    assert state.residual < 1e-10
    # mid-span blow-out: between the string value of the wires alone and zero
    cat = CatenaryIntegrator(en_model, dt=1e-3, static=state)
    dy = cat.contact_wire_at(270.0).y - 0.0
    assert 0.05 < dy < 8.0 * 60.0**2 / (8 * 20000.0) * 1.5


def test_elasticity_en50318_mid_span_more_elastic(en_model, capsys):
    curve = elasticity_curve(en_model)
    string = 60.0 / (4 * (20000.0 + 16000.0))  # two strings in parallel, rigid droppers
    assert curve.mid_span_m_per_N > curve.support_m_per_N
    assert 1.0 <= curve.mid_span_m_per_N / string <= 1.25
    with capsys.disabled():
        print(f"\nEN 50318 elasticity: mid-span {curve.mid_span_m_per_N * 1e3:.3f} mm/N, "
              f"support {curve.support_m_per_N * 1e3:.3f} mm/N, "
              f"non-uniformity {curve.nonuniformity:.3f}")


@pytest.mark.parametrize("name, kmh", [("en50318_2002", 300), ("benchmark_2015", 320),
                                       ("ln5", 300)])
def test_wave_indicators_of_shipped_catenaries(name, kmh, capsys):
    spec = load_catenary(name)
    w = wave_indicators(spec, kmh / 3.6)
    c = np.sqrt(spec.contact_wire.tension_N / spec.contact_wire.mass_per_length_kg_per_m)
    assert w.wave_speed_m_per_s == pytest.approx(c)
    assert w.speed_ratio == pytest.approx(kmh / 3.6 / c)
    assert w.doppler_factor == pytest.approx((1 - w.speed_ratio) / (1 + w.speed_ratio))
    assert 0 < w.reflection_coefficient < 1
    assert w.amplification_factor == pytest.approx(w.reflection_coefficient / w.doppler_factor)
    assert w.en50119_speed_ratio_ok
    with capsys.disabled():
        print(f"\n{name} at {kmh} km/h: c = {w.wave_speed_m_per_s:.1f} m/s, "
              f"v/c = {w.speed_ratio:.3f}, Doppler {w.doppler_factor:.3f}, "
              f"reflection {w.reflection_coefficient:.3f}, "
              f"amplification {w.amplification_factor:.2f}")
