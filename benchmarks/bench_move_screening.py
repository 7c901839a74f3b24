"""Screening the search's moves before converging them: measured on the bank, not kept.

The default search spends most of its LM iterations on moves from a series' current
best means: the pair swaps (15 at N = 6, each converged with the loose tolerance) and
the perturbation rounds (30 perturbations a round, each converged the same way)
(benchmarks/results/search_profile.md). Random starts are screened by 3 LM iterations
and only the best few converged; this asks whether the moves could be too: rank a
series' moves by a cheap predictor and converge only the m best.

For every bank series, from the search's state before the moves (swaps: after the
screened starts and their polishes; perturbations: after the swaps too; `fit_gaussians`
with cohort_rounds 0 and the later phases off, so the atlas screen, which in the search
follows the perturbation rounds, has also run), every move of the first round is
- scored by the bounded linear fit at the moved means (`linear_residuals`), and by 3
  LM iterations from them (`polish_starts(max_iter=3)`), and
- converged with the exploration tolerance (`polish_starts(ftol=explore_ftol)`).
Reported for the m best by each predictor: how often they hold the best converged move
of the round, how often they hold an improving move where one exists, and the LM
iterations (the screen's plus the m convergences) against converging every move.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_move_screening.py
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import actiondecomp as ad  # noqa: E402
from _provenance import results_header  # noqa: E402
from actiondecomp.gaussians.fit import linear_residuals, perturbation_table, polish_starts  # noqa: E402
from actiondecomp.gaussians.options import AUTO_COUNTS  # noqa: E402
from bank import Bank  # noqa: E402

N = 6
OUT = Path(__file__).parent / "results" / "move_screening.md"
PROMISING = 1e-9  # as the kernels: a move improves if lower by more than this (relative)
KEEP = (1, 2, 3, 5, 8)


def state(bank, **kw):
    """Means (P, N) and residual norms (P,) of pass 1 with the later phases switched off."""
    fits = ad.fit_gaussians(bank.series, N, groups=bank.group_ids(), cohort_rounds=0, **kw)
    return np.array([f.tau for f in fits]), np.array([f.residual_norm for f in fits])


def swaps(tau):
    pairs = [(a, b) for a in range(N) for b in range(a + 1, N)]
    out = np.repeat(tau[None], len(pairs), 0)
    for q, (a, b) in enumerate(pairs):
        out[q, a], out[q, b] = tau[b], tau[a]
    return out


def perturbations(kinds, vals):
    """The kernels' perturbation of the means (row k: per mean 0 keep, 1 replace, 2 add, 3 + i at mean i)."""
    def moved(tau):
        out = np.repeat(tau[None], len(kinds), 0)
        for k in range(len(kinds)):
            for j in range(N):
                kk = kinds[k, j]
                if kk == 1:
                    out[k, j] = vals[k, j]
                elif kk == 2:
                    out[k, j] = min(max(tau[j] + vals[k, j], 0.0), 1.0)
                elif kk >= 3:
                    out[k, j] = min(max(tau[kk - 3] + vals[k, j], 0.0), 1.0)
        return out
    return moved


def screen_table(bank, tau0, r0, moves, explore_ftol):
    zs = bank.series
    P = len(zs)
    starts = [moves(tau0[p]) for p in range(P)]
    M = len(starts[0])
    S = np.vstack(starts)
    owners = np.repeat(np.arange(P), M)
    lin = linear_residuals(zs, S, owners).reshape(P, M)
    s3 = polish_starts(zs, S, owners, max_iter=3, ftol=explore_ftol)["residual_norm"].reshape(P, M)
    conv = polish_starts(zs, S, owners, ftol=explore_ftol)
    full, it = conv["residual_norm"].reshape(P, M), conv["n_iter"].reshape(P, M)
    best = full.min(axis=1)
    improves = best < r0 * (1.0 - PROMISING)
    rows = []
    for name, score, screen_cost in (("bounded linear fit", lin, 0), ("3 LM iterations", s3, 3 * M)):
        order = np.argsort(score, axis=1, kind="stable")
        for m in KEEP:
            top = np.take_along_axis(full, order[:, :m], 1).min(axis=1)
            iters = screen_cost + np.take_along_axis(it, order[:, :m], 1).sum(axis=1).mean()
            rows.append((name, m, np.mean(top <= best * (1 + 1e-6)), np.mean((top < r0 * (1 - PROMISING))[improves]),
                         iters))
    return M, it.sum(axis=1).mean(), improves.mean(), rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    numba.set_num_threads(1)
    t0 = time.perf_counter()
    bank = Bank()
    opts = ad.FitOptions()
    n_perturb = AUTO_COUNTS["n_perturb"][0]  # a round's perturbations where the atlas has rows (N = 6)
    kinds, vals = perturbation_table(N, opts.perturb_rounds * n_perturb, opts.seed)
    phases = [
        ("pair swaps, round 1", {"swap_rounds": 0, "n_perturb": 0}, swaps),
        ("perturbations, round 1", {"n_perturb": 0}, perturbations(kinds[:n_perturb], vals[:n_perturb])),
    ]
    lines = [
        f"Bank: {len(bank)} series (benchmarks/results/bank.md), N = {N}, c in [-1, 1]; the library's default "
        f"options otherwise; exploration tolerance {opts.explore_ftol:g}; one thread; load average at start "
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores.",
        "",
        "| moves | predictor | m converged | holds the round's best move | holds an improving move, where one "
        "exists | LM iterations per series (screen + m) | converging every move |",
        "|---|---|---|---|---|---|---|",
    ]
    notes, found_rows = [], []
    for label, kw, moves in phases:
        tau0, r0 = state(bank, **kw)
        M, every, share, rows = screen_table(bank, tau0, r0, moves, opts.explore_ftol)
        notes.append(f"- {label}: {M} moves a series; an improving move exists in {share:.1%} of the series; "
                     f"converging every move costs {every:.0f} LM iterations a series.")
        for name, m, holds_best, holds_imp, iters in rows:
            found_rows.append((label, name, m, holds_best, holds_imp, iters))
            lines.append(f"| {label} | {name} | {m} | {holds_best:.1%} | {holds_imp:.1%} | {iters:.0f} | {every:.0f} |")
    found = {(lab, name, m): imp for lab, name, m, _, imp, _ in found_rows}
    sw = found[("pair swaps, round 1", "3 LM iterations", 5)]
    pe = found[("perturbations, round 1", "3 LM iterations", 3)]
    text = "\n".join([
        "# Screening the search's moves before converging them", "",
        "Not kept. A screen cheap enough to matter misses many of the improvements the moves exist for: of the "
        f"series where a perturbation improves the fit, the best 3 of {n_perturb} by the 3-iteration screen hold one in "
        f"{pe:.1%}; of those where a swap does, the best 5 of 15 hold one in {sw:.1%}, for about a third of the "
        "iterations. Where a move lands is decided by the LM path from it, not by the fit near its start.", "",
        *notes, "", *lines, "",
        f"Total benchmark time {time.perf_counter() - t0:.0f} s.", ""])
    Path(args.out).write_text(results_header() + text)
    print(text)


if __name__ == "__main__":
    main()
