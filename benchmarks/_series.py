"""Realistic ST series for benchmarks: projections z_1..z_3 of simulated jumps,
preprocessed exactly as `decompose` does by default (centered radians, SB-1 peak
scaling, sum-positive signs)."""

import numpy as np

from actiondecomp.gaussians.options import AUTO_COUNTS
from actiondecomp.spatial import spatial_basis
from actiondecomp.simulate import simulate_cohort

# The library default before the atlas screen: {"n_random_starts": 398, "n_perturb": 40,
# "atlas": "none"}, the budgets `FitOptions.for_n` gives where the atlas holds no rows.
EARLIER_DEFAULT = {**{name: without for name, (_, without) in AUTO_COUNTS.items()}, "atlas": "none"}


BANK_SEEDS = (7, 20240611)  # the reference bank's and the study's simulator seeds: never training


def training_series(seed: int) -> tuple[list[np.ndarray], np.ndarray]:
    """z_1..z_3 of every trial of `simulate_cohort(seed=seed)`, trial by trial, and the
    component index (0, 1, 2) of each: the training series of the shipped atlas
    (benchmarks/build_atlas.py). A seed of the
    reference bank or the study is refused."""
    if seed in BANK_SEEDS:
        raise ValueError(f"seeds: {seed} is a seed of the reference bank or the study")
    zs = [Z[:, i] for Z in (spatial_basis(Y).scores for Y in simulate_cohort(seed=seed).angles) for i in range(3)]
    return zs, np.tile(np.arange(3), len(zs) // 3)


def realistic_series(n_series: int, seed: int = 1, n_components: int = 3) -> list[np.ndarray]:
    b = simulate_cohort(seed=seed)
    out: list[np.ndarray] = []
    k = 0
    while len(out) < n_series:
        if k == len(b):
            b = simulate_cohort(seed=seed + 1000 + k)
            k = 0
        Z = spatial_basis(b.angles[k], n_components).scores
        out.extend(Z[:, i] for i in range(n_components))
        k += 1
    return out[:n_series]


def scipy_fit(z: np.ndarray, x0_tau=None, n_gaussians: int = 6) -> float:
    """Residual norm of one `scipy.optimize.least_squares` (trf, analytic Jacobian)
    fit of the Gaussian model with all 2N parameters bounded (tau in [0, 1], c in
    [-1, 1]), from means `x0_tau` (default j/(N+1)) and c = 0: the reference
    solver the benchmarks compare against."""
    from scipy.optimize import least_squares

    import actiondecomp as ad

    N = n_gaussians
    T = len(z)
    i = np.arange(T)[:, None]
    sig = ad.gaussian_widths(T, N)
    x0_tau = np.arange(1, N + 1) / (N + 1) if x0_tau is None else np.asarray(x0_tau, float)

    def basis(p):
        d = (i - p[:N] * (T - 1)) / sig
        return np.exp(-0.5 * d * d), d

    def fun(p):
        return basis(p)[0] @ p[N:] - z

    def jac(p):
        ph, d = basis(p)
        return np.hstack([ph * d / sig * (T - 1) * p[N:], ph])

    lo = np.r_[np.zeros(N), -np.ones(N)]
    s = least_squares(fun, np.r_[x0_tau, np.zeros(N)], jac=jac, bounds=(lo, np.ones(2 * N)), method="trf")
    return float(np.linalg.norm(s.fun))

