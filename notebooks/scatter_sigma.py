"""σ of the EN 50318 line (300 km/h, validated settings) against dropper-length scatter.

    python notebooks/scatter_sigma.py [--pairs 30] [--workers 2] [out.json]
    # about 6 minutes on 2 cores with 30 pairs

For each scatter level (0.5, 1, 2, 4, 8 mm standard deviation, Gaussian truncated at 2 sd)
and each seed 1..pairs, the line is built twice: with the seed's normal draws and with
their negatives (antithetic pair), the same draws scaled at every level. The members of a
level run as ensembles over the ideal line's matrices (`pancat.montecarlo.run_members`),
split over `--workers` processes (`run_members(..., workers=)`). Prints the pair means,
the standard error of their mean and the spread of σ over the members; the numbers are
quoted in the imperfect-lines guide.
"""

from __future__ import annotations

import argparse
import json
import statistics

from pancat.config import load_scenario
from pancat.montecarlo.runner import member_value, run_members
from pancat.simulation import run_scenario

LEVELS_M = (0.0005, 0.001, 0.002, 0.004, 0.008)


def level(sd_m: float, pairs: int, workers: int) -> list[tuple[float, float]]:
    """(σ, σ of the antithetic twin) [N] per seed 1..pairs at scatter sd_m [m]."""
    members = [(s, a) for s in range(1, pairs + 1) for a in (False, True)]
    scen = [load_scenario("en50318_300", [f"imperfections.dropper_length_sd_m={sd_m}",
                                          "imperfections.truncation_sd=2.0",
                                          f"imperfections.seed={seed}",
                                          f"imperfections.antithetic={str(anti).lower()}"])
            for seed, anti in members]
    sig = {}
    for (seed, anti), m in zip(members, run_members(scen, workers=workers), strict=True):
        v = member_value(m, "std_force_N")
        if v is None:
            raise RuntimeError(f"member seed {seed} antithetic {anti} at {sd_m} m failed")
        sig[(seed, anti)] = v
    return [(sig[(s, False)], sig[(s, True)]) for s in range(1, pairs + 1)]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?")
    ap.add_argument("--pairs", type=int, default=30)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    ideal = float(run_scenario(load_scenario("en50318_300")).summary["std_force_N"])
    rows: dict[str, object] = {"ideal": ideal, "pairs": args.pairs}
    print(f"ideal sigma {ideal:.3f} N; {args.pairs} antithetic pairs per level")
    for sd in LEVELS_M:
        pairs = level(sd, args.pairs, args.workers)
        members = [x for p in pairs for x in p]
        means = [(a + b) / 2 for a, b in pairs]
        se = statistics.stdev(means) / len(means) ** 0.5
        rows[str(sd)] = members
        change = statistics.mean(means) - ideal
        print(f"{sd * 1e3:4.1f} mm: mean {statistics.mean(members):.3f} N "
              f"(± {se:.3f} standard error over pairs; change {change:+.3f} N), "
              f"spread sd {statistics.stdev(members):.2f} N, "
              f"range {min(members):.2f}-{max(members):.2f} N", flush=True)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
