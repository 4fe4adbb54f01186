"""Validation against standards: ``run_validation("en50318", out_dir)``.

Writes ``validation.md`` (the band table) and ``validation.json`` (every check) next to
one run folder per case.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from pancat.errors import InputError

VALIDATIONS = ("en50318",)


def run_validation(name: str, out_dir: str | Path, quiet: bool = False,
                   overrides: Sequence[str] = ()):
    """Run a named validation into `out_dir`; returns its report (`.passed`, `.table()`).

    Raises:
        InputError: unknown validation name, a bad or non-numerical override, settings
            outside the validated range (`en50318.validation_scenarios`), before any run.
    """
    if name not in VALIDATIONS:
        raise InputError(name, None, f"unknown validation (known: {', '.join(VALIDATIONS)})")
    from pancat.results.summary import atomic_write_text, json_ready
    from pancat.runs import progress_bar
    from pancat.validation.en50318 import (
        ValidationReport,
        validate_en50318,
        validation_scenarios,
    )

    out = Path(out_dir)
    validation_scenarios((250, 300), overrides, numerical_only=True)  # before any run
    report: ValidationReport | None = None
    for v in (250, 300):
        with progress_bar(f"EN 50318 {v} km/h", 597.0 / (v / 3.6), quiet) as progress:
            part = validate_en50318((v,), out, overrides=overrides, progress=progress)
        if report is None:
            report = part
        else:
            report.checks.extend(part.checks)
            report.summaries.update(part.summaries)
    if report is None:  # pragma: no cover - the loop always runs
        raise RuntimeError("no validation speed")
    atomic_write_text(out / "validation.md",
                      "# EN 50318:2002 reference model\n\n" + report.table() + "\n")
    atomic_write_text(out / "validation.json",
                      json.dumps(json_ready(report.as_dict()), indent=2, allow_nan=False) + "\n")
    return report
