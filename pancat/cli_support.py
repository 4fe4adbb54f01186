"""What the CLI commands do, as plain functions (the CLI only parses and prints).

`wind_report` is ``pancat wind``; running scenarios (``pancat run``, progress bars,
recordings, ``--from``) lives in `pancat.runs`, which the studies and the validation use.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from pancat.config import load_scenario
from pancat.errors import InputError


def write_json(path: Path, data: dict) -> Path:
    """Write `data` as indented JSON (folders created)."""
    from pancat.results.summary import atomic_write_text, json_ready

    return atomic_write_text(path, json.dumps(json_ready(data), indent=2, default=float,
                                              allow_nan=False) + "\n")


def wind_report(scenario_name: str | Path, out_dir: Path, overrides: Sequence[str] = (),
                quiet: bool = False) -> str:
    """`pancat wind`: generate the scenario's field, report its statistics vs the targets.

    Writes ``wind_report.json`` (`pancat.coupling.wind_coupling.field_for_scenario`) and
    ``wind_field.png`` into `out_dir`; returns the text printed by the CLI.
    """
    import numpy as np

    from pancat.coupling.wind_coupling import field_for_scenario
    from pancat.results.wind_plots import plot_wind_field

    scenario = load_scenario(scenario_name, list(overrides))
    if scenario.wind.speed_ms <= 0.0:
        raise InputError(scenario.source, "wind.speed_ms", "must be > 0 for a wind field")
    field, rep = field_for_scenario(scenario)
    lead = rep["pantographs"][0]
    seen = np.column_stack([np.zeros(len(lead["t_s"])), lead["lateral_ms"], lead["w_ms"]])
    out = Path(out_dir)
    write_json(out / "wind_report.json", rep)
    plot_wind_field(field, np.asarray(lead["t_s"]), seen, out / "wind_field.png")
    return _format_wind(rep)


def _format_wind(rep: dict) -> str:
    u, w, x = rep["u"], rep["w"], rep["sections_m"]
    lines = [
        f"sections      {len(x)} from {x[0]:.1f} to {x[-1]:.1f} m, "
        f"{rep['duration_s']:.1f} s, seed {rep['parameters']['seed']}",
        f"u             mean {u['mean']:.3f} m/s (target {u['mean_target']:.3f}), "
        f"sigma {u['std']:.3f} m/s (target {u['std_target']:.3f}), "
        f"PSD within {100 * u['psd_max_deviation']:.1f} % of target (0.02–5 Hz bands)",
        f"              the spectral model holds sigma {u['std_synthesised']:.3f} m/s; a record "
        f"of {rep['duration_s']:.1f} s samples only part of the slow (L_u/U) fluctuations",
        f"w             mean {w['mean']:.3f} m/s, sigma {w['std']:.3f} m/s "
        f"(target {w['std_target']:.3f}), PSD within {100 * w['psd_max_deviation']:.1f} %",
    ]
    c = rep.get("coherence") or {}
    if c:
        dev = max(abs(a - b) for a, b in zip(c["root_coherence"], c["davenport"], strict=True))
        lines.append(f"coherence     dx = {c['separation_m']:.2f} m ({c['pairs']} pairs): max "
                     f"|estimate − Davenport| = {dev:.3f} (root-coherence)")
    for k, p in enumerate(rep["pantographs"]):
        line = (f"pantograph {k}  u met: mean {p['u_mean_ms']:.2f} m/s, sigma "
                f"{p['u_std_ms']:.2f} m/s; mean yaw {p['yaw_mean_deg']:.1f}°")
        if "loads" in p:
            ld = p["loads"]
            line += (f"; CX uplift S {ld['uplift_mean_N']:.1f} ± {ld['uplift_std_N']:.1f} N, "
                     f"drag {ld['drag_mean_N']:.1f} N")
        lines.append(line)
    return "\n".join(lines)
