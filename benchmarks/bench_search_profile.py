"""Where the ST search's CPU time goes, phase by phase, on the reference bank.

Each phase is measured as the difference between two runs of `fit_gaussians` on the
whole bank (one call, one thread, CPU time) that differ by that phase only:
the atlas screen, random-start screening and polishes (swap_rounds = n_perturb =
cohort_rounds = 0), + swaps,
+ perturbation rounds (= pass 1), + cohort passes (= the default), with the LM
iterations each adds (`STFit.n_iter`); and the cost of one bounded linear fit at fixed
means (`_local.linear_residuals`, what a pool or atlas screen runs per row). Writes
benchmarks/results/search_profile.md, headed by the commit and the command.

    NUMBA_NUM_THREADS=1 nice -n 10 python benchmarks/bench_search_profile.py [--options '{...}']
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import actiondecomp as ad  # noqa: E402
from _local import linear_residuals  # noqa: E402
from _provenance import results_header  # noqa: E402
from bank import Bank  # noqa: E402

OUT = Path(__file__).parent / "results" / "search_profile.md"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--options", default="{}", help="base FitOptions (JSON) whose phases are measured")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    base = json.loads(args.options)
    numba.set_num_threads(1)
    bank = Bank()
    zs, g = bank.series, bank.group_ids()
    ad.fit_gaussians(zs[:3], **base)
    steps = [
        ("atlas screen, random-start screening + polishes", {"swap_rounds": 0, "n_perturb": 0, "cohort_rounds": 0}),
        ("+ swaps", {"n_perturb": 0, "cohort_rounds": 0}),
        ("+ perturbation rounds (pass 1)", {"cohort_rounds": 0}),
        ("+ cohort passes (the search)", {}),
    ]
    load = os.getloadavg()[0]

    def measure(kw):
        """(CPU ms per series, LM iterations per series, share within 1%) of one call."""
        t = time.process_time()
        fits = ad.fit_gaussians(zs, groups=g, **{**base, **kw})
        ms = (time.process_time() - t) / len(zs) * 1e3
        it = float(np.mean([f.n_iter for f in fits]))
        return ms, it, np.mean(np.array([f.residual_norm for f in fits]) <= 1.01 * bank.best_residual)

    rows, prev_ms, prev_it = [], 0.0, 0.0
    for label, kw in steps:
        ms, it, w1 = measure(kw)
        d_ms, d_it = ms - prev_ms, it - prev_it
        rows.append(f"| {label} | {ms:.2f} | {d_ms:.2f} | {it:.0f} | {d_it:.0f} | "
                    f"{(d_ms / d_it * 1e3 if d_it > 0 else float('nan')):.1f} | {w1:.1%} |")
        print(rows[-1], flush=True)
        prev_ms, prev_it = ms, it
    # for reference, outside the chain: the same first phase without the atlas (the
    # search's fallback where the atlas holds no rows: more random starts)
    ms, it, w1 = measure({**steps[0][1], "atlas": "none"})
    reference = (f"For reference, the first phase with `atlas: none` (the search where the atlas holds no rows, "
                 f"with more random starts in its place): {ms:.2f} ms and {it:.0f} LM iterations per series, "
                 f"{w1:.1%} within 1%.\n")
    # one bounded linear fit at fixed means
    rng = np.random.default_rng(0)
    M = 2000
    taus = rng.uniform(0, 1, (M * 40, 6))
    owners = np.repeat(np.arange(40), M)
    linear_residuals(zs[:40], taus[:40], np.arange(40))  # loads the kernel from the cache first
    t = time.process_time()
    linear_residuals(zs[:40], taus, owners)
    us_lin = (time.process_time() - t) / len(taus) * 1e6
    T = np.array([len(z) for z in zs])
    text = (f"Bank: {len(zs)} series, T {T.min()}-{T.max()} (median {int(np.median(T))}), N = 6, c in [-1, 1]; "
            f"one call with groups = the bank's groups, one thread, CPU time; base options {base or 'the defaults'}; "
            f"load average at start {load:.1f} on {os.cpu_count()} cores (shared machine).\n\n"
            "| phases run | ms per series | ms added | LM iterations per series | iterations added | "
            "us per added iteration | within 1% of best-known |\n|---|---|---|---|---|---|---|\n"
            + "\n".join(rows) + "\n\n" + reference
            + f"\nOne bounded linear fit at fixed means (basis + BVLS, no Jacobian): {us_lin:.2f} us "
              f"(`linear_residuals`, {len(taus):,} rows on 40 series).\n")
    Path(args.out).write_text(results_header() + text)
    print(text)


if __name__ == "__main__":
    main()
