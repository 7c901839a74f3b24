"""Compiled (numba) kernels for the batched Gaussian ST fit (what `fit_gaussians` runs).

Why compiled: one ST fit is a 6-parameter problem on ~80 samples and the fit is
strongly multimodal, so a good answer needs many local solves per series. In numpy
each LM step is a dozen calls over (P, T, N) stacks whose overhead and temporaries
dominate; compiled, one LM iteration costs a few microseconds
(docs/benchmarks.md, "Speed of one fit against scipy", measures the gain).

The local solver is projected Levenberg-Marquardt on the variable-projection
functional r(tau) = z - Phi(tau) c(tau), c(tau) the bounded least-squares weights
(BVLS on the N x N normal equations), with the exact Golub-Pereyra Jacobian on the
free columns (or Kaufman's approximation), means boxed in [0, 1]. Series run in
parallel: each Python entry point (`alone_batch`, `pool_batch`, `linear_batch`) splits
its rows into chunks that Python threads run through the one compiled, GIL-free row
loop `_rows`, as many threads as numba's thread count
(`numba.set_num_threads`); each series' result depends only on its own data, so
results do not depend on the thread count or the chunks.

Compile time: numba compiles each jitted function on first use as a module of its
own, and LLVM optimises every caller's module with its callees linked in, so the cost
grows with the depth of the call chain, with every compiled function that links the
local solver, and with every distinct signature. Kept small here: one compiled row
loop, `_rows`, runs pass 1, the cohort pass and the screens, and the linear fits (a
`kind` argument chooses), so `_lm`, `evaluate` and BVLS are linked and optimised into
one caller, not three; the search's moves are written inside it rather than as jitted
helpers (each helper that calls `_lm` would be one more module re-optimising `_lm`'s
linked code); only `_rows` is called from Python (`ENTRY_POINTS`), so it alone is
loaded from the cache by later processes and its callees are compiled only when it
is; its arguments are a few records (namedtuples: `Problem`, `Rows`, `Budget`,
`Moves`, `State`), none a literal constant (``np.bool_(True)``, ``np.int64(1)``),
which would compile a specialisation per constant, and every call passes the same
field types (unused arrays as placeholders of the right dtype and rank); and no
``parallel=True``
(numba's parallel functions compile their loop body twice, as a kernel and inside the
outer function).
`actiondecomp.gaussians.warmup` compiles them ahead of the first fit.

Arrays are stored (N, T) so the inner loops over samples are contiguous.

Bounded linear screens: a cohort pass and the atlas screen rank the rows of a series'
pool by the bounded linear fit there (about 1,700 rows a series in the study) and keep
the lowest `lin_keep`. Each series first bounds its cost at every row from below, from
the unconstrained fit and the box (`_linear_bound`: Phi'z and a few N x N sums, no
bounded solve, no residual), and makes the fit (`evaluate`) only at rows whose bound can still be
among the lowest: the same rows kept, in the same order, as fitting every row. The
bound needs the row's basis, Gram matrix and Cholesky factor, which depend on the row
and the series' length and widths only, so the series of one group and length are
visited together and make them once per row.
"""

from __future__ import annotations

from collections import namedtuple
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit

from .basis import RIDGE  # one ridge for the compiled and the numpy engine

# reassociation lets the compiler vectorise the sample loops; no "nnan"/"ninf",
# because unbounded weights use +-inf bounds
FM = {"reassoc", "contract"}


@njit(fastmath=FM)
def _chol_solve_free(A, rhs, free, n, out, L, idx):
    """Solve A_FF x_F = rhs_F by Cholesky with a tiny ridge (rank deficiency never
    gives NaN); out[~free] untouched. L (>= n, >= n) and idx (>= n) are workspace."""
    m = _chol_factor_free(A, free, n, L, idx)
    _chol_subst(L, idx, m, rhs, out)


@njit(fastmath=FM)
def _chol_subst(L, idx, m, rhs, out):
    """Forward then backward substitution with the factor L[:m, :m] of the free block
    idx[:m]: out[idx] = (L L')^-1 rhs[idx], in place in out's free entries."""
    for a in range(m):
        s = rhs[idx[a]]
        for k in range(a):
            s -= L[a, k] * out[idx[k]]
        out[idx[a]] = s / L[a, a]
    for a in range(m - 1, -1, -1):
        s = out[idx[a]]
        for k in range(a + 1, m):
            s -= L[k, a] * out[idx[k]]
        out[idx[a]] = s / L[a, a]


@njit(fastmath=FM)
def bvls(A, b, lo, hi, n, c, free, wf, wi, wb):
    """min 0.5 c'Ac - b'c s.t. lo <= c <= hi (active set, Stark & Parker style).

    A (n, n) symmetric positive semidefinite, b (n,). Writes c (n,) and free (n,)
    bool (True = strictly inside the box). Returns c'Ac - 2 b'c (add ||z||^2 for the
    sum of squared residuals). Workspace: wf (>= n+3, >= n) float, wi (>= n) int,
    wb (2, >= n) bool.
    """
    L = wf[3:]
    x = wf[0]
    rhs = wf[1]
    xs = wf[2]
    atlo = wb[0]
    athi = wb[1]
    for i in range(n):
        free[i] = True
    _chol_solve_free(A, b, free, n, x, L, wi)
    inside = True
    for i in range(n):
        if x[i] < lo[i] or x[i] > hi[i]:
            inside = False
    if inside:
        for i in range(n):
            c[i] = x[i]
    else:
        for i in range(n):
            atlo[i] = x[i] < lo[i]
            athi[i] = x[i] > hi[i]
            c[i] = min(max(x[i], lo[i]), hi[i])
        bscale = 1e-300
        for i in range(n):
            bscale = max(bscale, abs(b[i]))
        for _it in range(4 * n + 8):
            for i in range(n):
                free[i] = not (atlo[i] or athi[i])
            for i in range(n):
                if free[i]:
                    s = b[i]
                    for j in range(n):
                        if not free[j]:
                            s -= A[i, j] * c[j]
                    rhs[i] = s
                else:
                    xs[i] = c[i]
            _chol_solve_free(A, rhs, free, n, xs, L, wi)
            out = False
            for i in range(n):
                if free[i] and (xs[i] < lo[i] or xs[i] > hi[i]):
                    out = True
            if out:
                # move toward xs until the first free variable reaches its bound
                step = 1.0
                for i in range(n):
                    if free[i]:
                        d = xs[i] - c[i]
                        if xs[i] < lo[i] and d < 0:
                            step = min(step, (lo[i] - c[i]) / d)
                        elif xs[i] > hi[i] and d > 0:
                            step = min(step, (hi[i] - c[i]) / d)
                step = max(step, 0.0)
                for i in range(n):
                    if free[i]:
                        d = xs[i] - c[i]
                        v = c[i] + step * d
                        if xs[i] < lo[i] and d < 0 and (lo[i] - c[i]) / d <= step + 1e-12:
                            atlo[i] = True
                            v = lo[i]
                        elif xs[i] > hi[i] and d > 0 and (hi[i] - c[i]) / d <= step + 1e-12:
                            athi[i] = True
                            v = hi[i]
                        c[i] = min(max(v, lo[i]), hi[i])
            else:
                for i in range(n):
                    c[i] = xs[i]
                # KKT: on the lower bound the gradient must be >= 0, on the upper <= 0
                worst = -1
                wv = 1e-12 * bscale
                for i in range(n):
                    if atlo[i] or athi[i]:
                        g = -b[i]
                        for j in range(n):
                            g += A[i, j] * c[j]
                        v = -g if atlo[i] else g
                        if v > wv:
                            wv = v
                            worst = i
                if worst < 0:
                    break
                atlo[worst] = False
                athi[worst] = False
        for i in range(n):
            free[i] = not (atlo[i] or athi[i])
    q = 0.0
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += A[i, j] * c[j]
        q += c[i] * s - 2.0 * b[i] * c[i]
    return q


@njit(fastmath=FM)
def _basis(tau, T, sigma, N, phi, dphi):
    """phi[j, i] = exp(-0.5 ((i - tau_j (T-1)) / sigma_j)^2) and d phi / d tau_j.

    The Gaussian is generated outward from its peak by the exact ratio recurrence
    e_{i+1} = e_i * q_i, q_{i+1} = q_i * exp(-1/sigma^2): two exps per column instead
    of T, and no underflow near the peak however long the series."""
    for j in range(N):
        mu = tau[j] * (T - 1)
        s2 = sigma[j] * sigma[j]
        w = (T - 1) / s2
        i0 = min(max(int(np.floor(mu + 0.5)), 0), T - 1)
        d0 = i0 - mu
        e0 = np.exp(-0.5 * d0 * d0 / s2)
        qq = np.exp(-1.0 / s2)
        # right of the peak: ratio e_{i+1}/e_i = exp(-(2 d_i + 1) / (2 s2))
        e = e0
        q = np.exp(-(2.0 * d0 + 1.0) / (2.0 * s2))
        for i in range(i0, T):
            phi[j, i] = e
            dphi[j, i] = e * (i - mu) * w
            e *= q
            q *= qq
        e = e0
        q = np.exp((2.0 * d0 - 1.0) / (2.0 * s2))  # e_{i-1}/e_i
        for i in range(i0 - 1, -1, -1):
            e *= q
            q *= qq
            phi[j, i] = e
            dphi[j, i] = e * (i - mu) * w


@njit(fastmath=FM)
def _chol_factor_free(A, free, n, L, idx):
    """Cholesky factor of A_FF + ridge into L[:m, :m]; idx[:m] the free indices. Returns m."""
    m = 0
    tr = 0.0
    for i in range(n):
        if free[i]:
            idx[m] = i
            m += 1
            tr += A[i, i]
    if m == 0:
        return 0
    ridge = RIDGE * tr / m + 1e-300
    for a in range(m):
        ia = idx[a]
        for b in range(a + 1):
            s = A[ia, idx[b]]
            if a == b:
                s += ridge
            for k in range(b):
                s -= L[a, k] * L[b, k]
            if a == b:
                L[a, a] = np.sqrt(s) if s > ridge else np.sqrt(ridge)
            else:
                L[a, b] = s / L[b, b]
    return m


@njit(cache=True, fastmath=FM)
def evaluate(z, T, N, sigma, tau, lo, hi, kaufman, want_jac, refit, at, work):
    """Basis, bounded linear solve, residual and (optionally) the VP Jacobian J (N, T)
    = d r / d tau (row l for tau_l), into the `Point` at (one of work.now, work.trial).
    Returns 0.5 * SSR.

    refit False: at and work.A already hold the linear fit at tau (an evaluation just
    made), so only the Jacobian is computed; returns 0."""
    phi, dphi, c, free, r, J = at.phi, at.dphi, at.c, at.free, at.r, at.J
    A = work.A
    cost = 0.0
    if refit:
        _basis(tau, T, sigma, N, phi, dphi)
        b = work.b
        for a in range(N):
            s = 0.0
            for i in range(T):
                s += phi[a, i] * z[i]
            b[a] = s
            for bc in range(a + 1):
                s = 0.0
                for i in range(T):
                    s += phi[a, i] * phi[bc, i]
                A[a, bc] = s
                A[bc, a] = s
        bvls(A, b, lo, hi, N, c, free, work.wf, work.wi, work.wb)
        for i in range(T):
            r[i] = z[i]
        for a in range(N):
            ca = c[a]
            for i in range(T):
                r[i] -= phi[a, i] * ca
        for i in range(T):
            cost += r[i] * r[i]
    if want_jac:
        L = work.L
        idx = work.wi
        m = _chol_factor_free(A, free, N, L, idx)
        # Ginv = (Phi_F' Phi_F)^-1 scattered to N x N (zero outside F)
        Gi = work.Gi
        y = work.y
        for a in range(N):
            for bc in range(N):
                Gi[a, bc] = 0.0
        for q in range(m):
            for a in range(m):
                y[a] = 1.0 if a == q else 0.0
            for a in range(m):
                s = y[a]
                for k in range(a):
                    s -= L[a, k] * y[k]
                y[a] = s / L[a, a]
            for a in range(m - 1, -1, -1):
                s = y[a]
                for k in range(a + 1, m):
                    s -= L[k, a] * y[k]
                y[a] = s / L[a, a]
            for a in range(m):
                Gi[idx[a], idx[q]] = y[a]
        # K[a, l] = (Ginv Phi' Dc)[a, l] - Ginv[a, l] (d_l . r), Dc[:, l] = c_l d_l
        PD = work.PD
        dr = work.dr
        for l in range(N):
            s = 0.0
            for i in range(T):
                s += dphi[l, i] * r[i]
            dr[l] = s
            for a in range(N):
                if free[a]:
                    s = 0.0
                    for i in range(T):
                        s += phi[a, i] * dphi[l, i]
                    PD[a, l] = s * c[l]
                else:
                    PD[a, l] = 0.0
        K = work.K
        for a in range(N):
            for l in range(N):
                s = 0.0
                for bc in range(N):
                    s += Gi[a, bc] * PD[bc, l]
                if not kaufman:
                    s -= Gi[a, l] * dr[l]
                K[a, l] = s
        # J_l = -(c_l d_l - Phi_F K[:, l]): the paper's -(A + B), A = P_F^perp Dc, B = (Phi_F^+)' D_F' r
        for l in range(N):
            cl = c[l]
            for i in range(T):
                J[l, i] = -cl * dphi[l, i]
            for a in range(N):
                if free[a]:
                    ka = K[a, l]
                    for i in range(T):
                        J[l, i] += phi[a, i] * ka
    return 0.5 * cost


EPS = np.finfo(np.float64).eps


@njit(fastmath=FM)
def _linear_bound(z, zz, T, N, phi, A, L, lo, hi, work):
    """A lower bound on the 0.5 SSR of the bounded linear fit at this row (`evaluate`'s),
    from its basis phi (N, T), Gram matrix A, A's Cholesky factor L with every column free
    (`_chol_factor_free`) and zz = z'z, without the bounded solve: with x the (ridge)
    unconstrained fit, g = Phi'(z - Phi x) and any c in the box, ||z - Phi c||^2 = ||z - Phi x||^2
    - 2 g'(c - x) + (c - x)'A(c - x) >= ||z - Phi x||^2 - 2 sum_a |g_a| max|c_a - x_a|,
    less every rounding error of the sums (forward error bounds, 4x over, from z'z, the
    Gram matrix and |x|: Phi >= 0) and of the cost `evaluate` computes. Valid for
    any x; -inf or NaN (no bound) when a weight is unbounded."""
    b = work.b
    for a in range(N):
        s = 0.0
        for i in range(T):
            s += phi[a, i] * z[i]
        b[a] = s
    idx = work.wi
    for a in range(N):
        idx[a] = a
    x = work.y
    _chol_subst(L, idx, N, b, x)  # L L' x = b, every column free
    nz = np.sqrt(zz)
    eps_t = 4.0 * (T + 2 * N + 8) * EPS
    f0 = zz  # ||z - Phi x||^2 = z'z - 2 b'x + x'Ax
    mag = zz  # the magnitudes its rounding errors scale with
    pen = 0.0
    cmax = nz  # ||z|| + sum_a max|c_a| ||phi_a||: of the computed cost's
    for a in range(N):
        ax = 0.0
        axa = 0.0
        for bc in range(N):
            ax += A[a, bc] * x[bc]
            axa += A[a, bc] * abs(x[bc])
        na = np.sqrt(A[a, a])
        f0 += x[a] * (ax - 2.0 * b[a])
        mag += abs(x[a]) * (2.0 * na * nz + axa)
        g = abs(b[a] - ax) + eps_t * (na * nz + axa)
        pen += g * max(abs(lo[a] - x[a]), abs(hi[a] - x[a]))
        cmax += max(abs(lo[a]), abs(hi[a])) * na
    return 0.5 * (f0 - eps_t * mag - 2.0 * pen) - 0.5 * eps_t * cmax * cmax


Point = namedtuple("Point", "phi dphi c free r J")
"""The linear fit at one set of means: basis phi and d phi / d tau (N, T), weights c (N,),
free (N,) (weights strictly inside their box), residual r (T,), Jacobian J (N, T)."""

Work = namedtuple("Work", "A b wf wi wb L Gi y PD dr K tn g H Hd step rhs mv L2 wi2 now trial")
"""Every buffer one series' LM needs: the solver's workspace, and the `Point` of the
current means (now) and of a trial step (trial)."""


@njit(fastmath=FM)
def _point(T, N):
    return Point(np.empty((N, T)), np.empty((N, T)), np.empty(N), np.empty(N, np.bool_), np.empty(T),
                 np.empty((N, T)))


@njit(cache=True, fastmath=FM)
def make_work(T, N):
    """Every buffer one series' LM needs (allocated once per series, not per step)."""
    return Work(
        np.empty((N, N)), np.empty(N), np.empty((N + 3, N)), np.empty(N, np.int64),
        np.empty((2, N), np.bool_), np.empty((N, N)), np.empty((N, N)), np.empty(N),
        np.empty((N, N)), np.empty(N), np.empty((N, N)), np.empty(N), np.empty(N),
        np.empty((N, N)), np.empty((N, N)), np.empty(N), np.empty(N), np.empty(N, np.bool_),
        np.empty((N, N)), np.empty(N, np.int64), _point(T, N), _point(T, N),
    )


XTOL = 1e-10  # the LM's step tolerance (max |step| of the means)
GTOL = 1e-12  # and its gradient tolerance, relative to ||r||^2


@njit(fastmath=FM)
def _lm(z, T, N, sigma, tau, lo, hi, kaufman, max_iter, ftol, c_out, work):
    """Projected LM from tau (modified in place). Returns (0.5 SSR, iterations, status),
    status as in `actiondecomp.lm.STATUS_MESSAGES` (0 max_iter, 1 gtol, 2 ftol, 3 xtol,
    4 damping limit); here the gtol test is max |g| <= GTOL ||r||^2, the xtol test
    max |step| <= XTOL."""
    xtol, gtol = XTOL, GTOL
    phi, dphi, c, free, r = work.now.phi, work.now.dphi, work.now.c, work.now.free, work.now.r
    phn, dphn, cn, frn, rn = work.trial.phi, work.trial.dphi, work.trial.c, work.trial.free, work.trial.r
    J = work.now.J
    cost = evaluate(z, T, N, sigma, tau, lo, hi, kaufman, np.bool_(True), np.bool_(True), work.now, work)
    tn = work.tn
    g = work.g
    H = work.H
    Hd = work.Hd
    step = work.step
    rhs = work.rhs
    mv = work.mv
    lam = -1.0
    nu = 2.0
    it = 0
    status = 0
    moved = True  # g and H are recomputed only when the point moved (a rejected step keeps them)
    while it < max_iter:
        it += 1
        if moved:
            moved = False
            for a in range(N):
                s = 0.0
                for i in range(T):
                    s += J[a, i] * r[i]
                g[a] = s
                for bc in range(a + 1):
                    s = 0.0
                    for i in range(T):
                        s += J[a, i] * J[bc, i]
                    H[a, bc] = s
                    H[bc, a] = s
        gmax = 0.0
        dmax = 1e-300
        for a in range(N):
            # a mean on its bound with the gradient pointing outward stays there
            mv[a] = not ((tau[a] <= 0.0 and g[a] > 0) or (tau[a] >= 1.0 and g[a] < 0))
            if mv[a]:
                gmax = max(gmax, abs(g[a]))
            dmax = max(dmax, H[a, a])
        if gmax <= gtol * 2.0 * cost + 1e-300:
            status = 1
            break
        if lam < 0:
            lam = 1e-3 * dmax
        for a in range(N):
            for bc in range(N):
                Hd[a, bc] = H[a, bc]
            Hd[a, a] += lam * max(H[a, a], 1e-12 * dmax)
            rhs[a] = -g[a] if mv[a] else 0.0
            step[a] = 0.0
        _chol_solve_free(Hd, rhs, mv, N, step, work.L2, work.wi2)
        smax = 0.0
        for a in range(N):
            if not mv[a]:
                step[a] = 0.0
            tn[a] = min(max(tau[a] + step[a], 0.0), 1.0)
            step[a] = tn[a] - tau[a]
            smax = max(smax, abs(step[a]))
        costn = evaluate(z, T, N, sigma, tn, lo, hi, kaufman, np.bool_(False), np.bool_(True), work.trial, work)
        # predicted reduction of the Gauss-Newton model along the clipped step
        pred = 0.0
        for a in range(N):
            pred -= g[a] * step[a]
            for bc in range(N):
                pred -= 0.5 * step[a] * H[a, bc] * step[bc]
        actual = cost - costn
        if actual > 0:
            rho = actual / pred if pred > 0 else 0.0
            lam *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            small = actual <= ftol * cost
            # the trial's linear fit is the new point's: keep it, and add only its Jacobian
            for a in range(N):
                tau[a] = tn[a]
                c[a] = cn[a]
                free[a] = frn[a]
                for i in range(T):
                    phi[a, i] = phn[a, i]
                    dphi[a, i] = dphn[a, i]
            for i in range(T):
                r[i] = rn[i]
            cost = costn
            moved = True
            evaluate(z, T, N, sigma, tau, lo, hi, kaufman, np.bool_(True), np.bool_(False), work.now, work)
            if small:
                status = 2
                break
        else:
            lam *= nu
            nu *= 2.0
            if lam > 1e12 * dmax:
                status = 4
                break
        if smax <= xtol:
            status = 3
            break
    for a in range(N):
        c_out[a] = c[a]
    return cost, it, status


# ------------------------------------------------------------------ start strategy
# A series' search: screened multistart, swap moves and perturbation rounds (pass 1,
# `alone_batch`), then cohort passes from a pool of other series' means (`pool_batch`).
# Every converged local minimum met on the way goes into a small per-series buffer
# (`_record`), from which `STFit.ambiguity` is computed.

SAME_C = 0.02  # two minima whose weights agree within this (max abs) are one entry of the buffer
PROMISING = 1e-9  # a candidate replaces the best only if lower by more than this (relative)


@njit(fastmath=FM)
def _record(v, c, tau, st, mres, mc, mtau, N):
    """Insert a converged minimum (0.5 SSR v, weights c, means tau; LM status st != 0) into
    the buffer mres (B,) residual norms ascending (inf = empty), mc / mtau (B, N). An
    entry whose c agrees within SAME_C is the same minimum: the lower one is kept."""
    if st == 0:
        return
    B = mres.shape[0]
    r = np.sqrt(2.0 * max(v, 0.0))
    dup = -1
    for e in range(B):
        if mres[e] == np.inf:
            break
        d = 0.0
        for j in range(N):
            d = max(d, abs(mc[e, j] - c[j]))
        if d <= SAME_C:
            dup = e
            break
    if dup >= 0 and mres[dup] <= r:
        return
    pos = B
    for e in range(B):
        if r < mres[e]:
            pos = e
            break
    if pos == B:
        return
    last = dup if dup >= 0 else B - 1  # entries pos..last-1 move down by one, last is overwritten
    for e in range(last, pos, -1):
        mres[e] = mres[e - 1]
        for j in range(N):
            mc[e, j] = mc[e - 1, j]
            mtau[e, j] = mtau[e - 1, j]
    mres[pos] = r
    for j in range(N):
        mc[pos, j] = c[j]
        mtau[pos, j] = tau[j]


# The search's moves from a series' current best means, written inside `_rows` rather
# than as jitted helpers: numba compiles every jitted function as a module of its own
# with its callees linked in and optimised again, so each helper between `_lm` and the
# row loop would cost `_lm`'s, `evaluate`'s and BVLS's optimisation once more (about
# 4-5 s of the cold compile each; docs/benchmarks.md, "Full reproduction and time to
# first result", "Fewer compiled levels"). Pass 1 and the cohort pass run the same lines
# of swaps.
#
# Pair swaps: exchange the means of Gaussian pairs and re-polish, keeping improvements.
# Why: Gaussians of neighbouring widths (T/2j vs T/2(j+1)) are nearly interchangeable, so
# many local minima differ only by which width sits where; a swap jumps between them,
# which random restarts do only by luck. Each swapped start runs LM with the loose
# tolerance; if it ends below the current cost it is continued to the tight one; both
# ends are recorded; rounds stop after one without improvement.
#
# Perturbation rounds (iterated local search, pass 1 only): each round perturbs the
# current means n_perturb ways (row k of kinds/vals: per mean 0 keep, 1 replace by
# vals[k, j], 2 add vals[k, j], 3 + i put it at mean i + vals[k, j]; clipped to [0, 1]),
# polishes each (loose tolerance), and moves to the round's best if it is lower (polished
# tight); stops after a round without improvement.


# The records `_rows` reads. Every call passes the same field types (int64 counts,
# float64 tolerances, C-contiguous arrays; `make_budget` makes a Budget so), so that
# the one signature compiled and cached serves every fit.
Problem = namedtuple("Problem", "Z Ts sigmas lo hi kaufman")
"""The series of one call and the model: Z (P, Tmax) the series padded with zeros, Ts (P,)
their lengths, sigmas (P, N) the Gaussians' widths in samples, lo, hi (N,) the weights'
bounds, kaufman (bool) Kaufman's Jacobian instead of Golub-Pereyra's."""

Rows = namedtuple("Rows", "tau start group visit")
"""The means a loop starts from: tau (M, N); for a pool, start (G + 1,) where each group's
rows begin, group (P,) each series' group and visit (P,) the order the series are visited
in; for the linear fits, group (M,) the series of each row."""

Budget = namedtuple(
    "Budget",
    "screen_iter n_keep lin_keep max_iter ftol explore_ftol explore_iter swap_rounds n_perturb perturb_rounds",
)
"""A pass's budgets and tolerances (`_rows`' docstring says what each does)."""

_BUDGET_TYPES = (int, int, int, int, float, float, int, int, int, int)

Moves = namedtuple("Moves", "pairs kinds vals")
"""The search's moves: pairs (n, 2) the Gaussian pairs a swap exchanges; kinds, vals
(R, N) the perturbations (`fit.perturbation_table`; pass 1 only)."""

State = namedtuple("State", "tau c cost iters status mres mc mtau")
"""Per series (or per row of the linear fits): means tau (P, N), weights c (P, N), 0.5 SSR
cost (P,), LM iterations iters (P,), status (P,) of the LM that produced the means, and
the buffer of converged minima mres (P, B), mc, mtau (P, B, N)."""


def make_budget(**values) -> Budget:
    """A Budget of these fields (the others 0), each an int or a float as the kernels are
    compiled for."""
    unknown = sorted(set(values) - set(Budget._fields))
    if unknown:
        raise TypeError(f"not fields of Budget: {', '.join(unknown)}")
    return Budget(*(t(values.get(name, 0)) for name, t in zip(Budget._fields, _BUDGET_TYPES)))


# The kinds of row loop of `_rows`: one compiled entry point runs them all, so that LLVM
# optimises the local solver's linked code once, not once per entry point (each entry
# point is a module of its own with `_lm`, `evaluate` and BVLS linked in again).
ALONE, POOL, LINEAR = 0, 1, 2


@njit(cache=True, nogil=True, fastmath=FM)
def _rows(r0, r1, kind, problem, rows, budget, moves, state):
    """Rows r0..r1-1 of one of three loops (`kind`) over the series of `problem`; the
    fields a kind does not use are not read.

    ALONE (pass 1, every series alone; rows.tau = the starts (S, N)): every start runs
    `screen_iter` LM iterations and the n_keep best continue to convergence (n_keep = 0:
    every start runs to convergence); the best goes through `swap_rounds` rounds of pair
    swaps, then `perturb_rounds` rounds of n_perturb perturbations (moves.kinds, vals), then
    (if those improved it) swaps again; a swap or perturbation is polished for at most
    `explore_iter` iterations with the looser tolerance `explore_ftol`, and converged with
    `ftol` (at most `max_iter` iterations) if promising. Writes every
    field of `state`: iters (every LM iteration spent on the series), status (the stopping
    reason of the LM that produced the kept means), the minima buffers filled with inf / 0
    by the caller.

    POOL (one cohort pass, or the atlas screen; rows.tau = the pool (M, N), rows.group =
    each series' group g, rows.start = where each group's rows start; the series visited
    in the order rows.visit[r0:r1]): series p starts from its current means state.tau[p]
    (re-evaluated: same cost and weights as when they were found) and screens
    tau[start[g]:start[g + 1]]: the bounded linear fit at every row, the lin_keep best run
    `screen_iter` LM iterations, the n_keep best of those converge. Consecutive series of
    `visit` with one group, length and widths share each row's basis, Gram matrix and
    Cholesky factor to bound each one's linear-fit cost at the row from below
    (`_linear_bound`), and each series makes the linear fit only at the rows its bounds do
    not rule out of the lin_keep lowest. The best replaces the current means only if
    lower (then swaps follow), so a pass never raises a series' residual. iters, status
    and the minima buffers updated.

    LINEAR (rows.tau = means (Q, N), row q on series rows.group[q]): the bounded linear
    fit at the given means (no LM step): state.c (Q, N) and the 0.5 SSR state.cost (Q,).
    """
    Z, Ts, sigmas, lo, hi, kaufman = problem.Z, problem.Ts, problem.sigmas, problem.lo, problem.hi, problem.kaufman
    N = sigmas.shape[1]
    tau_io, c_out, cost_out, iters_io, status_io = state.tau, state.c, state.cost, state.iters, state.status
    mres, mc, mtau = state.mres, state.mc, state.mtau
    if kind == LINEAR:
        for q in range(r0, r1):
            p = rows.group[q]
            T = Ts[p]
            w = make_work(T, N)
            cost_out[q] = evaluate(Z[p, :T], T, N, sigmas[p], rows.tau[q], lo, hi, np.bool_(False), np.bool_(False),
                                   np.bool_(True), w.now, w)
            for j in range(N):
                c_out[q, j] = w.now.c[j]
        return
    row_start, row_index, visit = rows.start, rows.group, rows.visit
    rtau = rows.tau
    screen_iter, n_keep, lin_keep, max_iter = budget.screen_iter, budget.n_keep, budget.lin_keep, budget.max_iter
    ftol, ftol_explore, swap_rounds = budget.ftol, budget.explore_ftol, budget.swap_rounds
    explore_iter = budget.explore_iter
    n_perturb, perturb_rounds = budget.n_perturb, budget.perturb_rounds
    pairs, kinds, vals = moves.pairs, moves.kinds, moves.vals
    blk_start = r0  # the POOL block of series sharing the linear fits' bases: visit[blk_start:blk_end]
    blk_end = r0
    bound_blk = np.empty((0, 0))
    for q0 in range(r0, r1):
        p = visit[q0] if kind == POOL else q0
        T = Ts[p]
        z = Z[p, :T]
        w = make_work(T, N)
        cc = np.empty(N)
        cp = np.empty(N)  # scratch of the moves: weights, trial means, a perturbation round's best
        tt = np.empty(N)
        bt = np.empty(N)
        used = 0
        if kind == ALONE:
            S = rtau.shape[0]
            taus = np.empty((S, N))
            costs = np.empty(S)
            status = 0
            direct = S == 1 or n_keep == 0
            # direct: every start runs to convergence in the first loop, whose weights and
            # stopping reasons are kept for the second; else the n_keep best screened converge
            cs = np.empty((S if direct else 0, N))
            sts = np.empty(S if direct else 0, np.int64)
            for s in range(S):
                for j in range(N):
                    taus[s, j] = min(max(rtau[s, j], 0.0), 1.0)
                v, it, st = _lm(z, T, N, sigmas[p], taus[s], lo, hi, kaufman, max_iter if direct else screen_iter,
                                ftol, cc, w)
                costs[s] = v
                used += it
                if direct:
                    sts[s] = st
                    for j in range(N):
                        cs[s, j] = cc[j]
            order = np.arange(S) if direct else np.argsort(costs)
            best = np.inf
            for q in range(S if direct else min(n_keep, S)):
                s = order[q]
                if direct:
                    v = costs[s]
                    st = sts[s]
                    for j in range(N):
                        cc[j] = cs[s, j]
                else:
                    v, it, st = _lm(z, T, N, sigmas[p], taus[s], lo, hi, kaufman, max_iter, ftol, cc, w)
                    used += it
                _record(v, cc, taus[s], st, mres[p], mc[p], mtau[p], N)
                if v < best:
                    best = v
                    status = st
                    for j in range(N):
                        tau_io[p, j] = taus[s, j]
                        c_out[p, j] = cc[j]
            rounds = swap_rounds
            n_rounds = perturb_rounds
        else:
            best = evaluate(z, T, N, sigmas[p], tau_io[p], lo, hi, kaufman, np.bool_(False), np.bool_(True), w.now, w)
            for j in range(N):
                c_out[p, j] = w.now.c[j]
            g = row_index[p]
            a0 = row_start[g]
            M = row_start[g + 1] - a0
            status = status_io[p]
            bi = -1
            if M > 0:
                if q0 >= blk_end:
                    blk_start = q0
                    blk_end = q0 + 1
                    while blk_end < r1:  # the next series screens the same rows with the same basis?
                        pn = visit[blk_end]
                        same = row_index[pn] == g and Ts[pn] == T
                        for j in range(N):
                            same = same and sigmas[pn, j] == sigmas[p, j]
                        if not same:
                            break
                        blk_end += 1
                    # each row's basis, Gram matrix and its factor made once for the block, and
                    # each series' lower bound on its linear fit's cost at the row
                    bound_blk = np.full((blk_end - blk_start, M), -np.inf)
                    if lin_keep < M:  # else every row is fitted anyway (a pool of at most lin_keep rows): no bounds
                        zz = np.empty(blk_end - blk_start)
                        for u in range(blk_end - blk_start):
                            zu = Z[visit[blk_start + u], :T]
                            s = 0.0
                            for i in range(T):
                                s += zu[i] * zu[i]
                            zz[u] = s
                        for m in range(M):
                            _basis(rtau[a0 + m], T, sigmas[p], N, w.now.phi, w.now.dphi)
                            for a in range(N):
                                for bc in range(a + 1):
                                    s = 0.0
                                    for i in range(T):
                                        s += w.now.phi[a, i] * w.now.phi[bc, i]
                                    w.A[a, bc] = s
                                    w.A[bc, a] = s
                                w.now.free[a] = True
                            _chol_factor_free(w.A, w.now.free, N, w.L, w.wi)
                            for u in range(blk_end - blk_start):
                                bound_blk[u, m] = _linear_bound(Z[visit[blk_start + u], :T], zz[u], T, N, w.now.phi,
                                                                w.A, w.L, lo, hi, w)
                # the linear fit (`evaluate`, as when every row was fitted) only at rows that can
                # be among the n_lin lowest, +inf at the others, in the order of their lower
                # bounds: once n_lin costs are known, a row whose bound exceeds the n_lin-th
                # lowest cannot enter, nor can any after it, so the n_lin lowest and their
                # order are those of every row fitted
                n_lin = min(lin_keep, M)
                bound = bound_blk[q0 - blk_start]
                lin = np.full(M, np.inf)
                top = np.empty(max(n_lin, 1))  # the n_lin lowest costs so far; theta their largest once full
                count = 0
                theta = np.inf
                for m in np.argsort(bound):
                    if n_lin == 0 or (count >= n_lin and bound[m] > theta):
                        break
                    v = evaluate(z, T, N, sigmas[p], rtau[a0 + m], lo, hi, kaufman, np.bool_(False), np.bool_(True),
                                 w.now, w)
                    lin[m] = v
                    if count < n_lin:
                        top[count] = v
                        count += 1
                        if count == n_lin:
                            theta = top.max()
                    elif v < theta:
                        for kk in range(n_lin):
                            if top[kk] == theta:
                                top[kk] = v
                                break
                        theta = top.max()
                order = np.argsort(lin)
                taus = np.empty((n_lin, N))
                costs = np.empty(n_lin)
                for q in range(n_lin):
                    for j in range(N):
                        taus[q, j] = rtau[a0 + order[q], j]
                    v, it, st = _lm(z, T, N, sigmas[p], taus[q], lo, hi, kaufman, screen_iter, ftol, cc, w)
                    costs[q] = v
                    used += it
                order2 = np.argsort(costs)
                bv = best
                bst = 0
                for q in range(min(n_keep, n_lin)):
                    s = order2[q]
                    v, it, st = _lm(z, T, N, sigmas[p], taus[s], lo, hi, kaufman, max_iter, ftol, cc, w)
                    used += it
                    _record(v, cc, taus[s], st, mres[p], mc[p], mtau[p], N)
                    if v < bv * (1.0 - PROMISING):
                        bv = v
                        bi = s
                        bst = st
                        for j in range(N):
                            bt[j] = cc[j]
                if bi >= 0:
                    best = bv
                    status = bst
                    for j in range(N):
                        tau_io[p, j] = taus[bi, j]
                        c_out[p, j] = bt[j]
            rounds = swap_rounds if bi >= 0 else 0  # swaps only from a new best
            n_rounds = 0  # no perturbation rounds in a cohort pass
        # the pair swaps, then the perturbation rounds, then one more round of swaps if those
        # improved the fit (the moves: the comment above `_rows`)
        tau = tau_io[p]
        perturbed = False
        while True:
            if rounds > 0 and N > 1:
                for _r in range(rounds):
                    improved = False
                    for q in range(pairs.shape[0]):
                        a = pairs[q, 0]
                        b = pairs[q, 1]
                        for j in range(N):
                            tt[j] = tau[j]
                        tt[a] = tau[b]
                        tt[b] = tau[a]
                        v, it, st = _lm(z, T, N, sigmas[p], tt, lo, hi, kaufman, explore_iter, ftol_explore, cp, w)
                        _record(v, cp, tt, st, mres[p], mc[p], mtau[p], N)
                        if v < best * (1.0 - PROMISING) and (ftol_explore > ftol or it >= explore_iter):
                            v, it2, st = _lm(z, T, N, sigmas[p], tt, lo, hi, kaufman, max_iter, ftol, cp, w)
                            it += it2
                            _record(v, cp, tt, st, mres[p], mc[p], mtau[p], N)
                        used += it
                        if v < best * (1.0 - PROMISING):
                            best = v
                            status = st
                            improved = True
                            for j in range(N):
                                tau[j] = tt[j]
                                c_out[p, j] = cp[j]
                    if not improved:
                        break
            if perturbed or not (n_rounds > 0 and n_perturb > 0):
                break
            perturbed = True
            before = best
            for r in range(n_rounds):
                bv = np.inf
                for q in range(n_perturb):
                    k = r * n_perturb + q
                    for j in range(N):
                        kk = kinds[k, j]
                        if kk == 1:
                            tt[j] = vals[k, j]
                        elif kk == 2:
                            tt[j] = min(max(tau[j] + vals[k, j], 0.0), 1.0)
                        elif kk >= 3:
                            tt[j] = min(max(tau[kk - 3] + vals[k, j], 0.0), 1.0)
                        else:
                            tt[j] = tau[j]
                    v, it, st = _lm(z, T, N, sigmas[p], tt, lo, hi, kaufman, explore_iter, ftol_explore, cp, w)
                    used += it
                    _record(v, cp, tt, st, mres[p], mc[p], mtau[p], N)
                    if v < bv:
                        bv = v
                        for j in range(N):
                            bt[j] = tt[j]
                if not bv < best * (1.0 - PROMISING):
                    break
                v, it, st = _lm(z, T, N, sigmas[p], bt, lo, hi, kaufman, max_iter, ftol, cp, w)
                used += it
                _record(v, cp, bt, st, mres[p], mc[p], mtau[p], N)
                if not v < best * (1.0 - PROMISING):
                    break
                best = v
                status = st
                for j in range(N):
                    tau[j] = bt[j]
                    c_out[p, j] = cp[j]
            rounds = 1 if best < before and swap_rounds > 0 else 0
        cost_out[p] = best
        if kind == ALONE:
            iters_io[p] = used
        else:
            iters_io[p] += used
        status_io[p] = status


# ------------------------------------------------------------------ entry points
CHUNKS_PER_THREAD = 4  # rows are split into this many chunks per thread, so unequal series balance out


def _over_rows(kernel, n_rows, *args):
    """kernel(r0, r1, *args) over rows 0..n_rows-1 in chunks, on numba's thread count of threads."""
    import numba

    n_threads = min(numba.get_num_threads(), n_rows)
    if n_threads <= 1:
        kernel(0, n_rows, *args)
        return
    edges = np.linspace(0, n_rows, min(n_rows, n_threads * CHUNKS_PER_THREAD) + 1).astype(np.int64)
    with ThreadPoolExecutor(n_threads) as pool:
        # list(): a kernel's exception is raised here
        list(pool.map(lambda ab: kernel(ab[0], ab[1], *args), zip(edges[:-1], edges[1:])))


# Placeholders for the fields of the records a kind does not read (the dtypes and ranks of
# the real ones, so that every call has the one signature compiled and cached).
_NO_INT = np.zeros(1, dtype=np.int64)
_NO_INT2 = np.zeros((1, 1), dtype=np.int64)
_NO_FLOAT2 = np.zeros((1, 1))
_NO_FLOAT3 = np.zeros((1, 1, 1))
_NO_BUDGET = make_budget()
_NO_MOVES = Moves(_NO_INT2, _NO_INT2, _NO_FLOAT2)


def alone_batch(problem: Problem, starts, budget: Budget, moves: Moves, state: State):
    """Pass 1 over every series of `problem` from the starts (S, N); the ALONE loop of `_rows`."""
    _over_rows(_rows, problem.Z.shape[0], ALONE, problem, Rows(starts, _NO_INT, _NO_INT, _NO_INT), budget, moves,
               state)


def pool_batch(problem: Problem, pool, pool_start, group, budget: Budget, pairs, state: State):
    """One cohort pass (or screen) over every series of `problem`: series p screens
    pool[pool_start[g]:pool_start[g + 1]], g = group[p]; the POOL loop of `_rows`. The series
    are visited sorted by group, length and widths, so that those screening the same rows
    with the same basis are neighbours and share it (each series' result is its own)."""
    sigmas = problem.sigmas
    visit = np.lexsort(tuple(sigmas[:, j] for j in range(sigmas.shape[1] - 1, -1, -1)) + (problem.Ts, group))
    _over_rows(_rows, problem.Z.shape[0], POOL, problem, Rows(pool, pool_start, group, visit.astype(np.int64)),
               budget, Moves(pairs, _NO_INT2, _NO_FLOAT2), state)


def linear_batch(problem: Problem, tau, owners, c_out, cost_out):
    """The bounded linear fit at every row of tau (Q, N), row q on series owners[q]: weights
    into c_out (Q, N), 0.5 SSR into cost_out (Q,); the LINEAR loop of `_rows`."""
    _over_rows(_rows, tau.shape[0], LINEAR, problem, Rows(tau, _NO_INT, owners, _NO_INT), _NO_BUDGET, _NO_MOVES,
               State(_NO_FLOAT2, c_out, cost_out, _NO_INT, _NO_INT, _NO_FLOAT2, _NO_FLOAT3, _NO_FLOAT3))


ENTRY_POINTS = (_rows,)
