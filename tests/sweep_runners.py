"""Case runners for the sweep tests (module level, so Dask can pickle them by reference).

`synthetic_runner` is *not* physics: a closed-form summary with the trends of the real
runs (Fm and σ rising with train and wind speed), used where a test is about the sweep
machinery (folder, resume, failures, errors) and not about the simulation.
"""

from __future__ import annotations

import time


def synthetic_runner(case, out_dir):
    """Summary dict in closed form of (train speed v [km/h], wind speed U [m/s])."""
    v, u = case.scenario.run.speed_kmh, case.scenario.wind.speed_ms
    fm = 100.0 + 0.0005 * v * v + 0.1 * u * u
    sd = 20.0 + 0.05 * v + 0.5 * u
    return {"speed_kmh": v, "analysis_window_m": [0.0, 1.0], "filter_hz": 20.0,
            "mean_force_N": fm, "std_force_N": sd, "max_force_N": fm + 3 * sd,
            "min_force_N": fm - 3 * sd, "stat_max_N": fm + 3 * sd, "stat_min_N": fm - 3 * sd,
            "loss_of_contact_pct": 0.0, "max_uplift_support_mm": 0.2 * v,
            "max_lateral_offset_m": 0.2 + 0.005 * u, "dewirement": False, "wall_time_s": 0.0,
            "simulated_time_s": 1.0, "status": "ok", "strip_half_length_m": 0.335}


class FailOn:
    """Wrap a runner; raise a deliberate error for one (train speed, wind speed) point."""

    def __init__(self, speed_kmh: float, wind_speed_ms: float, inner=synthetic_runner,
                 delay_s: float = 0.0):
        self.point, self.inner, self.delay_s = (speed_kmh, wind_speed_ms), inner, delay_s

    def __call__(self, case, out_dir):
        time.sleep(self.delay_s)
        if case.point[:2] == self.point:
            raise RuntimeError("deliberate failure for the test")
        return self.inner(case, out_dir)


class SlowOn:
    """Wrap a runner; hold the cases at one train speed for `hold_s` (to interrupt them)."""

    def __init__(self, speed_kmh: float, hold_s: float, inner=synthetic_runner):
        self.speed_kmh, self.hold_s, self.inner = speed_kmh, hold_s, inner

    def __call__(self, case, out_dir):
        if case.speed_kmh == self.speed_kmh:
            time.sleep(self.hold_s)
        return self.inner(case, out_dir)


class CrashOn:
    """Wrap a runner; kill the worker process itself at one (train speed, wind) point."""

    def __init__(self, speed_kmh: float, wind_speed_ms: float, inner=synthetic_runner):
        self.point, self.inner = (speed_kmh, wind_speed_ms), inner

    def __call__(self, case, out_dir):
        if case.point[:2] == self.point:
            import os

            os._exit(3)  # as a segfault would: no exception, the process is gone
        return self.inner(case, out_dir)


def threads_runner(case, out_dir):
    """`synthetic_runner`'s summary plus the worker's ``PANCAT_THREADS`` (the wind
    set-up's threads its cluster gave it, `pancat.sweep.execution.worker_environment`)."""
    import os

    return {**synthetic_runner(case, out_dir), "pancat_threads": os.environ.get("PANCAT_THREADS")}
