"""Where tasks run: in this process, a local process pool, or a Dask distributed cluster.

Each backend is a ``concurrent.futures.Executor`` plus the number of tasks to keep in flight
(``window``): the runner claims (``running``) only what a worker will start now.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
from contextlib import ExitStack
from dataclasses import dataclass

from csrom.campaign.workers import cpu_count, init_worker, numba_threads_per_worker
from fe_core.errors import InputError


class InlineExecutor(cf.Executor):
    """Runs each task at submission, in this process (``workers=0``: debugging and tests)."""

    def submit(self, fn, /, *args, **kwargs):
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # delivered through the future like a pool would
            fut.set_exception(exc)
        return fut


@dataclass(frozen=True)
class Backend:
    """An executor and how to use it.

    Attributes
    ----------
    executor : concurrent.futures.Executor
    window : int
        Tasks in flight at once.
    numba_threads : int or None or "auto"
        Sent with each task (``run_task`` sets it with ``numba.set_num_threads``).
    description : str
        For the log and the summary.
    """

    executor: cf.Executor
    window: int
    numba_threads: object
    description: str


def _check_workers(workers) -> None:
    ok = workers is None or (isinstance(workers, int) and not isinstance(workers, bool))
    if not ok or (workers is not None and workers < 0):
        raise InputError(
            "run_campaign", "workers", workers, "None (one per core), 0 (in-process) or an int >= 1"
        )


def _dask(stack: ExitStack, scheduler, workers) -> Backend:
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - a declared dependency
        raise InputError(
            "run_campaign", "scheduler", scheduler, "dask[distributed] installed"
        ) from None
    if isinstance(scheduler, Client):
        client = scheduler
    elif isinstance(scheduler, str) and "://" in scheduler:
        try:
            client = stack.enter_context(Client(scheduler, timeout="20s"))
        except (OSError, TimeoutError) as exc:
            raise InputError(
                "run_campaign",
                "scheduler",
                scheduler,
                f"the address of a running Dask scheduler, e.g. tcp://host:8786 ({exc})",
            ) from None
    else:
        raise InputError(
            "run_campaign",
            "scheduler",
            scheduler,
            "a Dask scheduler address such as tcp://host:8786 (or a distributed.Client)",
        )
    threads = max(1, sum(client.nthreads().values()))
    window = threads if workers in (None, 0) else min(workers, threads)
    ex = client.get_executor(pure=False)
    stack.callback(ex.shutdown, wait=False)
    return Backend(ex, window, "auto", f"dask {client.scheduler.address} ({threads} threads)")


def make_backend(stack: ExitStack, workers, scheduler, n_tasks: int) -> Backend:
    """The backend for ``workers`` / ``scheduler`` (closed with ``stack``).

    Parameters
    ----------
    stack : contextlib.ExitStack
        Owns the executor (and the Dask client it opened).
    workers : int or None
        Local processes (None: ``min(n_tasks, cores)``; 0: in this process). With a
        scheduler: at most this many tasks in flight.
    scheduler : str, distributed.Client or None
    n_tasks : int
        Tasks to run.
    """
    _check_workers(workers)
    if scheduler is not None:
        return _dask(stack, scheduler, workers)
    if workers == 0:
        return Backend(InlineExecutor(), 1, None, "in-process")
    cores = cpu_count()
    workers = max(1, min(n_tasks, cores)) if workers is None else workers
    nt = numba_threads_per_worker(workers, cores)
    ex = cf.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=init_worker,
        initargs=(nt,),
    )
    stack.callback(ex.shutdown, wait=True, cancel_futures=True)
    return Backend(ex, workers, nt, f"local pool of {workers} (numba threads {nt} each)")
