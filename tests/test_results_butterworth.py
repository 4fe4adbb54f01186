"""The EN 50317 low-pass without scipy.signal equals SciPy's design and filtering."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

import pancat.kernels as pk
from pancat.results import butterworth
from pancat.results.statistics import FilterSpec, low_pass

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("order", [1, 2, 3, 4, 5, 8])
@pytest.mark.parametrize(("fc", "fs"), [(20.0, 1000.0), (20.0, 200.0), (45.0, 100.0)])
def test_sections_are_scipys(order, fc, fs):
    ours = butterworth.lowpass_sos(order, fc, fs)
    theirs = signal.butter(order, fc, btype="low", fs=fs, output="sos")
    assert ours.shape == theirs.shape
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(butterworth.steady_state(ours), signal.sosfilt_zi(theirs),
                               rtol=1e-10, atol=1e-12)


def _record(n, seed=3):
    """A contact-force-like record [N]: a mean, a span-passing tone, broadband noise and
    two separations (zeros)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-3
    f = 120.0 + 30.0 * np.sin(2 * np.pi * 1.4 * t) + 15.0 * rng.standard_normal(n)
    f[n // 3 : n // 3 + 7] = 0.0
    f[-40:-35] = 0.0
    return f


@pytest.mark.skipif(not pk.NUMBA_AVAILABLE, reason="numba not available")
@pytest.mark.parametrize("order", [2, 3, 4])
@pytest.mark.parametrize("n", [28, 29, 1000, 60_001])
def test_zero_phase_and_causal_records_are_scipys(order, n):
    x = _record(n)
    sos = signal.butter(order, 20.0, btype="low", fs=1000.0, output="sos")
    edge = 3 * (2 * sos.shape[0] + 1 - min(np.sum(sos[:, 2] == 0), np.sum(sos[:, 5] == 0)))
    if n <= edge:
        with pytest.raises(ValueError, match="longer than"):
            butterworth.zero_phase(butterworth.lowpass_sos(order, 20.0, 1000.0), x)
        return
    ours = low_pass(x, 1000.0, FilterSpec(order=order))
    theirs = signal.sosfiltfilt(sos, x)
    assert np.max(np.abs(ours - theirs)) <= 1e-12 * np.max(np.abs(theirs))
    causal = low_pass(x, 1000.0, FilterSpec(order=order, zero_phase=False))
    assert np.max(np.abs(causal - signal.sosfilt(sos, x))) <= 1e-12 * np.max(np.abs(x))
    # the record itself is not touched
    assert np.array_equal(x, _record(n))


def test_the_filter_has_its_gain_at_the_cut_off_and_passes_dc():
    """Physics, not only SciPy: a sine at fc comes out at 1/2 (two passes of 1/sqrt 2),
    a constant unchanged, a sine at 5 fc attenuated to the design's (5^8)^-1/2 squared."""
    fs, fc = 1000.0, 20.0
    t = np.arange(20_000) / fs
    mid = slice(5000, 15000)
    spec = FilterSpec(order=4)
    for f, want in ((fc, 0.5), (5 * fc, float(spec.gain(np.array([5 * fc]), fs)[0]))):
        y = low_pass(np.sin(2 * np.pi * f * t), fs, spec)
        amp = np.sqrt(2.0 * np.mean(y[mid] ** 2))
        assert amp == pytest.approx(want, rel=2e-3)
    assert np.allclose(low_pass(np.full(500, 7.5), fs, spec), 7.5, rtol=0, atol=1e-12)


def test_a_run_needs_no_scipy_signal():
    """Importing the run's modules and computing a record's statistics does not import
    scipy.signal (its import is the second most of a sweep worker's start-up)."""
    code = ("import sys, numpy as np\n"
            "import pancat.simulation, pancat.sweep.grouping, pancat.coupling.wind_coupling\n"
            "from pancat.results.statistics import low_pass\n"
            "low_pass(np.linspace(0.0, 1.0, 500), 1000.0)\n"
            "print('scipy.signal' in sys.modules)\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop(pk.ENV_VAR, None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=300, check=True)
    expected = "True" if not pk.NUMBA_AVAILABLE else "False"
    assert out.stdout.strip().splitlines()[-1] == expected
