"""Seeded turbulent wind field along the line by spectral representation (Eq. 2-3).

At each section k and frequency f_l the complex amplitude Z_kl is built by the exact
Cholesky recursion of the Davenport coherence matrix (a Markov chain along x, see
`wind.coherence`) from unit-modulus random phases, so that
    E[Z_kl conj(Z_jl)] = exp(-C f_l |x_k - x_j| / U)
and the first section has a deterministic amplitude with a random phase (Eq. 2). The
series is
    u_k(t) = U + sum_l a_l Re(Z_kl exp(i 2 pi f_l t)),   a_l = sqrt(2 * var_l),
where var_l is the integral of the target PSD over the bin of f_l (Gauss-Legendre), the
lowest bin starting at 0 Hz: the synthesised variance is the target's integral up to the
Nyquist frequency (0.35 % of sigma_u is lost above 50 Hz with the defaults). It is
evaluated at every section by an inverse real FFT over the synthesis period
1 / df, df <= `frequency_step_hz` (0.005 Hz by default): the spectrum, not the run
length, sets the resolution; the run uses the first `duration_s` of the period.

Determinism: the phases come from numpy's PCG64 seeded by SeedSequence(seed,
spawn_key=(0,)) for u and (1,) for w; same seed -> bit-identical field, whether the two
components are made one after the other or side by side (`wind.threads`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft

from wind import _kernels
from wind.coherence import decay_rate, markov_ratio
from wind.errors import WindInputError
from wind.params import WindParams
from wind.spectra import bin_variances, get_spectrum
from wind.threads import map_components


@dataclass(frozen=True)
class ComponentSpectrum:
    """Discrete spectral model of one component.

    Attributes:
        component: "u" or "w".
        frequencies_hz: synthesis frequencies f_l [Hz], shape (n_f,).
        amplitudes_ms: cosine amplitudes a_l [m/s], shape (n_f,).
        decay_per_m: Davenport decay rate C f_l / U [1/m], shape (n_f,).
        sigma_ms: target standard deviation [m/s].
    """

    component: str
    frequencies_hz: np.ndarray
    amplitudes_ms: np.ndarray
    decay_per_m: np.ndarray
    sigma_ms: float

    @property
    def synthesised_variance(self) -> float:
        """Variance the discrete model carries [m^2/s^2] (target minus > Nyquist tail)."""
        return float(0.5 * np.sum(self.amplitudes_ms**2))


@dataclass(frozen=True)
class WindField:
    """Wind time histories at the sections of the line.

    Attributes:
        params: the parameters it was generated from.
        x_m: section positions along the track [m], shape (n_sec,), increasing.
        t_s: sample times [s], shape (n_t,), step params.time_step_s, from 0.
        u_ms: along-wind speed including the mean U [m/s], shape (n_t, n_sec).
        w_ms: vertical speed [m/s], shape (n_t, n_sec).
        spectra: {"u": ComponentSpectrum, "w": ComponentSpectrum}.
        amplitudes: {"u": Z (n_sec, n_f) complex, "w": ...}: the section amplitudes
            (used to sample moving points consistently, `wind.moving_point`).
        n_fft: samples in the synthesis period.
    """

    params: WindParams
    x_m: np.ndarray
    t_s: np.ndarray
    u_ms: np.ndarray
    w_ms: np.ndarray
    spectra: dict[str, ComponentSpectrum]
    amplitudes: dict[str, np.ndarray]
    n_fft: int

    @property
    def lateral_ms(self) -> np.ndarray:
        """Horizontal velocity normal to the track (+y) [m/s], shape (n_t, n_sec)."""
        return self.u_ms * math.sin(self.params.direction_rad)


def sections_along_line(start_m: float, end_m: float, step_m: float) -> np.ndarray:
    """Equally spaced sections covering `[start, end]` [m] (the end included), shape (n,)."""
    if not step_m > 0 or not end_m > start_m:
        raise WindInputError("wind sections", "step_m" if not step_m > 0 else "end_m",
                             "need step > 0 and end > start")
    n = int(math.ceil((end_m - start_m) / step_m - 1e-9)) + 1
    return start_m + step_m * np.arange(n)


def synthesis_length(params: WindParams, duration_s: float) -> int:
    """Even, FFT-friendly number of samples of the period: >= 1/(df dt), > duration/dt."""
    dt = params.time_step_s
    n = max(math.ceil(1.0 / (params.frequency_step_hz * dt)), math.ceil(duration_s / dt) + 1)
    n = scipy.fft.next_fast_len(n, real=True)
    while n % 2:
        n = scipy.fft.next_fast_len(n + 1, real=True)
    return int(n)


def component_spectrum(params: WindParams, component: str, n_fft: int) -> ComponentSpectrum:
    """Discrete amplitudes and decay rates of `component` on the grid of n_fft samples."""
    df = 1.0 / (n_fft * params.time_step_s)
    f = df * np.arange(1, n_fft // 2)
    sigma = params.sigma_u if component == "u" else params.sigma_w
    scale = params.scale_u_m if component == "u" else params.scale_w_m
    decay = params.coherence_decay_u if component == "u" else params.coherence_decay_w
    if sigma == 0.0:
        amps = np.zeros_like(f)
    else:
        edges = np.concatenate(([0.0], f[:-1] + 0.5 * df, [f[-1] + 0.5 * df]))
        var = bin_variances(get_spectrum(params.spectrum), component, sigma, scale,
                            params.mean_speed_ms, edges)
        amps = np.sqrt(2.0 * var)
    return ComponentSpectrum(component, f, amps, decay_rate(f, decay, params.mean_speed_ms),
                             sigma)


PHASOR_BLOCK = 1 << 16
"""Random phases drawn and turned into phasors per block on the compiled path (a buffer
that stays in cache instead of a second array of the field's size: the same draws, in
the same order)."""


def correlated_amplitudes(x_m: np.ndarray, decay_per_m: np.ndarray,
                          rng: np.random.Generator) -> np.ndarray:
    """Unit-variance complex amplitudes with Davenport coherence between sections.

    Args:
        x_m: section positions [m], shape (n_sec,), increasing.
        decay_per_m: decay rate per frequency [1/m], shape (n_f,).
        rng: random generator (consumed: n_sec * n_f uniform phases).

    Returns:
        Z [-], shape (n_sec, n_f), complex; |Z[0]| = 1.
    """
    compiled = _kernels.use_kernels()
    z = np.empty((x_m.size, decay_per_m.size), dtype=complex)  # exp(i 2 pi turns)
    if compiled:  # NumPy's draws in lanes (wind._pcg64), polynomial phasors, in blocks
        from wind._pcg64 import pcg64_random

        flat = z.reshape(-1).view(float)  # (re, im) pairs
        turns = np.empty(min(z.size, PHASOR_BLOCK))
        for lo in range(0, z.size, PHASOR_BLOCK):
            hi = min(z.size, lo + PHASOR_BLOCK)
            pcg64_random(rng, turns[: hi - lo])  # the stream continues from block to block
            _kernels.unit_phasors(turns[: hi - lo], flat[2 * lo : 2 * hi])
    else:  # written by parts
        turns = rng.random(z.shape)
        turns *= 2.0 * np.pi
        np.cos(turns, out=z.real)
        np.sin(turns, out=z.imag)
    steps = np.diff(x_m)
    distinct, which = np.unique(steps, return_inverse=True)  # spans repeat their layout
    ratios = [markov_ratio(decay_per_m, float(step)) for step in distinct]
    if compiled and x_m.size > 1:
        r_rows = np.array([r for r, _ in ratios])
        s_rows = np.array([s for _, s in ratios])
        _kernels.markov_chain(z, r_rows, s_rows, np.concatenate(([0], which)))
        return z
    for k in range(1, x_m.size):
        r, s = ratios[which[k - 1]]
        z[k] *= s
        z[k] += r * z[k - 1]
    return z


SYNTHESIS_BLOCK = 16
"""Sections transformed together: small buffers, reused, instead of three arrays of the
whole field's spectrum (the same numbers: each section's transform is its own)."""


def synthesise_sections(spec: ComponentSpectrum, z: np.ndarray, n_fft: int,
                        n_t: int) -> np.ndarray:
    """Fluctuation series at every section by one inverse real FFT per section.

    Returns:
        fluctuation [m/s], shape (n_t, n_sec), float64.
    """
    half = n_fft // 2
    out = np.empty((n_t, z.shape[0]))
    coeffs = np.zeros((min(SYNTHESIS_BLOCK, z.shape[0]), half + 1), dtype=complex)
    scale = 0.5 * n_fft * spec.amplitudes_ms
    for lo in range(0, z.shape[0], SYNTHESIS_BLOCK):
        hi = min(z.shape[0], lo + SYNTHESIS_BLOCK)
        block = coeffs[: hi - lo]
        np.multiply(z[lo:hi], scale, out=block[:, 1:half])
        out[:, lo:hi] = scipy.fft.irfft(block, n=n_fft, axis=1)[:, :n_t].T
    return out


def generate_field(params: WindParams, x_m: np.ndarray, duration_s: float) -> WindField:
    """Generate the seeded turbulent field at the sections x_m for duration_s.

    Args:
        params: validated wind parameters (seed included).
        x_m: section positions along the track [m], shape (n_sec,), strictly increasing.
        duration_s: length of the series [s], > 0.

    Returns:
        the WindField; n_t = floor(duration / dt) + 1 samples from t = 0.
    """
    x = np.asarray(x_m, dtype=float)
    if x.ndim != 1 or x.size < 1 or np.any(np.diff(x) <= 0):
        raise WindInputError(params.source, "sections", "must be a strictly increasing 1-D array")
    if not duration_s > 0:
        raise WindInputError(params.source, "duration_s", f"must be > 0, got {duration_s!r}")
    n_fft = synthesis_length(params, duration_s)
    n_t = int(math.floor(duration_s / params.time_step_s + 1e-9)) + 1

    def make(key: int) -> tuple[ComponentSpectrum, np.ndarray, np.ndarray]:
        spec = component_spectrum(params, ("u", "w")[key], n_fft)
        rng = np.random.Generator(np.random.PCG64(
            np.random.SeedSequence(params.seed, spawn_key=(key,))))
        z = correlated_amplitudes(x, spec.decay_per_m, rng)
        return spec, z, synthesise_sections(spec, z, n_fft, n_t)

    made = map_components(make, (0, 1))  # u and w side by side (wind.threads)
    spectra = {c: m[0] for c, m in zip(("u", "w"), made, strict=True)}
    amplitudes = {c: m[1] for c, m in zip(("u", "w"), made, strict=True)}
    series = {c: m[2] for c, m in zip(("u", "w"), made, strict=True)}
    series["u"] += params.mean_speed_ms
    t = params.time_step_s * np.arange(n_t)
    return WindField(params, x, t, series["u"], series["w"], spectra, amplitudes, n_fft)
