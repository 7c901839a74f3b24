"""Processes that find numba's cache cold together compile the kernels once: the first
takes a lock beside the cache and compiles, the others wait, see the cache warm and
load it (actiondecomp.gaussians._cache.compile_under_lock)."""

from __future__ import annotations

import threading
import time

from actiondecomp.gaussians import _cache as warmup


def test_two_cold_starts_compile_once(tmp_path):
    # two threads open the lock file apart, so flock excludes them as it would two processes
    warm = threading.Event()
    compiled = []

    def compile_():
        compiled.append(threading.get_ident())
        time.sleep(0.3)  # long enough for the other thread to reach the lock
        warm.set()

    results = []
    lock = tmp_path / "cache" / warmup.LOCK_NAME
    threads = [threading.Thread(target=lambda: results.append(
        warmup.compile_under_lock(str(lock), warm.is_set, compile_))) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(compiled) == 1 and sorted(results) == [False, True]
    assert lock.exists()


def test_a_warm_cache_takes_no_lock(tmp_path):
    lock = tmp_path / "cache" / warmup.LOCK_NAME
    assert warmup.compile_under_lock(str(lock), lambda: True, lambda: 1 / 0) is False
    assert not lock.exists()


def test_without_a_lock_file_it_still_compiles(tmp_path):
    # a cache folder where no lock file can be made: compile unlocked, as numba would
    blocker = tmp_path / "file"
    blocker.write_text("")
    done = []
    assert warmup.compile_under_lock(str(blocker / warmup.LOCK_NAME), lambda: bool(done), lambda: done.append(1))
    assert done == [1]


def test_the_kernels_cache_is_where_numba_keeps_it():
    from actiondecomp.gaussians import _kernels

    assert {k.stats.cache_path for k in _kernels.ENTRY_POINTS} == {warmup.cache_path()} and warmup.cache_path()
