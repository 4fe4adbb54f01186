"""Benchmark of the Monte Carlo of imperfect lines: EN 50318 at 300 km/h, N seeds.

Measures, in one process:
1. the per-step cost of a scattered line against the ideal line (the scatter is in the
   built state and preloads: the loop is the same, so the ratio should be 1), and of a
   contact-surface offset (profile deviation shorter than the dropper spacing) against
   none, as the ratio of loop times over the same steps (best of a few repeats);
2. the wall time of an N-seed Monte Carlo of the packaged ``en50318_300`` scenario with a
   3 mm dropper-length scatter and the study's profile PSD, through
   `pancat.montecarlo.runner.run_members` on `--workers` processes (the seeds split into
   one ensemble per worker: members with scatter share the ideal line's matrices), from
   a cold start of the processes (imports and the kernels' cache loads included).

Target (issue 13): 60 seeds in <= 1 minute on 2 cores; a scatter adds no per-step cost,
a profile offset <= 5 % of the step.

    OMP_NUM_THREADS=1 PYTHONPATH=. python benchmarks/bench_montecarlo.py [--seeds 60]
        [--workers 2] [--skip-mc]
"""

from __future__ import annotations

import argparse
import time

from pancat.config import load_scenario
from pancat.simulation import prepare_run
from pancat.studies.imperfect_line import IMPERFECTIONS

SHORT = ["run.length_m=200", "analysis.spans=[2, 3]"]
N_STEPS = 1500
REPEAT = 5


def loop_once(overrides: list[str], offset: bool) -> float:
    """Wall time of N_STEPS loop steps [s] (building excluded)."""
    prep = prepare_run(load_scenario("en50318_300", [*SHORT, *overrides]))
    if not offset:  # the same line, the contact read without its surface offset
        prep.loop.ensemble.has_offset = False
        prep.loop.ensemble._bind_args()
    t = time.perf_counter()
    prep.loop.run(N_STEPS)
    return time.perf_counter() - t


def loop_times(configs: dict) -> dict:
    """Best of REPEAT rounds per configuration, the configurations alternating in each
    round (a loaded machine drifts: alternating keeps the ratios fair) [s]."""
    best = {k: float("inf") for k in configs}
    for _ in range(REPEAT):
        for k, (ov, off) in configs.items():
            best[k] = min(best[k], loop_once(ov, off))
    return best


def offset_call_time(n: int = 200_000) -> float:
    """Time of one `ContactSurfaceOffset.at` call [s] (the per-step cost it adds)."""
    from pancat.coupling.setup import build_catenary

    sc = load_scenario("en50318_300", [*IMPERFECTIONS, "imperfections.seed=1"])
    off = build_catenary(sc, "vertical").surface_offset
    x = [240.0 + 0.0007 * i for i in range(n)]
    t = time.perf_counter()
    for xi in x:
        off.at(xi)
    return (time.perf_counter() - t) / n


def monte_carlo(n_seeds: int, workers: int) -> tuple[float, list]:
    """Wall time [s] and sigma of every member, the seeds split over `workers` processes
    (`run_members(..., workers=)`: one ensemble per process)."""
    from pancat.montecarlo.runner import member_value, run_members

    scen = [load_scenario("en50318_300", [*IMPERFECTIONS, f"imperfections.seed={s}"])
            for s in range(1, n_seeds + 1)]
    t = time.perf_counter()
    members = run_members(scen, workers=workers)
    wall = time.perf_counter() - t
    return wall, [member_value(m, "std_force_N") for m in members]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=60)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--skip-mc", action="store_true")
    args = ap.parse_args()
    prof = [*IMPERFECTIONS, "imperfections.seed=1"]
    t = loop_times({"ideal": ([], False),
                    "scatter": (["imperfections.seed=1",
                                 "imperfections.dropper_length_sd_m=0.003"], False),
                    "no_offset": (prof, False), "offset": (prof, True)})
    step = t["ideal"] / N_STEPS
    call = offset_call_time()
    print(f"loop, {N_STEPS} steps, best of {REPEAT} alternating rounds: ideal {t['ideal']:.3f} s "
          f"({1e6 * step:.0f} us/step), scatter {t['scatter']:.3f} s (ratio "
          f"{t['scatter'] / t['ideal']:.3f}); profile without/with the surface offset "
          f"{t['no_offset']:.3f} / {t['offset']:.3f} s (ratio {t['offset'] / t['no_offset']:.3f})")
    print(f"one ContactSurfaceOffset.at call: {1e6 * call:.2f} us = "
          f"{100 * call / step:.2f} % of an ideal step (one pantograph: one call per step)")
    if args.skip_mc:
        return
    from pancat.montecarlo import distribution

    wall, values = monte_carlo(args.seeds, args.workers)
    d = distribution("std_force_N", values)
    p95 = d.percentiles[95.0]
    print(f"Monte Carlo, {args.seeds} seeds on {args.workers} processes (one ensemble each): "
          f"{wall:.1f} s wall (target <= 60 s); sigma mean {d.mean:.2f} N, "
          f"p95 {p95.value:.2f} N [{p95.low:.2f}, {p95.high:.2f}], failed {d.n_failed}")


if __name__ == "__main__":
    main()
