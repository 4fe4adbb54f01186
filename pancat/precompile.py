"""Compile (or load from numba's cache) the per-step kernels before they are needed.

    python -m pancat.precompile

A kernel is compiled at its first call and cached on disk (`pancat.kernels`); in a fresh
install that first call costs one to two minutes in all, paid by whichever run comes
first. This module pays it up front by running tiny cases that call every kernel of the
common paths — EN 50318 as a two-member ensemble (FE step, slack droppers, contact,
record), Pombo (d) (both planes, wind on the wires and on the CX), a curve (track frame,
inertial loads), an overlap (several wires) and an imperfect line (contact-surface
offset) — so that the runs after it start warm. `make test` runs it next to the linters,
on the other core: a kernel that does not compile stops it before the suite. The
cases are short (20-200 m); their results are discarded.
Exit status 0; 1 with the error of a case that failed, or when a kernel did not compile
(it fell back to the reference path: `pancat.kernels.kernel_failed`). Where the reference
path runs anyway (no numba, or ``PANCAT_COMPUTE_PATH=reference``) there is nothing to
compile: status 0 at once.
"""

from __future__ import annotations

import sys
import time

CASES: tuple[tuple[str, int, tuple[str, ...]], ...] = (
    ("en50318_300", 2, ("catenary.spans=4", "run.start_m=2.0", "run.length_m=200",
                     "analysis.spans=[2, 3]")),
    ("pombo2009_d", 1, ("catenary.spans=5", "run.start_m=54", "run.length_m=20",
                     "analysis.skip_m=5")),
    ("ln5_curve", 1, ("run.length_m=20", "analysis.window_m=[65, 78]")),
    ("ln5_overlap", 1, ("run.length_m=20", "analysis.window_m=[65, 78]")),
    ("en50318_300", 2, ("catenary.spans=4", "run.start_m=2.0", "run.length_m=200",
                     "analysis.spans=[2, 3]", "imperfections.seed=1",
                     "imperfections.dropper_length_sd_m=0.002",
                     "imperfections.profile.psd_level_m3=6.8e-6")),
)
"""(packaged scenario, ensemble members, overrides) of the warm-up runs."""


def main() -> int:
    """Run the warm-up cases (see module docstring); 0 when all ran."""
    from pancat.config import load_scenario
    from pancat.kernels import failed_kernels, kernel_path
    from pancat.simulation import run_ensemble

    if kernel_path("auto") == "reference":  # no numba, or the reference path chosen
        print("pancat.precompile: the reference path runs here: nothing to compile")
        return 0
    t0 = time.perf_counter()
    for name, members, overrides in CASES:
        try:
            scenario = load_scenario(name, list(overrides))
            run_ensemble([scenario] * members)
        except Exception as exc:  # noqa: BLE001 - reported with the case, exit 1
            print(f"pancat.precompile: {name} {' '.join(overrides)}: "
                  f"{type(exc).__name__}: {exc}", file=sys.stderr)
            return 1
    failed = failed_kernels()  # fell back to the reference path (one warning each)
    if failed:
        print(f"pancat.precompile: kernels that did not compile: {', '.join(failed)}",
              file=sys.stderr)
        return 1
    print(f"pancat.precompile: kernels ready ({kernel_path('auto')} path) in "
          f"{time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
