"""One-sided power spectral densities of the wind turbulence, chosen by name.

Every spectrum is a plug-in with one signature (PyConTurb style)::

    spectrum(f, component, sigma, length_scale, mean_speed) -> S

    f: frequencies [Hz], any shape; component: "u" (along-wind) or "w" (vertical);
    sigma: standard deviation [m/s]; length_scale: integral scale L [m];
    mean_speed: U [m/s], > 0.  Returns S [m^2/s^2/Hz], the shape of f, one-sided:
    the integral over 0 < f < inf is sigma^2.

Add a spectrum by writing such a function and registering it in SPECTRA. The reduced
frequency is n = f L / U throughout.

von Karman (the standard forms; Eq. 1 of the extracted paper is garbled)::

    S_u = 4 sigma^2 (L/U) / (1 + 70.8 n^2)^(5/6)
    S_w = 4 sigma^2 (L/U) (1 + 755.2 n^2) / (1 + 283.2 n^2)^(11/6)

EN 1991-1-4 (Eq. B.2, along-wind only): f S / sigma^2 = 6.8 n / (1 + 10.2 n)^(5/3).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from wind.errors import WindInputError

SpectrumFunc = Callable[[np.ndarray, str, float, float, float], np.ndarray]


def von_karman(f: np.ndarray, component: str, sigma: float, length_scale: float,
               mean_speed: float) -> np.ndarray:
    """von Karman PSD of u or w [m^2/s^2/Hz] at frequencies f [Hz] (see module doc)."""
    t = length_scale / mean_speed
    n2 = (np.asarray(f, dtype=float) * t) ** 2
    if component == "u":
        return 4.0 * sigma**2 * t / (1.0 + 70.8 * n2) ** (5.0 / 6.0)
    if component == "w":
        return 4.0 * sigma**2 * t * (1.0 + 755.2 * n2) / (1.0 + 283.2 * n2) ** (11.0 / 6.0)
    raise WindInputError("spectrum von_karman", "component",
                         f"must be 'u' or 'w', got {component!r}")


def en1991_1_4(f: np.ndarray, component: str, sigma: float, length_scale: float,
               mean_speed: float) -> np.ndarray:
    """EN 1991-1-4 Annex B along-wind PSD [m^2/s^2/Hz] at f [Hz]; u only."""
    if component != "u":
        raise WindInputError("spectrum en1991_1_4", "component",
                             f"defined for 'u' only, got {component!r}")
    t = length_scale / mean_speed
    n = np.asarray(f, dtype=float) * t
    return 6.8 * sigma**2 * t / (1.0 + 10.2 * n) ** (5.0 / 3.0)


SPECTRA: dict[str, SpectrumFunc] = {"von_karman": von_karman, "en1991_1_4": en1991_1_4}


def get_spectrum(name: str) -> SpectrumFunc:
    """The spectrum registered under `name` (WindInputError if unknown)."""
    try:
        return SPECTRA[name]
    except KeyError:
        raise WindInputError("wind", "spectrum", f"unknown spectrum {name!r}, known: "
                             f"{sorted(SPECTRA)}") from None


_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)


def bin_variances(spectrum: SpectrumFunc, component: str, sigma: float, length_scale: float,
                  mean_speed: float, edges_hz: np.ndarray) -> np.ndarray:
    """Variance of the spectrum in each frequency bin, by 4-point Gauss-Legendre.

    Args:
        edges_hz: bin edges [Hz], shape (n + 1,), increasing.

    Returns:
        integral of S over each bin [m^2/s^2], shape (n,).
    """
    lo, hi = edges_hz[:-1], edges_hz[1:]
    half = 0.5 * (hi - lo)
    nodes = (0.5 * (hi + lo))[:, None] + half[:, None] * _GAUSS_X[None, :]
    values = spectrum(nodes, component, sigma, length_scale, mean_speed)
    return np.asarray(half * (values @ _GAUSS_W))
