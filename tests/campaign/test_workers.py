"""Worker thread set-up when the parent's main module already imported numba (spawn re-imports
it): the variable numba has read must not change; the thread count is limited instead."""

import os

import numba

from csrom.campaign.workers import init_worker


def test_init_worker_after_numba_import_limits_threads_without_touching_its_variable():
    saved = dict(os.environ)
    before_env = os.environ.get("NUMBA_NUM_THREADS")
    before = numba.get_num_threads()
    try:
        init_worker(1)
        assert os.environ.get("NUMBA_NUM_THREADS") == before_env
        assert numba.get_num_threads() == 1
        assert os.environ["OMP_NUM_THREADS"] == "1"
    finally:
        numba.set_num_threads(before)
        os.environ.clear()
        os.environ.update(saved)
