"""Compiled kernels: the numba decorator, its fallbacks and the choice of compute path.

Every per-step kernel of pancat is written as plain Python on arrays and compiled with
`njit`. What `njit` does depends on the installation, decided once per process:

- numba imports and a cache directory is writable: ``numba.njit(cache=True, nogil=True)``;
  a second process loads the compiled code from the cache instead of compiling again.
- numba imports but no cache directory is writable (read-only install, numba's
  "no locator available"): ``numba.njit(cache=False, nogil=True)``, one warning line on
  stderr; every process compiles again.
- numba is missing (or ``NUMBA_DISABLE_JIT`` is set): the plain Python function, one
  warning line; `kernel_path` then answers "reference", so nothing slow runs by accident.

`kernel_path(requested)` maps "auto" | "kernel" | "reference" to what runs. The
environment variable ``PANCAT_COMPUTE_PATH`` (same values) overrides "auto". A kernel that
fails to compile is reported with `kernel_failed`, which prints one warning line and makes
every later "auto" or "kernel" request answer "reference".
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any

PATHS = ("auto", "kernel", "reference")
ENV_VAR = "PANCAT_COMPUTE_PATH"

_warned: set[str] = set()
_failed: list[str] = []


def warn_once(key: str, message: str) -> None:
    """Print ``pancat: <message>`` as one line on stderr, once per process and key."""
    if key in _warned:
        return
    _warned.add(key)
    print(f"pancat: {message}", file=sys.stderr, flush=True)


try:
    import numba as _numba
    from numba.core import config as _numba_config
    NUMBA_AVAILABLE = not getattr(_numba_config, "DISABLE_JIT", False)
    if not NUMBA_AVAILABLE:
        warn_once("numba", "NUMBA_DISABLE_JIT is set: compiled kernels are off, using the "
                           "reference (LAPACK/BLAS) path")
except ImportError:  # pragma: no cover - exercised in a subprocess by the tests
    _numba = None  # type: ignore[assignment]
    NUMBA_AVAILABLE = False
    warn_once("numba", "numba is not installed: using the reference (LAPACK/BLAS) path")

_cache_ok = True


def njit(func: Callable[..., Any] | None = None, **options: Any) -> Any:
    """Compile ``func`` with numba (``cache=True, nogil=True`` unless given), see module doc.

    Usable bare (``@njit``) or with numba options (``@njit(boundscheck=False)``). Without
    numba it returns ``func`` unchanged.
    """
    if func is None:
        return lambda f: njit(f, **options)
    if _numba is None or not NUMBA_AVAILABLE:
        return func
    global _cache_ok
    options.setdefault("nogil", True)
    if _cache_ok and options.get("cache", True):
        try:
            return _numba.njit(cache=True, **{k: v for k, v in options.items() if k != "cache"})(
                func)
        except RuntimeError as exc:  # "cannot cache function ...: no locator available"
            if "locator" not in str(exc):
                raise
            _cache_ok = False
            warn_once("cache", "no writable numba cache directory (set NUMBA_CACHE_DIR): "
                               "kernels are compiled in every process")
    options["cache"] = False
    return _numba.njit(**options)(func)


def caching_enabled() -> bool:
    """True when compiled kernels are cached on disk (False: recompiled per process)."""
    return NUMBA_AVAILABLE and _cache_ok


def failed_kernels() -> list[str]:
    """Names of the kernels that fell back in this process (to the reference path, or a
    contact kernel to its Python form or the separate calls)."""
    return list(_failed)


def record_failure(name: str) -> None:
    """Record that kernel ``name`` fell back to its Python form (`failed_kernels`); the
    caller says so."""
    _failed.append(name)


def kernel_failed(name: str, error: BaseException) -> None:
    """Record that kernel ``name`` cannot run here: one warning line, "reference" from now."""
    _failed.append(name)
    first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
    warn_once("failed", f"compiled kernel {name} failed ({type(error).__name__}: {first[:120]}); "
                        "using the reference (LAPACK/BLAS) path")


def kernel_path(requested: str = "auto") -> str:
    """What runs for a requested path: "kernel" or "reference".

    Args:
        requested: "auto" (``PANCAT_COMPUTE_PATH`` if set, else "kernel" when numba
            works), "kernel" (falls back to "reference", with the warning already printed,
            when numba is missing or a kernel failed) or "reference".

    Raises:
        ValueError: an unknown path (in the argument or in ``PANCAT_COMPUTE_PATH``).
    """
    if requested not in PATHS:
        raise ValueError(f"path must be one of {PATHS}, got {requested!r}")
    if requested == "auto":
        env = os.environ.get(ENV_VAR, "auto").strip().lower() or "auto"
        if env not in PATHS:
            raise ValueError(f"environment variable {ENV_VAR} must be one of {PATHS}, "
                             f"got {env!r}")
        requested = env
    if requested == "reference":
        return "reference"
    return "kernel" if NUMBA_AVAILABLE and not _failed else "reference"


__all__ = ["NUMBA_AVAILABLE", "PATHS", "caching_enabled", "kernel_failed", "kernel_path",
           "njit", "warn_once"]
