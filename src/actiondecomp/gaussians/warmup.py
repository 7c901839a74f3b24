"""Compile the fit kernels once, ahead of the first fit, and say so.

    python -m actiondecomp.gaussians.warmup

numba compiles `actiondecomp.gaussians._kernels` on first use and caches the
machine code beside the module (``src/actiondecomp/gaussians/__pycache__``, or
numba's own cache folder when that is not writable, or ``NUMBA_CACHE_DIR``);
every later process, workflow jobs included, loads it from there in well under
a second. This module runs tiny fits through every kind of row loop the
library's fits use (pass 1, a cohort pass, a pass from previous fits and its
linear fits: all one compiled function, `_kernels._rows`), so that the
compilation happens at set-up (``make``) with a one-line message instead of
inside the first fit or the first workflow job.
Warm, it only loads the cache. The kernel's signature does not depend on N, T,
the options or the data (its arguments are records of fixed field types), so
these fits cover every later call.

A fit that finds the cache cold compiles the kernels itself, under a lock file
beside the cache (`actiondecomp.gaussians._cache`): processes that start cold together (a
workflow's first jobs, a cluster's array of jobs) compile once, and the others
wait and load the cache instead of each compiling for themselves.
"""

from __future__ import annotations

import sys
import time

from ._cache import EXPECTED_SECONDS, cache_is_warm, compile_once


def compile_kernels() -> float:
    """Run tiny fits through each kind of row loop; returns the seconds they took."""
    from .fit import run_every_kernel

    t0 = time.perf_counter()
    run_every_kernel()
    return time.perf_counter() - t0


def main(argv=None) -> int:
    from .fit import run_every_kernel

    cold = not cache_is_warm()
    if cold:
        print(f"compiling the fit kernels (once, ~{EXPECTED_SECONDS} s on 2 cores) ...", flush=True)
    t0 = time.perf_counter()
    compiled = compile_once(run_every_kernel, announce=False)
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
