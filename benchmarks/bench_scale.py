"""Decomposition cost against cohort size: the library alone, and through the workflow with -j2.

Library (--series, default 3,000): `ad.fit_gaussians` on that many distinct series
(z_1..z_3 of simulated jumps, one cohort), all threads, wall time, with the default and
the "fast" options; the projection to 30,000 series is linear (pass 1 is per series, the
cohort passes cost pool_size linear fits per series).

Workflow:

For each size (default 1,000, 10,000, 100,000 trials) the simulator's design is
scaled (same 5 populations in the paper's proportions, ~9 trials per participant),
the bundle is simulated first (not timed), then

    snakemake -j2 results/scale_<n>/decomposition/k3_N6/params.csv

is timed from no decomposition outputs: chunk jobs of decomposition.batch_size
trials plus the merge. The growth exponent is the slope of log(time) on
log(trials). Peak memory per job comes from Snakemake's benchmark files (max_rss).
Writes benchmarks/results/scale.md, headed by the commit and the command.

    python benchmarks/bench_scale.py [--series 3000] [--sizes 1000 10000 100000] [--fit '{...}']
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).parent))
from _provenance import results_header  # noqa: E402
from _series import EARLIER_DEFAULT  # noqa: E402
PAPER = {"td_child_female": (9, 86), "adult_female": (6, 61), "td_child_male": (10, 81),
         "adult_male": (5, 56), "dcd_child": (7, 59)}


def design_for(n: int) -> dict:
    total = sum(t for _, t in PAPER.values())
    out, left = {}, n
    pops = list(PAPER)
    for k, pop in enumerate(pops):
        t = left if k == len(pops) - 1 else round(n * PAPER[pop][1] / total)
        left -= t
        out[pop] = [max(1, round(t / 9.3)), t]
    return out


FAST = {"n_random_starts": 38, "screen_iter": 4, "n_polish": 4, "n_perturb": 0, "atlas": "none"}
PREV = EARLIER_DEFAULT  # the default before the atlas screen


def library_speed(n_series: int) -> list[str]:
    """Wall time of fit_gaussians on n_series distinct series, default and fast options."""
    import numba

    import actiondecomp as ad

    zs = []
    seed = 100
    while len(zs) < n_series:
        b = ad.simulate_cohort(seed=seed)
        zs += [ad.spatial_basis(Y).scores[:, i] for Y in b.angles for i in range(3)]
        seed += 1
    zs = zs[:n_series]
    ad.fit_gaussians(zs[:3])  # compile / load the numba cache outside the timing
    threads = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(threads)
    lines = [f"Library: fit_gaussians on {n_series:,} distinct series (z_1..z_3 of simulated jumps, one call = one "
             f"cohort), {threads} threads, wall time; load average at start {os.getloadavg()[0]:.1f}.", "",
             "| options | wall (s) | ms per series (wall) | series/s | 30,000 series, projected (s) |",
             "|---|---|---|---|---|"]
    for label, kw in (("default", {}), ("previous default " + json.dumps(PREV), PREV),
                      ("fast " + json.dumps(FAST), FAST)):
        t = time.perf_counter()
        ad.fit_gaussians(zs, **kw)
        dt = time.perf_counter() - t
        lines.append(f"| {label} | {dt:.1f} | {dt / n_series * 1e3:.2f} | {n_series / dt:,.0f} | "
                     f"{dt / n_series * 30000:.0f} |")
        print(lines[-1], flush=True)
    return lines


def snakemake(args, cfg_path):
    # targets first: --configfile takes every path after it
    exe = Path(sys.executable).with_name("snakemake")
    cmd = [str(exe), *args, "-j2", "--configfile", str(cfg_path)]
    with open(REPO / "results" / "bench_scale.log", "a") as log:
        subprocess.run(cmd, cwd=REPO, check=True, stdout=log, stderr=subprocess.STDOUT)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--series", type=int, default=3000, help="library timing on this many series (0: skip)")
    ap.add_argument("--sizes", type=int, nargs="*", default=[1000, 10000, 100000])
    ap.add_argument("--fit", default="{}", help="decomposition.fit as JSON (default: library defaults)")
    ap.add_argument("--keep", action="store_true", help="keep results/scale_* afterwards")
    args = ap.parse_args()
    head = library_speed(args.series) + [""] if args.series else []
    rows = []
    for n in args.sizes:
        dataset = f"scale_{n}"
        batch = max(200, math.ceil(n / 8))  # 8 chunks: 4 rounds of 2 parallel jobs
        cfg = {"dataset": dataset, "simulation": {"design": design_for(n)},
               "decomposition": {"batch_size": batch, "fit": json.loads(args.fit)}}
        cfg_path = REPO / "results" / f".{dataset}.yaml"
        cfg_path.parent.mkdir(exist_ok=True)
        cfg_path.write_text(json.dumps(cfg))
        out = REPO / "results" / dataset
        shutil.rmtree(out, ignore_errors=True)
        t = time.perf_counter()
        snakemake([f"results/{dataset}/ingest/bundle"], cfg_path)
        t_sim = time.perf_counter() - t
        t = time.perf_counter()
        snakemake([f"results/{dataset}/decomposition/k3_N6/params.csv"], cfg_path)
        t_dec = time.perf_counter() - t
        rss = []
        for f in (out / "benchmarks").rglob("*.tsv") if (out / "benchmarks").exists() else []:
            if "decompose" in str(f):
                rss.append(pd.read_csv(f, sep="\t")["max_rss"].max())
        tab = pd.read_csv(out / "decomposition" / "k3_N6" / "params.csv")
        rows.append({"trials": n, "chunks": math.ceil(n / batch), "simulate_s": t_sim, "decompose_s": t_dec,
                     "trials_per_s": n / t_dec, "max_rss_mb": max(rss) if rss else float("nan"),
                     "mean_r2": tab["r2_trial"].mean()})
        print(rows[-1], flush=True)
        if not args.keep:
            shutil.rmtree(out, ignore_errors=True)
        cfg_path.unlink()
    df = pd.DataFrame(rows)
    slope = np.polyfit(np.log(df["trials"]), np.log(df["decompose_s"]), 1)[0] if len(df) > 1 else float("nan")
    lines = head + ["Workflow (-j2, decomposition.batch_size = max(200, n/8)):", "", "| trials | chunk jobs | simulate (s) | decompose, wall (s) | trials/s | peak RSS per job (MB) | mean trial R^2 |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['trials']:,} | {r['chunks']} | {r['simulate_s']:.1f} | {r['decompose_s']:.1f} | "
                     f"{r['trials_per_s']:,.0f} | {r['max_rss_mb']:.0f} | {r['mean_r2']:.4f} |")
    lines.append("")
    if len(df) > 1:
        lines.append(f"Growth exponent (slope of log time on log trials): {slope:.2f}.")
    if len(df):
        per = df["decompose_s"].iloc[-1] / df["trials"].iloc[-1]
        lines.append(f"fit options: {args.fit}. 100,000 trials projected linearly from {df['trials'].iloc[-1]:,}: "
                     f"{per * 100000:.0f} s.")
    text = results_header() + "\n".join(lines) + "\n"
    print(text)
    (REPO / "benchmarks" / "results" / "scale.md").write_text(text)


if __name__ == "__main__":
    sys.exit(main())
