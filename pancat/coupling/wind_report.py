"""Statistics of a scenario's wind against its targets, for `pancat wind` (JSON-ready).

`scenario_wind_report(field, scenario)` gathers what the command prints and plots:
- the point statistics of u and w pooled over all sections (mean and sigma against U and
  I U, PSD against the target spectrum on log bands: `wind.statistics.field_report`) and
  the Welch PSD with its target on the Welch grid;
- the root-coherence (magnitude, Davenport's convention) of the section pairs at the most
  common spacing against exp(-C f dx / U) (pairs at one separation only: the sections at
  droppers and supports are not equally spaced);
- per pantograph, the wind met along x0 + V t (along-wind u, vertical w, lateral v_y),
  the relative flow speed and yaw angle, and for the CX its aerodynamic loads: global drag
  and lift and the uplift S of Eq. 7 (MuJoCo Jacobians at its reference height).
A record of one run (about 12 s) is short against the 200 s synthesis period: its
estimates scatter (sigma within about 10-20 %); they are what the run will see.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from wind.coherence import davenport_root_coherence
from wind.pantograph_aero import relative_flow
from wind.spectra import get_spectrum
from wind.statistics import field_report, log_bands, root_coherence, welch_psd

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from pancat.config import Scenario
    from pancat.coupling.wind_pantograph import PantographWind
    from wind import WindField

_SEGMENT_MAX_S = 100.0


def _segment(field: WindField) -> float:
    record = field.t_s[-1] - field.t_s[0]
    seg: float = min(_SEGMENT_MAX_S, max(record / 2.0, 4.0 * field.params.time_step_s))
    return seg


def psd_curves(field: WindField) -> dict[str, dict[str, list[float]]]:
    """Pooled Welch PSD and target of u and w: {c: {"f_hz", "estimate", "target"}}."""
    p = field.params
    spectrum = get_spectrum(p.spectrum)
    out: dict[str, dict[str, list[float]]] = {}
    for c, sigma, scale in (("u", p.sigma_u, p.scale_u_m), ("w", p.sigma_w, p.scale_w_m)):
        f, est = welch_psd(getattr(field, f"{c}_ms"), p.time_step_s, _segment(field))
        target = np.zeros_like(f) if sigma == 0 else spectrum(f, c, sigma, scale,
                                                              p.mean_speed_ms)
        out[c] = {"f_hz": f[1:].tolist(), "estimate": est[1:].tolist(),
                  "target": target[1:].tolist()}
    return out


def coherence_at_common_spacing(field: WindField, f_lo: float = 0.02,
                                f_hi: float = 5.0) -> dict[str, Any]:
    """Root-coherence of u between sections at the most common spacing vs Davenport."""
    x = field.x_m
    if x.size < 2:
        return {}
    dx = np.round(np.diff(x), 6)
    values, counts = np.unique(dx, return_counts=True)
    spacing = float(values[np.argmax(counts)])
    pairs = np.nonzero(dx == spacing)[0]
    seg = _segment(field)
    f, coh = root_coherence(field.u_ms[:, pairs], field.u_ms[:, pairs + 1],
                            field.params.time_step_s, seg)
    fc, est = log_bands(f[1:], coh[1:], max(f_lo, 2.0 / seg), f_hi, 8)
    p = field.params
    model = davenport_root_coherence(fc, spacing, p.coherence_decay_u, p.mean_speed_ms)
    return {"separation_m": spacing, "pairs": int(pairs.size), "band_hz": fc.tolist(),
            "root_coherence": est.tolist(), "davenport": model.tolist()}


def pantograph_wind_report(field: WindField, times_s: ArrayLike, wind_ms: np.ndarray,
                           train_speed_ms: float) -> dict[str, Any]:
    """The wind met by one pantograph: series and statistics (JSON-ready)."""
    p = field.params
    lateral = wind_ms[:, 1]
    along = wind_ms[:, 0] * math.cos(p.direction_rad) + lateral * math.sin(p.direction_rad)
    flow = np.array([relative_flow(train_speed_ms, w) for w in wind_ms])
    return {"t_s": np.asarray(times_s).tolist(), "u_ms": along.tolist(),
            "w_ms": wind_ms[:, 2].tolist(), "lateral_ms": lateral.tolist(),
            "relative_speed_ms": flow[:, 0].tolist(), "yaw_deg": np.degrees(flow[:, 1]).tolist(),
            "u_mean_ms": float(along.mean()), "u_std_ms": float(along.std()),
            "u_std_target_ms": p.sigma_u, "w_std_ms": float(wind_ms[:, 2].std()),
            "w_std_target_ms": p.sigma_w,
            "yaw_mean_deg": float(np.degrees(flow[:, 1]).mean())}


def aero_loads_report(table: PantographWind) -> dict[str, Any]:
    """Global drag, lift and uplift S of a `PantographWind` (series and statistics)."""
    loads = table.global_loads()
    out: dict[str, Any] = {"drag_N": loads["drag_N"].tolist(), "lift_N": loads["lift_N"].tolist(),
           "uplift_N": table.uplift_N.tolist()}
    for key in ("drag_N", "lift_N", "uplift_N"):
        series = np.asarray(out[key])
        out[f"{key[:-2]}_mean_N"] = float(series.mean())
        out[f"{key[:-2]}_std_N"] = float(series.std())
    return out


def scenario_wind_report(field: WindField, scenario: Scenario, seen_ms: list[np.ndarray],
                         tables: list[PantographWind | None]) -> dict[str, Any]:
    """The whole report (see module docstring).

    Args:
        field: the scenario's field.
        seen_ms: wind at each pantograph (n_t, 3) [m/s], on field.t_s.
        tables: `PantographWind` per pantograph or None (no CX / no aerodynamics).
    """
    p = field.params
    report: dict[str, Any] = {"parameters": {k: getattr(p, k) for k in (
                  "mean_speed_ms", "direction_deg", "turbulence_u", "turbulence_w",
                  "scale_u_m", "scale_w_m", "coherence_decay_u", "coherence_decay_w",
                  "spectrum", "frequency_step_hz", "time_step_s", "air_density_kg_m3",
                  "seed")},
              "sections_m": field.x_m.tolist(), "duration_s": float(field.t_s[-1]),
              "on_catenary": scenario.wind.on_catenary,
              "on_pantograph": scenario.wind.on_pantograph}
    report.update(field_report(field))
    report["coherence"] = coherence_at_common_spacing(field)
    report["psd"] = psd_curves(field)
    v = scenario.run.speed_ms
    report["pantographs"] = []
    for seen, table in zip(seen_ms, tables, strict=True):
        entry = pantograph_wind_report(field, field.t_s, seen, v)
        if table is not None:
            entry["loads"] = aero_loads_report(table)
        report["pantographs"].append(entry)
    return report
