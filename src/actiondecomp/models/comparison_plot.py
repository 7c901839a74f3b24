"""The model-comparison figure (a matplotlib Figure, drawn in the style ``"comparison"`` of
`actiondecomp.plotting`; saving it is the caller's, under the same style)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..plotting import figure_style
from .comparison import summarise_comparison
from .registry import MODEL_LABELS, MODELS

_MARKERS = {"gaussian_fixed": "o", "gaussian_free": "D", "fourier": "s", "bspline": "^", "pca": "X"}


def plot_model_comparison(df: pd.DataFrame, discrimination: pd.DataFrame | None = None):
    """The comparison figure: a matplotlib Figure (Agg canvas), nothing written.

    df: `comparison_table` output. Left: mean +- SD of R^2 per trial against
    parameters per trial (kJ + k * temporal), one curve per model, the PCA
    rank-k ceiling as a dotted line. Middle: 1 - R^2 (log axis) of the median and
    the 5th-percentile (worst) trial. Right, when `discrimination`
    (`compare_discrimination` output) is given: LOPO balanced accuracy with 95 %
    bootstrap intervals per feature set, chance dashed. For stable bytes save it with
    ``plotting.save_figure(fig, path, style="comparison")``.
    """
    import seaborn as sns
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    s = summarise_comparison(df)
    med = df.groupby(["model", "order"], sort=False)["r2_trial"].median()
    s["r2_median"] = [med[(m, o)] for m, o in zip(s["model"], s["order"])]
    models = [m for m in MODELS if m in set(s["model"])]
    with figure_style("comparison"):
        palette = dict(zip(MODELS, sns.color_palette("colorblind", len(MODELS))))
        n_pan = 3 if discrimination is not None and len(discrimination) else 2
        fig = Figure(figsize=(5.2 * n_pan, 4.4), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(1, n_pan)
        ax_m, ax_w = axes[0], axes[1]
        k_main = int(df.loc[df["model"] != "pca", "n_components"].max()) if (df["model"] != "pca").any() else None
        temporal = s[s["model"] != "pca"]
        x_hi = float(temporal["n_params"].max()) if len(temporal) else float(s["n_params"].max())
        y_floor = 0.85
        for m in models:
            sm = s[s["model"] == m].sort_values("n_params")
            kw = dict(color=palette[m], marker=_MARKERS[m], markersize=4.5, linewidth=1.4)
            ax_m.errorbar(sm["n_params"], sm["r2_mean"], yerr=sm["r2_sd"], capsize=2, label=MODEL_LABELS[m],
                          **kw)
            ax_w.plot(sm["n_params"], 1.0 - sm["r2_median"], label=MODEL_LABELS[m], **kw)
            ax_w.plot(sm["n_params"], 1.0 - sm["r2_p05"], linestyle="--", color=palette[m], linewidth=1.0,
                      marker=_MARKERS[m], markersize=3, markerfacecolor="none")
            if m == "pca" and k_main is not None:
                ceil = sm[sm["order"] == k_main]
                if len(ceil):
                    c_mean = float(ceil["r2_mean"].iloc[0])
                    ax_m.axhline(c_mean, color=palette[m], linestyle=":", linewidth=1.0)
                    ax_m.annotate(f"PCA k={k_main} ceiling ({float(ceil['n_params'].iloc[0]):.0f} params): "
                                  f"{c_mean:.4f}", (0.02, c_mean), xycoords=("axes fraction", "data"),
                                  xytext=(0, 3), textcoords="offset points", fontsize=7, color=palette[m])
                    ax_w.axhline(1.0 - float(ceil["r2_median"].iloc[0]), color=palette[m], linestyle=":",
                                 linewidth=1.0)
        ax_m.set_xlabel("parameters per trial (kJ + k x temporal)")
        ax_m.set_ylabel("R$^2$ per trial (mean over joints)")
        ax_m.set_title(f"Mean $\\pm$ SD over {df['trial_id'].nunique()} trials (orders below "
                       f"{y_floor:g} off axis)", fontsize=10)
        ax_m.set_ylim(y_floor, 1.0)
        ax_m.set_xlim(min(float(s["n_params"].min()), 20.0) - 2, x_hi + 10)
        ax_m.legend(fontsize=7, loc="lower right", frameon=True)
        ax_w.set_yscale("log")
        ax_w.set_xlabel("parameters per trial (kJ + k x temporal; PCA: kJ + kT)")
        ax_w.set_ylabel("1 - R$^2$ per trial")
        ax_w.set_title("Median trial (solid), 5th-percentile trial (dashed)", fontsize=10)
        ax_w.set_xlim(0, float(s["n_params"].max()) * 1.03)
        if n_pan == 3:
            ax_d = axes[2]
            d = discrimination
            sets = list(dict.fromkeys(d["feature_set"]))
            y = np.arange(len(sets))
            for off, level, mk in ((-0.17, "trial", "o"), (0.17, "participant", "s")):
                sub = d[d["level"] == level].set_index("feature_set").reindex(sets)
                ba = sub["balanced_accuracy"].to_numpy(float)
                err = np.vstack([ba - sub["ci_low"].to_numpy(float), sub["ci_high"].to_numpy(float) - ba])
                cols = [palette.get(m, "0.3") for m in sub["model"]]
                for yi, b, e0, e1, c in zip(y + off, ba, err[0], err[1], cols):
                    ax_d.errorbar([b], [yi], xerr=[[e0], [e1]], fmt=mk, color=c, capsize=2, markersize=5)
                ax_d.plot([], [], mk, color="0.3", label=f"{level} level")
            chance = float(d["chance"].iloc[0])
            ax_d.axvline(chance, color="k", linestyle="--", linewidth=0.8, label=f"chance {chance:.2f}")
            ax_d.set_yticks(y, sets, fontsize=8)
            ax_d.invert_yaxis()
            ax_d.set_xlim(0, 1)
            ax_d.set_xlabel("LOPO balanced accuracy (95 % bootstrap CI)")
            ax_d.set_title("Class discrimination from ST-1 parameters", fontsize=10)
            ax_d.legend(fontsize=7, loc="lower right")
    return fig
