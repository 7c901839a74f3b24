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
"""

from __future__ import annotations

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


def main(argv=None) -> int:
    from ._kernels import cache_is_warm

    warm = cache_is_warm()
    if not warm:
        print(f"compiling the fit kernels (once, ~{EXPECTED_SECONDS} s on 2 cores) ...", flush=True)
    seconds = compile_kernels()
    if warm:
        print(f"fit kernels loaded from numba's cache in {seconds:.1f} s")
    else:
        print(f"fit kernels compiled and cached in {seconds:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
