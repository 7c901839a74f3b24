"""How far the shipped basin atlas can take the ST search, and how well its screens rank it.

Every row of the "jumps" atlas (1,024 mean configurations, N = 6) is run on every
bank series three ways, one start at a time and no strategy around it:

- the bounded linear fit at the row (`linear_residuals`: what the atlas screen ranks by);
- 3 LM iterations from the row (`polish_starts(max_iter=3)`: what the screened rows get);
- LM to convergence from the row (`polish_starts`).

It reports the ceiling (share of series for which *some* row converges within 1% of
the best-known optimum: no ranking of these rows can do better), the share reached
when only the K best rows of each screen are converged, the cost of each step, and
the ceiling per bank group. The atlas is built from simulator seeds that the bank
never uses (benchmarks/results/atlas.md); the real-recording groups are the ones it
has never seen anything like. Writes benchmarks/results/atlas_ceiling.md, headed by
the commit and the command.

    NUMBA_NUM_THREADS=2 python benchmarks/bench_atlas_ceiling.py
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
from actiondecomp.gaussians import linear_residuals, polish_starts  # noqa: E402
from actiondecomp.gaussians._atlas import atlas_rows  # noqa: E402
from _provenance import results_header  # noqa: E402
from bank import Bank  # noqa: E402

OUT = Path(__file__).parent / "results" / "atlas_ceiling.md"
KS = (1, 2, 4, 8, 16, 32, 64, 128, 256, 1024)


def _cpu(fn, *args, **kw):
    t = time.process_time()
    out = fn(*args, **kw)
    return out, time.process_time() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    bank = Bank()
    P, rows = len(bank), atlas_rows("jumps", 6)
    M = len(rows)
    owners, starts = np.repeat(np.arange(P), M), np.tile(rows, (P, 1))
    polish_starts(bank.series[:2], rows[:4], np.array([0, 0, 1, 1]))  # compile or load the kernels
    load = os.getloadavg()[0]
    lin, t_lin = _cpu(linear_residuals, bank.series, starts, owners)
    three, t_three = _cpu(polish_starts, bank.series, starts, owners, max_iter=3)
    full, t_full = _cpu(polish_starts, bank.series, starts, owners)
    lin = lin.reshape(P, M)
    short = three["residual_norm"].reshape(P, M)
    ratio = full["residual_norm"].reshape(P, M) / bank.best_residual[:, None]
    hit = ratio <= 1.01
    iters = full["n_iter"].mean()
    n = P * M

    def reached(score, k):
        top = np.argsort(score, axis=1, kind="stable")[:, :k]
        return np.take_along_axis(hit, top, 1).any(axis=1).mean()

    table = "\n".join(f"| {k} | {reached(lin, k):.1%} | {reached(short, k):.1%} |" for k in KS)
    groups = sorted(set(bank.groups))
    ceiling = hit.any(axis=1)
    per_group = " / ".join(f"{ceiling[bank.groups == g].mean():.0%}" for g in groups)
    # where the first row that converges into the best basin sits in each screen's order
    def first_rank(score):
        order = np.argsort(score, axis=1, kind="stable")
        ranked = np.take_along_axis(hit, order, 1)
        return np.array([np.argmax(r) + 1 for r, c in zip(ranked, ceiling) if c])

    r_lin, r_short = first_rank(lin), first_rank(short)
    miss = ratio.min(axis=1)[~ceiling]
    text = (
        f"Bank: {P} series (benchmarks/results/bank.md), N = 6, c in [-1, 1]; atlas \"jumps\": {M} rows. "
        f"{numba.get_num_threads()} threads, CPU time summed over threads; load average at start {load:.1f} "
        f"on {os.cpu_count()} cores.\n\n"
        f"Cost per row and series: bounded linear fit {t_lin / n * 1e6:.1f} us; 3 LM iterations "
        f"{t_three / n * 1e6:.1f} us; LM to convergence {t_full / n * 1e6:.1f} us "
        f"({iters:.1f} iterations on average, {t_full / n / iters * 1e6:.1f} us per iteration).\n\n"
        f"**Ceiling**: some atlas row converges within 1% of the best-known optimum for "
        f"{ceiling.mean():.1%} of the series ({' / '.join(groups)}: {per_group}). "
        f"For the other {(~ceiling).sum()} the best row ends a median {np.median(miss) - 1:.1%} above "
        f"the best-known (within 5%: {(miss <= 1.05).mean():.0%} of them).\n\n"
        "Share of series within 1% when each series converges only the K best rows of a screen:\n\n"
        "| K rows converged | ranked by the linear fit | ranked after 3 LM iterations |\n|---|---|---|\n"
        + table
        + f"\n\nWhere the series that can be reached find their first good row: median rank "
          f"{np.median(r_lin):.0f} (90th percentile {np.percentile(r_lin, 90):.0f}) in the linear order, "
          f"{np.median(r_short):.0f} ({np.percentile(r_short, 90):.0f}) after 3 iterations.\n")
    Path(args.out).write_text(results_header() + text)
    print(text)


if __name__ == "__main__":
    main()
