"""Study ``imperfect_line``: Monte Carlo of imperfect lines against the ideal line.

Two parts, the same imperfections on both (each seed a built line):
- the EN 50318 reference line at 300 km/h (`en50318_300`);
- ln5 + CX with the Pombo 2009 turbulent cross-wind on catenary and pantograph
  (`pombo2009_d`, wind seed fixed: the spread is the line's).

Imperfections (chosen magnitudes, not a measured line): dropper-length scatter
sd 3 mm truncated at 2 sd; a contact-wire profile deviation with the PSD
S(n) = S0 (n / n0)^-2, S0 = 6.8e-6 m^2/(cycle/m) at n0 = 0.1 cycle/m between 1 m and
60 m wavelengths (rms about 2 mm; the part shorter than the dropper spacing, about 0.6 mm
rms, is the contact-surface offset).

Sizes: ``PANCAT_STUDY_SIZE=small`` (3 seeds, 3-span EN 50318 line over 170 m and a
5-span ln5 line over 80 m: a smoke test, minutes) or ``full`` (default: 60 seeds, 59
needed for a 95 %/95 % one-sided statement by Wilks' rule, on the packaged scenarios).
Writes ``distributions.md`` / ``distributions.csv`` (mean, 5/50/95 % percentiles with
their 95 % order-statistic intervals, failures, ideal value) and ``distributions.png``.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pancat.config import load_scenario

IMPERFECTIONS = ["imperfections.dropper_length_sd_m=0.003", "imperfections.truncation_sd=2.0",
                 "imperfections.profile.psd_level_m3=6.8e-6",
                 "imperfections.profile.psd_exponent=2.0",
                 "imperfections.profile.reference_wavelength_m=10.0",
                 "imperfections.profile.min_wavelength_m=1.0",
                 "imperfections.profile.max_wavelength_m=60.0"]
STATISTICS = ("std_force_N", "max_uplift_support_mm", "stat_max_N", "stat_min_N")
SIZES: dict[str, dict[str, Any]] = {
    "small": {"seeds": 3, "en50318_300": ["catenary.spans=3", "run.length_m=170",
                                          "analysis.spans=[2, 2]"],
              "pombo2009_d": ["catenary.spans=5", "run.start_m=54", "run.length_m=80",
                              "analysis.skip_m=10"]},
    "full": {"seeds": 60, "en50318_300": [], "pombo2009_d": []},
}


@dataclass
class StudyResult:
    """Per part: the ideal summary, the members, the distributions; the files written."""

    parts: dict = field(default_factory=dict)
    table_markdown: str = ""
    files: list[Path] = field(default_factory=list)


def study_size() -> str:
    """``PANCAT_STUDY_SIZE`` (small | full), default full."""
    size = os.environ.get("PANCAT_STUDY_SIZE", "full")
    if size not in SIZES:
        from pancat.errors import InputError

        raise InputError("PANCAT_STUDY_SIZE", None, f"must be one of {sorted(SIZES)}, "
                         f"got {size!r}")
    return size


def run_imperfect_line(out_dir: str | Path, overrides: Sequence[str] = (),
                       quiet: bool = False, size: str | None = None,
                       parts: Sequence[str] = ("en50318_300", "pombo2009_d"), **_ignored
                       ) -> StudyResult:
    """Run the parts (default both, see module docstring) into `out_dir`."""
    from pancat.montecarlo import distribution
    from pancat.montecarlo.runner import member_value, run_members
    from pancat.simulation import run_scenario

    size = size or study_size()
    cfg = SIZES[size]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result = StudyResult()
    seeds = range(1, cfg["seeds"] + 1)
    # every scenario is loaded (and checked) before anything runs
    plans = {}
    for part in parts:
        base = [*cfg[part], *overrides]
        plans[part] = (load_scenario(part, base),
                       [load_scenario(part, [*base, *IMPERFECTIONS,
                                             f"imperfections.seed={s}"]) for s in seeds])
    for part, (ideal_sc, members_sc) in plans.items():
        if not quiet:
            print(f"{part}: ideal line + {len(members_sc)} imperfect members ({size})")
        ideal = run_scenario(ideal_sc).summary
        members = run_members(members_sc)
        dists = {k: distribution(k, [member_value(m, k) for m in members],
                                 worse="low" if k == "stat_min_N" else "high")
                 for k in STATISTICS}
        result.parts[part] = {"ideal": ideal, "members": members, "distributions": dists}
    result.table_markdown, files = _write(out, result)
    result.files += files
    return result


def _rows(result: StudyResult) -> list[list]:
    rows = []
    for part, p in result.parts.items():
        for k, d in p["distributions"].items():
            row = [part, k, p["ideal"].get(k), d.n, d.n_failed, d.mean]
            for q in (5.0, 50.0, 95.0):
                iv = d.percentiles[q]
                row += [iv.value, iv.low, iv.high]
            rows.append(row)
    return rows


HEADER = ["part", "statistic", "ideal", "n", "failed", "mean", "p5", "p5_low", "p5_high",
          "p50", "p50_low", "p50_high", "p95", "p95_low", "p95_high"]


def _write(out: Path, result: StudyResult) -> tuple[str, list[Path]]:
    rows = _rows(result)
    with (out / "distributions.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(HEADER)
        w.writerows(rows)

    def fmt(v):
        return f"{v:.2f}" if isinstance(v, float) else str(v)

    lines = ["| part | statistic | ideal | n | failed | mean | p5 [95 % CI] | p50 [95 % CI] "
             "| p95 [95 % CI] |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cis = [f"{fmt(r[i])} [{fmt(r[i + 1])}, {fmt(r[i + 2])}]" for i in (6, 9, 12)]
        lines.append("| " + " | ".join([r[0], r[1], fmt(r[2]), str(r[3]), str(r[4]),
                                        fmt(r[5]), *cis]) + " |")
    md = "\n".join(lines) + "\n"
    (out / "distributions.md").write_text(md)
    return md, [out / "distributions.csv", out / "distributions.md", _figure(out, result)]


def _figure(out: Path, result: StudyResult) -> Path:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import numpy as np

    keys = ("std_force_N", "max_uplift_support_mm")
    fig, axes = plt.subplots(len(result.parts), len(keys), figsize=(10, 3.2 * len(result.parts)),
                             squeeze=False)
    for i, (part, p) in enumerate(result.parts.items()):
        for j, k in enumerate(keys):
            ax = axes[i, j]
            v = p["distributions"][k].values
            ax.hist(v[np.isfinite(v)], bins=max(5, v.size // 4), color="0.6")
            ideal = p["ideal"].get(k)
            if ideal is not None:
                ax.axvline(ideal, color="k", ls="--", label="ideal line")
            ax.set_title(f"{part}: {k}")
            ax.legend()
    fig.tight_layout()
    path = out / "distributions.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
