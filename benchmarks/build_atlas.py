"""Build the basin atlas shipped with the library (src/actiondecomp/gaussians/atlas_jumps.npz).

Training bank (kept apart from the reference bank benchmarks/results/bank.npz, which is
built from `simulate_cohort(seed=7)`, the real recordings in tests/data/real and model
series of seed 5, and from the study's seed 20240611): z_1..z_3 of every trial of
`ad.simulate_cohort(seed=s)` for s in --seeds (default 101..104; 343 trials each). No
real recording is used: every one the repository holds is in the reference bank.

Search per training series (heavier than the library's default): `fit_gaussians` on each
seed's cohort as one call, groups = component index, cohort_rounds 4, pool_per_series 3,
pool_screen 128, pool_polish 6. Candidate rows: each series' best means and its recorded
minima within --tie (default 1%) of its best.

Selection: greedy cover of the candidates by max-abs balls of radius --radius in tau
(each step takes the candidate whose ball holds the most uncovered candidates), rows in
the order chosen (most covering first), at most --rows. Writes the atlas (key tau_n6,
plus the seeds, radius and the share of candidates covered) and
benchmarks/results/atlas.md, headed by the commit and the command.

    nice -n 10 python benchmarks/build_atlas.py [--seeds 101 102 103 104] [--rows 1024] [--candidates C.npz]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import actiondecomp as ad

sys.path.insert(0, str(Path(__file__).parent))
from _provenance import results_header  # noqa: E402
from _series import training_series  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "src" / "actiondecomp" / "gaussians" / "atlas_jumps.npz"
REPORT = REPO / "benchmarks" / "results" / "atlas.md"
N = 6
SEARCH = {"cohort_rounds": 4, "pool_per_series": 3, "pool_screen": 128, "pool_polish": 6}


def training_candidates(seeds, tie):
    rows, n_series = [], 0
    for s in seeds:
        zs, comp = training_series(s)
        t = time.perf_counter()
        fits = ad.fit_gaussians(zs, N, groups=comp, **SEARCH)
        print(f"seed {s}: {len(zs)} series fitted in {time.perf_counter() - t:.0f} s", flush=True)
        n_series += len(zs)
        for f in fits:
            rows.append(f.tau[None])
            near = f.minima_residual <= tie * f.residual_norm
            rows.append(f.minima_tau[near])
    taus = np.vstack(rows)
    _, first = np.unique(np.round(taus, 9), axis=0, return_index=True)
    return taus[np.sort(first)], n_series


def greedy_cover(taus, radius, max_rows):
    """Indices of the chosen rows (most covering first) and the share of rows covered."""
    n = len(taus)
    nbrs = []
    for a in range(0, n, 256):
        ball = np.abs(taus[a:a + 256, None, :] - taus[None, :, :]).max(axis=2) <= radius
        nbrs.extend(np.flatnonzero(row) for row in ball)
    count = np.array([len(m) for m in nbrs])
    left = np.ones(n, bool)
    chosen = []
    while len(chosen) < max_rows:
        best = int(np.argmax(count))
        if count[best] == 0:
            break
        chosen.append(best)
        for m in nbrs[best][left[nbrs[best]]]:
            left[m] = False
            count[nbrs[m]] -= 1  # the balls holding m lose an uncovered row (the relation is symmetric)
    return np.array(chosen, dtype=np.int64), 1.0 - left.mean()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="+", default=[101, 102, 103, 104])
    ap.add_argument("--rows", type=int, default=1024)
    ap.add_argument("--radius", type=float, default=0.06)
    ap.add_argument("--tie", type=float, default=1.01)
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--candidates", default="", help="npz cache of the training candidates (read if present)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    cache = Path(args.candidates) if args.candidates else None
    if cache is not None and cache.exists():
        with np.load(cache) as d:
            if list(d["seeds"]) != args.seeds or float(d["tie"]) != args.tie:
                raise ValueError(f"candidates: {cache} holds seeds {list(d['seeds'])}, tie {float(d['tie'])}")
            taus, n_series = d["taus"], int(d["n_series"])
    else:
        taus, n_series = training_candidates(args.seeds, args.tie)
        if cache is not None:
            np.savez_compressed(cache, taus=taus, n_series=n_series, seeds=np.array(args.seeds), tie=args.tie)
    idx, covered = greedy_cover(taus, args.radius, args.rows)
    atlas = np.ascontiguousarray(taus[idx])
    np.savez_compressed(args.out, tau_n6=atlas, seeds=np.array(args.seeds), radius=args.radius,
                        covered=covered, n_series=n_series)
    text = (f"Atlas {Path(args.out).name}: {len(atlas)} rows (N = 6) from {len(taus)} candidate configurations "
            f"(best means and minima within {args.tie - 1:.0%} of the best) of {n_series} training series "
            f"(z_1..z_3 of `simulate_cohort(seed=s)`, s in {args.seeds}; search {SEARCH}); greedy cover radius "
            f"{args.radius} (max abs in tau) covers {covered:.1%} of the candidates; "
            f"{time.perf_counter() - t0:.0f} s wall.\n")
    REPORT.write_text(results_header() + text)
    print(text)


if __name__ == "__main__":
    main()
