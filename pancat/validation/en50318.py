"""EN 50318:2002 validation: the reference model at 250 and 300 km/h against its bands.

The packaged scenarios ``en50318_250`` and ``en50318_300`` hold the parameter set of
docs/sources/en50318.md, reference model, fixed before running (catenary ``en50318_2002``, the
two-mass pantograph with F0 = 120 N, penalty contact 50 kN/m, vertical plane), and the
validated statistics: spans 5-6, 4th-order Butterworth at 20 Hz applied forward and
backward (`pancat.results.statistics.FilterSpec(order=4)`). Each of the 8 quantities per
speed is compared with its acceptance band (docs/sources/en50318.md, acceptance bands).

    from pancat.validation.en50318 import validate_en50318
    report = validate_en50318()            # both speeds
    print(report.table()); report.passed
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pancat.config import load_scenario
from pancat.recorders.provenance import ProvenanceRecorder
from pancat.simulation import run_scenario

BANDS: dict[int, dict[str, tuple[float, float]]] = {
    250: {"mean_force_N": (110, 120), "std_force_N": (26, 31), "stat_max_N": (190, 210),
          "stat_min_N": (20, 40), "max_force_N": (175, 210), "min_force_N": (50, 75),
          "max_uplift_support_mm": (48, 55), "loss_of_contact_pct": (0, 0)},
    300: {"mean_force_N": (110, 120), "std_force_N": (32, 40), "stat_max_N": (210, 230),
          "stat_min_N": (-5, 20), "max_force_N": (190, 225), "min_force_N": (30, 55),
          "max_uplift_support_mm": (55, 65), "loss_of_contact_pct": (0, 0)},
}
"""EN 50318:2002 acceptance ranges of the reference model (docs/sources/en50318.md,
[confirmed]); summary key -> (low, high), inclusive. Units in the keys."""

LABELS = {"mean_force_N": "mean contact force Fm [N]", "std_force_N": "standard deviation [N]",
          "stat_max_N": "statistical maximum Fm + 3 sigma [N]",
          "stat_min_N": "statistical minimum Fm - 3 sigma [N]",
          "max_force_N": "actual maximum [N]", "min_force_N": "actual minimum [N]",
          "max_uplift_support_mm": "maximum uplift at support [mm]",
          "loss_of_contact_pct": "loss of contact [%]"}


@dataclass(frozen=True)
class BandCheck:
    """One quantity at one speed against its band."""

    speed_kmh: int
    key: str
    value: float
    low: float
    high: float

    @property
    def passed(self) -> bool:
        return self.value is not None and self.low <= self.value <= self.high

    @property
    def margin(self) -> float:
        """Distance to the nearer band edge (negative outside) [unit of the key]."""
        return min(self.value - self.low, self.high - self.value)


@dataclass
class ValidationReport:
    """Band checks of every speed and the run summaries.

    Attributes:
        checks: one `BandCheck` per quantity and speed (8 per speed).
        summaries: speed [km/h] -> summary dict of its run.
    """

    checks: list[BandCheck] = field(default_factory=list)
    summaries: dict[int, dict] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """All quantities in band and every run finished with status "ok"."""
        return all(c.passed for c in self.checks) and all(
            s["status"] == "ok" for s in self.summaries.values())

    def table(self) -> str:
        """Markdown table: quantity, value and band per speed, pass/fail."""
        speeds = sorted(self.summaries)
        head = "| quantity | " + " | ".join(f"{v} km/h | band | ok" for v in speeds) + " |"
        rule = "|---|" + "---:|---|:-:|" * len(speeds)
        rows = [head, rule]
        for key, label in LABELS.items():
            cells = []
            for v in speeds:
                c = next(c for c in self.checks if c.speed_kmh == v and c.key == key)
                cells.append(f"{c.value:.1f} | {c.low:g} – {c.high:g} | "
                             f"{'pass' if c.passed else 'FAIL'}")
            rows.append(f"| {label} | " + " | ".join(cells) + " |")
        return "\n".join(rows)

    def as_dict(self) -> dict:
        """JSON-ready form: passed, and per check speed/key/value/band/passed."""
        return {"passed": self.passed,
                "checks": [{"speed_kmh": c.speed_kmh, "key": c.key, "value": c.value,
                            "band": [c.low, c.high], "passed": c.passed} for c in self.checks]}


def check_bands(speed_kmh: int, summary: dict) -> list[BandCheck]:
    """The 8 band checks of one run's summary at 250 or 300 km/h."""
    return [BandCheck(speed_kmh, key, summary[key], lo, hi)
            for key, (lo, hi) in BANDS[speed_kmh].items()]


NUMERICAL_KEYS = ("run.dt_s", "catenary.element_size_m")
"""Scenario keys `validate_en50318` accepts as overrides (besides ``output.*``): numerical
settings, never the reference model's parameters (those are the standard's)."""


def validation_scenarios(speeds: Sequence[int] = (250, 300), overrides: Sequence[str] = (),
                         numerical_only: bool = False):
    """Load and check the scenarios of the given speeds, before anything runs.

    The settings must be at or finer than the validated ones (`pancat.health` grade
    "validated": dt <= 1 ms, h <= 0.5 m, the penalty period resolved as validated). With
    `numerical_only` (``pancat validate --set``) an override must also be a numerical
    setting (`NUMERICAL_KEYS` or ``output.*``); from Python a shorter line may be set to
    exercise the path at test size (its bands then do not apply).

    Returns:
        {speed: scenario}.

    Raises:
        InputError: an override of a model parameter, settings outside the validated
            range, or any other bad input.
    """
    from pancat.errors import InputError
    from pancat.prerun import check_scenario

    for item in overrides if numerical_only else ():
        key = item.partition("=")[0].strip()
        if key not in NUMERICAL_KEYS and not key.startswith("output."):
            raise InputError("--set", item, "the validation's model parameters are fixed by "
                             "EN 50318 (never tuned); only numerical settings may be set: "
                             f"{', '.join(NUMERICAL_KEYS)}, output.*")
    out = {}
    for v in speeds:
        if v not in BANDS:
            raise ValueError(f"EN 50318:2002 gives bands at 250 and 300 km/h, not {v}")
        scenario = load_scenario(f"en50318_{v}", list(overrides))
        health = check_scenario(scenario)
        for hi in health.items:
            if hi.grade != "validated":
                raise InputError("--set", hi.field, f"{hi.note}: outside the validated "
                                 "range; a validation runs at the validated settings or "
                                 "finer")
        out[v] = scenario
    return out


def validate_en50318(speeds: Sequence[int] = (250, 300), out_dir: str | Path | None = None,
                     overrides: Sequence[str] = (), progress=None) -> ValidationReport:
    """Run the packaged EN 50318 scenarios and check every quantity against its band.

    Args:
        speeds: 250 and/or 300 [km/h].
        out_dir: folder receiving one run folder per speed (``en50318_<v>``), or None.
        overrides: ``key=value`` scenario overrides (numerical settings only, at or finer
            than the validated ones, e.g. ``run.dt_s=5e-4``; `validation_scenarios`).
        progress: callable(fraction, simulated time) per run, or None.

    Raises:
        InputError: see `validation_scenarios`, before anything runs.
        KeyboardInterrupt: a run was interrupted (its partial results are kept).
    """
    from pancat.exit_codes import status_kind

    report = ValidationReport()
    for v, scenario in validation_scenarios(speeds, overrides).items():
        run_dir = None if out_dir is None else Path(out_dir) / f"en50318_{v}"
        result = run_scenario(scenario, out_dir=run_dir, progress=progress,
                              recorders=[ProvenanceRecorder(scenario)])
        if status_kind(result.summary) == "interrupted":
            raise KeyboardInterrupt
        report.summaries[v] = result.summary
        report.checks.extend(check_bands(v, result.summary))
    return report
