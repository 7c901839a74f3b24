"""How often the fit lands in the best basin known, against the reference bank.

Bank: benchmarks/results/bank.npz (benchmarks/build_bank.py): 432 series (z_1..z_3 of
100 simulated jumps, of 24 cuts of 4 real recordings, and 60 series of the model itself),
each with a best-known optimum from a search far heavier than the library's and the
distinct minima that search met. Reported per strategy (all on the whole bank as one
call, i.e. one cohort; "default" with groups = the bank's groups, the way decompose_many
groups z_i of one action):
- within 1% / 5%: residual <= 1.01 / 1.05 x best-known, overall and per group;
- c = best-known's (max abs difference < 0.05) in the series with no near-tie within 5%
  (no recorded minimum with c > 0.3 away and residual within 5% of the best-known);
- ms per series (CPU time, one thread);
all in one run, so the rows are comparable (the machine is shared: the load average is
printed). The frontier (share within 1% against ms per series) is also written to
benchmarks/results/start_strategy_frontier.csv and drawn from it to start_strategy_frontier.png.
Then, for the default and the previous default (400 starts, 40 perturbations, no atlas):
seed 0 against seed 1 (same c within 0.05) in the unambiguous series (no near-tie
within 1%); the ambiguity flag's recall of the bank's near-ties and its false-flag rate;
every series fitted alone (one call each) against the bank as a cohort;
scipy.optimize.least_squares (trf, analytic Jacobian, 2N bounded) with K random starts on
a subset of the bank, the share within 1% against K and its cost, including K at the CPU
budget of the default and of the previous default; the share of ambiguous ST fits (STFit.ambiguity < 1.01) in the default simulated cohort.
Writes benchmarks/results/start_strategy.md, headed by the commit and the command.

    NUMBA_NUM_THREADS=1 nice -n 10 python benchmarks/bench_start_strategy.py [--scipy-every 6] [--skip-cohort]
    python benchmarks/bench_start_strategy.py --figure-only   # redraw the figure from start_strategy_frontier.csv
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
from _series import EARLIER_DEFAULT, scipy_fit  # noqa: E402
from bank import Bank  # noqa: E402

N = 6
OUT = Path(__file__).parent / "results" / "start_strategy.md"
FAST = {"n_random_starts": 38, "screen_iter": 4, "n_polish": 4, "n_perturb": 0, "atlas": "none"}
PREV = EARLIER_DEFAULT  # the default before the atlas screen
ATLAS = {"atlas": "jumps", "atlas_screen": 32, "atlas_polish": 6}
NEW = {}  # the library's default: 100 random starts, 30 perturbations, atlas screen 32/6
NEW_LABEL = "**default**: 100 starts, 30 perturbations x 3 rounds, atlas 32/6, 2 cohort passes"
PREV_LABEL = "previous default: 400 starts, 40 perturbations x 3 rounds, no atlas, 2 cohort passes"
STRATEGIES = [
    ("single start j/(N+1) (the paper's varpro.m setup)", {"strategy": "single"}),
    ("library default before the perturbations: 12 starts x 8 iterations, 3 polished, adjacent swaps",
     {"n_random_starts": 10, "screen_iter": 8, "n_polish": 3, "swap_rounds": 2, "swap_pairs": "adjacent",
      "n_perturb": 0, "cohort_rounds": 0, "explore_ftol": 1e-10, "atlas": "none"}),
    ("cheap + atlas: 2 starts, 2 polished, 1 swap round, atlas 32/6, pool 16/2",
     {"n_random_starts": 0, "n_polish": 2, "swap_rounds": 1, "n_perturb": 0, **ATLAS, "pool_screen": 16,
      "pool_polish": 2}),
    ("fast: 40 starts x 4, 4 polished, all-pair swaps, 2 cohort passes", FAST),
    ("fast + atlas 32/6", {**FAST, **ATLAS}),
    ("fast + 1 round of 20 perturbations + atlas 32/6", {**FAST, "n_perturb": 20, "perturb_rounds": 1, **ATLAS}),
    ("pass 1 of the previous default alone (cohort_rounds=0)", {**PREV, "cohort_rounds": 0}),
    (PREV_LABEL, PREV),
    ("previous default + atlas 32/6", {**PREV, **ATLAS}),
    ("default without the atlas screen (atlas: none)", {"atlas": "none"}),
    ("default with atlas 16/3", {"atlas_screen": 16, "atlas_polish": 3}),
    ("default with the atlas's first 256 rows", {"atlas_rows": 256}),
    ("default with 150 random starts", {"n_random_starts": 150}),
    ("pass 1 of the default alone (cohort_rounds=0)", {"cohort_rounds": 0}),
    (NEW_LABEL, NEW),
]


def score(bank, fits):
    r = np.array([f.residual_norm for f in fits])
    c = np.array([f.c for f in fits])
    w1, w5 = r <= bank.best_residual * 1.01, r <= bank.best_residual * 1.05
    dc = np.abs(c - bank.best_c).max(axis=1)
    return r, c, w1, w5, dc


def flags(bank, fits):
    """(ambiguity recall of the bank's near-ties within 1%, false-flag rate among the untied)."""
    amb = np.array([f.ambiguity for f in fits]) < ad.gaussians.AMBIGUOUS
    return amb[bank.tie_1].mean(), amb[~bank.tie_1].mean()


def seed_agreement(bank, fits0, fits1):
    c0, c1 = np.array([f.c for f in fits0]), np.array([f.c for f in fits1])
    same = np.abs(c0 - c1).max(axis=1) < 0.05
    return same[~bank.tie_1].mean(), same.mean()


def write_points(points, path):
    """The frontier's points as a tidy CSV (row, strategy, kind, ms_per_series, within_1pct): the figure's data."""
    import csv

    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["row", "strategy", "kind", "ms_per_series", "within_1pct"])
        for k, (label, ms, share, kind) in enumerate(points):
            w.writerow([k + 1, label, kind, f"{ms:.3f}", f"{share:.6f}"])


def frontier_figure(csv_path, path):
    """Share within 1% against CPU ms per series, drawn from write_points' CSV."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(csv_path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for r in rows:
        ms, share = float(r["ms_per_series"]), float(r["within_1pct"]) * 100
        # "retrieval": rows of runs that measured the retrieval screen, since removed
        # (docs/benchmarks.md, "Experiments not kept"), as the stored csv holds them
        style = {"default": ("k", "s"), "atlas": ("C3", "o"), "other": ("C0", "^"), "scipy": ("C2", "x"),
                 "retrieval": ("C1", "D")}[r["kind"]]
        ax.plot(ms, share, marker=style[1], color=style[0], ls="none", ms=7)
        ax.annotate(r["row"], (ms, share), textcoords="offset points", xytext=(5, 3), fontsize=8)
    ax.axhline(95, color="grey", lw=0.8, ls="--")
    ax.axvline(3, color="grey", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_ylim(0, 100)  # the goal line at 95 % stays in view
    ax.set_xlabel("CPU ms per series (one thread)")
    ax.set_ylabel("series within 1% of best-known (%)")
    ax.set_title("ST search frontier on the reference bank (dashed: the goal 95% at 3 ms)", fontsize=9)
    kinds = {"default": "default, fast, previous default", "atlas": "with the atlas screen",
             "other": "without the atlas", "retrieval": "with the retrieval screen", "scipy": "scipy least_squares"}
    for kind, text in kinds.items():
        color, marker = {"default": ("k", "s"), "atlas": ("C3", "o"), "other": ("C0", "^"), "scipy": ("C2", "x"),
                         "retrieval": ("C1", "D")}[kind]
        ax.plot([], [], marker=marker, color=color, ls="none", label=text)
    ax.legend(loc="center right", fontsize=7, frameon=False)
    ax.text(1.02, 1.0, "\n".join(f"{r['row']}: {r['strategy'].replace('**', '')[:48]}" for r in rows),
            transform=ax.transAxes, fontsize=6.5, va="top")
    fig.subplots_adjust(right=0.58)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scipy-every", type=int, default=6, help="every k-th bank series for the scipy runs")
    ap.add_argument("--scipy-starts", type=int, nargs="+", default=[1, 4, 16, 64])
    ap.add_argument("--skip-cohort", action="store_true")
    ap.add_argument("--figure-only", action="store_true", help="redraw the figure from its CSV, nothing measured")
    args = ap.parse_args()
    if args.figure_only:
        frontier_figure(OUT.with_name("start_strategy_frontier.csv"), OUT.with_name("start_strategy_frontier.png"))
        return
    t_start = time.perf_counter()
    bank = Bank()
    zs = bank.series
    g = bank.group_ids()
    groups = sorted(set(bank.groups))
    real = np.char.startswith(bank.groups.astype(str), "real")
    numba.set_num_threads(1)
    ad.fit_gaussians(zs[:3], **NEW)  # compile / load the numba cache and the atlas outside the timing
    lines = [
        f"Bank: {len(zs)} series ({', '.join(f'{x} {np.sum(bank.groups == x)}' for x in groups)}), N = 6, "
        "c in [-1, 1]; reference = best-known optimum (benchmarks/build_bank.py). Every strategy on the whole "
        "bank as one call with groups = the bank's groups (the way decompose_many groups z_i of one action), one "
        f"thread, CPU time; machine: {os.cpu_count()} cores shared with other work, load average at start "
        f"{os.getloadavg()[0]:.1f} (CPU times inflate with the load: compare rows of one run).",
        f"Near-ties in the bank: {bank.tie_1.mean():.0%} of series have a minimum with c > 0.3 away within 1% "
        f"of the best-known, {bank.tie_5.mean():.0%} within 5%. The atlas (`atlas`: \"jumps\", "
        "benchmarks/results/atlas.md) is built from simulator seeds the bank never uses and no real recording.",
        "",
        "| # | strategy | within 1% | " + " / ".join(groups) + " | real (72) | within 5% | c = best-known's, no "
        f"near-tie within 5% (n = {np.sum(~bank.tie_5)}) | ambiguity recall / false flags | ms per series |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    results, points = {}, []
    for k, (label, kw) in enumerate(STRATEGIES):
        t = time.process_time()
        fits = ad.fit_gaussians(zs, groups=g, **kw)
        ms = (time.process_time() - t) / len(zs) * 1e3
        r, c, w1, w5, dc = score(bank, fits)
        rec, false = flags(bank, fits)
        results[label] = (fits, w1, ms)
        kind = "default" if kw in (NEW, FAST, PREV) else "other" if kw.get("atlas") == "none" else "atlas"
        points.append((label, ms, w1.mean(), kind))
        per = " / ".join(f"{w1[bank.groups == x].mean():.0%}" for x in groups)
        lines.append(f"| {k + 1} | {label} | {w1.mean():.1%} | {per} | {w1[real].mean():.1%} | {w5.mean():.1%} | "
                     f"{np.mean(dc[~bank.tie_5] < 0.05):.1%} | {rec:.1%} / {false:.1%} | {ms:.1f} |")
        print(lines[-1], flush=True)
    lines += ["", f"Previous default = `{PREV}`; FAST = `{FAST}`; ATLAS = `{ATLAS}`.", "",
              "| strategy | seed 0 vs seed 1: same c, unambiguous series (n = "
              f"{np.sum(~bank.tie_1)}) / all | seed 1 within 1% | alone (one call per series): within 1% / real / "
              "ms per series | in the cohort: within 1% / real | cohort never worse than alone |",
              "|---|---|---|---|---|---|"]
    for label, kw in ((PREV_LABEL, PREV), (NEW_LABEL, NEW)):
        fits0, w1, ms_c = results[label]
        fits1 = ad.fit_gaussians(zs, groups=g, seed=1, **kw)
        s_unamb, s_all = seed_agreement(bank, fits0, fits1)
        r1 = np.array([f.residual_norm for f in fits1])
        t = time.process_time()
        alone = [ad.fit_gaussians(z, **kw) for z in zs]
        ms_alone = (time.process_time() - t) / len(zs) * 1e3
        ra = np.array([f.residual_norm for f in alone])
        rc = np.array([f.residual_norm for f in fits0])
        wa = ra <= 1.01 * bank.best_residual
        never_worse = np.all(rc <= ra * (1 + 1e-12))
        lines.append(f"| {label.split(':')[0]} | {s_unamb:.1%} / {s_all:.1%} | "
                     f"{np.mean(r1 <= 1.01 * bank.best_residual):.1%} | {wa.mean():.1%} / {wa[real].mean():.1%} / "
                     f"{ms_alone:.1f} | {w1.mean():.1%} / {w1[real].mean():.1%} | {'yes' if never_worse else 'NO'} |")
        print(lines[-1], flush=True)
    # scipy multistart on a subset, including the CPU budgets of the default and of the previous one
    ms_new = results[NEW_LABEL][2]
    ms_default = results[PREV_LABEL][2]
    sub = np.arange(0, len(zs), args.scipy_every)
    rng = np.random.default_rng(0)
    K = max(args.scipy_starts)
    starts = rng.uniform(0, 1, (K, N))
    starts[0] = np.arange(1, N + 1) / (N + 1)
    res = np.zeros((len(sub), K))
    t = time.process_time()
    for a, p in enumerate(sub):
        for q in range(K):
            res[a, q] = scipy_fit(zs[p], starts[q])
    ms_per_start = (time.process_time() - t) / (len(sub) * K) * 1e3
    best = bank.best_residual[sub]
    lines += ["", f"scipy least_squares (trf, analytic Jacobian, 2N bounded), K starts (the first j/(N+1), "
                  f"the rest uniform), on every {args.scipy_every}-th bank series ({len(sub)}); "
                  f"{ms_per_start:.1f} ms per start:", "",
              "| solver | within 1% of best-known | ms per series |", "|---|---|---|"]
    budgets = {k: f"scipy, {k} start(s)" for k in sorted(args.scipy_starts)}
    for ms_b, name in ((ms_new, "the default"), (ms_default, "the previous default")):
        k = int(min(K, max(1, round(ms_b / ms_per_start))))
        budgets[k] = f"scipy, {k} start(s) (the CPU budget of {name})"
    for k in sorted(budgets):
        w = res[:, :k].min(axis=1) <= 1.01 * best
        lines.append(f"| {budgets[k]} | {w.mean():.1%} | {k * ms_per_start:.0f} |")
        points.append((budgets[k], k * ms_per_start, w.mean(), "scipy"))
    for label in (NEW_LABEL, PREV_LABEL):
        lines.append(f"| ad.fit_gaussians {label.split(':')[0]} (bank as cohort) | {results[label][1][sub].mean():.1%} | "
                     f"{results[label][2]:.1f} |")
    print("\n".join(lines[-12:]), flush=True)
    fig_path, csv_path = OUT.with_name("start_strategy_frontier.png"), OUT.with_name("start_strategy_frontier.csv")
    write_points(points, csv_path)
    frontier_figure(csv_path, fig_path)
    lines += ["", f"Figure: {fig_path.relative_to(OUT.parents[2])} (share within 1% against ms per series, "
                  f"rows numbered as above, scipy after them; drawn from {csv_path.name})."]
    if not args.skip_cohort:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        b = ad.simulate_cohort(seed=20240611)
        for label, kw in (("previous default", PREV), ("default", NEW)):
            t = time.perf_counter()
            decs = ad.decompose_many(b.angles, fit=kw)
            wall = time.perf_counter() - t
            A = np.array([d.ambiguity for d in decs])
            lines += ["", f"Simulated cohort (`ad.simulate_cohort(seed=20240611)`, {len(decs)} trials, {label}, "
                          f"decompose_many on {numba.config.NUMBA_NUM_THREADS} threads in {wall:.0f} s): ambiguous "
                          f"(ambiguity < 1.01) ST-1 fits {np.mean(A[:, 0] < 1.01):.1%}, ST-2 {np.mean(A[:, 1] < 1.01):.1%}, "
                          f"ST-3 {np.mean(A[:, 2] < 1.01):.1%}; median ambiguity_1 {np.median(A[:, 0]):.3f}."]
            print(lines[-1], flush=True)
    lines += ["", f"Total benchmark time {time.perf_counter() - t_start:.0f} s."]
    OUT.write_text(results_header() + "\n".join(lines) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
