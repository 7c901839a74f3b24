"""Realism of the simulated cohort: its curves and its Fig. 6 statistics beside real jumps.

``plot_realism(bundle)`` draws, per joint (hip, knee, ankle; left and right
averaged) and developmental class, the mean +- SD of the trials over
normalised time (0 = initial, 1 = final peak knee flexion), with the real
adult countermovement jump and child squat jump of
``actiondecomp.simulate.REFERENCE_CURVES`` as markers (and, optionally, more
real trials as thin lines), and returns the matplotlib Figure (13 x 3.6
inches, made for 120 dpi; no pyplot state).  Writing it to a file is the
caller's; its bytes are stable when it is saved with
``actiondecomp.plotting.save_figure(fig, path, style="realism")``, the style it
is drawn in.

``spatial_statistics(tables)`` summarises decomposition tables (one per set of
trials, e.g. the simulated cohort and real recordings) the way the paper's
Fig. 6 does: mean and SD over trials of every SB-i coefficient per joint, of
the explained-variance ratios and of the per-joint R^2.  Coefficients come
twice: as produced (the library's sign convention) and with signs aligned
to a common axis (`align_signs`), because the sign of SB-2 and SB-3 is
arbitrary up to the convention and an "as produced" SD mostly counts sign
flips.  ``plot_spatial_realism(stats)`` draws that table.

Why SB-2's sign varies at all: SB-2 is orthogonal to SB-1, so the sum of its
coefficients, which the default convention ("sum_positive") makes positive,
equals its projection on 1 - (1 . v1) v1, the direction in which SB-1 departs
from equal weights.  SB-2's signs are therefore as variable as that
direction is from trial to trial, and its "as produced" means over trials
add up to the mean absolute sum of its coefficients (never negative).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from .bundle import Bundle
from .conventions import DEV_CLASSES, JOINT_SHORT, JOINTS
from .plotting import figure_style
from .simulate import REFERENCE_CURVES, REFERENCE_FRACTIONS

JOINT_TYPES = (("hip", "hip flexion"), ("knee", "knee flexion"), ("ankle", "ankle dorsiflexion"))

if TYPE_CHECKING:
    from matplotlib.figure import Figure

_REAL_LINES = (":", "-.", (0, (5, 1, 1, 1)), (0, (1, 2)), (0, (3, 1, 1, 1, 1, 1)))

_REF_STYLE = {
    "adult CMJ": dict(color="black", marker="o", linestyle="-", linewidth=0.8, markersize=4),
    "child SJ": dict(color="0.45", marker="s", linestyle="--", linewidth=0.8, markersize=4),
}


def normalised_curves(angles: list[np.ndarray], n_points: int = 101) -> np.ndarray:
    """Trials resampled to n_points of normalised time, sides averaged: (n, n_points, 3) degrees.

    angles: list of (T_i, 6) arrays in JOINTS order (L/R hip, knee, ankle).
    """
    u = np.linspace(0.0, 1.0, n_points)
    out = np.empty((len(angles), n_points, 3))
    for i, a in enumerate(angles):
        a = np.asarray(a, dtype=float)
        ui = np.linspace(0.0, 1.0, len(a))
        sides = a.reshape(len(a), 3, 2).mean(axis=2)
        for j in range(3):
            out[i, :, j] = np.interp(u, ui, sides[:, j])
    return out


def plot_realism(bundle: Bundle, *, n_points: int = 101, real: Mapping[str, np.ndarray] | None = None) -> Figure:
    """The realism figure of ``bundle``: simulated mean +- SD per class beside the real jumps.

    bundle: trials with ``dev_class`` and angles (T, 6) in degrees; n_points:
    samples of normalised time; real: optional name -> (T_i, 6) degrees of
    further real trials (cut like the simulated ones), drawn as thin lines.
    Returns the Figure.
    """
    import seaborn as sns
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    curves = normalised_curves(bundle.angles, n_points)
    real_names = list(real or {})
    real_curves = normalised_curves([real[k] for k in real_names], n_points) if real_names else []
    classes = bundle.trials["dev_class"].to_numpy()
    present = [c for c in DEV_CLASSES if np.any(classes == c)]
    u = np.linspace(0.0, 1.0, n_points)

    with figure_style("realism"):
        palette = dict(zip(DEV_CLASSES, sns.color_palette("colorblind", len(DEV_CLASSES))))
        fig = Figure(figsize=(13.0, 3.6), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(1, 3, sharex=True)
        for j, (ax, (_, label)) in enumerate(zip(axes, JOINT_TYPES)):
            for cls in present:
                c = curves[classes == cls, :, j]
                m, s = c.mean(axis=0), c.std(axis=0)
                ax.fill_between(u, m - s, m + s, color=palette[cls], alpha=0.2, linewidth=0)
                ax.plot(u, m, color=palette[cls], linewidth=1.6, label=f"{cls} (n={len(c)}), mean \u00b1 SD")
            for name, ref in REFERENCE_CURVES.items():
                ax.plot(REFERENCE_FRACTIONS, ref[:, j], label=f"real {name}", **_REF_STYLE[name])
            for k, (name, c) in enumerate(zip(real_names, real_curves)):
                ax.plot(u, c[:, j], color="0.25", linewidth=0.7, linestyle=_REAL_LINES[k % len(_REAL_LINES)],
                        label=f"real {name}")
            ax.set_title(label)
            ax.set_xlabel("normalised time (peak to peak knee flexion)")
            ax.set_xlim(0, 1)
        axes[0].set_ylabel("angle (deg)")
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside right center", fontsize=8, frameon=False)
        source = str(bundle.meta.get("producer", "bundle"))
        fig.suptitle(f"Simulated vs real vertical jumps ({len(bundle)} trials, {source})", fontsize=10)
    return fig


# ------------------------------------------------------------ Fig. 6 statistics

STAT_COLUMNS = ("set", "quantity", "vector", "joint", "signs", "mean", "sd", "n_trials")
"""Columns of `spatial_statistics`: quantity "coefficient" (signs "as produced" or
"aligned"), "explained_variance" or "r2" (signs empty); vector "SB-i" (empty for r2);
joint a `JOINTS` name (empty for explained_variance)."""


def _components(table: pd.DataFrame) -> list[int]:
    return sorted(int(m.group(1)) for c in table.columns if (m := re.fullmatch(r"evr_(\d+)", c)))


def common_axes(tables: Mapping[str, pd.DataFrame]) -> dict[int, np.ndarray]:
    """Component i -> unit axis (J,) of its SB-i vectors over all sets, each set weighted equally.

    The axis is the leading eigenvector of the mean over sets of the mean of
    v v^T over the set's trials (a sign-free average of the directions), its
    sign fixed so that its largest-magnitude coefficient is positive.
    """
    axes = {}
    for i in sorted(set.intersection(*(set(_components(t)) for t in tables.values()))):
        cols = [f"sb_{i}_{j}" for j in JOINTS]
        M = sum(np.einsum("nj,nk->jk", t[cols].to_numpy(float), t[cols].to_numpy(float)) / len(t)
                for t in tables.values())
        w, U = np.linalg.eigh(M)
        a = U[:, -1]
        axes[i] = a if a[np.argmax(np.abs(a))] > 0 else -a
    return axes


def align_signs(table: pd.DataFrame, axes: Mapping[int, np.ndarray]) -> pd.DataFrame:
    """A copy of a decomposition table with each trial's SB-i multiplied by sign(v_i . axes[i]) (ties: +1)."""
    out = table.copy()
    for i, a in axes.items():
        cols = [f"sb_{i}_{j}" for j in JOINTS]
        V = out[cols].to_numpy(float)
        s = np.where(V @ np.asarray(a, float) < 0, -1.0, 1.0)
        out[cols] = V * s[:, None]
    return out


def spatial_statistics(tables: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """Fig. 6 statistics of each set of trials: a tidy table with `STAT_COLUMNS`.

    tables: set name -> decomposition table (`actiondecomp.decompose.decomposition_table`:
    columns evr_i, sb_i_<joint>, r2_<joint>).  Per set: mean and SD (ddof 1; NaN for
    one trial) over trials of every SB-i coefficient, as produced and aligned to the
    sets' common axis (`common_axes`, `align_signs`), of each evr_i and of each r2_<joint>.
    """
    if not tables:
        raise ValueError("tables: need at least one set of trials")
    axes = common_axes(tables)
    rows = []

    def add(name, quantity, vector, joint, signs, x):
        x = np.asarray(x, float)
        rows.append((name, quantity, vector, joint, signs, float(np.mean(x)),
                     float(np.std(x, ddof=1)) if len(x) > 1 else float("nan"), int(len(x))))

    for name, table in tables.items():
        aligned = align_signs(table, axes)
        for i in _components(table):
            for signs, t in (("as produced", table), ("aligned", aligned)):
                for j in JOINTS:
                    add(name, "coefficient", f"SB-{i}", j, signs, t[f"sb_{i}_{j}"])
        for i in _components(table):
            add(name, "explained_variance", f"SB-{i}", "", "", table[f"evr_{i}"])
        for j in JOINTS:
            if f"r2_{j}" in table:
                add(name, "r2", "", j, "", table[f"r2_{j}"])
    return pd.DataFrame(rows, columns=list(STAT_COLUMNS))


def plot_spatial_realism(stats: pd.DataFrame) -> Figure:
    """Fig. 6 of every set side by side, from `spatial_statistics`: a Figure (2 x 4 panels).

    Top row: SB-1..3 coefficients as produced (mean +- SD per joint) and the
    explained-variance ratios; bottom row: the coefficients with aligned signs
    and the per-joint R^2.  One colour per set.
    """
    import seaborn as sns
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    sets = list(dict.fromkeys(stats["set"]))
    vectors = list(dict.fromkeys(stats.loc[stats["quantity"] == "coefficient", "vector"]))[:3]
    n = len(vectors)
    with figure_style("realism"):
        colors = dict(zip(sets, sns.color_palette("colorblind", len(sets))))
        fig = Figure(figsize=(3.3 * (n + 1), 6.4), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(2, n + 1, squeeze=False)
        width = 0.7
        step = width / max(len(sets), 1)

        def dodged(ax, sub, key, order):
            xs = np.arange(len(order))
            for h, name in enumerate(sets):
                d = sub[sub["set"] == name].set_index(key).reindex(order)
                n_trials = int(d["n_trials"].max()) if d["n_trials"].notna().any() else 0
                ax.errorbar(xs - width / 2 + step * (h + 0.5), d["mean"].to_numpy(float),
                            yerr=np.nan_to_num(d["sd"].to_numpy(float)), fmt="o", ms=4, capsize=2.5, lw=1.0,
                            color=colors[name], label=f"{name} (n={n_trials})")
            ax.set_xlim(-0.6, len(order) - 0.4)

        for row, signs in enumerate(("as produced", "aligned")):
            for ax, v in zip(axes[row], vectors):
                sub = stats[(stats["quantity"] == "coefficient") & (stats["vector"] == v) & (stats["signs"] == signs)]
                dodged(ax, sub, "joint", list(JOINTS))
                ax.set_xticks(range(len(JOINTS)), [JOINT_SHORT[j] for j in JOINTS], rotation=45, fontsize=8)
                ax.axhline(0, color="0.3", lw=0.8)
                ax.set_ylim(-1.05, 1.05)
                ax.set_title(f"{v}, signs {signs}", fontsize=10)
            axes[row][0].set_ylabel("coefficient (mean \u00b1 SD)")
        ev = stats[stats["quantity"] == "explained_variance"]
        evs = list(dict.fromkeys(ev["vector"]))
        ax = axes[0][n]
        dodged(ax, ev, "vector", evs)
        ax.set_xticks(range(len(evs)), evs)
        ax.set_ylim(0, 1.02)
        ax.set_title("explained variance ratio", fontsize=10)
        ax.legend(fontsize=8, loc="upper right")
        r2 = stats[stats["quantity"] == "r2"]
        ax = axes[1][n]
        dodged(ax, r2, "joint", list(JOINTS))
        ax.set_xticks(range(len(JOINTS)), [JOINT_SHORT[j] for j in JOINTS], rotation=45, fontsize=8)
        lo = float(np.nanmin(r2["mean"] - r2["sd"].fillna(0))) if len(r2) else 0.9
        ax.set_ylim(min(0.95, lo - 0.005), 1.0)
        ax.set_title("per-joint R$^2$", fontsize=10)
        fig.suptitle("Spatial basis (paper Fig. 6) of simulated and real jumps, library defaults", fontsize=11)
    return fig
