"""Common output of the benchmarks: a ``--json PATH`` option and the JSON it writes.

A benchmark builds its rows and calls `write_report`; ``docs/gen_pages.py`` renders every
``docs/data/benchmarks/*.json`` into the "Measured benchmarks" page, so the numbers in the
documentation are the numbers a run printed, with the machine they were measured on.

    from _report import add_json_option, write_report
    parser = add_json_option(argparse.ArgumentParser())
    args = parser.parse_args()
    write_report(args.json, "bench_x", "what it measures", [
        {"case": "step", "value": 12.0, "unit": "us/step", "target": "<= 30"}])

Rows are dicts with at least ``case``, ``value`` and ``unit``; ``target`` and ``note`` are
optional. Run a benchmark from the repository root (``python benchmarks/bench_x.py``) so
that ``benchmarks/`` is on the path.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

REQUIRED_KEYS = ("case", "value", "unit")

ROOT = Path(__file__).resolve().parents[1]
"""The repository the benchmarks belong to."""
BASE_COMMIT = "f8c596e"
"""The code before the performance issue: what the speed-ups are measured against."""


def commit_tree(commit: str = BASE_COMMIT, tree: Path | None = None) -> Path:
    """A checkout of `commit`: a detached ``git worktree`` at `tree` (default
    build/ab_<commit>), made the first time.

    Raises:
        RuntimeError: git could not make it (not a clone, or the commit is missing).
    """
    tree = ROOT / "build" / f"ab_{commit}" if tree is None else tree
    if not (tree / "pancat" / "simulation.py").is_file():
        done = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach",
                               str(tree), commit], capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"no checkout of {commit} at {tree}: {done.stderr.strip()}")
    return tree


def child_env(tree: Path) -> dict[str, str]:
    """Environment of a benchmark's child process running the code of `tree`: that tree
    first on the path, one BLAS/OpenMP thread, no plot windows, the default compute path."""
    env = {**os.environ, "PYTHONPATH": str(tree), "OMP_NUM_THREADS": "1",
           "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    env.pop("PANCAT_COMPUTE_PATH", None)
    return env


def add_json_option(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add ``--json PATH`` (write the measured rows there as well as printing them)."""
    parser.add_argument("--json", type=Path, default=None, metavar="PATH",
                        help="also write the results as JSON (docs/data/benchmarks/<name>.json)")
    return parser


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def _commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, check=True, cwd=Path(__file__).parent)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True,
                               cwd=Path(__file__).parent).stdout.strip()
        return out.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return None


def machine() -> dict[str, Any]:
    """What the numbers were measured on: CPU count, Python and library versions, threads."""
    return {
        "cpus": os.cpu_count(),
        "processor": platform.processor() or platform.machine(),
        "python": platform.python_version(),
        "numpy": _version("numpy"), "scipy": _version("scipy"),
        "mujoco": _version("mujoco"), "numba": _version("numba"),
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
        "openblas_num_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
        "commit": _commit(),
    }


def write_report(path: str | Path | None, name: str, title: str,
                 rows: Sequence[dict[str, Any]], notes: str = "") -> dict[str, Any]:
    """Check the rows and write ``{name, title, notes, measured_utc, machine, command, rows}``.

    Args:
        path: JSON file to write, or None (nothing written; the report is still returned).
        name: benchmark name (the script's stem, e.g. ``"bench_pantograph"``).
        title: one line saying what is measured.
        rows: dicts with ``case`` (str), ``value`` (number), ``unit`` (str) and optionally
            ``target`` and ``note`` (str).
        notes: free text (how it was measured, what the target means).

    Raises:
        ValueError: a row without ``case``, ``value`` or ``unit``.
    """
    for row in rows:
        missing = [k for k in REQUIRED_KEYS if k not in row]
        if missing:
            raise ValueError(f"{name}: benchmark row {row!r} lacks {', '.join(missing)}")
    report = {"name": name, "title": title, "notes": notes,
              "measured_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
              "machine": machine(), "command": " ".join([Path(sys.argv[0]).name,
                                                         *sys.argv[1:]]),
              "rows": [dict(r) for r in rows]}
    if path is not None:
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(report, indent=2) + "\n")
    return report
