"""Does a lighter ST search change what the calibration says about the class tests?

The calibration target spends ~97 % of its time in the ST-1 fits of its simulated
cohorts.  This benchmark runs `calibration_batch` on the same seeds with the study's
search and with lighter ones and compares, per test, parameter and subset, the
false-positive rate (null cohorts) and the power (effect cohorts): the two rates
with their Wilson 95 % intervals, and the paired comparison (same cohorts, so the
cohorts where the two searches disagree at alpha decide it: exact McNemar p).

    python benchmarks/bench_calibration_fit.py run --search study --mode null --seeds 0-99 \
        --out /tmp/calfit/study_null_0-99.csv
    python benchmarks/bench_calibration_fit.py summary /tmp/calfit/*.csv \
        --md benchmarks/results/calibration_fit.md

``run`` writes the per-cohort p-values (`BATCH_COLUMNS` plus ``search`` and the
CPU seconds of each cohort); run several at once on separate cores with
``NUMBA_NUM_THREADS=1``.  ``from-workflow`` takes the same p-values from the
calibration target's batch files (``results/<dataset>/calibration/batches/*.csv``:
the same cohorts for the same seeds), labelled with the search that ran them, so a
full calibration run is compared with these files without fitting again:

    python benchmarks/bench_calibration_fit.py from-workflow --search default --seeds 0-99 \
        --out /tmp/calfit/default_0-99.csv.gz results/jump_study/calibration/batches/*.csv
    python benchmarks/bench_calibration_fit.py summary benchmarks/results/calibration_fit/*.csv.gz \
        /tmp/calfit/default_0-99.csv.gz --rename study=earlier_study --reference default --md OUT.md

``--rename OLD=NEW`` relabels a search of the files read (a file's "study" is the
study's search of its commit).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _provenance import results_header  # noqa: E402


def parse_seeds(text: str) -> list[int]:
    seeds = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        seeds.extend(range(int(lo), int(hi or lo) + 1))
    return seeds


def searches() -> dict[str, dict]:
    """The searches compared: the study's, the library's "light" one (``atlas_light``),
    and a heavier light candidate with one swap round (``atlas_swap``)."""
    from _series import EARLIER_DEFAULT
    from actiondecomp.gaussians.options import SEARCHES
    return {
        "study": SEARCHES["study"],
        "default": {},  # the library default (what "study" runs with the default config)
        # the library default before the atlas screen (the "study" of the stored files of 4bfa940)
        "earlier_study": EARLIER_DEFAULT,
        "atlas_light": SEARCHES["light"],
        "atlas_swap": {"atlas": "jumps", "atlas_rows": 256, "atlas_screen": 16, "atlas_polish": 3,
                       "n_random_starts": 0, "n_polish": 2, "swap_rounds": 1, "n_perturb": 0,
                       "perturb_rounds": 0, "cohort_rounds": 1, "pool_screen": 16, "pool_polish": 2},
    }


def run(args) -> None:
    from actiondecomp.stats.calibration import calibration_batch

    fit = searches()[args.search]
    frames = []
    for seed in parse_seeds(args.seeds):
        t0 = time.process_time()
        out = calibration_batch([seed], args.mode, n_gaussians=6, fit=fit)
        out["cpu_s"] = time.process_time() - t0
        out.insert(0, "search", args.search)
        frames.append(out)
        print(f"{args.search} {args.mode} seed {seed}: {out['cpu_s'].iloc[0]:.1f} CPU s", flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    pd.concat(frames, ignore_index=True).to_csv(args.out, index=False)


def from_workflow(args) -> None:
    keep = set(parse_seeds(args.seeds))
    raw = pd.concat([pd.read_csv(f, keep_default_na=False, na_values=[""]) for f in args.files],
                    ignore_index=True)
    raw = raw[raw["seed"].isin(keep)].sort_values(["mode", "seed"], kind="stable")
    raw.insert(0, "search", args.search)
    raw["cpu_s"] = np.nan  # the batch files do not time single cohorts
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    raw.to_csv(args.out, index=False)
    print(f"{raw.groupby('mode')['seed'].nunique().to_dict()} cohorts -> {args.out}")


def mcnemar_p(b: int, c: int) -> float:
    """Exact two-sided McNemar p from the discordant counts b and c."""
    from scipy.stats import binomtest
    n = b + c
    return 1.0 if n == 0 else float(binomtest(b, n, 0.5).pvalue)


def summary(args) -> None:
    from actiondecomp.stats.calibration import wilson_interval

    raw = pd.concat([pd.read_csv(f, keep_default_na=False, na_values=[""]) for f in args.files],
                    ignore_index=True)
    for pair in args.rename or []:
        old, new = pair.split("=", 1)
        raw.loc[raw["search"] == old, "search"] = new
    raw = raw[raw["test"] != "error"]
    # the omnibus rows: one per (seed, mode, subset, parameter, test)
    from actiondecomp.stats.calibration_rates import OMNIBUS_TESTS
    raw = raw[(raw["contrast"] == "omnibus") & raw["test"].isin(OMNIBUS_TESTS) & np.isfinite(raw["p"])]
    raw["reject"] = raw["p"] < args.alpha
    key = ["mode", "subset", "parameter", "test"]
    ref = args.reference
    rows = []
    for name in sorted(set(raw["search"]) - {ref}):
        a = raw[raw["search"] == ref].set_index(key + ["seed"])["reject"]
        b = raw[raw["search"] == name].set_index(key + ["seed"])["reject"]
        both = pd.concat({"ref": a, "alt": b}, axis=1).dropna()
        for k, g in both.groupby(level=list(range(len(key)))):
            n = len(g)
            r_ref, r_alt = int(g["ref"].sum()), int(g["alt"].sum())
            lo_r, hi_r = wilson_interval(r_ref, n)
            lo_a, hi_a = wilson_interval(r_alt, n)
            only_ref = int((g["ref"] & ~g["alt"].astype(bool)).sum())
            only_alt = int((g["alt"].astype(bool) & ~g["ref"].astype(bool)).sum())
            rows.append(dict(zip(key, k), search=name, n_cohorts=n, rate_study=r_ref / n,
                             ci_study=f"[{lo_r:.3f}, {hi_r:.3f}]", rate_light=r_alt / n,
                             ci_light=f"[{lo_a:.3f}, {hi_a:.3f}]", only_study=only_ref, only_light=only_alt,
                             mcnemar_p=mcnemar_p(only_ref, only_alt),
                             inside=bool(lo_r <= r_alt / n <= hi_r)))
    table = pd.DataFrame(rows)
    cpu = raw.groupby(["search", "seed", "mode"])["cpu_s"].first().groupby("search").agg(["mean", "count"])
    lines = [results_header(), "", "# Calibration: the study's ST search against lighter ones, same cohorts", "",
             f"alpha = {args.alpha}; rate = share of cohorts rejecting (null: false-positive rate, effect: "
             "power); ci = Wilson 95 %; only_* = cohorts rejected by one search and not the other; "
             "mcnemar_p = exact McNemar test of the paired decisions; inside = the light rate lies inside "
             f"the study rate's interval. Here *_study is the reference search, {ref!r}, and *_light the "
             "search the section names.", "",
             "CPU seconds per cohort (simulation, ST-1 fits of 343 trials, every test; one thread):", "",
             cpu.rename(columns={"mean": "CPU s per cohort", "count": "cohorts"}).to_markdown(floatfmt=".2f"),
             ""]
    for name, g in table.groupby("search"):
        lines += [f"## {name}: {searches().get(name, {})}", "",
                  f"{int(g['inside'].sum())} of {len(g)} rates inside the study's interval; "
                  f"smallest McNemar p {g['mcnemar_p'].min():.3f}.", "",
                  g.drop(columns=["search"]).to_markdown(index=False, floatfmt=".3f"), ""]
    text = "\n".join(lines)
    if args.md:
        Path(args.md).write_text(text)
    print(text)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--search", required=True)
    r.add_argument("--mode", choices=("null", "effect"), required=True)
    r.add_argument("--seeds", required=True, help="e.g. 0-99 or 0-9,20")
    r.add_argument("--out", required=True)
    s = sub.add_parser("summary")
    s.add_argument("files", nargs="+")
    s.add_argument("--reference", default="study")
    s.add_argument("--alpha", type=float, default=0.05)
    s.add_argument("--md")
    s.add_argument("--rename", nargs="*", help="OLD=NEW: relabel a search of the files read")
    w = sub.add_parser("from-workflow")
    w.add_argument("files", nargs="+")
    w.add_argument("--search", required=True)
    w.add_argument("--seeds", required=True)
    w.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    {"run": run, "summary": summary, "from-workflow": from_workflow}[args.command](args)


if __name__ == "__main__":
    main()
