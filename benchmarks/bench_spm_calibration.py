"""SPM on curves against the mixed-model tests on c_1,2 / c_1,6: false positives, power, where.

Cohorts: ``simulate_cohort(seed=s, effects="none")`` (null: every population
drawn from one distribution, participant random effects kept) and
``effects="default"`` (the planted effects of actiondecomp.simulate.effects:
adults land with more hip and knee flexion; DCD children extend earlier and
more variably in propulsion and sequence hip -> knee -> ankle less), seeds
first_seed .. first_seed + n - 1 in both modes, the paper's design (37
participants, 343 jumps).

- SPM side (every cohort): `actiondecomp.stats.spm.spm_analysis` with the
  defaults (101 points, alpha 0.05, Sidak over the 3 class pairs).
- ST side (the first ``--n-st`` seeds of each mode, the SAME cohorts):
  `actiondecomp.stats.calibration.calibration_batch`, i.e. the decomposition
  (k = 1, N = 6, library default fit) and the mixed-model / rank tests of
  c_1_2 and c_1_6.

Writes the raw per-cohort rows to ``--raw`` (CSV, git-ignored by default) and
the tables to ``--out`` (markdown).  Runs its jobs in ``--workers`` processes::

    nice -n 10 python benchmarks/bench_spm_calibration.py --n-null 1000 --n-effect 500 --n-st 200
    python benchmarks/bench_spm_calibration.py --summarise-only     # tables from the raw CSVs

``--power-only`` runs the omnibus SPM{F} alone on the cohorts of ``--seeds``
(``--mode effect``: its power; ``--mode null``: its false-positive rate), in
this process, and writes ``--out`` (default benchmarks/results/spm_power.md)::

    nice -n 10 python benchmarks/bench_spm_calibration.py --power-only --seeds 0-19,20240611
    nice -n 10 python benchmarks/bench_spm_calibration.py --power-only --mode null --seeds 0-999 \
        --out benchmarks/results/spm_omnibus_null.md

Every results file starts with the commit and the command it came from.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).parent))
from _provenance import results_header  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CLASSES = ("adult", "td_child", "dcd_child")
TOLERANCE = 5.0  # % of the jump a cluster may spill over a planted window


# ---------------------------------------------------------------- jobs

def spm_job(seeds, mode, posthoc=True):
    """Per-cohort SPM tests and clusters of the given seeds (posthoc False: the
    omnibus SPM{F} alone, a quarter of the cost)."""
    from actiondecomp.simulate import simulate_cohort
    from actiondecomp.stats.spm import spm_analysis

    tests, clusters = [], []
    for s in seeds:
        b = simulate_cohort(seed=int(s), effects="none" if mode == "null" else "default")
        r = spm_analysis(b.trials, b.angles, CLASSES, posthoc=posthoc)
        tests.append(r.tests.assign(seed=int(s), mode=mode))
        clusters.append(r.clusters.assign(seed=int(s), mode=mode))
    return pd.concat(tests, ignore_index=True), pd.concat(clusters, ignore_index=True)


def st_job(seeds, mode):
    """Per-cohort p-values of the ST-parameter tests (calibration_batch)."""
    import numba

    from actiondecomp.stats.calibration import calibration_batch

    numba.set_num_threads(1)
    return calibration_batch(seeds, mode)


def run(args):
    raw = Path(args.raw)
    raw.mkdir(parents=True, exist_ok=True)
    chunk = args.chunk
    jobs = []
    first = args.first_seed
    # null cohorts: the pairs on the first n_posthoc, the omnibus alone on the rest
    null_seeds = list(range(first, first + args.n_null))
    for seeds, posthoc in ((null_seeds[:args.n_posthoc], True), (null_seeds[args.n_posthoc:], False)):
        jobs += [("spm", seeds[i:i + chunk], "null", posthoc) for i in range(0, len(seeds), chunk)]
    eff_seeds = list(range(first, first + args.n_effect))
    jobs += [("spm", eff_seeds[i:i + chunk], "effect", True) for i in range(0, len(eff_seeds), chunk)]
    st_seeds = list(range(first, first + args.n_st))
    for mode in ("null", "effect"):
        jobs += [("st", st_seeds[i:i + chunk], mode, None) for i in range(0, args.n_st, chunk)]
    # ST jobs first: they are the long ones
    jobs.sort(key=lambda j: j[0] != "st")
    # every job keeps its rows in its own file, so an interrupted run resumes where it stopped
    jobs_dir = raw / "jobs"
    jobs_dir.mkdir(exist_ok=True)

    def stem(kind, seeds, mode, posthoc):
        return jobs_dir / f"{kind}_{mode}_{seeds[0]}-{seeds[-1]}{'' if posthoc in (None, True) else '_omnibus'}"

    todo = [j for j in jobs if not Path(f"{stem(*j)}.done").exists()]
    print(f"{len(jobs) - len(todo)} of {len(jobs)} jobs already done", flush=True)
    # wall time of the earlier, interrupted runs of these jobs
    wall_file = raw / "wall_seconds.txt"
    previous = float(wall_file.read_text()) if wall_file.exists() and len(todo) < len(jobs) else 0.0
    t0 = time.time()
    failed = []
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        futures = {pool.submit(spm_job, seeds, mode, posthoc) if kind == "spm" else pool.submit(st_job, seeds, mode):
                   (kind, seeds, mode, posthoc) for kind, seeds, mode, posthoc in todo}
        for k, fut in enumerate(as_completed(futures), 1):
            job = futures[fut]
            try:
                out = fut.result()
            except Exception as exc:  # noqa: BLE001 - the other jobs go on; reported below
                failed.append(f"{stem(*job).name}: {type(exc).__name__}: {' '.join(str(exc).split())[:300]}")
                print(f"FAILED {failed[-1]}", flush=True)
                continue
            base = stem(*job)
            if job[0] == "spm":
                out[0].to_csv(f"{base}_tests.csv", index=False)
                out[1].to_csv(f"{base}_clusters.csv", index=False)
            else:
                out.to_csv(f"{base}_st.csv", index=False)
            Path(f"{base}.done").write_text("")
            wall_file.write_text(f"{previous + time.time() - t0:.0f}\n")
            print(f"{k}/{len(todo)} jobs done, {time.time() - t0:.0f} s", flush=True)
    wall = previous + time.time() - t0
    if failed:
        raise SystemExit(f"{len(failed)} job(s) failed (rerun to retry them):\n" + "\n".join(failed))
    for part, name in (("tests", "spm_tests.csv"), ("clusters", "spm_clusters.csv"), ("st", "st_tests.csv")):
        frames = [pd.read_csv(f, keep_default_na=False, na_values=[""])
                  for f in sorted(jobs_dir.glob(f"*_{part}.csv"))]
        pd.concat(frames, ignore_index=True).to_csv(raw / name, index=False)
    wall_file.write_text(f"{wall:.0f}\n")
    return wall


# ---------------------------------------------------------------- summary

def _rate(reject: pd.Series) -> tuple[float, int, float, float]:
    from actiondecomp.stats.calibration_rates import wilson_interval

    k, n = int(reject.sum()), int(reject.size)
    lo, hi = wilson_interval(k, n)
    return (k / n if n else np.nan), n, lo, hi


def _cell(reject: pd.Series) -> str:
    r, n, lo, hi = _rate(reject)
    return f"{r:.3f} [{lo:.3f}, {hi:.3f}]" if n else "-"


def _per_cohort(tests, mode, joints, contrasts, alpha_fn, seeds=None):
    """Per cohort: does any of the (joint, contrast) tests reject at its corrected level?"""
    sub = tests[(tests["mode"] == mode) & tests["joint"].isin(joints) & tests["contrast"].isin(contrasts)]
    if seeds is not None:
        sub = sub[sub["seed"].isin(seeds)]
    m = len(joints) * len(contrasts)
    level = alpha_fn(m)
    return sub.groupby("seed")["p_max"].min() < level


def planted_windows(joint: str, contrast: str) -> list[tuple[float, float]]:
    """Where the simulator plants a mean difference between the two classes (% of the jump).

    Landing (adults: hip and knee flexion at peak landing force and landing
    peak): from touchdown to the end.  DCD propulsion timing (all joints): from
    the countermovement bottom to take-off; DCD sequencing (hip and knee
    propulsion keyframes): to early flight.  z_1 mixes all joints (and is
    centred and scaled per trial, which spreads any difference), so it gets the
    union of the windows of its contrast.  Keyframe times: the ankle's template
    (actiondecomp.simulate.TEMPLATE_U).
    """
    from actiondecomp.simulate import K_F1, K_TD, K_TO, TEMPLATE_U

    a, b = contrast.split(" vs ")
    joint_type = "z" if joint == "z_1" else joint.split("_")[1]
    out = []
    if "adult" in (a, b) and joint_type in ("hip", "knee", "z"):
        out.append((100 * TEMPLATE_U[K_TD], 100.0))
    if "dcd_child" in (a, b):
        end = TEMPLATE_U[K_F1] if joint_type in ("hip", "knee", "z") else TEMPLATE_U[K_TO]
        out.append((0.0, 100 * end))
    return out


def _inside_share(clusters: pd.DataFrame, windows) -> float:
    """Share of the clusters' total extent inside the windows widened by TOLERANCE."""
    total = float((clusters["end"] - clusters["start"]).sum())
    if total <= 0:
        return np.nan
    inside = 0.0
    for r in clusters.itertuples(index=False):
        for lo, hi in windows:
            inside += max(0.0, min(r.end, hi + TOLERANCE) - max(r.start, lo - TOLERANCE))
    return min(inside / total, 1.0)


def _coverage_text(clusters: pd.DataFrame, n_cohorts: int, level: float) -> str:
    """Stretches of the jump covered by a cluster in at least ``level`` of the cohorts."""
    grid = np.arange(101.0)
    cover = np.zeros(grid.size)
    for _, g in clusters.groupby("seed"):
        hit = np.zeros(grid.size, bool)
        for r in g.itertuples(index=False):
            hit |= (grid >= r.start) & (grid <= r.end)
        cover += hit
    cover /= max(n_cohorts, 1)
    on = cover >= level
    if not on.any():
        return "-"
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    return ", ".join(f"{grid[s]:.0f}-{grid[e - 1]:.0f}" for s, e in zip(edges[::2], edges[1::2]))


def summarise(args, wall=None):
    from actiondecomp.stats.spm import SPM_VARIABLES, posthoc_alpha
    from actiondecomp.stats.spm_report import variable_label

    raw = Path(args.raw)
    tests = pd.read_csv(raw / "spm_tests.csv", keep_default_na=False, na_values=[""])
    clusters = pd.read_csv(raw / "spm_clusters.csv", keep_default_na=False, na_values=[""])
    st = pd.read_csv(raw / "st_tests.csv", keep_default_na=False, na_values=[""])
    if wall is None and (raw / "wall_seconds.txt").exists():
        wall = float((raw / "wall_seconds.txt").read_text())
    alpha = args.alpha
    n_null = tests.loc[tests["mode"] == "null", "seed"].nunique()
    n_eff = tests.loc[tests["mode"] == "effect", "seed"].nunique()
    n_null_pairs = tests.loc[(tests["mode"] == "null") & (tests["contrast"] != "omnibus"), "seed"].nunique()
    st_seeds = {m: sorted(st.loc[st["mode"] == m, "seed"].unique()) for m in ("null", "effect")}
    n_st_null, n_st_eff = len(st_seeds["null"]), len(st_seeds["effect"])
    pairs = [c for c in dict.fromkeys(tests["contrast"]) if c != "omnibus"]
    sidak = lambda m: posthoc_alpha(alpha, m, "sidak")  # noqa: E731

    def spm_row(label, joints, contrasts, level_fn):
        null = _per_cohort(tests, "null", joints, contrasts, level_fn)
        eff = _per_cohort(tests, "effect", joints, contrasts, level_fn)
        eff_st = _per_cohort(tests, "effect", joints, contrasts, level_fn, st_seeds["effect"])
        null_st = _per_cohort(tests, "null", joints, contrasts, level_fn, st_seeds["null"])
        return (f"| {label} | {_cell(null)} | {_cell(eff)} | {int(null.size)} / {int(eff.size)} | "
                f"{_cell(null_st)} | {_cell(eff_st)} |")

    def st_row(label, test, params, level_fn):
        # the tests on all trials: calibration_batch also tests the unambiguous fits alone
        # (subset "unambiguous"), which is another analysis, not another parameter
        every = st[st["subset"] == "all"] if "subset" in st.columns else st
        omni = every[(every["contrast"] == "omnibus") & (every["test"] == test) & every["parameter"].isin(params)]
        rej = {m: omni[omni["mode"] == m].groupby("seed")["p"].min() < level_fn(len(params))
               for m in ("null", "effect")}
        return (f"| {label} | {_cell(rej['null'])} | {_cell(rej['effect'])} | "
                f"{int(rej['null'].size)} / {int(rej['effect'].size)} | (same) | (same) |")

    one = lambda m: alpha  # noqa: E731
    lines = [
        "# SPM on curves against the ST-parameter tests: false positives and power",
        "",
        results_header().rstrip("\n"),
        "",
        f"Cohorts: `simulate_cohort(seed=s, effects=\"none\" | \"default\")`, the paper's design (37 "
        f"participants, 343 jumps); SPM on seeds {args.first_seed}..{args.first_seed + n_null - 1} (null) and "
        f"{args.first_seed}..{args.first_seed + n_eff - 1} (effect), the ST-parameter tests on the first "
        f"{n_st_null} / {n_st_eff} of them (the same cohorts; each needs a decomposition, k = 1, N = 6, "
        "library default fit). alpha = 0.05; brackets: Wilson 95 % intervals. A cohort counts as a "
        "rejection when the method's test (or any test of its family, at the corrected level) rejects. "
        "The last two columns are the SPM rows again on only the cohorts the ST tests saw. The class "
        f"pairs (SPM{{t}} rows) were tested on the first {n_null_pairs} null cohorts only (a pair costs "
        "as much as the omnibus).",
        "",
        "`python benchmarks/bench_spm_calibration.py "
        f"--n-null {n_null} --n-effect {n_eff} --n-st {n_st_null} --n-posthoc {n_null_pairs}`"
        + (f", {wall / 60:.1f} min wall with {args.workers} processes on {os.cpu_count()} cores." if wall else "."),
        "",
        "| method | FPR, null cohorts | power, effect cohorts | n null / n effect | FPR, ST cohorts | "
        "power, ST cohorts |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for v in SPM_VARIABLES:
        lines.append(spm_row(f"SPM{{F}} {variable_label(v)}", [v], ["omnibus"], one))
    lines.append(spm_row("SPM{F}, any of the 7 curves, each at alpha (no correction over curves)",
                         list(SPM_VARIABLES), ["omnibus"], one))
    lines.append(spm_row("SPM{F}, any of the 7 curves, Sidak over the curves (p of the maximum)",
                         list(SPM_VARIABLES), ["omnibus"], sidak))
    lines.append(spm_row("SPM{t} pairs of z_1, any of the 3 (Sidak over the pairs)", ["z_1"], pairs, sidak))
    lines.append(spm_row("SPM{t} pairs of L knee flexion, any of the 3 (Sidak over the pairs)", ["l_knee"],
                         pairs, sidak))
    for test, label in (("mixedlm_wald", "mixed model Wald F (all trials)"), ("kruskal_wallis_participants",
                                                                  "Kruskal-Wallis, participant means (all trials)")):
        for p in ("c_1_2", "c_1_6"):
            lines.append(st_row(f"{label}, {p}", test, [p], one))
        lines.append(st_row(f"{label}, c_1_2 or c_1_6 (Sidak over the 2)", test, ["c_1_2", "c_1_6"], sidak))

    # where the clusters fall
    eff_cl = clusters[clusters["mode"] == "effect"]
    null_cl = clusters[clusters["mode"] == "null"]
    lines += [
        "",
        "## Where the post-hoc clusters fall (effect cohorts)",
        "",
        f"Per variable and class pair: the share of the {n_eff} effect cohorts with a suprathreshold "
        f"SPM{{t}} cluster (pairs at the Sidak level {posthoc_alpha(alpha, 3, 'sidak'):.4f}), the stretches "
        "of the jump inside a cluster in at least 50 % and 20 % of the cohorts, the planted windows "
        "(simulator keyframes: touchdown 80 %, take-off 31 %, early flight 42 %), and the share of all "
        f"cluster extent that lies inside them (+-{TOLERANCE:g} %). Null cohorts: share of the "
        f"{n_null_pairs} with pairs tested that have any cluster.",
        "",
        "| variable | contrast | detected | covered >= 50 % | covered >= 20 % | planted window(s) | "
        "extent inside | null: any cluster |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for v in SPM_VARIABLES:
        for c in pairs:
            sub = eff_cl[(eff_cl["joint"] == v) & (eff_cl["contrast"] == c)]
            det = sub["seed"].nunique() / max(n_eff, 1)
            win = planted_windows(v, c)
            wtxt = ", ".join(f"{lo:.0f}-{hi:.0f}" for lo, hi in win) or "none"
            share = _inside_share(sub, win) if win else (0.0 if len(sub) else np.nan)
            nsub = null_cl[(null_cl["joint"] == v) & (null_cl["contrast"] == c)]
            lines.append(f"| {variable_label(v)} | {c} | {det:.2f} | {_coverage_text(sub, n_eff, 0.5)} | "
                         f"{_coverage_text(sub, n_eff, 0.2)} | {wtxt} | "
                         f"{'-' if not np.isfinite(share) else f'{share:.2f}'} | "
                         f"{nsub['seed'].nunique() / max(n_null_pairs, 1):.3f} |")
    # direction of the z_1 clusters by phase of the jump
    from actiondecomp.simulate import K_TD, K_TO, TEMPLATE_U

    to, td = 100 * TEMPLATE_U[K_TO], 100 * TEMPLATE_U[K_TD]
    z = eff_cl[(eff_cl["joint"] == "z_1") & (eff_cl["contrast"] != "omnibus")]
    if len(z):
        phase = np.select([z["peak_at"] < to, z["peak_at"] < td],
                          [f"propulsion (peak < {to:.0f} %)", f"flight ({to:.0f}-{td:.0f} %)"],
                          f"landing (>= {td:.0f} %)")
        counts = (z.assign(phase=phase).groupby(["contrast", "phase", "direction"], sort=False)
                  .agg(clusters=("seed", "size"), cohorts=("seed", "nunique"), start=("start", "median"),
                       end=("end", "median")).reset_index().sort_values(["contrast", "phase", "direction"]))
        lines += ["", f"z_1 clusters of the pairs in the {n_eff} effect cohorts, by the phase of their peak "
                  "(template take-off and touchdown) and direction; start and end: medians (% of the jump):",
                  "", "| contrast | phase | direction | cohorts | median start-end |",
                  "| --- | --- | --- | --- | --- |"]
        lines += [f"| {r.contrast} | {r.phase} | {r.direction} | {r.cohorts} | {r.start:.0f}-{r.end:.0f} |"
                  for r in counts.itertuples(index=False)]
    text = "\n".join(lines) + "\n"
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text)
    print(text)


def parse_seeds(text: str) -> list[int]:
    """Seeds from "0-19,20240611": comma-separated integers and inclusive ranges a-b."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        lo, sep, hi = part.partition("-")
        try:
            seeds += list(range(int(lo), int(hi) + 1)) if sep else [int(part)]
        except ValueError:
            raise SystemExit(f"--seeds: {part!r} is not an integer or a range a-b") from None
    if not seeds or len(set(seeds)) != len(seeds):
        raise SystemExit(f"--seeds: {text!r} must name distinct seeds")
    return seeds


def power_only(args):
    """Rejection rate of the omnibus SPM{F} per curve on the cohorts of ``args.seeds`` in
    ``args.mode`` (effect: power; null: false-positive rate)."""
    from actiondecomp.stats.calibration_rates import wilson_interval
    from actiondecomp.stats.spm import SPM_VARIABLES, posthoc_alpha
    from actiondecomp.stats.spm_report import variable_label

    seeds = parse_seeds(args.seeds)
    t0 = time.process_time()
    tests, _ = spm_job(seeds, args.mode, posthoc=False)
    cpu = time.process_time() - t0
    omni = tests[tests["contrast"] == "omnibus"]
    p = omni.pivot(index="seed", columns="joint", values="p_max").reindex(index=seeds, columns=list(SPM_VARIABLES))
    alpha = args.alpha
    sidak = posthoc_alpha(alpha, len(SPM_VARIABLES), "sidak")
    n = len(seeds)

    def row(label, reject):
        k = int(reject.sum())
        lo, hi = wilson_interval(k, n)
        d = 3 if n >= 200 else 2  # a rate over many cohorts has a third significant digit
        return f"| {label} | {k} / {n} | {k / n:.{d}f} | [{lo:.{d}f}, {hi:.{d}f}] |"

    rate = "power" if args.mode == "effect" else "false-positive rate"
    effects = ("effects=\"default\")` (the paper's design, 37 participants, 343 jumps, the planted effects)"
               if args.mode == "effect" else
               "effects=\"none\")` (the paper's design, 37 participants, 343 jumps, every population drawn "
               "from one distribution)")
    lines = [
        f"# {rate.capitalize()} of the omnibus SPM{{F}} per curve",
        "",
        results_header().rstrip("\n"),
        "",
        f"Cohorts: `simulate_cohort(seed=s, {effects} for the {n} seeds {args.seeds}. Per curve: one-way "
        "SPM{F} over the developmental classes (adult, td_child, dcd_child) on one curve per participant, "
        "`actiondecomp.stats.spm.spm_analysis` with its defaults (101 points); a cohort counts as detected "
        f"(rejected) when the RFT p-value of the field's maximum is below alpha = {alpha:g}. Brackets: "
        f"Wilson 95 % intervals. CPU time {cpu / 60:.1f} min in one process.",
        "",
        f"| curve | cohorts rejected | {rate} | Wilson 95 % |",
        "| --- | --- | --- | --- |",
    ]
    for v in SPM_VARIABLES:
        lines.append(row(f"SPM{{F}} {variable_label(v)}", p[v] < alpha))
    lines.append(row(f"any of the {len(SPM_VARIABLES)} curves, Sidak over the curves (p of the maximum < "
                     f"{sidak:.4f})", p.min(axis=1) < sidak))
    if n <= 50:  # the p-values themselves, for a handful of cohorts
        lines += ["", "p of the maximum per cohort:", "",
                  "| seed | " + " | ".join(SPM_VARIABLES) + " |", "| --- |" + " --- |" * len(SPM_VARIABLES)]
        lines += [f"| {s} | " + " | ".join(f"{p.at[s, v]:.3g}" for v in SPM_VARIABLES) + " |" for s in seeds]
    text = "\n".join(lines) + "\n"
    out = Path(args.out or REPO / "benchmarks" / "results" / "spm_power.md")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-null", type=int, default=1000)
    ap.add_argument("--n-effect", type=int, default=400)
    ap.add_argument("--n-st", type=int, default=120)
    ap.add_argument("--n-posthoc", type=int, default=200, help="null cohorts whose class pairs are tested too")
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--alpha", type=float, default=0.05)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--chunk", type=int, default=20, help="cohorts per job")
    ap.add_argument("--raw", default=str(REPO / "results" / "bench_spm_calibration"))
    ap.add_argument("--out", default=None, help="markdown results (default benchmarks/results/spm_calibration.md, "
                    "with --power-only benchmarks/results/spm_power.md)")
    ap.add_argument("--summarise-only", action="store_true")
    ap.add_argument("--power-only", action="store_true",
                    help="only the omnibus SPM{F} on the effect cohorts of --seeds, in this process")
    ap.add_argument("--seeds", default="0-19,20240611", help="cohort seeds of --power-only: a,b,c-d")
    ap.add_argument("--mode", choices=("effect", "null"), default="effect",
                    help="--power-only on cohorts with the planted effects (power) or without (false positives)")
    args = ap.parse_args()
    if args.power_only:
        power_only(args)
        return
    if args.out is None:
        args.out = str(REPO / "benchmarks" / "results" / "spm_calibration.md")
    wall = None if args.summarise_only else run(args)
    summarise(args, wall)


if __name__ == "__main__":
    main()
