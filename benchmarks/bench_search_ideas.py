"""Structured searches for the ST fit, measured on the reference bank and not kept.

Each replaces random starts by a structure of the model or of the data; each falls far
short of the library's search, and the results file says by how much, so that none is
tried again without a new reason.

1. **Grid coordinate descent on tabulated atoms.** The widths depend only on T, so
   Gaussian j at G grid means is a fixed atom; the bounded linear fit of any choice
   of one atom per width costs a 6 x 6 Gram matrix and BVLS, no exponential. From
   the atlas's rows ranked by that fit, the `n_icm` best are improved by scanning one
   width's G means at a time (others fixed) until no scan lowers the residual
   (optionally also scanning pairs of widths jointly on a coarser grid); the
   `n_polish` best distinct ends are then converged by LM (`polish_starts`).
2. **Continuation over N.** The N-Gaussian model is the (N-1)-Gaussian one plus
   its narrowest Gaussian: fit N = 1 from a grid of means, then at each N append
   the new mean at G grid values to each of the B best distinct (N-1)-minima, keep
   each parent's m children with the lowest linear fit, converge them, keep B.
3. **Starts retrieved by the series' shape, alone.** The shipped retrieval table
   (`actiondecomp.gaussians._retrieval`, benchmarks/build_retrieval.py: simulated jump
   series of seeds the bank never uses, with the minima the default search found for
   them): the K training series whose shape is nearest the series' give their best
   means, or all their rows, each converged by LM, and nothing else. Kept in another
   form: screened (3 LM iterations each, the best few converged) after the atlas
   screen, inside the default search, it lifts the search
   (`FitOptions.retrieval`, benchmarks/results/start_strategy.md); alone it does not.
4. **Starts from a sparse relaxation.** Every width's Gaussian at G grid means is an
   atom; the box-bounded lasso over all N G atoms (penalty lam * max |<atom, z>| per
   unit atom norm, coordinate descent) leaves a few atoms per width; the `peaks`
   largest local maxima of each width's |weights| are combined into every choice of
   one mean per width, each converged by LM.

One thread, CPU time per bank series, within 1% of the best-known optimum as in
bench_start_strategy.py. Writes benchmarks/results/search_ideas.md.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_search_ideas.py
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).parent))
from actiondecomp.gaussians import linear_residuals, polish_starts  # noqa: E402
from actiondecomp.gaussians._atlas import atlas_rows  # noqa: E402
from actiondecomp.gaussians._kernels import bvls  # noqa: E402
from _provenance import results_header  # noqa: E402
from bank import Bank  # noqa: E402

OUT = Path(__file__).parent / "results" / "search_ideas.md"
N = 6


@njit(cache=False)
def _atoms(T, G):
    A = np.empty((N, G, T))
    for j in range(N):
        s = T / (2.0 * (j + 1))
        for g in range(G):
            m = g / (G - 1) * (T - 1)
            for i in range(T):
                d = (i - m) / s
                A[j, g, i] = np.exp(-0.5 * d * d)
    return A


@njit(cache=False)
def _cost(A, bz, zz, sel, lo, hi, K, b, c, free, wf, wi, wb):
    T = A.shape[2]
    for j in range(N):
        b[j] = bz[j, sel[j]]
        for k in range(j, N):
            s = 0.0
            for i in range(T):
                s += A[j, sel[j], i] * A[k, sel[k], i]
            K[j, k] = s
            K[k, j] = s
    return zz + bvls(K, b, lo, hi, N, c, free, wf, wi, wb)


@njit(cache=False)
def _grid_descent(z, A, rows, n_icm, lo, hi, pair, out_sel, out_cost):
    G, T = A.shape[1], z.size
    bz = np.zeros((N, G))
    for j in range(N):
        for g in range(G):
            s = 0.0
            for i in range(T):
                s += A[j, g, i] * z[i]
            bz[j, g] = s
    zz = 0.0
    for i in range(T):
        zz += z[i] * z[i]
    K, b, c = np.zeros((N, N)), np.zeros(N), np.zeros(N)
    free = np.zeros(N, np.bool_)
    wf, wi, wb = np.zeros((2 * N + 3, N)), np.zeros(N, np.int64), np.zeros((2, N), np.bool_)
    costs = np.empty(rows.shape[0])
    sel = np.empty(N, np.int64)
    for r in range(rows.shape[0]):
        sel[:] = rows[r]
        costs[r] = _cost(A, bz, zz, sel, lo, hi, K, b, c, free, wf, wi, wb)
    order = np.argsort(costs)
    n_eval = rows.shape[0]
    for q in range(n_icm):
        sel[:] = rows[order[q]]
        best = costs[order[q]]
        improved = True
        while improved:
            improved = False
            for j in range(N):
                keep = sel[j]
                bg = keep
                for g in range(G):
                    if g != keep:
                        sel[j] = g
                        v = _cost(A, bz, zz, sel, lo, hi, K, b, c, free, wf, wi, wb)
                        n_eval += 1
                        if v < best * (1 - 1e-12):
                            best, bg = v, g
                sel[j] = bg
                improved |= bg != keep
            if pair and not improved:
                for j in range(N):
                    for k in range(j + 1, N):
                        kj, kk = sel[j], sel[k]
                        bj, bk = kj, kk
                        for g in range(0, G, 2):
                            for h in range(0, G, 2):
                                sel[j], sel[k] = g, h
                                v = _cost(A, bz, zz, sel, lo, hi, K, b, c, free, wf, wi, wb)
                                n_eval += 1
                                if v < best * (1 - 1e-12):
                                    best, bj, bk = v, g, h
                        sel[j], sel[k] = bj, bk
                        improved |= bj != kj or bk != kk
        out_sel[q] = sel
        out_cost[q] = best
    return n_eval


def _distinct(taus, costs, owners, keep, tol=0.02):
    """Per owner, the indices of up to `keep` lowest-cost rows no two within tol (max abs)."""
    out = {}
    for q in np.lexsort((costs, owners)):
        kept = out.setdefault(owners[q], [])
        if len(kept) < keep and all(np.max(np.abs(taus[q] - taus[r])) >= tol for r in kept):
            kept.append(q)
    return out


def _converge(bank, starts, owners, t0):
    """LM to convergence from every start (Q, N) on its owner's series: each series' best
    residual (P,), the CPU seconds since t0 (process_time, up to the end of the LM) and
    the LM iterations."""
    res = polish_starts(bank.series, starts, owners)
    cpu = time.process_time() - t0
    best = np.full(len(bank), np.inf)
    np.minimum.at(best, owners, res["residual_norm"])
    return best, cpu, res["n_iter"].sum()


def grid_descent(bank, G, n_icm, n_polish, pair):
    rows = np.rint(atlas_rows("jumps", N) * (G - 1)).astype(np.int64)
    lo, hi = -np.ones(N), np.ones(N)
    tables, starts, owners, n_eval = {}, [], [], 0
    t = time.process_time()
    for p, z in enumerate(bank.series):
        if z.size not in tables:
            tables[z.size] = _atoms(z.size, G)
        sel, cost = np.zeros((n_icm, N), np.int64), np.zeros(n_icm)
        n_eval += _grid_descent(z, tables[z.size], rows, n_icm, lo, hi, pair, sel, cost)
        for q in _distinct(sel / (G - 1), cost, np.zeros(n_icm, int), n_polish, tol=0.5 / (G - 1))[0]:
            starts.append(sel[q] / (G - 1))
            owners.append(p)
    best, cpu, iters = _converge(bank, np.array(starts), np.array(owners), t)
    return best, cpu, n_eval, iters


def continuation(bank, B, G, m, G1=41):
    zs, P = bank.series, len(bank)
    grid = np.linspace(0, 1, G)
    t = time.process_time()
    st, ow = np.tile(np.linspace(0, 1, G1)[:, None], (P, 1)), np.repeat(np.arange(P), G1)
    r = polish_starts(zs, st, ow)
    iters, n_lin = r["n_iter"].sum(), 0
    kept = _distinct(r["tau"], r["residual_norm"], ow, B)
    parents = {p: r["tau"][kept[p]] for p in range(P)}
    for n in range(2, N + 1):
        cand = np.array([np.append(par, g) for p in range(P) for par in parents[p] for g in grid])
        cow = np.array([p for p in range(P) for _ in parents[p] for _ in grid])
        lin = linear_residuals(zs, cand, cow)
        n_lin += len(cand)
        blocks = np.arange(len(cand)).reshape(-1, G)
        sel = np.concatenate([blk[np.argsort(lin[blk], kind="stable")[:m]] for blk in blocks])
        r = polish_starts(zs, cand[sel], cow[sel])
        iters += r["n_iter"].sum()
        kept = _distinct(r["tau"], r["residual_norm"], cow[sel], B)
        parents = {p: r["tau"][kept[p]] for p in range(P)}
    best = np.array([r["residual_norm"][kept[p][0]] for p in range(P)])
    return best, time.process_time() - t, n_lin, iters


def retrieval(bank, K, with_minima):
    """Converge every start of the K nearest training series of the shipped retrieval
    table (their best means, or all their rows): the rows alone, without the search."""
    from actiondecomp.gaussians._retrieval import retrieval_table, series_shapes

    shapes, table, offsets = retrieval_table("jumps", N)
    t = time.process_time()
    starts, owners = [], []
    for p, d in enumerate(series_shapes(bank.series)):
        near = np.argsort(-np.abs(shapes @ d), kind="stable")[:K]
        rows = [table[offsets[m]:offsets[m + 1] if with_minima else offsets[m] + 1] for m in near]
        rows = np.unique(np.concatenate(rows), axis=0)
        starts.append(rows)
        owners.append(np.full(len(rows), p))
    best, cpu, iters = _converge(bank, np.concatenate(starts), np.concatenate(owners), t)
    return best, cpu, 0, iters


@njit(cache=False)
def _relax(z, A, lam, lo, hi, sweeps, out):
    """Box-bounded lasso over the atoms A (N, G, T) by coordinate descent: out (N, G) the
    weights; penalty lam * ||atom|| per unit |weight|."""
    G, T = A.shape[1], z.size
    M = N * G
    D = A.reshape(M, T)
    Gm = np.zeros((M, M))
    g = np.zeros(M)  # D z - Gm a, a = 0 at the start
    for k in range(M):
        s = 0.0
        for i in range(T):
            s += D[k, i] * z[i]
        g[k] = s
        for m in range(k + 1):
            s = 0.0
            for i in range(T):
                s += D[k, i] * D[m, i]
            Gm[k, m] = s
            Gm[m, k] = s
    a = np.zeros(M)
    scale = 0.0
    for k in range(M):
        scale = max(scale, abs(g[k]) / np.sqrt(Gm[k, k]))
    pen = lam * scale
    for _ in range(sweeps):
        change = 0.0
        for k in range(M):
            d = Gm[k, k]
            rho = g[k] + d * a[k]
            t = pen * np.sqrt(d)
            v = 0.0
            if rho > t:
                v = (rho - t) / d
            elif rho < -t:
                v = (rho + t) / d
            v = min(max(v, lo), hi)
            dv = v - a[k]
            if dv != 0.0:
                for m in range(M):
                    g[m] -= Gm[m, k] * dv
                a[k] = v
                change = max(change, abs(dv))
        if change < 1e-6:
            break
    out[:] = a.reshape(N, G)


def _peaks(w, k):
    """Means (grid positions in [0, 1]) of the k largest local maxima of |w| (G,)."""
    m, G = np.abs(w), w.size
    loc = [g for g in range(G) if m[g] > 0 and (g == 0 or m[g] >= m[g - 1]) and (g == G - 1 or m[g] >= m[g + 1])]
    loc = sorted(loc, key=lambda g: -m[g])[:k] or [int(np.argmax(m))]
    return [g / (G - 1) for g in loc]


def relaxation(bank, G, lam, peaks, sweeps=200):
    import itertools

    tables, starts, owners = {}, [], []
    w = np.zeros((N, G))
    t = time.process_time()
    for p, z in enumerate(bank.series):
        if z.size not in tables:
            tables[z.size] = _atoms(z.size, G)
        _relax(z, tables[z.size], lam, -1.0, 1.0, sweeps, w)
        combos = np.array(list(itertools.product(*[_peaks(w[j], peaks) for j in range(N)])))
        starts.append(combos)
        owners.append(np.full(len(combos), p))
    best, cpu, iters = _converge(bank, np.concatenate(starts), np.concatenate(owners), t)
    return best, cpu, 0, iters


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    numba.set_num_threads(1)
    bank = Bank()
    P, groups = len(bank), sorted(set(bank.groups))
    small = Bank()
    small.series = bank.series[:4]
    grid_descent(small, 11, 1, 1, True)  # compile the prototypes outside the timings
    relaxation(small, 11, 0.1, 1, sweeps=2)
    load = os.getloadavg()[0]

    def row(label, best, cpu, evals, iters):
        hit = best <= 1.01 * bank.best_residual
        per = " / ".join(f"{hit[bank.groups == g].mean():.0%}" for g in groups)
        line = (f"| {label} | {hit.mean():.1%} | {per} | {cpu / P * 1e3:.1f} | {evals / P:.0f} | "
                f"{iters / P:.0f} |")
        print(line, flush=True)
        return line

    lines = [row(f"grid descent, G {G}, {k} descents, {pol} converged{', pair scans' if pair else ''}",
                 *grid_descent(bank, G, k, pol, pair))
             for G, k, pol, pair in ((41, 8, 3, False), (41, 16, 4, False), (81, 8, 3, False), (41, 8, 3, True))]
    lines += [row(f"continuation over N, B {B}, G {G}, m {m}", *continuation(bank, B, G, m))
              for B, G, m in ((4, 21, 2), (8, 21, 2), (16, 21, 3))]
    lines += [row(f"retrieval by shape, {K} nearest{', their minima too' if mins else ''}, all converged",
                  *retrieval(bank, K, mins))
              for K, mins in ((1, False), (8, False), (64, False), (4, True), (16, True))]
    lines += [row(f"sparse relaxation, G {G}, lam {lam}, {pk} peaks per width", *relaxation(bank, G, lam, pk))
              for G, lam, pk in ((41, 0.02, 2), (41, 0.001, 3))]
    text = (f"Bank: {P} series (benchmarks/results/bank.md), N = 6, c in [-1, 1]; one thread, CPU time per series; "
            f"load average at start {load:.1f} on {os.cpu_count()} cores. For comparison "
            "(benchmarks/results/start_strategy.md): the library default reaches 83.1% within 1% at 25.5 ms a "
            "series, the first phase of its pass 1 (atlas screen, random starts, polishes) 42.1% at 8.4 ms "
            "(benchmarks/results/search_profile.md).\n\n"
            f"| search | within 1% of best-known | {' / '.join(groups)} | ms per series | "
            "linear fits per series | LM iterations per series |\n|---|---|---|---|---|---|\n"
            + "\n".join(lines) + "\n")
    Path(args.out).write_text(results_header() + text)
    print(text)


if __name__ == "__main__":
    main()
