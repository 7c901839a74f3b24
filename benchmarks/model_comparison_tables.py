"""The tables of docs/model_comparison.md, read off a finished study's model comparison.

Input: a results folder of the workflow (``snakemake -j2``: ``compare/summary.csv``,
``compare/residual_by_phase.csv``, ``compare/discrimination.csv``, ``compare/fits/*.npz``
and the trial bundle with the simulator's truth). Nothing is fitted here: the
reconstruction and discrimination tables are the workflow's own, reformatted; the
event-window column (squared joint-angle residual within 4 frames of take-off or
touchdown, from the bundle's ``truth.csv``) is summed from the stored reconstructions.
Also copies ``compare/comparison.png`` to docs/figures/model_comparison.png.

Writes benchmarks/results/model_comparison_tables.md, headed by the commit and the command.

    python benchmarks/model_comparison_tables.py [results/jump_study]
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).parent))
from _provenance import REPO, results_header  # noqa: E402

from actiondecomp.bundle import read_bundle  # noqa: E402
from actiondecomp.models import ORDER_SYMBOL, load_model_fits  # noqa: E402

OUT = Path(__file__).parent / "results" / "model_comparison_tables.md"
FIGURE = REPO / "docs" / "figures" / "model_comparison.png"
# the error table's rows: each model near the paper's 54 parameters per trial, and PCA's ceiling
ERROR_ROWS = [("gaussian_fixed", 6), ("gaussian_free", 4), ("fourier", 5), ("fourier", 6), ("bspline", 12),
              ("pca", 3)]
EVENT_HALF_WIDTH = 4  # frames either side of take-off and touchdown


def _count(x: float) -> str:
    # PCA truncation's parameters grow with the trial's length: the summary holds their mean
    return f"{x:.0f}" if float(x).is_integer() else f"{x:.1f}"


def reconstruction_table(summary: pd.DataFrame) -> list[str]:
    lines = ["| model | order | params / trial | R² mean | SD | 5th pct | min |", "|---|---|---|---|---|---|---|"]
    for r in summary.itertuples():
        lines.append(f"| {r.model} | {ORDER_SYMBOL[r.model]} = {r.order} | {_count(r.n_params)} | {r.r2_mean:.4f} | "
                     f"{r.r2_sd:.4f} | {r.r2_p05:.4f} | {r.r2_min:.4f} |")
    return lines


def event_sse(angles, truth: pd.DataFrame, fits) -> float:
    """Squared joint-angle residual (deg^2) summed over frames within EVENT_HALF_WIDTH of either event."""
    total = 0.0
    for Y, f, (_, t) in zip(angles, fits, truth.iterrows()):
        Y = np.asarray(Y, float)
        frames = np.arange(len(Y))
        near = np.zeros(len(Y), bool)
        for event in ("takeoff_frame", "touchdown_frame"):
            near |= np.abs(frames - float(t[event])) <= EVENT_HALF_WIDTH
        total += float(((Y - f.reconstruction)[near] ** 2).sum())
    return total


def error_table(phase: pd.DataFrame, fits: dict, angles, truth: pd.DataFrame, summary: pd.DataFrame) -> list[str]:
    lines = ["| model | params / trial | total | first and last 10 % of the trial | interior | "
             f"±{EVENT_HALF_WIDTH} frames of take-off or touchdown |", "|---|---|---|---|---|---|"]
    for model, order in ERROR_ROWS:
        p = phase[(phase["model"] == model) & (phase["order"] == order)]
        if p.empty or (model, order) not in fits:
            continue
        edge = p[(p["u_lo"] < 0.1 - 1e-9) | (p["u_hi"] > 0.9 + 1e-9)]["sse"].sum()
        total = p["sse"].sum()
        n_params = _count(summary[(summary["model"] == model) & (summary["order"] == order)]["n_params"].iloc[0])
        ev = event_sse(angles, truth, fits[(model, order)])
        lines.append(f"| {model} {ORDER_SYMBOL[model]} = {order} | {n_params} | {total / 1e3:.0f} | {edge / 1e3:.0f} | "
                     f"{(total - edge) / 1e3:.0f} | {ev / 1e3:.0f} |")
    return lines


def discrimination_table(disc: pd.DataFrame) -> list[str]:
    lines = ["| feature set | features | trial-level BA [95 % CI] | p | participant-level BA [95 % CI] | p |",
             "|---|---|---|---|---|---|"]
    for name, d in disc.groupby("feature_set", sort=False):
        t, p = d[d["level"] == "trial"].iloc[0], d[d["level"] == "participant"].iloc[0]
        lines.append(f"| {name} | {int(t['n_features'])} | {t['balanced_accuracy']:.3f} [{t['ci_low']:.3f}, "
                     f"{t['ci_high']:.3f}] | {t['p_permutation']:.3f} | {p['balanced_accuracy']:.3f} "
                     f"[{p['ci_low']:.3f}, {p['ci_high']:.3f}] | {p['p_permutation']:.3f} |")
    return lines


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", nargs="?", default=str(REPO / "results" / "jump_study"),
                    help="a finished study's results folder (default results/jump_study)")
    args = ap.parse_args(argv)
    res = Path(args.results)
    compare = res / "compare"
    summary = pd.read_csv(compare / "summary.csv")
    phase = pd.read_csv(compare / "residual_by_phase.csv")
    disc = pd.read_csv(compare / "discrimination.csv", keep_default_na=False, na_values=[""])
    bundle = read_bundle(res / "ingest" / "bundle")
    if bundle.truth is None:
        raise SystemExit(f"{res}: the bundle has no truth.csv (simulated cohorts only)")
    truth = bundle.truth.copy().set_index("trial_id").loc[bundle.trials["trial_id"]].reset_index()
    fits = {}
    for f in sorted((compare / "fits").glob("*.npz")):
        fits.update(load_model_fits(f))
    prov = json.loads((res / "provenance.json").read_text())
    study = prov["git_revision"][:7] + ("-dirty" if prov.get("git_dirty") else "")
    lines = [results_header() + f"Study: `{res}`, {len(bundle.trials)} trials, run at commit `{study}` "
             "(its provenance.json).", "",
             "## Reconstruction: R² per trial", "", *reconstruction_table(summary), "",
             "## Where the error sits (10³ deg², summed over the cohort)", "",
             *error_table(phase, fits, bundle.angles, truth, summary), "",
             "## Discrimination of the developmental class", "", *discrimination_table(disc)]
    OUT.write_text("\n".join(lines) + "\n")
    shutil.copyfile(compare / "comparison.png", FIGURE)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
