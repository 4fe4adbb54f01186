"""Statistics of generated wind series against their targets (tests and `pancat wind`).

PSDs are one-sided [m^2/s^2/Hz], estimated by Welch (Hann window, 50 % overlap) and
averaged over the columns of an ensemble; comparisons are made on logarithmic bands so
that each band holds several independent bins. Coherences: `root_coherence` is the
magnitude |S_12| / sqrt(S_11 S_22) (Davenport's convention in this package);
scipy.signal.coherence gives its square.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from wind.field import WindField


def welch_psd(series: np.ndarray, time_step_s: float, segment_s: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """Ensemble-averaged Welch PSD.

    Args:
        series: samples [m/s], shape (n_t,) or (n_t, n_series) (columns averaged).
        time_step_s: sampling step [s].
        segment_s: Welch segment length [s] (resolution 1 / segment_s).

    Returns:
        (f [Hz], psd [m^2/s^2/Hz]), each shape (n_f,).
    """
    x = np.asarray(series, dtype=float)
    x = x[:, None] if x.ndim == 1 else x
    nperseg = min(int(round(segment_s / time_step_s)), x.shape[0])
    from scipy.signal import welch  # here: importing scipy.signal takes about a second

    f, p = welch(x, fs=1.0 / time_step_s, nperseg=nperseg, axis=0, detrend="constant")
    return f, p.mean(axis=1)


def log_bands(f: np.ndarray, values: np.ndarray, f_lo: float, f_hi: float, n_bands: int
              ) -> tuple[np.ndarray, np.ndarray]:
    """Mean of `values` in logarithmic bands of `[f_lo, f_hi]` [Hz] (empty bands dropped).

    Returns:
        (band centres [Hz] (geometric mean of the bins), band means), each (n,).
    """
    edges = np.geomspace(f_lo, f_hi, n_bands + 1)
    centres, means = [], []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = (f >= lo) & (f < hi)
        if np.any(sel):
            centres.append(float(np.exp(np.mean(np.log(f[sel])))))
            means.append(float(np.mean(values[sel])))
    return np.array(centres), np.array(means)


def psd_band_ratios(f: np.ndarray, psd: np.ndarray, target: Callable[[np.ndarray], np.ndarray],
                    f_lo: float, f_hi: float, n_bands: int = 16
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Estimated over target PSD on logarithmic bands (band means of both).

    Returns:
        (band centres [Hz], ratio [-]), each (n,).
    """
    sel = (f >= f_lo) & (f < f_hi)
    fc, est = log_bands(f[sel], psd[sel], f_lo, f_hi, n_bands)
    _, tgt = log_bands(f[sel], target(f[sel]), f_lo, f_hi, n_bands)
    return fc, est / tgt


def root_coherence(a: np.ndarray, b: np.ndarray, time_step_s: float, segment_s: float
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Ensemble root-coherence |<S_ab>| / sqrt(<S_aa><S_bb>) of columns of a and b.

    Args:
        a, b: series (n_t,) or (n_t, n_series); each column of a pairs with b's.

    Returns:
        (f [Hz], root coherence [-]).
    """
    from scipy.signal import csd, welch

    a2 = a[:, None] if a.ndim == 1 else a
    b2 = b[:, None] if b.ndim == 1 else b
    nperseg = min(int(round(segment_s / time_step_s)), a2.shape[0])
    kw = {"fs": 1.0 / time_step_s, "nperseg": nperseg, "axis": 0}
    f, sab = csd(a2, b2, **kw)
    _, saa = welch(a2, **kw)
    _, sbb = welch(b2, **kw)
    return f, np.abs(sab.mean(axis=1)) / np.sqrt(saa.mean(axis=1) * sbb.mean(axis=1))


def point_report(series: np.ndarray, time_step_s: float, mean_target: float, sigma_target: float,
                 target_psd: Callable[[np.ndarray], np.ndarray], f_lo: float = 0.02,
                 f_hi: float = 5.0, segment_s: float = 100.0) -> dict[str, Any]:
    """Mean, sigma and PSD of a series (or ensemble) against the targets.

    Returns:
        {"mean", "mean_target", "std", "std_target", "psd_band_hz", "psd_ratio",
        "psd_max_deviation"} with plain floats / lists (JSON-ready).
    """
    x = np.asarray(series, dtype=float)
    f, p = welch_psd(x, time_step_s, segment_s)
    fc, ratio = psd_band_ratios(f, p, target_psd, f_lo, f_hi)
    return {"mean": float(x.mean()), "mean_target": float(mean_target),
            "std": float(np.sqrt(np.mean((x - x.mean(axis=0)) ** 2))),
            "std_target": float(sigma_target), "psd_band_hz": fc.tolist(),
            "psd_ratio": ratio.tolist(), "psd_max_deviation": float(np.max(np.abs(ratio - 1)))}


def _target(spec: Callable[..., np.ndarray], component: str, sigma: float, scale: float,
            mean_speed: float, f: np.ndarray) -> np.ndarray:
    return spec(f, component, sigma, scale, mean_speed)


def field_report(field: WindField, f_lo: float = 0.02, f_hi: float = 5.0) -> dict[str, Any]:
    """Statistics of a generated field against its targets (JSON-ready; `pancat wind`).

    All sections are pooled (they share the point statistics). For records shorter than
    the synthesis period the estimates carry the sampling scatter of a short record: the
    numbers are what the field holds, the targets what it was asked for.

    Returns:
        {"u": {...}, "w": {...}, "coherence": {...}}: per component the `point_report`
        keys plus "std_synthesised" (the discrete model's sigma, up to Nyquist); for the
        nearest section pair the root-coherence against Davenport on log bands.
    """
    from wind.coherence import davenport_root_coherence
    from wind.spectra import get_spectrum

    p, dt = field.params, field.params.time_step_s
    spec = get_spectrum(p.spectrum)
    record = field.t_s[-1] - field.t_s[0]
    segment = min(100.0, max(record / 2.0, 4.0 * dt))
    out: dict[str, Any] = {}
    for c in ("u", "w"):
        sigma = p.sigma_u if c == "u" else p.sigma_w
        scale = p.scale_u_m if c == "u" else p.scale_w_m
        series = getattr(field, f"{c}_ms")
        rep = point_report(series, dt, p.mean_speed_ms if c == "u" else 0.0, sigma,
                           functools.partial(_target, spec, c, sigma, scale, p.mean_speed_ms),
                           max(f_lo, 2.0 / segment), f_hi, segment)
        rep["std_synthesised"] = float(np.sqrt(field.spectra[c].synthesised_variance))
        out[c] = rep
    if field.x_m.size > 1:
        dx = float(field.x_m[1] - field.x_m[0])
        f, coh = root_coherence(field.u_ms[:, :-1], field.u_ms[:, 1:], dt, segment)
        fc, est = log_bands(f[1:], coh[1:], max(f_lo, 2.0 / segment), f_hi, 8)
        model = davenport_root_coherence(fc, dx, p.coherence_decay_u, p.mean_speed_ms)
        out["coherence"] = {"separation_m": dx, "band_hz": fc.tolist(),
                            "root_coherence": est.tolist(), "davenport": model.tolist()}
    return out
