"""σ of the EN 50318 line (300 km/h, validated settings) against dropper-length scatter.

    python notebooks/scatter_sigma.py [out.json]      # about 5 minutes on 2 cores

For each scatter level (0.5, 1, 2, 4, 8 mm standard deviation, Gaussian truncated at 2 sd)
and each seed 1-6, the line is built twice: with the seed's normal draws and with their
negatives (antithetic pair), the same draws scaled at every level. Prints σ per member,
the pair means, the standard error of their mean and the spread of σ over the members;
the numbers are quoted in the imperfect-lines guide.
"""

from __future__ import annotations

import json
import statistics
import sys

from pancat.catenary import load_catenary
from pancat.catenary.imperfections import ImperfectionSection
from pancat.catenary.line import build_line_model
from pancat.config import load_scenario
from pancat.simulation import run_scenario

LEVELS_M = (0.0005, 0.001, 0.002, 0.004, 0.008)
SEEDS = range(1, 7)


def sigma(scenario, spec, sd_m: float, seed: int, antithetic: bool) -> float:
    """σ of the contact force [N] on the line built with one seed's dropper scatter."""
    line = ImperfectionSection(seed=seed, dropper_length_sd_m=sd_m, antithetic=antithetic)
    model = build_line_model(spec, 0.5, "vertical", line)
    return float(run_scenario(scenario, model=model).summary["std_force_N"])


def main(out: str | None) -> None:
    scenario = load_scenario("en50318_300")
    spec = load_catenary("en50318_2002")
    ideal = sigma(scenario, spec, 0.0, 1, False)
    rows = {"ideal": ideal}
    print(f"ideal sigma {ideal:.3f} N")
    for sd in LEVELS_M:
        pairs = [(sigma(scenario, spec, sd, s, False), sigma(scenario, spec, sd, s, True))
                 for s in SEEDS]
        members = [x for p in pairs for x in p]
        means = [(a + b) / 2 for a, b in pairs]
        se = statistics.stdev(means) / len(means) ** 0.5
        rows[str(sd)] = members
        print(f"{sd * 1e3:4.1f} mm: mean {statistics.mean(members):.3f} N "
              f"(± {se:.3f} standard error over pairs), "
              f"spread sd {statistics.stdev(members):.2f} N, "
              f"range {min(members):.2f}-{max(members):.2f} N")
    if out:
        with open(out, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
