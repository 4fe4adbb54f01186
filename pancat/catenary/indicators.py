"""Design indicators of a catenary: elasticity along a span and wave indicators.

Elasticity: static uplift of the contact wire under an upward point force F (default
100 N) applied at x, divided by F [m/N], along one span (droppers may go slack); its
non-uniformity (e_max - e_min) / (e_max + e_min) (Kiessling et al., *Contact Lines for
Electric Railways*, the usual measure).

Wave indicators (same source; EN 50119 asks v <= 0.7 c):
- wave speed of the contact wire c = sqrt(T / m') [m/s];
- speed ratio beta = v / c;
- Doppler factor alpha = (c - v) / (c + v);
- reflection coefficient r = Z_cw / (Z_cw + Z_mw), impedance Z = sqrt(T m') [N s/m];
- amplification factor gamma = r / alpha.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pancat.catenary.equilibrium import model_static_solver
from pancat.catenary.model import CatenaryModel
from pancat.catenary.spec import CatenarySpec

DEFAULT_UPLIFT_FORCE_N = 100.0  # usual static uplift force of elasticity curves [N]
EN50119_MAX_SPEED_RATIO = 0.7   # EN 50119: train speed at most 0.7 of the wave speed


@dataclass(frozen=True)
class ElasticityCurve:
    """Static elasticity along one span.

    Attributes:
        x: positions of the force [m], shape (n,).
        uplift_m: uplift at the force [m], shape (n,).
        elasticity_m_per_N: uplift / force [m/N], shape (n,).
        force_N: the upward force [N].
        mid_span_m_per_N, support_m_per_N: elasticity at mid-span and at the span's first
            support [m/N].
        nonuniformity: (e_max - e_min) / (e_max + e_min) [-].
    """

    x: np.ndarray
    uplift_m: np.ndarray
    elasticity_m_per_N: np.ndarray
    force_N: float
    mid_span_m_per_N: float
    support_m_per_N: float
    nonuniformity: float


def elasticity_curve(model: CatenaryModel, span: int | None = None,
                     force_N: float = DEFAULT_UPLIFT_FORCE_N,
                     n_points: int = 31) -> ElasticityCurve:
    """Elasticity of ``model`` along ``span`` (default: the central span).

    Args:
        span: span index (0-based); None for the central one.
        force_N: upward static force [N].
        n_points: positions from the span's first support to its second (inclusive).
    """
    geom = model.geometry
    n_spans = geom.support_x.size - 1
    span = n_spans // 2 if span is None else span
    if not 0 <= span < n_spans:
        raise ValueError(f"span must be in [0, {n_spans - 1}], got {span}")
    a, b = geom.support_x[span], geom.support_x[span + 1]
    xs = np.linspace(a, b, n_points)
    solver = model_static_solver(model)
    z0 = np.array([solver.contact_height(solver.solve(solver.load_vectors()), x) for x in xs])
    up = np.empty(n_points)
    for i, x in enumerate(xs):
        state = solver.solve(solver.load_vectors(point_loads=[(x, force_N, 0.0)]))
        up[i] = solver.contact_height(state, x) - z0[i]
    e = up / force_N
    mid = 0.5 * (a + b)
    state = solver.solve(solver.load_vectors(point_loads=[(mid, force_N, 0.0)]))
    e_mid = (solver.contact_height(state, mid) - np.interp(mid, xs, z0)) / force_N
    return ElasticityCurve(xs, up, e, force_N, float(e_mid), float(e[0]),
                           float((e.max() - e.min()) / (e.max() + e.min())))


@dataclass(frozen=True)
class WaveIndicators:
    """Wave indicators of a catenary at a train speed (see module docstring)."""

    wave_speed_m_per_s: float
    speed_ratio: float
    doppler_factor: float
    reflection_coefficient: float
    amplification_factor: float
    en50119_speed_ratio_ok: bool


def wave_indicators(spec: CatenarySpec, train_speed_m_per_s: float) -> WaveIndicators:
    """Wave indicators of ``spec`` at a train speed [m/s]."""
    cw, mw = spec.contact_wire, spec.messenger_wire
    c = float(np.sqrt(cw.tension_N / cw.mass_per_length_kg_per_m))
    v = float(train_speed_m_per_s)
    z_cw = np.sqrt(cw.tension_N * cw.mass_per_length_kg_per_m)
    z_mw = np.sqrt(mw.tension_N * mw.mass_per_length_kg_per_m)
    r = float(z_cw / (z_cw + z_mw))
    alpha = (c - v) / (c + v)
    gamma = r / alpha if alpha > 0 else float("inf")
    return WaveIndicators(c, v / c, alpha, r, gamma, v / c <= EN50119_MAX_SPEED_RATIO)
