"""The wind's set-up in two threads (u and w side by side) gives the very bits of one."""

from __future__ import annotations

import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import wind.threads as wt
from pancat.sweep.execution import worker_environment
from wind.field import generate_field, sections_along_line
from wind.moving_point import moving_point_series
from wind.params import WindParams

V = 300 / 3.6  # [m/s]


def _make(seed: int):
    x = sections_along_line(0.0, 240.0, 5.0)
    field = generate_field(WindParams(seed=seed, time_step_s=0.01, frequency_step_hz=0.02),
                           x, 2.5)
    t = np.arange(0.0, 2.4, 0.001)
    return field, moving_point_series(field, 3.0, V, t, probe=1)


def test_two_threads_give_the_bits_of_one(monkeypatch):
    seen: set[str] = set()
    real = wt.map_components

    def spy(fn, items):
        def named(item):
            seen.add(threading.current_thread().name)
            return fn(item)
        return real(named, items)

    monkeypatch.setattr("wind.field.map_components", spy)
    monkeypatch.setattr("wind.moving_point.map_components", spy)
    monkeypatch.setenv(wt.THREADS_ENV, "1")
    f1, (u1, w1) = _make(11)
    assert seen == {threading.current_thread().name}  # one thread: the caller's
    seen.clear()
    monkeypatch.setenv(wt.THREADS_ENV, "2")
    f2, (u2, w2) = _make(11)
    assert len(seen) == 2 and threading.current_thread().name not in seen
    for a, b in ((f1.u_ms, f2.u_ms), (f1.w_ms, f2.w_ms), (u1, u2), (w1, w2),
                 (f1.amplitudes["u"], f2.amplitudes["u"]),
                 (f1.amplitudes["w"], f2.amplitudes["w"])):
        assert np.array_equal(a, b)
    _, (u3, _) = _make(12)  # and another seed is another realisation
    assert not np.array_equal(u1, u3)


def test_thread_count_from_the_environment(monkeypatch, capsys):
    monkeypatch.setenv(wt.THREADS_ENV, "1")
    assert wt.component_threads() == 1
    monkeypatch.setenv(wt.THREADS_ENV, "8")
    assert wt.component_threads() == 2  # two components: two threads at most
    monkeypatch.delenv(wt.THREADS_ENV)
    assert wt.component_threads() == min(2, wt.available_cores())
    for bad in ("0", "two"):
        monkeypatch.setenv(wt.THREADS_ENV, bad)
        assert wt.component_threads() == min(2, wt.available_cores())
        wt.component_threads()  # reported once
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and wt.THREADS_ENV in err[0] and repr(bad) in err[0]


def test_an_error_in_a_component_thread_reaches_the_caller(monkeypatch):
    monkeypatch.setenv(wt.THREADS_ENV, "2")

    def fn(k):
        if k == 1:
            raise ValueError("component w failed")
        return k

    with pytest.raises(ValueError, match="component w failed"):
        wt.map_components(fn, (0, 1))


def test_sweep_workers_share_the_cores(monkeypatch):
    monkeypatch.delenv(wt.THREADS_ENV, raising=False)
    cores = wt.available_cores()
    env = worker_environment(1)
    assert env[wt.THREADS_ENV] == str(cores) and env["OMP_NUM_THREADS"] == "1"
    assert worker_environment(cores)[wt.THREADS_ENV] == "1"
    assert worker_environment(4 * cores)[wt.THREADS_ENV] == "1"
    monkeypatch.setenv(wt.THREADS_ENV, "1")  # the user's choice is kept
    assert worker_environment(1)[wt.THREADS_ENV] == "1"


def test_a_local_sweeps_workers_run_with_their_share_of_the_cores(tmp_path, monkeypatch):
    from pancat.resources import scenarios_dir
    from pancat.sweep import run_sweep
    from tests.sweep_runners import threads_runner

    monkeypatch.delenv(wt.THREADS_ENV, raising=False)
    res = run_sweep(scenarios_dir() / "sweeps" / "two_span_demo.toml", tmp_path / "out",
                    n_workers=2, progress=False, runner=threads_runner)
    seen = {r["summary"]["pancat_threads"] for r in res.records.values()}
    assert seen == {str(max(1, wt.available_cores() // 2))}
    assert wt.THREADS_ENV not in os.environ  # the client's own is untouched


def test_a_kernel_called_first_by_two_threads_is_compiled_once(monkeypatch):
    """The components' threads may call a wind kernel for the first time together: one
    compiles (or loads) it, the other waits for it and runs the same code."""
    from wind import _kernels

    if not _kernels.NUMBA_AVAILABLE:
        pytest.skip("numba not available")
    kernel = _kernels._Kernel(lambda a: a + 1)
    made, started = [], threading.Barrier(2)

    def slow_compile():
        made.append(threading.current_thread().name)
        time.sleep(0.2)  # both threads are in __call__ by now
        return kernel.py_func

    monkeypatch.setattr(kernel, "_compile", slow_compile)

    def call(k):
        started.wait()
        return kernel(k)

    with ThreadPoolExecutor(2) as pool:
        assert list(pool.map(call, (1, 2))) == [2, 3]
    assert len(made) == 1
