"""Compile the fit kernels once, ahead of the first fit, and say so.

    python -m actiondecomp.gaussians.warmup

numba compiles `actiondecomp.gaussians._kernels` on first use and caches the
machine code beside the module (``src/actiondecomp/gaussians/__pycache__``, or
numba's own cache folder when that is not writable, or ``NUMBA_CACHE_DIR``);
every later process, workflow jobs included, loads it from there in well under
a second. This module runs one tiny fit through every kind of row loop the
library's fits use (pass 1, a cohort pass, a pass from previous fits, the bare
local solver, the linear fits: all one compiled function, `_kernels._rows`), so
that the compilation happens at set-up (``make``) with a one-line message instead
of inside the first fit or the first workflow job.
Warm, it only loads the cache. The kernels' signatures do not depend on N, T,
the options or the data, so these fits cover every later call.

A fit that finds the cache cold compiles the kernels through `compile_once`,
under a lock file beside the cache: processes that start cold together (a
workflow's first jobs, a cluster's array of jobs) compile once, and the others
wait and load the cache instead of each compiling for themselves.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time

# measured on the 2-core development machine (benchmarks/results/time_to_result.md)
EXPECTED_SECONDS = 20  # 17-22 s in a fresh process on an idle machine (benchmarks/results/time_to_result.md, "One compiled row loop")


def compile_kernels() -> float:
    """Run one tiny fit through each kind of row loop; returns the seconds it took."""
    import numpy as np

    from .fit import fit_gaussians, linear_residuals, polish_starts

    t0 = time.perf_counter()
    zs = [np.sin(np.linspace(0.0, 3.0, 40)), np.cos(np.linspace(0.0, 2.0, 30))]
    fits = fit_gaussians(zs, 2, n_random_starts=2, n_perturb=1, perturb_rounds=1, cohort_rounds=1)  # pass 1, pool
    fit_gaussians(zs, 2, previous=fits, cohort_rounds=0)  # from previous fits
    polish_starts(zs[0], [[0.3, 0.7]])
    linear_residuals(zs[0], [[0.3, 0.7]])
    return time.perf_counter() - t0


LOCK_NAME = "actiondecomp-kernels.lock"  # in numba's cache folder of the kernels

_checked = False  # compile_once has run in this process


@contextlib.contextmanager
def _exclusive(path):
    """An exclusive lock on the file `path` (created if missing), held while the block
    runs; without one (no fcntl, a read-only folder, a file system without locks) the
    block runs unlocked: each process then compiles as numba would on its own."""
    try:
        import fcntl

        os.makedirs(os.path.dirname(path), exist_ok=True)
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except (ImportError, OSError):
        yield
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:
            pass
        yield
    finally:
        os.close(fd)  # releases the lock


def compile_under_lock(lock_path, is_warm, compile_) -> bool:
    """compile_() unless is_warm(), checked again once the lock on lock_path is held
    (another process may have compiled while this one waited). True if it compiled."""
    if is_warm():
        return False
    with _exclusive(lock_path):
        if is_warm():
            return False
        compile_()
        return True


def compile_once(announce: bool = True) -> bool:
    """Compile the kernels into numba's cache if it is cold, once per cache however many
    processes start together (`compile_under_lock`); a no-op after the first call in a
    process. announce: say so on stderr before compiling. True if this process compiled."""
    global _checked
    if _checked:
        return False
    _checked = True  # before compiling: compile_kernels' own fits come back here
    from . import _kernels

    def compile_():
        if announce:
            print(f"actiondecomp: compiling the fit kernels (once, ~{EXPECTED_SECONDS} s on 2 cores) ...",
                  file=sys.stderr, flush=True)
        compile_kernels()

    return compile_under_lock(os.path.join(_kernels.cache_path(), LOCK_NAME), _kernels.cache_is_warm, compile_)


def main(argv=None) -> int:
    from ._kernels import cache_is_warm

    cold = not cache_is_warm()
    if cold:
        print(f"compiling the fit kernels (once, ~{EXPECTED_SECONDS} s on 2 cores) ...", flush=True)
    t0 = time.perf_counter()
    compiled = compile_once(announce=False)
    compile_kernels()  # loads every kind from the cache (compiled by now, here or by another process)
    seconds = time.perf_counter() - t0
    if compiled:
        print(f"fit kernels compiled and cached in {seconds:.0f} s")
    elif cold:
        print(f"fit kernels compiled by another process, loaded in {seconds:.1f} s")
    else:
        print(f"fit kernels loaded from numba's cache in {seconds:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
