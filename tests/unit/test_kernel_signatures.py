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


def test_linearise_on_a_read_only_series_reuses_the_compiled_kernel():
    """pandas' to_numpy() gives read-only arrays; one would be another signature of the
    compiled linear step (a compile of several seconds in each fresh process)."""
    from actiondecomp.gaussians import _kernels
    from actiondecomp.gaussians.fit import linearise

    z = np.sin(np.linspace(0.0, 3.0, 40))
    linearise(z, [0.3, 0.7])
    before = set(_kernels.evaluate.signatures)
    z.flags.writeable = False
    r = linearise(z, [0.3, 0.7])[1]
    assert set(_kernels.evaluate.signatures) == before
    assert np.allclose(r, linearise(z.copy(), [0.3, 0.7])[1])
