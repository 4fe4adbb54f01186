"""Packaged studies: ``run_study("pombo2009", out_dir)``, ``run_study("imperfect_line", ...)``,
``run_study("curve", out_dir)``, ``run_study("overlap_curve", out_dir)``."""

from __future__ import annotations

from pathlib import Path

from pancat.errors import InputError

STUDIES = ("pombo2009", "imperfect_line", "curve", "overlap_curve")


def run_study(name: str, out_dir: str | Path, **kwargs):
    """Run a named study into `out_dir` (see `pancat.studies.pombo2009.run_pombo2009`).

    Raises:
        InputError: unknown study name.
    """
    if name not in STUDIES:
        raise InputError(name, None, f"unknown study (known: {', '.join(STUDIES)})")
    if name == "imperfect_line":
        from pancat.studies.imperfect_line import run_imperfect_line

        return run_imperfect_line(out_dir, **kwargs)
    if name == "overlap_curve":
        from pancat.studies.overlap_curve import run_overlap_curve

        return run_overlap_curve(out_dir, **kwargs)
    if name == "curve":
        from pancat.studies.curve import run_curve

        kwargs.pop("sway", None)
        return run_curve(out_dir, **kwargs)
    from pancat.studies.pombo2009 import run_pombo2009

    return run_pombo2009(out_dir, **kwargs)
