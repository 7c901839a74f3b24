"""Option sets that could replace the default search: quality and CPU time against it, measured alike.

The retrieval screen (`retrieval: "jumps"`) finds basins that the random starts and the
perturbation rounds otherwise pay for, so with it some of their budget may go. Each
candidate is scored on the reference bank as benchmarks/bench_start_strategy.py scores a
strategy (the bank as one call with its groups; within 1 % of the best-known optimum,
overall and on the real-recording series; c = best-known's where no near-tie lies within
5 %; the ambiguity flag's recall of the near-ties within 1 % and its false-flag rate;
seed 0 against seed 1 in the unambiguous series; every series fitted alone), and its
CPU time is measured in `--reps` rounds in which every candidate runs once, in turn, so
that the machine's drift falls on all of them alike (median and range given).

A candidate is not the default: a default is rerun with the study, its reproduction
notes and the 1,200-cohort calibration (docs/calibration.csv).

    NUMBA_NUM_THREADS=1 python benchmarks/bench_default_candidates.py [--reps 3]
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
from bank import Bank  # noqa: E402
from bench_start_strategy import flags, score, seed_agreement  # noqa: E402

OUT = Path(__file__).parent / "results" / "default_candidates.md"
R = {"retrieval": "jumps"}
CANDIDATES = [
    ("default", {}),
    ("default + retrieval", R),
    ("retrieval, 1 perturbation round", {**R, "perturb_rounds": 1}),
    ("retrieval, 5 polished, 1 perturbation round", {**R, "n_polish": 5, "perturb_rounds": 1}),
    ("retrieval, 5 polished, 1 perturbation round, 50 random starts",
     {**R, "n_polish": 5, "perturb_rounds": 1, "n_random_starts": 50}),
    ("retrieval (16 nearest), 5 polished, 1 perturbation round, 50 random starts",
     {**R, "retrieval_k": 16, "n_polish": 5, "perturb_rounds": 1, "n_random_starts": 50}),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=3, help="rounds of the timed cohort fit")
    args = ap.parse_args()
    t0 = time.perf_counter()
    numba.set_num_threads(1)
    bank = Bank()
    zs, g = bank.series, bank.group_ids()
    real = np.char.startswith(bank.groups.astype(str), "real")
    ad.fit_gaussians(zs[:3], **R)  # compile / load the cache, the atlas and the table outside the timing
    ms = {label: [] for label, _ in CANDIDATES}
    fits = {}
    for _ in range(args.reps):
        for label, kw in CANDIDATES:
            t = time.process_time()
            fits[label] = ad.fit_gaussians(zs, groups=g, **kw)
            ms[label].append((time.process_time() - t) / len(zs) * 1e3)
    lines = [
        f"Bank: {len(zs)} series (benchmarks/results/bank.md), N = 6, c in [-1, 1]; one thread, CPU time; "
        f"{args.reps} rounds of the timed cohort fit, every candidate once per round in turn; load average at "
        f"start {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores.",
        "",
        "| candidate | within 1% | real (72) | c = best-known's, untied (n = "
        f"{np.sum(~bank.tie_5)}) | ambiguity recall / false flags | seed 0 vs 1 same c, unambiguous (n = "
        f"{np.sum(~bank.tie_1)}) | alone: within 1% / ms | cohort never worse than alone | ms per series, median "
        "[range] | ms against the default's, median of the rounds |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    base = np.array(ms["default"])
    for label, kw in CANDIDATES:
        f0 = fits[label]
        r, c, w1, w5, dc = score(bank, f0)
        rec, false = flags(bank, f0)
        s_unamb, _ = seed_agreement(bank, f0, ad.fit_gaussians(zs, groups=g, seed=1, **kw))
        t = time.process_time()
        alone = [ad.fit_gaussians(z, **kw) for z in zs]
        ms_alone = (time.process_time() - t) / len(zs) * 1e3
        ra = np.array([f.residual_norm for f in alone])
        never_worse = np.all(r <= ra * (1 + 1e-12))
        m = np.array(ms[label])
        lines.append(
            f"| {label} `{kw}` | {w1.mean():.1%} | {w1[real].mean():.1%} | {np.mean(dc[~bank.tie_5] < 0.05):.1%} | "
            f"{rec:.1%} / {false:.1%} | {s_unamb:.1%} | {np.mean(ra <= 1.01 * bank.best_residual):.1%} / "
            f"{ms_alone:.1f} | {'yes' if never_worse else 'NO'} | {np.median(m):.1f} [{m.min():.1f}-{m.max():.1f}] | "
            f"{np.median(m / base):.2f} |")
        print(lines[-1], flush=True)
    text = "\n".join(["# Candidates for the default search", "", *lines, "",
                      f"Total benchmark time {time.perf_counter() - t0:.0f} s.", ""])
    OUT.write_text(results_header() + text)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
