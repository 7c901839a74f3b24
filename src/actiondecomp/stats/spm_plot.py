"""The SPM figure: class curves, the SPM{F} with its threshold, and where the pairs differ.

`plot_spm` draws the tables of `actiondecomp.stats.spm.SPMResult` (as written
by the workflow: ``figures/spm_curves.csv``, ``figures/spm_statistic.csv``,
``stats/spm_clusters.csv``, ``stats/spm_tests.csv``) and returns a matplotlib
Figure; writing it is the caller's.  One column per variable (four per row):

- top: class mean +- SD of the participant curves over % of the jump;
- middle: the omnibus SPM{F}, its RFT critical threshold F* (dashed) and the
  suprathreshold clusters shaded;
- bottom: one line per class pair, a bar wherever the post-hoc SPM{t} has a
  suprathreshold cluster, coloured by the class whose mean is higher there; a
  pair without one says why (its threshold t*, or why it did not run).

The events at 0 % and 100 % of the jump are named once, under the figure.

Drawn in the style ``"paper"`` of `actiondecomp.plotting`; save it under the same style.
"""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..figures import CLASS_LABELS
from ..jumps import axis_text
from ..plotting import rc_params
from .spm_report import variable_label

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_spm"]

CLASS_SHORT = {"adult": "AD", "td_child": "TD", "dcd_child": "DCD"}
"""Short class names on the post-hoc rows."""

_N_COLUMNS = 4


def _short(cls: str) -> str:
    return CLASS_SHORT.get(cls, cls)


def plot_spm(curves: pd.DataFrame, statistic: pd.DataFrame, clusters: pd.DataFrame,
             tests: pd.DataFrame, jump_types=("countermovement",)) -> Figure:
    """The SPM figure of the module doc.

    curves: `CURVE_COLUMNS`; statistic: `STATISTIC_COLUMNS`; clusters:
    `CLUSTER_COLUMNS`; tests: `SPM_TEST_COLUMNS` (contrasts and notes; a
    variable whose omnibus did not run shows its note instead of the SPM{F});
    jump_types: the trials' jump types, naming 0 % and 100 % on the x axis
    (`actiondecomp.jumps.axis_text`).
    Returns the Figure (Agg canvas, no pyplot state).
    """
    import matplotlib
    import seaborn as sns
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    variables = list(dict.fromkeys(curves["joint"])) or list(dict.fromkeys(tests["joint"]))
    classes = list(dict.fromkeys(curves["dev_class"]))
    colors = dict(zip(classes, sns.color_palette("colorblind", max(len(classes), 1))))
    pairs = [c for c in dict.fromkeys(tests["contrast"]) if c != "omnibus"]
    n_cols = min(_N_COLUMNS, max(len(variables), 1))
    n_blocks = int(np.ceil(max(len(variables), 1) / n_cols))
    strip = 0.35 + 0.3 * max(len(pairs), 1)
    ratios = [3.0, 2.0, strip] * n_blocks
    with matplotlib.rc_context(rc_params("paper")):
        fig = Figure(figsize=(3.3 * n_cols, (5.0 + 0.3 * strip) * n_blocks + 0.5), layout="constrained")
        FigureCanvasAgg(fig)
        grid = fig.add_gridspec(3 * n_blocks, n_cols, height_ratios=ratios)
        for i, v in enumerate(variables):
            blk, col = divmod(i, n_cols)
            ax_m = fig.add_subplot(grid[3 * blk, col])
            ax_f = fig.add_subplot(grid[3 * blk + 1, col], sharex=ax_m)
            ax_p = fig.add_subplot(grid[3 * blk + 2, col], sharex=ax_m)
            _mean_panel(ax_m, curves[curves["joint"] == v], classes, colors, v, first=col == 0)
            omni = tests[(tests["joint"] == v) & (tests["contrast"] == "omnibus")]
            note = omni["note"].iloc[0] if len(omni) else "not run"
            note = "" if pd.isna(note) else str(note)
            _f_panel(ax_f, statistic[(statistic["joint"] == v) & (statistic["contrast"] == "omnibus")],
                     clusters[(clusters["joint"] == v) & (clusters["contrast"] == "omnibus")],
                     note, first=col == 0)
            _pair_panel(ax_p, clusters[(clusters["joint"] == v) & (clusters["contrast"] != "omnibus")],
                        pairs, colors, first=col == 0,
                        tests=tests[(tests["joint"] == v) & (tests["contrast"] != "omnibus")])
            for ax in (ax_m, ax_f):
                ax.tick_params(labelbottom=False)
            ax_p.set_xlim(0, 100)
            ax_p.set_xticks([0, 25, 50, 75, 100])
            ax_p.set_xlabel("% of jump", fontsize="x-small")
        # the events at 0 % and 100 %, said once for every column (under each axis they
        # overlapped their neighbours and ran off the figure)
        fig.supxlabel(textwrap.fill(axis_text(jump_types), 160), fontsize="small")
        handles = [Line2D([], [], color=colors[c], lw=2) for c in classes]
        labels = [CLASS_LABELS.get(c, c) + f" ({_short(c)})" for c in classes]
        handles.append(Patch(color="0.6", alpha=0.6))
        labels.append("suprathreshold cluster")
        fig.legend(handles, labels, loc="outside upper center", ncols=len(handles), frameon=False)
    return fig


def _mean_panel(ax, sub, classes, colors, variable, first):
    for cls in classes:
        c = sub[sub["dev_class"] == cls].sort_values("percent")
        if c.empty:
            continue
        x = c["percent"].to_numpy(float)
        m = c["mean"].to_numpy(float)
        sd = np.nan_to_num(c["sd"].to_numpy(float))
        ax.fill_between(x, m - sd, m + sd, color=colors[cls], alpha=0.18, lw=0)
        ax.plot(x, m, color=colors[cls], lw=1.4)
    unit = "" if variable == "z_1" else " (deg)"  # z_1: as preprocessed, unit-peak by default
    ax.set_title(f"{variable_label(variable)}{unit}", fontsize="medium")
    if first:
        ax.set_ylabel("mean +- SD")


def _f_panel(ax, stat, clusters, note, first):
    if stat.empty or not np.isfinite(stat["value"]).any():
        ax.text(0.5, 0.5, textwrap.fill(f"SPM{{F}} {note}".strip(), 42), transform=ax.transAxes,
                ha="center", va="center", fontsize="x-small")
        ax.set_yticks([])
    else:
        s = stat.sort_values("percent")
        x = s["percent"].to_numpy(float)
        z = s["value"].to_numpy(float)
        thr = float(s["threshold"].iloc[0])
        ax.plot(x, z, color="k", lw=1.1)
        ax.axhline(thr, color="tab:red", ls="--", lw=0.9)
        xf = np.linspace(0, 100, 1001)
        zf = np.interp(xf, x[np.isfinite(z)], z[np.isfinite(z)])
        for r in clusters.itertuples(index=False):
            sel = (xf >= r.start) & (xf <= r.end)
            ax.fill_between(xf[sel], thr, np.maximum(zf[sel], thr), color="0.6", alpha=0.6, lw=0)
        ax.annotate(f"F* = {thr:.2f}", (0.01, thr), xycoords=("axes fraction", "data"), xytext=(0, 2),
                    textcoords="offset points", ha="left", va="bottom", fontsize="x-small", color="tab:red",
                    bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7})
        ax.set_ylim(bottom=0)
    if first:
        ax.set_ylabel("SPM{F}")


def _pair_panel(ax, clusters, pairs, colors, first, tests=None):
    """One row per class pair: a bar per suprathreshold cluster, or, where there is none,
    why (the pair's note when it did not run, else its critical threshold t*)."""
    tests = tests if tests is not None else pd.DataFrame(columns=["contrast", "threshold", "note"])
    for k, pair in enumerate(pairs):
        a, b = pair.split(" vs ")
        mine = clusters[clusters["contrast"] == pair]
        for r in mine.itertuples(index=False):
            higher = a if ">" in r.direction else b
            ax.broken_barh([(r.start, max(r.end - r.start, 0.3))], (k - 0.35, 0.7),
                           color=colors.get(higher, "0.4"))
        if mine.empty:
            row = tests[tests["contrast"] == pair]
            note = "" if row.empty or pd.isna(row["note"].iloc[0]) else str(row["note"].iloc[0])
            if row.empty:
                text = "not tested"
            elif note.startswith("not run"):
                text = textwrap.shorten(note, 60, placeholder=" ...")
            else:
                thr = float(row["threshold"].iloc[0])
                text = f"no cluster: |t| < t* = {thr:.2f}" if np.isfinite(thr) else "no cluster"
            ax.text(50, k, text, ha="center", va="center", fontsize="xx-small", color="0.35",
                    bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none"})
    if not pairs:
        ax.text(0.5, 0.5, "no class pair tested (fewer than two classes)", transform=ax.transAxes,
                ha="center", va="center", fontsize="x-small", color="0.35")
    ax.set_ylim(max(len(pairs), 1) - 0.5, -0.5)
    ax.set_yticks(range(len(pairs)))
    ax.set_yticklabels([" - ".join(_short(c) for c in p.split(" vs ")) for p in pairs] if first else [],
                       fontsize="x-small")
    ax.grid(axis="y", visible=False)
    if first:
        ax.set_ylabel("SPM{t}", fontsize="small")
