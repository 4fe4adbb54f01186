"""The wind package's compiled kernels equal its NumPy reference: the moving point's
OU-bridge series to roundoff (same draws, exact identities for the decay factors, the line
sum reassociated), the field's section amplitudes to roundoff (polynomial phasors), and the
four-lane PCG64 fill NumPy's draws to the bit."""

from __future__ import annotations

import numpy as np
import pytest

import wind.field
from wind import _kernels
from wind.field import correlated_amplitudes, generate_field
from wind.moving_point import moving_point_series
from wind.params import WindParams

pytestmark = pytest.mark.skipif(not _kernels.NUMBA_AVAILABLE, reason="numba not installed")


def _sections():
    """Uneven sections (dropper-like spacings repeating per 'span', an odd one)."""
    span = np.array([4.5, 6.4, 6.5, 6.4, 6.4, 4.5])
    steps = np.concatenate([np.tile(span, 8), [3.1]])
    return np.concatenate(([0.0], np.cumsum(steps)))


def _series(monkeypatch, kernel: bool, field, x0, v, t, probe=0):
    monkeypatch.setattr(_kernels, "use_kernels", lambda: kernel)
    return moving_point_series(field, x0, v, t, probe=probe)


@pytest.mark.parametrize(("speed_ms", "dt_s", "x0"), [(300 / 3.6, 0.01, 2.0),
                                                      (160 / 3.6, 0.007, 0.0),
                                                      (300 / 3.6, 0.05, 10.9)])
def test_moving_point_kernel_equals_reference(monkeypatch, speed_ms, dt_s, x0):
    """Kernel and reference agree to 1e-12 of the series' sigma (u and w), for several
    speeds, samplings (points per interval 1..9) and a start exactly on a section."""
    x = _sections()
    params = WindParams(seed=7, frequency_step_hz=0.02, time_step_s=0.01)
    field = generate_field(params, x, 6.0)
    t = np.arange(0.0, (x[-1] - x0) / speed_ms, dt_s)
    ref = _series(monkeypatch, False, field, x0, speed_ms, t, probe=1)
    ker = _series(monkeypatch, True, field, x0, speed_ms, t, probe=1)
    for r, k in zip(ref, ker, strict=True):
        scale = np.std(r)
        assert scale > 0.1
        assert np.max(np.abs(k - r)) <= 1e-12 * scale


def test_moving_point_kernel_non_uniform_times(monkeypatch):
    """Irregular times: the phasors are evaluated exactly at each point."""
    x = _sections()
    field = generate_field(WindParams(seed=3, frequency_step_hz=0.02), x, 6.0)
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0.0, 3.0, 200))
    ref = _series(monkeypatch, False, field, 0.5, 80.0, t)
    ker = _series(monkeypatch, True, field, 0.5, 80.0, t)
    for r, k in zip(ref, ker, strict=True):
        assert np.max(np.abs(k - r)) <= 1e-12 * np.std(r)


def test_field_amplitudes_kernel_equals_reference(monkeypatch):
    """The field's amplitudes: the compiled phasors and section recursion against NumPy's
    cos, sin and the Python recursion, to roundoff (the recursion is a contraction, so
    the phasors' 1e-16 stay 1e-16)."""
    x = _sections()
    rate = 10.0 * np.linspace(0.01, 20.0, 300) / 20.0
    monkeypatch.setattr(_kernels, "use_kernels", lambda: False)
    ref = correlated_amplitudes(x, rate, np.random.default_rng(5))
    monkeypatch.setattr(_kernels, "use_kernels", lambda: True)
    ker = correlated_amplitudes(x, rate, np.random.default_rng(5))
    assert np.max(np.abs(ker - ref)) <= 4e-15
    assert np.max(np.abs(np.abs(ker[0]) - 1.0)) <= 4e-16
    for block in (997, 4096, ker.size + 1):  # drawn and turned in blocks: the same bits
        monkeypatch.setattr(wind.field, "PHASOR_BLOCK", block)
        rng = np.random.default_rng(5)
        assert np.array_equal(correlated_amplitudes(x, rate, rng), ker)
        # and the generator stands where the phases end, as if NumPy had drawn them
        ahead = np.random.default_rng(5)
        ahead.random(ker.size)
        assert rng.random() == ahead.random()


@pytest.mark.skipif(np.finfo(np.longdouble).precision < 18,
                    reason="needs an extended-precision long double for the exact values")
def test_unit_phasors_are_accurate_to_an_ulp():
    """cos and sin of 2 pi r by the kernel against extended-precision values: within
    one ulp of 1 over [0, 1), every octant and its edges included (NumPy's cos(2 pi r)
    is off by up to three: it rounds the argument first)."""
    rng = np.random.default_rng(11)
    r = np.concatenate([rng.random(200_000), np.arange(17) / 16.0,
                        np.nextafter(np.arange(1, 17) / 16.0, 0.0)])
    r = r[r < 1.0]
    out = np.empty(2 * r.size)
    _kernels.unit_phasors(r, out)
    turn = r.astype(np.longdouble) * (2 * np.longdouble("3.14159265358979323846264338327950288"))
    assert np.max(np.abs(out[0::2] - np.cos(turn))) <= 2.3e-16
    assert np.max(np.abs(out[1::2] - np.sin(turn))) <= 2.3e-16


def test_negative_expm1_is_within_four_ulp():
    """The bridge's vectorised expm1 against extended-precision values: within 4 ulp of the
    result over x in [-800, 0] (scales from 1e-12 to beyond the underflow of exp), 0 and
    -0 exact, -1 from x = -700 down (NumPy's expm1 is within one: a library call, not in
    vector lanes)."""
    rng = np.random.default_rng(5)
    x = np.concatenate([-rng.random(50_000) * s for s in (1e-12, 1e-6, 0.35, 1.0, 5.0, 50.0,
                                                          800.0)]
                       + [np.array([-np.log(2.0) / 2, -1.5 * np.log(2.0), -700.0, -1e300])])
    out = np.empty_like(x)
    _kernels.negative_expm1(x, out)
    exact = np.expm1(x.astype(np.longdouble))
    ulps = np.abs(out - exact) / np.spacing(np.abs(exact).astype(float))
    assert np.max(ulps) <= 4.0
    edge = np.array([0.0, -0.0, -700.0, -1e300])
    _kernels.negative_expm1(edge, out[:4])
    assert list(out[:4]) == [0.0, 0.0, -1.0, -1.0]


@pytest.mark.parametrize("n", [0, 1, 3, 4, 5, 8, 100_003])
def test_pcg64_lanes_are_numpys_draws(n):
    """The four-lane PCG64 fill gives NumPy's doubles bit for bit (every tail length) and
    leaves the generator where NumPy's own draws would: what follows is the same too."""
    from wind._pcg64 import pcg64_random

    def stream():
        return np.random.Generator(np.random.PCG64(np.random.SeedSequence(9, spawn_key=(2, 1))))

    ours, numpys = stream(), stream()
    out = np.empty(n)
    pcg64_random(ours, out)
    assert np.array_equal(out, numpys.random(n))
    assert ours.bit_generator.state == numpys.bit_generator.state
    assert np.array_equal(ours.random(7), numpys.random(7))


def test_disabled_numba_takes_the_reference_path(monkeypatch):
    """NUMBA_DISABLE_JIT turns the wind's kernels off as it does pancat's (the four-lane
    PCG64 fill, an LLVM intrinsic, has no Python form)."""
    monkeypatch.delenv("PANCAT_COMPUTE_PATH", raising=False)
    monkeypatch.delenv("NUMBA_DISABLE_JIT", raising=False)
    assert _kernels.use_kernels()
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")
    assert not _kernels.use_kernels()


def test_pcg64_fill_asks_other_generators():
    """Another bit generator, or a PCG64 holding a buffered half word, is asked itself."""
    from wind._pcg64 import pcg64_random

    for make in (lambda: np.random.Generator(np.random.Philox(3)),
                 lambda: np.random.Generator(np.random.PCG64(3))):
        ours, theirs = make(), make()
        ours.integers(0, 2**32, dtype=np.uint32)  # leaves half a word buffered
        theirs.integers(0, 2**32, dtype=np.uint32)
        out = np.empty(11)
        pcg64_random(ours, out)
        assert np.array_equal(out, theirs.random(11))


def test_pantograph_force_series_equals_per_sample():
    """The vectorised component forces over a wind history equal the per-sample call
    (yaws across the whole table, beyond its end and at 0)."""
    from wind.cx_coefficients import load_cx_coefficients
    from wind.pantograph_aero import PantographAero

    aero = PantographAero(load_cx_coefficients())
    rng = np.random.default_rng(0)
    wind = np.column_stack([rng.normal(0, 3, 300), rng.normal(20, 8, 300),
                            rng.normal(0, 2, 300)])
    wind[:4, 1] = [0.0, 1e3, -1e3, -60.0]
    series = aero.component_forces_series(300 / 3.6, wind)
    ref = np.array([aero.component_forces(300 / 3.6, w) for w in wind])
    assert np.max(np.abs(series - ref)) <= 1e-14 * np.max(np.abs(ref))
