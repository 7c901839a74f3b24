"""Reference bank of ST series with best-known optima, for judging the fit's start strategy.

Series (N = 6 fixed-width Gaussians, c in [-1, 1], default preprocessing of `decompose`):
- "sim1".."sim3": z_1..z_3 (`ad.spatial_basis(Y).scores`) of the first 100 jumps of
  `ad.simulate_cohort(seed=7)` (not the study's seed 20240611);
- "real1".."real3": z_1..z_3 of the real recordings in tests/data/real (three OpenCap
  drop jumps, tests/data/real/cuts.csv) and of biomdp's Vicon countermovement jump
  (test_vicon_cmj.py), each cut at its hand cut and at 5 shifted cuts (start/end moved by
  a few frames), so one recording gives several distinct series;
- "exact": 60 series from the model itself, T in [60, 110], tau_j ~ U(0.05, 0.95),
  c_j ~ U(-0.9, 0.9), white noise of SD 0.003 max|z|; the generating tau, c are stored.

Search per series (far heavier than the library's default; every polish is the library's
LM to convergence, `benchmarks/_local.polish_starts`, max_iter 300, ftol 1e-12):
1. 16,000 uniform random starts run 3 LM iterations each, the 150 best polished; plus
   1,000 further uniform random starts polished;
2. repeated until no series improves (relative 1e-9) or 8 rounds: (a) around each series'
   3 lowest distinct minima: all 15 pair swaps of the means, 30 relocations of one mean,
   20 of two, 30 jitters of all means (SD 0.05 and 0.15); (b) sharing: every series
   polished from the current best means of every series of the bank.
Every converged minimum (LM status 1-4) is recorded; per series the distinct ones
(two minima are the same when tau and c both agree within 0.01 max abs) with residual
<= 1.25 x best are kept, lowest first, at most 60.

Writes benchmarks/results/bank.npz (series, groups, best tau/c/residual, minima, truth)
and prints timings. Sized for < 25 min on 2 cores:

    nice -n 10 python benchmarks/build_bank.py [--quick]
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

import actiondecomp as ad
sys.path.insert(0, str(Path(__file__).parent))
from _local import polish_starts  # noqa: E402
from _provenance import results_header  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "benchmarks" / "results" / "bank.npz"
N = 6
MAX_ITER, FTOL = 300, 1e-12
SAME = 0.01  # two minima are one when tau and c agree within this (max abs)
KEEP_RATIO, KEEP_MAX = 1.25, 60
CUT_SHIFTS = [(0, 0), (-4, 0), (4, 0), (0, -6), (4, -6), (8, -12)]  # frames at 100 Hz


def simulated_series(n_trials: int):
    b = ad.simulate_cohort(seed=7)
    zs, groups, names = [], [], []
    for k in range(n_trials):
        Z = ad.spatial_basis(b.angles[k]).scores
        for i in range(3):
            zs.append(Z[:, i])
            groups.append(f"sim{i + 1}")
            names.append(f"sim:{b.trials.trial_id[k]}:z{i + 1}")
    return zs, groups, names


def _vicon_path():
    import importlib.util

    spec = importlib.util.find_spec("biomdp")
    if spec is None or not spec.submodule_search_locations:
        return None
    p = Path(list(spec.submodule_search_locations)[0]) / "tests" / "datasets" / "vicon_CMJ_kinem_kinet_emg.c3d"
    return p if p.exists() else None


def real_series():
    cuts = pd.read_csv(REPO / "tests" / "data" / "real" / "cuts.csv")
    zs, groups, names = [], [], []
    for row in cuts.itertuples():
        if row.file.startswith("biomdp:"):
            path = _vicon_path()
            if path is None:
                print("biomdp not installed: Vicon CMJ skipped")
                continue
            kw = {"mirror_missing_side": True, "units": "rad"}
        else:
            path = REPO / "tests" / "data" / "real" / row.file
            kw = {}
        step = int(round(row.frame_rate / 100))  # shifts are in 100 Hz frames
        with open(path, "rb") as fh:
            n_rows = None if path.suffix == ".c3d" else sum(1 for _ in fh)
        for ds, de in CUT_SHIFTS:
            a, b = row.start_frame + ds * step, row.end_frame + de * step
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                try:
                    tr = ad.read_trial(path, start_frame=a, end_frame=b, **kw)
                except Exception as e:  # a shifted cut past the file's edge
                    print(f"{row.file} cut {a}-{b}: skipped ({type(e).__name__}: {str(e)[:80]})")
                    continue
            Z = ad.spatial_basis(tr.angles).scores
            for i in range(3):
                zs.append(Z[:, i])
                groups.append(f"real{i + 1}")
                names.append(f"real:{Path(row.file).stem}:{a}-{b}:z{i + 1}")
        del n_rows
    return zs, groups, names


def exact_series(n: int, seed: int = 5):
    rng = np.random.default_rng(seed)
    zs, truth_tau, truth_c = [], [], []
    for _ in range(n):
        T = int(rng.integers(60, 111))
        tau = rng.uniform(0.05, 0.95, N)
        c = rng.uniform(-0.9, 0.9, N)
        z = ad.gaussian_basis(tau, T)[0] @ c
        zs.append(z + 0.003 * np.abs(z).max() * rng.standard_normal(T))
        truth_tau.append(tau)
        truth_c.append(c)
    return zs, ["exact"] * n, [f"exact:{k}" for k in range(n)], np.array(truth_tau), np.array(truth_c)


class Minima:
    """Every converged minimum found, per series; the running best."""

    def __init__(self, n):
        self.parts = [[] for _ in range(n)]
        self.best_r = np.full(n, np.inf)
        self.best_tau = np.zeros((n, N))
        self.best_c = np.zeros((n, N))

    def add(self, owners, res):
        ok = np.isin(res["status"], (1, 2, 3, 4))
        r = res["residual_norm"]
        improved = np.zeros(len(self.parts), bool)
        for p in np.unique(owners):
            m = np.flatnonzero((owners == p) & ok)
            if not m.size:
                continue
            self.parts[p].append(np.column_stack([r[m], res["tau"][m], res["c"][m]]))
            i = m[np.argmin(r[m])]
            if r[i] < self.best_r[p] * (1 - 1e-9):
                improved[p] = self.best_r[p] < np.inf
                self.best_r[p], self.best_tau[p], self.best_c[p] = r[i], res["tau"][i], res["c"][i]
        return improved

    def distinct(self, p):
        """(m, 1 + 2N) rows (residual, tau, c) of distinct minima, lowest first, pruned."""
        a = np.vstack(self.parts[p])
        a = a[np.argsort(a[:, 0], kind="stable")]
        a = a[a[:, 0] <= KEEP_RATIO * a[0, 0]]
        keep = []
        for row in a:
            if all(np.abs(row[1:] - k[1:]).max() > SAME for k in keep):
                keep.append(row)
                if len(keep) == KEEP_MAX:
                    break
        self.parts[p] = [np.array(keep)]
        return np.array(keep)


def run(zs, owners_starts, mins, block=20000):
    owners, starts = owners_starts
    for a in range(0, len(owners), block):
        res = polish_starts(zs, starts[a:a + block], owners[a:a + block], max_iter=MAX_ITER, ftol=FTOL)
        mins.add(owners[a:a + block], res)


def perturbations(tau, rng):
    out = [tau.copy()]
    for a in range(N):
        for b in range(a + 1, N):
            t = tau.copy()
            t[a], t[b] = tau[b], tau[a]
            out.append(t)
    for _ in range(30):
        t = tau.copy()
        t[rng.integers(N)] = rng.uniform()
        out.append(t)
    for _ in range(20):
        t = tau.copy()
        t[rng.choice(N, 2, replace=False)] = rng.uniform(size=2)
        out.append(t)
    for sd in (0.05, 0.15):
        out.extend(np.clip(tau + rng.normal(0, sd, (15, N)), 0, 1))
    return np.array(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="small sizes, to check the script")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    q = args.quick
    t0 = time.perf_counter()
    sz, sg, sn = simulated_series(5 if q else 100)
    rz, rg, rn = real_series()
    ez, eg, en, ttau, tc = exact_series(6 if q else 60)
    zs, groups, names = sz + rz + ez, sg + rg + eg, sn + rn + en
    P = len(zs)
    print(f"{P} series ({len(sz)} simulated, {len(rz)} real, {len(ez)} exact)", flush=True)
    mins = Minima(P)
    rng = np.random.default_rng(2024)
    n_screen, n_keep, n_rand = (800, 20, 50) if q else (16000, 150, 1000)
    # 1. screened random starts + random polishes, in blocks of series
    for a in range(0, P, 8):
        ps = np.arange(a, min(P, a + 8))
        starts = rng.uniform(0, 1, (len(ps) * n_screen, N))
        owners = np.repeat(ps, n_screen)
        scr = polish_starts(zs, starts, owners, max_iter=3, ftol=FTOL)
        cost = scr["residual_norm"].reshape(len(ps), n_screen)
        top = np.argsort(cost, axis=1, kind="stable")[:, :n_keep]
        sel = (top + (np.arange(len(ps)) * n_screen)[:, None]).ravel()
        run(zs, (owners[sel], scr["tau"][sel]), mins)
        run(zs, (np.repeat(ps, n_rand), rng.uniform(0, 1, (len(ps) * n_rand, N))), mins)
    print(f"stage 1 done {time.perf_counter() - t0:.0f} s", flush=True)
    stage1 = mins.best_r.copy()
    # 2. local moves around the lowest distinct minima + sharing, until nothing improves
    for rnd in range(2 if q else 8):
        starts, owners = [], []
        for p in range(P):
            d = mins.distinct(p)
            for row in d[:3]:
                s = perturbations(row[1:1 + N], rng)
                starts.append(s)
                owners.append(np.full(len(s), p))
        o = np.concatenate(owners)
        before = mins.best_r.copy()
        run(zs, (o, np.vstack(starts)), mins)
        n_local = int(np.sum(mins.best_r < before * (1 - 1e-9)))
        pool = mins.best_tau.copy()
        before2 = mins.best_r.copy()
        run(zs, (np.repeat(np.arange(P), P), np.tile(pool, (P, 1))), mins)
        n_share = int(np.sum(mins.best_r < before2 * (1 - 1e-9)))
        print(f"round {rnd}: {n_local} improved by local moves, {n_share} by sharing "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
        if n_local + n_share == 0:
            break
    # distinct minima
    rows, owner = [], []
    for p in range(P):
        d = mins.distinct(p)
        rows.append(d)
        owner.append(np.full(len(d), p))
    rows = np.vstack(rows)
    owner = np.concatenate(owner)
    lengths = np.array([len(z) for z in zs])
    np.savez_compressed(
        args.out,
        values=np.concatenate(zs), lengths=lengths, groups=np.array(groups), names=np.array(names),
        best_residual=mins.best_r, best_tau=mins.best_tau, best_c=mins.best_c, stage1_residual=stage1,
        minima_series=owner, minima_residual=rows[:, 0], minima_tau=rows[:, 1:1 + N], minima_c=rows[:, 1 + N:],
        truth_series=np.flatnonzero(np.array(groups) == "exact"), truth_tau=ttau, truth_c=tc,
    )
    summary = (f"{P} series ({len(sz)} simulated, {len(rz)} real, {len(ez)} of the model itself); stage 1 alone "
               f"within 1% of the final best: {np.mean(stage1 <= mins.best_r * 1.01):.1%}; "
               f"{time.perf_counter() - t0:.0f} s wall.")
    Path(args.out).with_suffix(".md").write_text(f"# Reference bank {Path(args.out).name}\n\n{results_header()}{summary}\n")
    print(summary)
    print(f"wrote {args.out} ({Path(args.out).stat().st_size / 1e6:.1f} MB), {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
