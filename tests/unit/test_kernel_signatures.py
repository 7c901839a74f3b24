"""Every fit reaches the compiled kernels with the same argument types, so numba
compiles (and caches) each kernel once, whatever N, T or the bounds are."""

from __future__ import annotations

import numpy as np
import pytest

from actiondecomp.gaussians.fit import check_c_bounds


@pytest.mark.parametrize("n", [1, 2, 6])
@pytest.mark.parametrize("bounds", [(-1.0, 1.0), (-1, 1), (np.array([-1.0]), 1.0), (None, None)])
def test_weight_bounds_are_writeable_contiguous_float_arrays(n, bounds):
    if bounds == (None, None):
        bounds = (-np.inf, np.inf)
    elif isinstance(bounds[0], np.ndarray):
        bounds = (np.full(n, -1.0), 1.0)
    lo, hi = check_c_bounds(bounds, n)
    for a in (lo, hi):
        # a read-only array (np.broadcast_to of one value to (1,) is one) is another numba type:
        # N = 1 would compile every kernel again
        assert a.flags.writeable and a.flags.c_contiguous and a.dtype == np.float64 and a.shape == (n,)


def test_a_read_only_series_reuses_the_compiled_row_loop():
    """pandas' to_numpy() gives read-only arrays; one reaching the kernels would be another
    signature of the compiled row loop (a compile of many seconds in each fresh process)."""
    import actiondecomp as ad
    from actiondecomp.gaussians import _kernels

    z = np.sin(np.linspace(0.0, 3.0, 40))
    fit = ad.fit_gaussians(z, 2, n_random_starts=2)
    before = set(_kernels._rows.signatures)
    z.flags.writeable = False
    again = ad.fit_gaussians(z, 2, n_random_starts=2)
    assert set(_kernels._rows.signatures) == before
    assert np.array_equal(fit.tau, again.tau) and np.array_equal(fit.c, again.c)


def test_every_kind_of_fit_runs_the_one_compiled_row_loop():
    """Pass 1, cohort passes, the atlas screen and fits from previous fits (the linear
    fits) all run `_rows` with one signature: a placeholder of another dtype or rank, or a
    Python float where an int goes, would compile (and cache) a second specialisation."""
    import actiondecomp as ad
    from actiondecomp.gaussians import _kernels

    zs = [np.sin(np.linspace(0.0, 3.0, 40)), np.cos(np.linspace(0.0, 2.0, 30))]
    fits = ad.fit_gaussians(zs, 2, n_random_starts=2, n_perturb=1, perturb_rounds=1, cohort_rounds=1)
    ad.fit_gaussians(zs, 2, previous=fits, cohort_rounds=0)
    ad.fit_gaussians(zs[:1], 1, None, strategy="single", jacobian="kaufman")
    ad.fit_gaussians(zs, 6, n_random_starts=3, swap_pairs="adjacent", groups=[0, 1], ftol=0, max_iter=3.0)
    assert len(_kernels._rows.signatures) == 1
