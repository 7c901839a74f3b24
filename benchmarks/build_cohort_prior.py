"""Build the cohort estimator's shipped prior (src/actiondecomp/gaussians/cohort_jumps.npz).

Reference cohorts: z_1..z_3 of every trial of `ad.simulate_cohort(seed=s)` for s in
--seeds (default 8001..8004, 4 x 343 trials, 148 participants; seeds no study, the
reference bank, the atlas, the retrieval table of earlier versions or the calibration's first 1,000 cohorts
use), pooled per component. The real recordings of tests/data/real are not used: they
are the held-out evaluation of benchmarks/bench_estimators.py.

Template: for each component, the atlas rows and `default_starts(6)` are screened by the
pooled cohort's cost at shared means (`cohort_template`'s cost), the --candidates lowest
are refined, and distinct refined templates (max-abs difference > 0.02) are the
candidate configurations. Configurations of near-equal cost label the Gaussians
differently (the best two of the first reference cohort swap G5 and G6: cost 44.1 and
46.1), so the choice among them is made on what the study needs: among the candidates
whose mean ST R^2 after the cohort fit is within --r2-tol (0.001) of the best
candidate's, the one whose 12 parameters (tau and c) have the highest mean ICC(1)
across the reference participants' trials. For ST-1 the candidates are first restricted to the paper's labelling where one
fits within the tolerance: G6 in the second half of the jump (sec. 4.3 and Fig. 7:
"the distributions of adults' tau_1,2 and tau_1,6 peak closer to the end of trial"),
so that c_1,6 is the weight the paper tests. The participants of these cohorts
choose the labelling only; no class label is read, and the evaluation cohorts are
others.
The shipped prior is `estimate_prior` of the pooled reference cohort from that template.

    nice -n 10 python benchmarks/build_cohort_prior.py [--seeds 8001 8002 8003 8004]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import actiondecomp as ad
from actiondecomp.gaussians import cohort as C
from actiondecomp.gaussians.fit import atlas_screen_rows, default_starts
from actiondecomp.spatial import spatial_basis
from actiondecomp.stats.reliability import icc1

sys.path.insert(0, str(Path(__file__).parent))
from _provenance import results_header  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "src" / "actiondecomp" / "gaussians" / "cohort_jumps.npz"
REPORT = REPO / "benchmarks" / "results" / "cohort_prior.md"
N = 6


def reference(seeds):
    zs, groups, pid = [], [], []
    for s in seeds:
        b = ad.simulate_cohort(seed=s)
        for Y, p in zip(b.angles, b.trials["participant"]):
            Z = spatial_basis(Y).scores
            zs.extend(Z[:, i] for i in range(3))
            groups.extend(range(3))
            pid.extend([f"{s}:{p}"] * 3)
    return zs, np.array(groups), np.array(pid)


def candidates(series, n_candidates):
    # the subset of series `estimate_prior` sets its template with
    series = [series[i] for i in C._subset(series, np.arange(len(series)), C._TEMPLATE_SERIES)]
    rows = np.vstack([atlas_screen_rows(N, "jumps"), default_starts(N)])
    res = C._template_residual(series, N)
    cost = np.array([float(np.sum(res(r) ** 2)) for r in rows])
    out = []
    for r in rows[np.argsort(cost, kind="stable")[:n_candidates]]:
        t = C.cohort_template(series, N, start=r)
        if all(np.abs(t - o).max() > 0.02 for o in out):
            out.append(t)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[8001, 8002, 8003, 8004])
    ap.add_argument("--candidates", type=int, default=10)
    ap.add_argument("--r2-tol", type=float, default=0.001)
    a = ap.parse_args(argv)
    zs, groups, pid = reference(a.seeds)
    lines = [f"# The cohort estimator's shipped prior\n\n{results_header(argv)}",
             "Candidates: distinct refined common templates; chosen: within the R^2 tolerance "
             f"({a.r2_tol}) of the best, ST-1 with G6 in the second half (the paper's labelling), the highest "
             "mean ICC(1) of the 12 parameters.\n",
             f"Reference cohorts: seeds {a.seeds} ({len(zs) // 3} trials, {len(set(pid))} participants).\n"]
    arrays = {}
    chosen = []
    for g in range(3):
        idx = np.flatnonzero(groups == g)
        series = [zs[i] for i in idx]
        lines += [f"\n## ST-{g + 1}\n", "| template tau | cost | mean ST R^2 | mean ICC (12 parameters) | "
                  "ICC c_j | chosen |", "|---|---|---|---|---|---|"]
        rows = []
        res = C._template_residual(series, N)
        for t in candidates(series, a.candidates):
            start = C.CohortPrior(np.array([0]), t[None], np.zeros((1, 2 * N)), np.eye(2 * N)[None], np.ones(1),
                                  np.zeros(1, np.int64), source="given")
            fits, prior = C.fit_cohort(series, N, start=start)
            th = np.array([np.r_[f.tau, f.c] for f in fits])
            icc = np.array([icc1(th[:, j], pid[idx]) for j in range(2 * N)])
            rows.append((t, float(np.sum(res(t) ** 2)), float(np.mean([f.r2 for f in fits])), icc, prior))
        best_r2 = max(r[2] for r in rows)
        ok = [r for r in rows if r[2] >= best_r2 - a.r2_tol]
        if g == 0 and any(r[0][N - 1] > 0.5 for r in ok):
            # the paper's labelling of ST-1 (sec. 4.3, Fig. 7): G6 late in the jump
            ok = [r for r in ok if r[0][N - 1] > 0.5]
        pick = max(ok, key=lambda r: float(np.nanmean(r[3])))
        for r in rows:
            lines.append(f"| {np.round(r[0], 3).tolist()} | {r[1]:.2f} | {r[2]:.5f} | {np.nanmean(r[3]):.3f} | "
                         f"{np.round(r[3][N:], 2).tolist()} | {'yes' if r is pick else ''} |")
        chosen.append(pick[4])
    prior = C.CohortPrior(np.arange(3, dtype=np.int64), np.concatenate([p.template for p in chosen]),
                          np.concatenate([p.mean for p in chosen]), np.concatenate([p.cov for p in chosen]),
                          np.concatenate([p.noise for p in chosen]), np.concatenate([p.n_series for p in chosen]),
                          source="shipped")
    arrays.update({f"N{N}_{k}": v for k, v in prior.to_arrays().items()})
    np.savez(OUT, seeds=np.array(a.seeds), **arrays)
    REPORT.write_text("\n".join(lines) + f"\n\nWritten: `{OUT.relative_to(REPO)}`.\n")
    print(REPORT.read_text())


if __name__ == "__main__":
    main()
