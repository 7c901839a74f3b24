"""The library's local solver without the search around it, for the benchmarks.

`polish_starts` runs the compiled projected LM (`actiondecomp.gaussians._kernels._lm`,
the one every fit runs) to convergence from each of many starts, each on its own series
(benchmarks/build_bank.py maps a series' local minima with it); `linear_residuals`
makes the bounded linear fit at fixed means, the fit a pool or atlas screen makes per
row (`_kernels.linear_batch`; bench_search_profile.py times it). Neither is part of the
library: a fit's user runs `fit_gaussians`.

The row loop of `polish_starts` is compiled here, on its first call, into numba's cache
beside this file (benchmarks/__pycache__); the library's own kernels are not touched.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from actiondecomp.gaussians import _kernels
from actiondecomp.gaussians.fit import _pack, check_c_bounds, check_series


@njit(cache=True, nogil=True, fastmath=_kernels.FM)
def _polish_rows(r0, r1, problem, starts, owners, max_iter, ftol, state):
    """LM to convergence from starts[q] on series owners[q], q = r0..r1-1: state.tau, c
    (Q, N), cost, iters, status (Q,) per start."""
    Z, Ts, sigmas = problem.Z, problem.Ts, problem.sigmas
    N = sigmas.shape[1]
    for q in range(r0, r1):
        p = owners[q]
        T = Ts[p]
        w = _kernels.make_work(T, N)
        for j in range(N):
            state.tau[q, j] = min(max(starts[q, j], 0.0), 1.0)
        v, it, st = _kernels._lm(Z[p, :T], T, N, sigmas[p], state.tau[q], problem.lo, problem.hi, problem.kaufman,
                                 max_iter, ftol, state.c[q], w)
        state.cost[q] = v
        state.iters[q] = it
        state.status[q] = st


def _owned(zs, starts, owners, c_bounds, kaufman=False):
    """(problem, starts (Q, N), owners (Q,)) from one series or a list, checked."""
    series, _ = check_series(zs)
    starts = np.ascontiguousarray(np.atleast_2d(np.asarray(starts, float)))
    if owners is None and len(series) != 1:
        raise ValueError("owners is required with more than one series")
    owners = np.zeros(len(starts), np.int64) if owners is None else np.ascontiguousarray(owners, dtype=np.int64)
    if owners.shape != (len(starts),) or (owners.size and (owners.min() < 0 or owners.max() >= len(series))):
        raise ValueError(f"owners must index the {len(series)} series, one per start")
    N = starts.shape[1]
    lo, hi = check_c_bounds(c_bounds, N)
    return _kernels.Problem(*_pack(series, N), lo, hi, bool(kaufman)), starts, owners


def polish_starts(zs, starts, owners=None, c_bounds=(-1.0, 1.0), *, max_iter: int = 200, ftol: float = 1e-10):
    """LM to convergence from every start (Q, N) (clipped to [0, 1]), start q on series
    owners[q] (omit for one series). A dict of arrays: tau (Q, N), c (Q, N),
    residual_norm (Q,) (= sqrt(2 cost) as the kernels compute it), n_iter (Q,), status (Q,)
    (`actiondecomp.lm.STATUS_MESSAGES`). Each start's result depends on its start and
    its series only."""
    problem, starts, owners = _owned(zs, starts, owners, c_bounds)
    Q, N = starts.shape
    state = _kernels.State(np.zeros((Q, N)), np.zeros((Q, N)), np.zeros(Q), np.zeros(Q, np.int64),
                           np.zeros(Q, np.int64), _kernels._NO_FLOAT2, _kernels._NO_FLOAT3, _kernels._NO_FLOAT3)
    if Q:
        _kernels._over_rows(_polish_rows, Q, problem, starts, owners, int(max_iter), float(ftol), state)
    return {"tau": state.tau, "c": state.c, "residual_norm": np.sqrt(2.0 * state.cost), "n_iter": state.iters,
            "status": state.status}


def linear_residuals(zs, taus, owners=None, c_bounds=(-1.0, 1.0)) -> np.ndarray:
    """Residual norms (Q,) of the bounded linear fit at fixed means taus (Q, N), row q on
    series owners[q] (omit for one series)."""
    problem, taus, owners = _owned(zs, taus, owners, c_bounds)
    Q, N = taus.shape
    cost = np.zeros(Q)
    if Q:
        _kernels.linear_batch(problem, np.clip(taus, 0.0, 1.0), owners, np.zeros((Q, N)), cost)
    return np.sqrt(2.0 * cost)
