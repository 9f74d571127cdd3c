"""Worker processes of the local pool: threads per worker, set before numba and numpy load.

Each of ``w`` worker processes on a ``c``-core machine gets ``NUMBA_NUM_THREADS = max(1, c // w)``
and single-threaded BLAS / OpenMP (``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``,
``MKL_NUM_THREADS`` = 1): the FE kernels are numba code, and nested BLAS threads only
oversubscribe the cores. This module imports nothing heavy: the pool's ``spawn`` workers import
it (and ``csrom.campaign``) before anything else.
"""

from __future__ import annotations

import os
import sys

BLAS_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def cpu_count() -> int:
    """Cores this process may use (affinity-aware where the platform tells)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - macOS, Windows
        return max(1, os.cpu_count() or 1)


def numba_threads_per_worker(workers: int, cores: int | None = None) -> int:
    """``max(1, cores // workers)``."""
    cores = cpu_count() if cores is None else cores
    return max(1, cores // max(1, workers))


def thread_env(numba_threads: int) -> dict:
    """Environment variables of a worker with ``numba_threads`` numba threads."""
    env = {v: "1" for v in BLAS_VARS}
    env["NUMBA_NUM_THREADS"] = str(int(numba_threads))
    return env


def init_worker(numba_threads: int) -> None:
    """Pool initializer: set the thread variables (before numba / numpy are imported).

    A spawned worker first imports the parent's main module; when that already imported numba
    (a user script importing csrom at the top), numba has read ``NUMBA_NUM_THREADS`` and changing
    it now would break its configuration: the worker then keeps the variable and limits its
    threads with ``numba.set_num_threads`` instead.
    """
    env = thread_env(numba_threads)
    if "numba" in sys.modules:
        env.pop("NUMBA_NUM_THREADS")
        os.environ.update(env)
        import numba

        numba.set_num_threads(max(1, min(int(numba_threads), numba.config.NUMBA_NUM_THREADS)))
    else:
        os.environ.update(env)
