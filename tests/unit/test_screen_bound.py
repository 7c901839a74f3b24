"""The linear screens' lower bound (`_kernels._linear_bound`): a row is skipped only when
its bound exceeds the keep-th lowest cost found, so the bound must never exceed the
bounded least-squares cost at that row, whatever the conditioning, scale or box, and it
must be close to the cost where the box does not bind (else it prunes nothing)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import lsq_linear

import actiondecomp as ad
from actiondecomp.gaussians import _kernels, gaussian_widths


def bound_and_cost(z, tau, lo, hi):
    """The kernel's bound (its Python code; only its substitution compiles) and the lower of the
    screen's own linear-fit cost and scipy's bounded least-squares cost, both on the
    0.5 SSR scale, at means tau."""
    T, N = z.size, tau.size
    sigma = np.asarray(gaussian_widths(T, N), float)
    phi, dphi = np.empty((N, T)), np.empty((N, T))
    _kernels._basis.py_func(tau, T, sigma, N, phi, dphi)
    A = phi @ phi.T
    L, idx = np.zeros((N, N)), np.zeros(N, np.int64)
    _kernels._chol_factor_free.py_func(A, np.ones(N, np.bool_), N, L, idx)
    work = _kernels.make_work.py_func(T, N)
    bound = _kernels._linear_bound.py_func(z, float(z @ z), T, N, phi, A, L, lo, hi, work)
    # the cost the screen computes (and ranks by), and scipy's of the exact bounded optimum
    w = _kernels.make_work(T, N)
    own = _kernels.evaluate(z, T, N, sigma, tau, lo, hi, False, False, True, w.now, w)
    fit = lsq_linear(phi.T, z, bounds=(lo, hi), method="bvls", tol=1e-14)
    return bound, min(own, 0.5 * float(np.sum((z - phi.T @ fit.x) ** 2))), fit.x


CASES = {
    "spread means, jump-like series": (80, 6, lambda rng: rng.uniform(0, 1, 6), 1.0),
    "near-equal means (ill-conditioned Gram)": (80, 6, lambda rng: 0.5 + rng.uniform(-1e-7, 1e-7, 6), 1.0),
    "means at the ends": (80, 6, lambda rng: rng.choice([0.0, 1.0], 6), 1.0),
    "short series, tiny values": (12, 3, lambda rng: rng.uniform(0, 1, 3), 1e-9),
    "long series, huge values": (400, 6, lambda rng: rng.uniform(0, 1, 6), 1e9),
}


@pytest.mark.parametrize("box", [(-1.0, 1.0), (0.0, 0.3), (-0.05, 2.0)])
@pytest.mark.parametrize("case", list(CASES))
def test_the_screen_bound_never_exceeds_the_bounded_fits_cost(case, box):
    T, N, draw, scale = CASES[case]
    rng = np.random.default_rng(abs(hash((case, box))) % 2**32)
    t = np.linspace(0, 1, T)
    lo, hi = np.full(N, scale * box[0]), np.full(N, scale * box[1])  # the weights scale with the series
    tight = model = 0
    for k in range(40):
        tau = np.clip(draw(rng), 0, 1)
        if k % 2:
            # a few bumps and a drift, and noise: mostly outside the box's reach
            z = scale * (1.5 * np.sin(2 * np.pi * rng.uniform(0.5, 2) * t + rng.uniform(0, 6))
                         + 0.3 * t + 0.05 * rng.standard_normal(T))
        else:
            # the model at these means with weights inside the box, and noise
            c = rng.uniform(box[0], box[1], N) * 0.8 + 0.1 * (box[0] + box[1])
            z = scale * (ad.gaussian_basis(tau, T)[0] @ c + 1e-3 * rng.standard_normal(T))  # c * scale: in lo, hi
        bound, cost, c = bound_and_cost(z, tau, lo, hi)
        assert not bound > cost, (case, bound, cost)
        if k % 2 == 0 and np.all((c > lo + 1e-3 * (hi - lo)) & (c < hi - 1e-3 * (hi - lo))):
            model += 1
            tight += bool(bound >= cost - 1e-9 * float(z @ z))  # its margins: rounding, ~1e-11 z'z
    if "ill-conditioned" not in case:
        assert tight == model >= 5  # where the box does not bind, the bound is the cost


def test_an_unbounded_weight_gives_no_bound():
    rng = np.random.default_rng(1)
    z = rng.standard_normal(50)
    bound, cost, _ = bound_and_cost(z, rng.uniform(0, 1, 4), np.full(4, -np.inf), np.full(4, np.inf))
    assert not bound > cost
