"""Benchmark: a run through a curve, and one through an overlap, against a straight run
of the same length.

ln5 + CX at 300 km/h (`ln5_curve`: 100 m straight, 300 m clothoid to R = 4000 m with
180 mm cant, the arc), dt = 1 ms, h = 1 m, over LENGTH_M; the straight run is the same
scenario without its [track]. Cases: no wind (vertical plane) and the Pombo (d) wind
(both planes, wind on catenary and pantograph). Runs alternate (curve, straight, curve,
straight, ...) and the best loop time of each is kept; the ratio curve / straight is the
figure of merit (target <= 1.5). The overlap case (`ln5_overlap`, no wind) runs LENGTH_M
from x = 350 m through the three-span overlap (486-648 m) against the same run on the
one-length ln5. The set-up times are printed apart. Run:

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 PYTHONPATH=. python benchmarks/bench_reallines.py
"""

from __future__ import annotations

import dataclasses
import sys

from pancat.config import load_scenario
from pancat.simulation import run_scenario

LENGTH_M = 400.0
REPEAT = 2
WIND = ["wind.on_catenary=true", "wind.on_pantograph=true"]


def _times(scenario) -> tuple[float, float]:
    res = run_scenario(scenario)
    assert res.status == "ok", res.status
    return res.outcome.wall_time_s, float(res.summary.get("setup_time_s", float("nan")))


def main(length_m: float = LENGTH_M, repeat: int = REPEAT) -> None:
    print(f"ln5 + CX, 300 km/h, {length_m:.0f} m from x = 60 m, dt = 1 ms, h = 1 m; "
          f"best of {repeat}, alternating")
    print(f"{'case':<22}{'curve loop [s]':>16}{'straight loop [s]':>19}{'ratio':>8}"
          f"{'curve setup [s]':>17}{'straight setup [s]':>20}")
    for name, extra in (("no wind", []), ("Pombo (d) wind", WIND)):
        curve = load_scenario("ln5_curve", [f"run.length_m={length_m}",
                                            "analysis.window_m=[200.0, 440.0]"] + extra)
        straight = dataclasses.replace(curve, track=None)
        best = {"curve": (float("inf"), 0.0), "straight": (float("inf"), 0.0)}
        for _ in range(repeat):
            for key, sc in (("curve", curve), ("straight", straight)):
                loop, setup = _times(sc)
                if loop < best[key][0]:
                    best[key] = (loop, setup)
        (lc, sc_), (ls, ss) = best["curve"], best["straight"]
        print(f"{name:<22}{lc:>16.2f}{ls:>19.2f}{lc / ls:>8.2f}{sc_:>17.2f}{ss:>20.2f}")
        sys.stdout.flush()
    overlap_case(length_m, repeat)


def overlap_case(length_m: float = LENGTH_M, repeat: int = REPEAT) -> float:
    """Best loop time through the overlap over best straight (one-length) loop time."""
    window = f"analysis.window_m=[400.0, {350.0 + length_m - 10.0}]"
    base = [f"run.length_m={length_m}", "run.start_m=350.0", window]
    cases = {"overlap": load_scenario("ln5_overlap", base),
             "straight": load_scenario("ln5_overlap", base + ['catenary.name="ln5"',
                                                              "catenary.spans=20"])}
    best = {k: (float("inf"), 0.0) for k in cases}
    for _ in range(repeat):
        for key, sc in cases.items():
            loop, setup = _times(sc)
            if loop < best[key][0]:
                best[key] = (loop, setup)
    (lo, so), (ls, ss) = best["overlap"], best["straight"]
    print(f"{'overlap (column 1)':<22}{lo:>16.2f}{ls:>19.2f}{lo / ls:>8.2f}{so:>17.2f}"
          f"{ss:>20.2f}")
    sys.stdout.flush()
    return lo / ls


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else LENGTH_M)
