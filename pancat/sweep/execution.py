"""Running sweep cases on Dask (dask.distributed).

By default a `LocalCluster` of worker *processes* sized to the machine (one per usable
core), one thread each, with one BLAS/OpenMP thread per worker (``OMP_NUM_THREADS``,
``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS`` = 1 set in the workers' environment before
they start) and the cores per worker as the wind set-up's threads (``PANCAT_THREADS``,
`wind.threads`): a case is a serial time loop, so parallelism is across cases. With
``scheduler=ADDRESS`` the cases go to an existing cluster (its workers must be able to
import pancat); an unreachable address fails with `InputError` within `timeout_s`.
Without one, the environment variable ``DASK_SCHEDULER_ADDRESS`` (Dask's own convention)
names the scheduler (`scheduler_from_env`). From Python, `scheduler` may also be a
connected `distributed.Client` (used as it is, left open) or a cluster object — anything
with a ``scheduler_address``, e.g. a dask-jobqueue ``SLURMCluster`` or a dask-kubernetes
``KubeCluster`` (a client is connected to it and closed at the end; the cluster stays
up). The dashboard's address is logged (`pancat.log`, and printed by the CLI's sweep).

Each finished case's record is written by the client as soon as it arrives
(`store.write_case`, atomic), so an interrupted sweep (Ctrl-C, a killed client) keeps
every case finished until then. Dask reruns the tasks of a dead worker (also finished
ones whose result was still on it); a task that killed
``distributed.scheduler.allowed-failures`` + 1 workers is recorded as failed
(KilledWorker).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from pancat.errors import InputError
from pancat.sweep.cases import CaseRunner, lost_case_record
from pancat.sweep.spec import SweepCase

ONE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""Environment of local workers: one BLAS thread each (parallel across cases)."""


def worker_environment(n_workers: int) -> dict[str, str]:
    """Environment of `n_workers` local workers: one BLAS thread each (`ONE_THREAD_ENV`)
    and the cores per worker as the wind set-up's threads (`wind.threads`; a value the
    user set is kept)."""
    from wind.threads import THREADS_ENV

    per_worker = max(1, default_n_workers() // max(1, n_workers))
    return {**ONE_THREAD_ENV, THREADS_ENV: os.environ.get(THREADS_ENV) or str(per_worker)}


SCHEDULER_TIMEOUT_S = 10.0
"""Time allowed to reach an existing scheduler [s]."""


def default_n_workers() -> int:
    """Usable cores of this process (affinity-aware, `wind.threads.available_cores`)."""
    from wind.threads import available_cores

    return available_cores()


SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"
"""Environment variable naming the scheduler when none is given (Dask's convention)."""


def scheduler_from_env(scheduler: Any = None) -> Any:
    """`scheduler` if given, else ``$DASK_SCHEDULER_ADDRESS`` if set and not blank, else
    None (a local cluster)."""
    if scheduler is not None:
        return scheduler
    address = os.environ.get(SCHEDULER_ENV, "").strip()
    return address or None


def is_client(obj: Any) -> bool:
    """A connected `distributed.Client` (or anything used like one)."""
    return hasattr(obj, "submit") and hasattr(obj, "gather") and hasattr(obj, "scheduler_info")


def is_cluster(obj: Any) -> bool:
    """A Dask cluster object (LocalCluster, dask-jobqueue, dask-kubernetes ...)."""
    return not isinstance(obj, str) and hasattr(obj, "scheduler_address")


def dashboard_link(client: Any) -> str | None:
    """The Dask dashboard's address of `client`'s scheduler, or None."""
    try:
        link = client.dashboard_link
    except Exception:  # noqa: BLE001 - no dashboard (bokeh missing, disabled)
        return None
    return str(link) if link else None


def _announce(client: Any) -> None:
    from pancat.log import get_logger

    link = dashboard_link(client)
    if link is not None:
        get_logger(__name__).info("Dask dashboard at %s", link)
        client.pancat_dashboard = link


@contextmanager
def dask_client(scheduler: Any = None, n_workers: int | None = None,
                timeout_s: float = SCHEDULER_TIMEOUT_S, security: Any = None) -> Iterator[Any]:
    """A connected `distributed.Client` (local cluster, or `scheduler`), closed on exit.

    Args:
        scheduler: None (a local cluster), an address, a connected `Client` (yielded as
            it is and not closed) or a cluster object (a client is connected to it).
        security: a `distributed.Security` for a tls:// scheduler, or None (Dask's
            configuration; `pancat.sweep.security`).

    Raises:
        InputError: `scheduler` unreachable within `timeout_s`, or n_workers < 1.
    """
    import dask
    from distributed import Client, LocalCluster

    if is_client(scheduler):
        _announce(scheduler)
        yield scheduler
        return
    if is_cluster(scheduler):
        with Client(scheduler, timeout=timeout_s) as client:
            _announce(client)
            yield client
        return
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=timeout_s, security=security)
        except (OSError, ValueError, TimeoutError) as exc:
            raise InputError("--scheduler", scheduler, f"no Dask scheduler reachable within "
                                                       f"{timeout_s:g} s ({exc})") from None
        _announce(client)
        try:
            yield client
        finally:
            client.close()
        return
    n = default_n_workers() if n_workers is None else int(n_workers)
    if n < 1:
        raise InputError("--workers", None, f"must be >= 1, got {n_workers}")
    # dashboard_address ":0": a free port (the scheduler's HTTP server starts even without
    # a dashboard, and the default 8787 may belong to another cluster on the machine)
    # resources: one case slot per worker, so the scheduler keeps waiting cases to itself
    # instead of queueing them on a worker, where a case that kills its worker would take
    # innocent queued cases down with it (Dask counts them suspicious too)
    # no statistical profiler in the workers: every 10 ms it walks the running case's
    # stack under the GIL, and the co-simulation's per-step Python glue pays for it
    with dask.config.set({"distributed.worker.profile.enabled": False}), \
            LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                      dashboard_address=":0", silence_logs=logging.ERROR,
                      resources={CASE_SLOT: 1},
                      env=worker_environment(n)) as cluster, \
            Client(cluster) as client:
        client.pancat_case_slots = True  # its workers carry CASE_SLOT (run_cases uses it)
        _announce(client)
        yield client


CASE_SLOT = "pancat_case"
"""Worker resource of the local cluster: one running case per worker process."""


def run_cases(client, cases: Sequence[SweepCase], runner: CaseRunner,
              run_dirs: Sequence[str | None], on_record: Callable[[dict], None],
              key_prefix: str, groups: Sequence[Sequence[int]] | None = None,
              group_runner: Callable | None = None) -> None:
    """Submit `cases` and hand each record to `on_record` as it finishes.

    Args:
        client: a `distributed.Client`.
        cases: the cases to compute.
        runner: the case runner (picklable).
        run_dirs: each case's run folder (or None), same length as `cases`.
        on_record: called in the client for each record, in completion order.
        key_prefix: task key prefix (unique per sweep file, e.g. part of its hash).
        groups: indices into `cases` of each ensemble (`pancat.sweep.grouping`), one task
            per group returning its members' records (`grouping.execute_group`, which
            adds each record's ``compute_path``); None: one task per case.
        group_runner: the ensembles' runner (`grouping.execute_group`), or None.

    On an interruption (KeyboardInterrupt) the pending tasks are cancelled and the
    exception propagates; records handed over before are kept by the caller. A group
    lost with its worker records each member as lost.
    """
    from distributed import as_completed

    from pancat.sweep.grouping import execute_group

    slots = {CASE_SLOT: 1} if getattr(client, "pancat_case_slots", False) else None
    futures = {}
    for g in groups if groups is not None else [[i] for i in range(len(cases))]:
        members = [cases[i] for i in g]
        key = f"{key_prefix}-{members[0].case_id}" + (f"-n{len(g)}" if len(g) > 1 else "")
        fut = client.submit(execute_group, members, runner, [run_dirs[i] for i in g],
                            group_runner, pure=False, resources=slots, key=key)
        futures[fut.key] = (fut, members)
    try:
        done = as_completed([f for f, _ in futures.values()])
        for fut in done:
            recs = _records_of(fut, futures[fut.key][1])
            if recs is None or recs[0] is None:  # result lost with a worker: recomputed
                done.add(fut)
                continue
            for rec in recs:
                on_record(rec)
            fut.release()
    except BaseException:
        client.cancel([f for f, _ in futures.values()])
        raise


def _records_of(fut, members: Sequence[SweepCase]) -> list[dict] | None:
    """The records of a completed group task; None if it is pending again."""
    if fut.status == "finished":
        try:
            return fut.result()
        except Exception as exc:  # lost between completion and fetch
            if fut.status in ("pending", "lost"):
                return None
            return [lost_case_record(c, exc) for c in members]
    if fut.status in ("error", "cancelled"):
        records = [_record_of(fut, c) for c in members]
        done = [r for r in records if r is not None]
        return done if len(done) == len(records) else None  # else pending again
    return None


def _record_of(fut, case: SweepCase) -> dict | None:
    """The record of a completed future; None if it is pending again (result lost)."""
    if fut.status == "finished":
        try:
            return fut.result()
        except Exception as exc:  # lost between completion and fetch
            return None if fut.status in ("pending", "lost") else lost_case_record(case, exc)
    if fut.status == "error":  # e.g. KilledWorker: the case killed its workers
        return lost_case_record(case, fut.exception())
    if fut.status == "cancelled":
        return lost_case_record(case, RuntimeError("task cancelled by the cluster"))
    return None
