"""The simulated cohort's Fig. 6 statistics beside those of real jumps.

Decomposes, with the library defaults (k = 3, N = 6, `ad.decompose_many`),

- the default simulated cohort (`ad.simulate_cohort(seed=SEED)`, the paper's
  design: 37 participants, 343 jumps), and
- the real recordings shipped as test fixtures: the three OpenCap drop jumps of
  tests/data/real (cut at the hand cuts of tests/data/real/cuts.csv) and, when
  the test dependency biomdp is installed, its Vicon countermovement jump (cut
  at source frames 802-1014, left side mirrored),

and writes

- benchmarks/results/realism.csv: `actiondecomp.realism.spatial_statistics` of
  both sets (SB-1..3 coefficient mean and SD per joint, as produced and with
  aligned signs; explained-variance ratios; per-joint R^2),
- benchmarks/results/realism.md: the table beside the paper's Fig. 6 text, the
  simulated populations, and where the two sets still differ,
- docs/figures/realism.png (joint curves, simulated classes and real jumps) and
  docs/figures/realism_fig6.png (`plot_spatial_realism`).

    python benchmarks/realism_check.py [--seed 20240611]
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

import actiondecomp as ad
from actiondecomp.conventions import JOINTS
from actiondecomp.pipeline import atomic_path, write_csv
from actiondecomp.plotting import save_figure
from actiondecomp.realism import plot_realism, plot_spatial_realism, spatial_statistics

sys.path.insert(0, str(Path(__file__).parent))
from _provenance import results_header  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
REAL = REPO / "tests" / "data" / "real"
SEED = 20240611
VICON_CUT = (802, 1014)

# The paper's words on Fig. 6 (section 4.3), per statistic of the table.
PAPER = {
    ("SB-1", "mean"): "hips and ankles 0.4 to 0.6, knees -0.6 to -0.4 (knee extension-positive; ours is flexion-positive)",
    ("SB-1", "sd"): "low; overlapping across populations",
    ("SB-2", "mean"): "almost zero-centered",
    ("SB-2", "sd"): "high, in special left and right ankle",
    ("SB-3", "mean"): "mostly zero-centered",
    ("SB-3", "sd"): "even higher than SB-2; less agreement across populations",
    ("EVR", "mean"): "SB-1 over 50%",
}


def real_recordings() -> dict[str, np.ndarray]:
    """name -> (T, 6) degrees of every real fixture available, cut by hand."""
    cuts = pd.read_csv(REAL / "cuts.csv")
    out = {}
    for r in cuts.itertuples():
        if r.file.startswith("opencap/"):
            name = "OpenCap " + Path(r.file).stem.removesuffix("_ik").replace("_", " ")
            out[name] = ad.read_trial(REAL / r.file, start_frame=int(r.start_frame), end_frame=int(r.end_frame)).angles
    spec = importlib.util.find_spec("biomdp")
    if spec is not None and spec.submodule_search_locations:
        path = Path(list(spec.submodule_search_locations)[0]) / "tests" / "datasets" / "vicon_CMJ_kinem_kinet_emg.c3d"
        if path.exists():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out["Vicon CMJ (biomdp)"] = ad.read_trial(path, start_frame=VICON_CUT[0], end_frame=VICON_CUT[1],
                                                          mirror_missing_side=True, units="rad").angles
    return out


def _table(angles: list[np.ndarray], trials: pd.DataFrame) -> pd.DataFrame:
    return ad.decomposition_table(trials, ad.decompose_many(angles))


def _by_type(stats: pd.DataFrame, set_name: str, quantity: str, vector: str, signs: str, what: str) -> list[float]:
    """Left/right average of a statistic per joint type (hip, knee, ankle)."""
    sub = stats[(stats["set"] == set_name) & (stats["quantity"] == quantity) & (stats["vector"] == vector)
                & (stats["signs"] == signs)].set_index("joint")[what]
    return [float(sub[[f"l_{j}", f"r_{j}"]].mean()) for j in ("hip", "knee", "ankle")]


def _fmt(values, spec: str = "+.2f") -> str:
    return " / ".join(format(v, spec) if np.isfinite(v) else "-" for v in values)


def markdown(stats: pd.DataFrame, sim_table: pd.DataFrame, n_real: int, names: list[str], seconds: float,
             seed: int) -> str:
    sets = list(dict.fromkeys(stats["set"]))
    sim, real = sets
    lines = [
        "# Realism of the simulated cohort: Fig. 6 statistics",
        "",
        results_header().rstrip("\n"),
        "",
        f"`python benchmarks/realism_check.py` ({seconds:.0f} s). Simulated: `ad.simulate_cohort(seed={seed})`, "
        f"{len(sim_table)} jumps of {sim_table['participant'].nunique()} participants. Real: {n_real} recordings "
        f"shipped as test fixtures ({', '.join(names)}), cut by hand (tests/data/real/cuts.csv). Both decomposed "
        "with the library defaults (k = 3, N = 6, radians, centred, sb1_peak scaling, sum_positive signs).",
        "",
        "Values are hip / knee / ankle, each the mean of the left and right joints' statistic. "
        "\"as produced\": the library's sign convention; \"aligned\": each trial's SB-i multiplied by the sign "
        "that makes it agree with the axis of SB-i common to both sets (the leading eigenvector of the mean of "
        "v v^T, each set weighted equally), so the SD measures the spread of the pattern, not its sign flips.",
        "",
        f"| statistic | paper (Fig. 6 text) | real (n={n_real}) | simulated (n={len(sim_table)}) |",
        "|---|---|---|---|",
    ]
    for v in ("SB-1", "SB-2", "SB-3"):
        for what in ("mean", "sd"):
            for signs in ("as produced", "aligned"):
                if v == "SB-1" and signs == "aligned":
                    continue  # SB-1's signs are the same either way (sum_positive is stable for SB-1)
                paper = PAPER.get((v, what), "") if signs == "as produced" else ""
                label = f"{v} {'mean' if what == 'mean' else 'SD'}" + ("" if v == "SB-1" else f", {signs}")
                spec = "+.2f" if what == "mean" else ".2f"
                lines.append(f"| {label} | {paper} | {_fmt(_by_type(stats, real, 'coefficient', v, signs, what), spec)} | "
                             f"{_fmt(_by_type(stats, sim, 'coefficient', v, signs, what), spec)} |")
    ev = stats[stats["quantity"] == "explained_variance"].set_index(["set", "vector"])
    for what in ("mean", "sd"):
        r = " / ".join(f"{ev.loc[(real, f'SB-{i}'), what]:.3f}" for i in (1, 2, 3))
        s = " / ".join(f"{ev.loc[(sim, f'SB-{i}'), what]:.3f}" for i in (1, 2, 3))
        lines.append(f"| explained variance SB-1 / SB-2 / SB-3, {what.upper() if what == 'sd' else what} | "
                     f"{PAPER.get(('EVR', what), '')} | {r} | {s} |")
    lines.append(f"| per-joint R^2, mean | - | {_fmt(_by_type(stats, real, 'r2', '', '', 'mean'), '.4f')} | "
                 f"{_fmt(_by_type(stats, sim, 'r2', '', '', 'mean'), '.4f')} |")
    lines += ["", "## Simulated populations", "",
              "| population | n | SB-1 mean | SB-1 SD | SB-2 mean, as produced | SB-2 SD, as produced | EVR SB-1 |",
              "|---|---|---|---|---|---|---|"]
    for pop, sub in sim_table.groupby("population", sort=False):
        st = spatial_statistics({pop: sub})
        lines.append(f"| {pop} | {len(sub)} | {_fmt(_by_type(st, pop, 'coefficient', 'SB-1', 'as produced', 'mean'))} | "
                     f"{_fmt(_by_type(st, pop, 'coefficient', 'SB-1', 'as produced', 'sd'), '.2f')} | "
                     f"{_fmt(_by_type(st, pop, 'coefficient', 'SB-2', 'as produced', 'mean'))} | "
                     f"{_fmt(_by_type(st, pop, 'coefficient', 'SB-2', 'as produced', 'sd'), '.2f')} | "
                     f"{sub['evr_1'].mean():.3f} |")
    lines += ["", "## Where they still differ", "",
              "Every coefficient statistic (per joint type, left/right averaged) and the explained variances, "
              "sorted by the absolute difference simulated - real; differences below 0.05 are left out. "
              f"With {n_real} real jumps the real SDs are themselves uncertain by about "
              f"{100 / np.sqrt(2 * max(n_real - 1, 1)):.0f}% (and the real means by about SD/{np.sqrt(n_real):.0f}).", "",
              "| statistic | real | simulated | simulated - real |", "|---|---|---|---|"]
    diffs = []
    for v in ("SB-1", "SB-2", "SB-3"):
        for signs in ("as produced", "aligned"):
            for what in ("mean", "sd"):
                r = _by_type(stats, real, "coefficient", v, signs, what)
                s = _by_type(stats, sim, "coefficient", v, signs, what)
                for jt, rv, sv in zip(("hip", "knee", "ankle"), r, s):
                    diffs.append((f"{v} {what.upper() if what == 'sd' else what} {jt}, {signs}", rv, sv))
    for i in (1, 2, 3):
        for what in ("mean", "sd"):
            diffs.append((f"explained variance SB-{i}, {what.upper() if what == 'sd' else what}",
                          float(ev.loc[(real, f"SB-{i}"), what]), float(ev.loc[(sim, f"SB-{i}"), what])))
    diffs = [d for d in diffs if abs(d[2] - d[1]) >= 0.05]
    for label, rv, sv in sorted(diffs, key=lambda d: -abs(d[2] - d[1])):
        lines.append(f"| {label} | {rv:+.3f} | {sv:+.3f} | {sv - rv:+.3f} |")
    if not diffs:
        lines.append("| (none) | | | |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--results", type=Path, default=REPO / "benchmarks" / "results")
    parser.add_argument("--figures", type=Path, default=REPO / "docs" / "figures")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    real = real_recordings()
    names = list(real)
    real_trials = pd.DataFrame({"trial_id": names, "participant": names, "population": "real", "dev_class": "adult"})
    real_table = _table([real[k] for k in names], real_trials)
    bundle = ad.simulate_cohort(seed=args.seed)
    sim_table = _table(bundle.angles, bundle.trials)
    stats = spatial_statistics({"simulated": sim_table, "real": real_table})
    seconds = time.perf_counter() - t0
    write_csv(stats, args.results / "realism.csv")
    md = markdown(stats, sim_table, len(names), names, seconds, args.seed)
    with atomic_path(args.results / "realism.md") as tmp:
        tmp.write_text(md)
    # The "adult CMJ" of REFERENCE_CURVES is the Vicon jump (to within 0.5 deg), drawn already.
    drop_jumps = {k: v for k, v in real.items() if not k.startswith("Vicon")}
    save_figure(plot_realism(bundle, real=drop_jumps), args.figures / "realism.png", style="realism", dpi=120)
    save_figure(plot_spatial_realism(stats), args.figures / "realism_fig6.png", style="realism", dpi=120)
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
