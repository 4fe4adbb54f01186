"""The wind's two components side by side: threads for the set-up's independent halves.

The along-wind (u) and vertical (w) components of a field, and of the series a moving
point meets in it, come from two random streams of their own (`wind.field`,
`wind.moving_point`) and share nothing while they are made: each can be made in a thread
of its own. The compiled kernels that make them (`wind._kernels`, `wind._pcg64`) and
SciPy's FFT release the GIL, so on a machine with a free core the two halves overlap
(Pombo (d)'s moving point: 0.35 s in one thread, about 0.2 s in two). The numbers are
the same bits whatever the count: each half writes its own arrays from its own stream.

How many threads: the environment variable ``PANCAT_THREADS`` (an integer >= 1) if set,
else the cores this process may run on (`os.sched_getaffinity`), at most two. A sweep
sets it in its workers to the cores per worker (`pancat.sweep.runner`), so that two
workers on two cores do not run four threads.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

THREADS_ENV = "PANCAT_THREADS"
"""Environment variable: threads the wind's set-up may use (integer >= 1)."""

T = TypeVar("T")
R = TypeVar("R")

_warned: set[str] = set()


def available_cores() -> int:
    """Cores this process may run on (its affinity mask where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - no affinity on this OS
        return max(1, os.cpu_count() or 1)


def component_threads() -> int:
    """Threads for the two components: ``PANCAT_THREADS`` or the available cores, in
    [1, 2]. A value that is not an integer >= 1 is reported once on stderr and ignored."""
    value = os.environ.get(THREADS_ENV, "").strip()
    if value:
        try:
            n = int(value)
            if n < 1:
                raise ValueError
            return min(n, 2)
        except ValueError:
            if value not in _warned:
                _warned.add(value)
                print(f"wind: {THREADS_ENV}={value!r} is not an integer >= 1; ignored",
                      file=sys.stderr)
    return min(available_cores(), 2)


def map_components(fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
    """[fn(item) for item in items], the items in threads of their own when
    `component_threads` allows (results in order; the first exception is raised)."""
    threads = min(len(items), component_threads())
    if threads < 2:
        return [fn(item) for item in items]
    with ThreadPoolExecutor(max_workers=threads,
                            thread_name_prefix="wind-component") as pool:
        return list(pool.map(fn, items))
