"""Which code made a result: `code_identity()` (version, git commit, dirty flag, source hash).

The version number alone does not change when the code does, so a result's identity
also holds a hash of the package's own sources (every ``.py`` file of ``pancat`` and
``wind``, the shipped MJCF models, catenary, scenario and coefficient files), and, when
the package runs from a git checkout, the commit and whether the tree differs from it.
The sweep's resume check compares it (`pancat.sweep.spec`); traceable outputs carry it.

    >>> from pancat.provenance import code_identity
    >>> code_identity()["version"]
    '0.1.0'

The identity is computed once per process (about 10–30 ms: one ``git`` call and the
hash of about 200 small files) and cached.
"""

from __future__ import annotations

import functools
import hashlib
import subprocess
from pathlib import Path
from typing import Any

from pancat import __version__

_PKG = Path(__file__).resolve().parent
_SOURCE_SUFFIXES = (".py", ".toml", ".xml", ".json", ".csv", ".DAT")


def source_roots() -> list[Path]:
    """Folders whose files make up the code: ``pancat``, ``wind`` and the MJCF models."""
    roots = [_PKG, _PKG.parent / "wind"]
    models = _PKG / "_models" if (_PKG / "_models").is_dir() else _PKG.parent / "models"
    roots.append(models)
    return [r for r in roots if r.is_dir()]


def source_sha256() -> str:
    """sha256 over the relative paths and bytes of every source file (hex)."""
    h = hashlib.sha256()
    for root in source_roots():
        files = sorted(p for p in root.rglob("*")
                       if p.is_file() and p.suffix in _SOURCE_SUFFIXES
                       and "__pycache__" not in p.parts)
        for p in files:
            h.update(f"{root.name}/{p.relative_to(root).as_posix()}\0".encode())
            h.update(hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(_PKG.parent), *args], capture_output=True,
                             text=True, timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def git_state() -> tuple[str | None, bool | None]:
    """(commit, dirty) of the checkout holding the package, or (None, None) outside git.

    Dirty means a tracked or untracked file under the source roots differs from the
    commit (``git status --porcelain``).
    """
    top = _git("rev-parse", "--show-toplevel")
    if top is None or Path(top).resolve() != _PKG.parent:
        return None, None  # not our checkout (e.g. an installed copy inside another repo)
    commit = _git("rev-parse", "HEAD")
    paths = [str(r.relative_to(_PKG.parent)) for r in source_roots()]
    status = _git("status", "--porcelain", "--", *paths)
    return commit, (None if status is None else bool(status))


@functools.cache
def code_identity() -> dict[str, Any]:
    """The code's identity (cached per process).

    Returns:
        {"version": package version, "git_commit": hex or None, "git_dirty": bool or
        None (None outside a git checkout), "source_sha256": hash of the sources}.
    """
    commit, dirty = git_state()
    return {"version": __version__, "git_commit": commit, "git_dirty": dirty,
            "source_sha256": source_sha256()}


def describe(identity: dict[str, Any]) -> str:
    """Short text of an identity, e.g. ``0.1.0 (f8c596e, dirty)`` or ``0.1.0 (src 3fa2…)``."""
    if identity.get("git_commit"):
        dirty = ", dirty" if identity.get("git_dirty") else ""
        return f"{identity['version']} ({identity['git_commit'][:7]}{dirty})"
    return f"{identity.get('version')} (sources {str(identity.get('source_sha256'))[:8]})"


# ------------------------------------------------------------------ what made a run
PROVENANCE_KEY = "provenance"
"""Key of the provenance block in ``summary.json``, a sweep record and the Parquet
schema metadata (``pancat.provenance``)."""
_LIBRARIES = ("numpy", "scipy", "mujoco", "numba", "pyarrow", "dask")
_command_line: list[str] | None = None


def set_command_line(argv: list[str] | None) -> None:
    """Record the command that runs in this process (the CLI calls it with its argv)."""
    global _command_line
    _command_line = None if argv is None else ["pancat", *argv]


def command_line() -> list[str]:
    """The ``pancat ...`` command of this process, or ``sys.argv`` for a script."""
    import sys

    return list(_command_line) if _command_line is not None else list(sys.argv)


@functools.cache
def environment() -> dict[str, str | None]:
    """Versions of Python and the libraries that compute a run (None: not installed)."""
    import importlib.metadata
    import platform

    out: dict[str, str | None] = {"python": platform.python_version(),
                                  "platform": platform.platform()}
    for name in _LIBRARIES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    return out


def resolved_scenario(scenario: object) -> dict[str, Any]:
    """The scenario as a plain mapping with every default filled in (JSON-ready).

    Loading it back with `pancat.strict.from_mapping` (`scenario_from_record`) gives an
    equal `Scenario`. ``source`` is made absolute, so the record does not depend on the
    working directory.
    """
    import dataclasses

    data: dict[str, Any] = _plain(dataclasses.asdict(scenario))  # type: ignore[call-overload]
    if data.get("source"):
        data["source"] = str(Path(data["source"]).resolve())
    return data


def scenario_from_record(data: dict[str, Any], source: str | None = None) -> Any:
    """The `Scenario` of a `resolved_scenario` record (strictly loaded again).

    Keys whose value is None are left out (None is each such field's default, and the
    file format has no null), so the loader fills them in as it did for the run.

    Raises:
        InputError: the record no longer loads (naming `source` and the dotted field).
    """
    from pancat.config import Scenario
    from pancat.strict import from_mapping

    clean = _without_none(data)
    return from_mapping(Scenario, clean, source=clean.get("source") or source)


def _without_none(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _without_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_without_none(v) for v in value]
    return value


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def scenario_input_files(scenario: object) -> list[tuple[str, Path]]:
    """The files a scenario reaches: (role, path) of its file, catenary file, pantograph
    MJCF files and, with wind on the pantograph, its force files.

    Raises:
        InputError: a named file that does not exist.
    """
    from pancat.pantograph.loading import resolve_model_path
    from pancat.prerun import force_files_folder
    from pancat.resources import data_dir, resolve_named_file
    from wind.force_files import TABLE4_FILES

    sc: Any = scenario
    files = [("scenario", Path(sc.source))] if sc.source else []
    files.append(("catenary", resolve_named_file(sc.catenary.name, data_dir("catenaries"),
                                                 ".toml", "catenary")))
    files += [("pantograph model", resolve_model_path(p.model)) for p in sc.pantographs]
    if sc.wind.on_pantograph and sc.wind.force_files is not None:
        folder = force_files_folder(sc)
        files += [("force file", folder / n) for n in TABLE4_FILES.values()
                  if (folder / n).is_file()]
    return files


def file_sha256(path: Path) -> str:
    """sha256 of a file's bytes (hex)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def default_wind_synthesis_s(scenario: object) -> float | None:
    """Length [s] of the wind field a run of `scenario` synthesises by itself (the run's
    duration plus the wind coupling's margin), or None without generated wind."""
    sc: Any = scenario
    if not sc.wind.any_on or (sc.wind.force_files is not None and not sc.wind.on_catenary):
        return None
    from pancat.coupling.wind_coupling import DURATION_MARGIN_S, run_duration_s

    return float(run_duration_s(sc) + DURATION_MARGIN_S)


def _synthesis_samples(scenario: Any, duration_s: float | None) -> int | None:
    """FFT length of the wind synthesis of `duration_s` [s] (`wind.field.synthesis_length`)."""
    if duration_s is None:
        return None
    from pancat.coupling.wind_coupling import wind_params
    from wind.field import synthesis_length

    return synthesis_length(wind_params(scenario.wind, scenario.source), duration_s)


def run_provenance(scenario: object, wind_synthesis_s: float | None = None,
                   compute_path: str | None = None) -> dict[str, Any]:
    """How a run was made: the block ``summary["provenance"]`` (JSON-ready).

    Args:
        scenario: the `Scenario` as run (after ``--set``), or None when unknown.
        wind_synthesis_s: length [s] of the wind field the run's field was cut from (a
            sweep shares one long field among train speeds), or None for the run's own
            (`default_wind_synthesis_s`).
        compute_path: "kernel" or "reference" when known (the loop fills it in).

    Returns:
        {"scenario": resolved scenario (`resolved_scenario`) or None, "seeds": {"wind",
        "imperfections"}, "wind_synthesis_s": [s] or None, "wind_synthesis_samples": its
        FFT length [-] or None, "compute_path", "code":
        `code_identity()`, "environment": `environment()`, "command_line": `command_line()`,
        "working_directory", "inputs": {"<role>: <path>": sha256}}.
    """
    import os

    sc: Any = scenario
    out: dict[str, Any] = {"scenario": None, "seeds": {}, "wind_synthesis_s": None,
                           "wind_synthesis_samples": None,
                           "compute_path": compute_path, "code": dict(code_identity()),
                           "environment": dict(environment()),
                           "command_line": command_line(), "working_directory": os.getcwd(),
                           "inputs": {}}
    if sc is None:
        return out
    out["scenario"] = resolved_scenario(sc)
    imp = getattr(sc, "imperfections", None)
    out["seeds"] = {"wind": sc.wind.seed if sc.wind.any_on else None,
                    "imperfections": getattr(imp, "seed", None)}
    out["wind_synthesis_s"] = (default_wind_synthesis_s(sc) if wind_synthesis_s is None
                               else float(wind_synthesis_s))
    out["wind_synthesis_samples"] = _synthesis_samples(sc, out["wind_synthesis_s"])
    try:
        out["inputs"] = {f"{role}: {p.resolve()}": file_sha256(p)
                         for role, p in scenario_input_files(sc)}
    except (OSError, ValueError):  # a file gone since the run was checked: no hash
        out["inputs"] = {}
    return out
