"""The calibration figure: false-positive rate and power of every omnibus test.

`plot_calibration` draws a `rates.summarise_calibration` table and returns the
matplotlib Figure, drawn in the style ``"calibration"`` of `actiondecomp.plotting`;
writing it to a file is the caller's: ``plotting.save_figure(fig, path,
style="calibration")`` keeps its bytes depending on the data alone.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..plotting import rc_params
from .calibration_rates import OMNIBUS_TESTS, wilson_interval

TEST_LABELS = {
    "mixedlm_wald": "Mixed model\nWald F",
    "mixedlm_lrt": "Mixed model\nLRT (perm.)",
    "naive_lrt_chi2": "Naive LRT\nchi2",
    "kruskal_wallis_participants": "Kruskal-Wallis\nparticipants",
    "naive_anova_trials": "Naive ANOVA\ntrials",
}
"""Axis labels of the tests."""

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def plot_calibration(calib_df: pd.DataFrame, *, band: tuple[float, float] = (0.035, 0.065)) -> Figure:
    """FPR (log scale, target band shaded) and power per test, Wilson 95 % error bars.

    calib_df: `summarise_calibration` output (CI columns recomputed from the rates
    and counts if absent).  band: the target interval of the false-positive rate,
    shaded.  Returns the Figure (11 x 4.4 inches, Agg canvas, no pyplot state);
    save it under the style ``"calibration"`` for stable bytes.
    """
    import matplotlib
    import seaborn as sns
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    df = calib_df.copy()
    for rate, n_col in (("fpr", "n_cohorts"), ("power", "n_cohorts_effect" if "n_cohorts_effect" in df else "n_cohorts")):
        if f"{rate}_ci_low" not in df:
            cis = [wilson_interval(int(round(r * n)), int(n)) if np.isfinite(r) else (np.nan, np.nan)
                   for r, n in zip(df[rate], df[n_col])]
            df[f"{rate}_ci_low"] = [c[0] for c in cis]
            df[f"{rate}_ci_high"] = [c[1] for c in cis]
    tests = [t for t in OMNIBUS_TESTS if t in set(df["test"])] + sorted(set(df["test"]) - set(OMNIBUS_TESTS))
    if "subset" not in df:
        df["subset"] = "all"
    # one series per (parameter, subset), labelled "c_1_2" or "c_1_2, unambiguous"
    df["series"] = [p if s == "all" else f"{p}, {s}" for p, s in zip(df["parameter"], df["subset"])]
    params = list(dict.fromkeys(df["series"]))
    alpha = float(df["alpha"].iloc[0]) if len(df) else 0.05
    m = int(df["n_cohorts"].max()) if len(df) else 0
    m_eff = int(df["n_cohorts_effect"].max()) if "n_cohorts_effect" in df and len(df) else m
    with matplotlib.rc_context(rc_params("calibration")):
        fig = Figure(figsize=(11, 4.4))
        FigureCanvasAgg(fig)
        ax_f, ax_p = fig.subplots(1, 2)
        colors = sns.color_palette("colorblind", max(len(params), 1))
        width = 0.8 / max(len(params), 1)
        x = np.arange(len(tests))
        floor = 0.5 / max(m, 1)  # where a zero rate is drawn on the log axis
        for ax, rate in ((ax_f, "fpr"), (ax_p, "power")):
            for i, param in enumerate(params):
                sub = df[df["series"] == param].set_index("test").reindex(tests)
                xs = x - 0.4 + width * (i + 0.5)
                val = sub[rate].to_numpy(float)
                lo = sub[f"{rate}_ci_low"].to_numpy(float)
                hi = sub[f"{rate}_ci_high"].to_numpy(float)
                shown = np.maximum(val, floor) if rate == "fpr" else val
                err = np.vstack([np.clip(shown - np.maximum(lo, floor if rate == "fpr" else 0), 0, None),
                                 np.clip(hi - shown, 0, None)])
                ax.errorbar(xs, shown, yerr=err, fmt="o", color=colors[i], capsize=3, label=param, ms=5)
                for xv, yv, v in zip(xs, shown, val):
                    if np.isfinite(v):
                        ax.annotate(f"{v:.3f}", (xv, yv), xytext=(4, 0), textcoords="offset points",
                                    fontsize="x-small", va="center", color=colors[i])
            ax.set_xticks(x, [TEST_LABELS.get(t, t) for t in tests])
            ax.set_xlim(-0.6, len(tests) - 0.4)
        ax_f.axhspan(*band, color="tab:green", alpha=0.18, lw=0, label=f"target [{band[0]:g}, {band[1]:g}]")
        ax_f.axhline(alpha, color="k", ls="--", lw=0.8, label=f"alpha = {alpha:g}")
        ax_f.set_yscale("log")
        ax_f.set_ylim(floor * 0.8, 1.0)
        ax_f.set_ylabel("false-positive rate (null cohorts)")
        ax_f.set_title(f"False-positive rate, M = {m} null cohorts")
        ax_p.set_ylim(0, 1.02)
        ax_p.set_ylabel("power (planted effects)")
        ax_p.set_title(f"Power, M = {m_eff} cohorts with effects")
        fig.text(0.5, 0.005, "error bars: Wilson 95 % intervals (Monte-Carlo uncertainty)",
                 ha="center", va="bottom", fontsize="small")
        ax_f.legend(loc="upper left", fontsize="small", frameon=True)
        for ax in (ax_f, ax_p):
            for label in ax.get_xticklabels():
                label.set_fontsize("small")
        fig.tight_layout(rect=(0, 0.04, 1, 1))
    return fig
