"""The paper's Figures 4-7 redrawn with seaborn, from tidy tables.

Two kinds of functions:

- ``*_table``: decomposition table(s) (docs/architecture.md) -> the tidy table a
  figure shows (mean and SD per group, densities, ...).  The workflow writes it
  as CSV next to the figure, so every number drawn can be read back.
- ``plot_*``: one per figure; takes those tidy tables and returns a
  `matplotlib.figure.Figure` (Agg canvas, no pyplot state).

Every figure here is drawn in the style ``"paper"`` of `actiondecomp.plotting`;
save it under the same style (ticks and layout are computed again when it is
saved): ``actiondecomp.plotting.save_figure(fig, png, svg, style="paper")``,
which writes atomically, with no date or software metadata, so the bytes
depend on the data alone.  SDs are sample SDs (ddof = 1), NaN for a group of
one trial.
"""

from __future__ import annotations

import re
import textwrap
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from .conventions import JOINT_SHORT, JOINTS
from .gaussians import gaussian_widths
from .plotting import figure_style
from .stats.kde import MIN_KDE_VALUES, STRIP_RULE, strip_note

if TYPE_CHECKING:  # matplotlib loads when a figure is drawn
    from matplotlib.figure import Figure

POPULATION_LABELS = {
    "adult_female": "adult female",
    "adult_male": "adult male",
    "td_child_female": "TD child female",
    "td_child_male": "TD child male",
    "dcd_child": "DCD child",
}
CLASS_LABELS = {"adult": "adults", "td_child": "TD children", "dcd_child": "DCD children"}

SUMMARY_COLUMNS = ("mean", "sd", "n_trials")
R2_BY_JOINT_COLUMNS = ("population", "joint", *SUMMARY_COLUMNS)
R2_VS_N_COLUMNS = ("n_gaussians", "fit", *SUMMARY_COLUMNS, "chosen")
SPATIAL_BASIS_COLUMNS = ("population", "vector", "quantity", "joint", *SUMMARY_COLUMNS)
ST1_GAUSSIAN_COLUMNS = ("dev_class", "gaussian", "tau_mean", "tau_sd", "width", "c_mean", "c_sd", "n_trials")
BANDWIDTH_COLUMNS = ("subset", "parameter", "dev_class", "bandwidth", "bandwidth_rule", "n_trials")
SUBSET_LABELS = {"all": "all trials", "unambiguous": "unambiguous ST-1 fits"}


def _label(name: str, labels: dict) -> str:
    return labels.get(name, str(name).replace("_", " "))


# ------------------------------------------------------------------ tidy tables


def _summary(df: pd.DataFrame, by: list[str], value: str = "value") -> pd.DataFrame:
    g = df.groupby(by, sort=False, observed=True)[value]
    out = g.agg(mean="mean", sd="std", n_trials="count").reset_index()
    out["n_trials"] = out["n_trials"].astype(int)
    return out


def r2_by_joint_table(table: pd.DataFrame, populations) -> pd.DataFrame:
    """Fig. 4: per-joint reconstruction R^2, mean and SD over trials, per population.

    populations: ids in plot order (rows of other populations are left out).
    Columns `R2_BY_JOINT_COLUMNS`.
    """
    cols = [f"r2_{j}" for j in JOINTS]
    sub = table[table["population"].isin(list(populations))]
    long = sub.melt(id_vars=["population"], value_vars=cols, var_name="joint", value_name="value")
    long["joint"] = long["joint"].str.removeprefix("r2_")
    long["population"] = pd.Categorical(long["population"], categories=list(populations))
    long["joint"] = pd.Categorical(long["joint"], categories=list(JOINTS))
    out = _summary(long, ["population", "joint"]).sort_values(["population", "joint"]).reset_index(drop=True)
    out["population"] = out["population"].astype(str)
    out["joint"] = out["joint"].astype(str)
    return out[list(R2_BY_JOINT_COLUMNS)]


def r2_vs_n_table(sweeps: list[pd.DataFrame], chosen_n: int, study: pd.DataFrame | None = None) -> pd.DataFrame:
    """Fig. 5: trial R^2 (mean over joints) mean and SD over trials for each N.

    sweeps: tables with ``n_gaussians`` and ``r2_trial`` (one row per trial),
    one or several N each (column ``fit`` = "sweep"); study: the decomposition
    table of the chosen N (``r2_trial`` per trial), whose fit is the study's own
    search: its row (``fit`` = "decomposition") is the one marked ``chosen``, beside
    the sweep's row at that N.  Without it the sweep's row at chosen_n is marked.
    Columns `R2_VS_N_COLUMNS`, sorted by N, the sweep first.
    """
    df = pd.concat([s[["n_gaussians", "r2_trial"]] for s in sweeps], ignore_index=True).assign(fit="sweep")
    if study is not None:
        df = pd.concat([df, study[["r2_trial"]].assign(n_gaussians=int(chosen_n), fit="decomposition")],
                       ignore_index=True)
    out = _summary(df.rename(columns={"r2_trial": "value"}), ["n_gaussians", "fit"])
    out = out.assign(_own=out["fit"] == "decomposition").sort_values(["n_gaussians", "_own"], kind="stable")
    out = out.drop(columns="_own").reset_index(drop=True)
    out["n_gaussians"] = out["n_gaussians"].astype(int)
    marked = "decomposition" if study is not None else "sweep"
    out["chosen"] = (out["n_gaussians"] == int(chosen_n)) & (out["fit"] == marked)
    return out[list(R2_VS_N_COLUMNS)]


def spatial_basis_table(table: pd.DataFrame, populations) -> pd.DataFrame:
    """Fig. 6: SB-i coefficients per joint and explained-variance ratio of SB-i,
    mean and SD over trials, per population.

    Rows with quantity "coefficient" (joint set) and "explained_variance"
    (joint empty); vector "SB-1".."SB-k".  Columns `SPATIAL_BASIS_COLUMNS`.
    """
    ks = sorted(int(m.group(1)) for c in table.columns if (m := re.fullmatch(r"evr_(\d+)", c)))
    sub = table[table["population"].isin(list(populations))]
    frames = []
    for i in ks:
        cols = [f"sb_{i}_{j}" for j in JOINTS]
        long = sub.melt(id_vars=["population"], value_vars=cols, var_name="joint", value_name="value")
        long["joint"] = long["joint"].str.removeprefix(f"sb_{i}_")
        long["vector"], long["quantity"] = f"SB-{i}", "coefficient"
        frames.append(long)
    for i in ks:
        ev = sub[["population", f"evr_{i}"]].rename(columns={f"evr_{i}": "value"})
        ev = ev.assign(joint="", vector=f"SB-{i}", quantity="explained_variance")
        frames.append(ev)
    long = pd.concat(frames, ignore_index=True)
    long["population"] = pd.Categorical(long["population"], categories=list(populations))
    out = _summary(long, ["quantity", "vector", "joint", "population"])
    out["population"] = out["population"].astype(str)
    order = {p: i for i, p in enumerate(populations)}
    jorder = {j: i for i, j in enumerate(("", *JOINTS))}
    out = out.assign(_p=out["population"].map(order), _j=out["joint"].map(jorder))
    out = out.sort_values(["quantity", "vector", "_p", "_j"], kind="stable").drop(columns=["_p", "_j"])
    return out[list(SPATIAL_BASIS_COLUMNS)].reset_index(drop=True)


def st1_gaussians_table(table: pd.DataFrame, n_frames: pd.Series, classes) -> pd.DataFrame:
    """Fig. 7 left column: each Gaussian of ST-1 at its mean tau, per class.

    n_frames: trial length T per trial_id (the bundle's trials table), for the
    width sigma_j = T/(2j) samples expressed in normalised time, sigma_j/(T-1),
    averaged over the class's trials.  Columns `ST1_GAUSSIAN_COLUMNS`.
    """
    js = sorted(int(m.group(1)) for c in table.columns if (m := re.fullmatch(r"tau_1_(\d+)", c)))
    T = table["trial_id"].map(n_frames)
    if T.isna().any():
        missing = table.loc[T.isna(), "trial_id"].iloc[0]
        raise ValueError(f"trial {missing}: not in the bundle's trials table (no n_frames)")
    T = T.to_numpy(float)
    widths = np.stack([gaussian_widths(int(t), len(js)) / (t - 1) for t in T])  # (trials, N)
    rows = []
    for cl in classes:
        m = (table["dev_class"] == cl).to_numpy()
        for j in js:
            tau = table.loc[m, f"tau_1_{j}"].to_numpy(float)
            c = table.loc[m, f"c_1_{j}"].to_numpy(float)
            rows.append({
                "dev_class": cl, "gaussian": j,
                "tau_mean": tau.mean() if tau.size else np.nan,
                "tau_sd": tau.std(ddof=1) if tau.size > 1 else np.nan,
                "width": widths[m, j - 1].mean() if m.any() else np.nan,
                "c_mean": c.mean() if c.size else np.nan,
                "c_sd": c.std(ddof=1) if c.size > 1 else np.nan,
                "n_trials": int(m.sum()),
            })
    return pd.DataFrame(rows, columns=list(ST1_GAUSSIAN_COLUMNS))


def bandwidth_table(densities: pd.DataFrame) -> pd.DataFrame:
    """One row per (subset, parameter, class) of a `class_densities` table: its bandwidth.

    A table without a ``subset`` column counts as subset "all".
    """
    if "subset" not in densities.columns:
        densities = densities.assign(subset="all")
    out = densities.groupby(["subset", "parameter", "dev_class"], sort=False)
    out = out[["bandwidth", "bandwidth_rule", "n_trials"]]
    return out.first().reset_index()[list(BANDWIDTH_COLUMNS)]


def fig7_notes(classes, missing_subsets: dict[str, str], threshold: float | None = None,
               densities: pd.DataFrame | None = None) -> list[str]:
    """The sentences Fig. 7 adds to its footer and caption about what it shows and what did not run.

    classes: the developmental classes drawn; missing_subsets: {subset: reason}
    of the subsets that could not be formed (`stats.kde.subset_densities`);
    threshold: the unambiguous subset's ambiguity cut, when it was drawn;
    densities: the drawn `class_densities` table, for the note on classes
    shown as strips of values (fewer than `stats.kde.MIN_KDE_VALUES`).
    """
    notes = []
    classes = list(classes)
    if len(classes) < 2:
        notes.append(f"One developmental class ({', '.join(classes)}): the densities of that class alone; "
                     "no class comparison was run (it needs at least two classes).")
    if "unambiguous" in missing_subsets:
        reason = missing_subsets["unambiguous"].split(": ", 1)[-1]
        notes.append(f"Densities of unambiguous ST-1 fits not drawn: {reason}.")
    elif threshold is not None:
        notes.append(f"Dashed: trials whose ST-1 fit is unambiguous (ambiguity_1 >= {threshold:g}), "
                     "with their own bandwidths.")
    if densities is not None:
        note = strip_note(densities)
        if note:
            notes.append(note)
    return notes


def bandwidth_caption(template: str, bandwidths: pd.DataFrame, notes=()) -> str:
    """Fig. 7's report caption: ``template`` (reStructuredText) followed by ``notes``
    (`fig7_notes`), the bandwidth rule and every bandwidth of `bandwidth_table`, as an
    rst table (one column per class and subset)."""
    if "subset" not in bandwidths.columns:
        bandwidths = bandwidths.assign(subset="all")
    classes = list(dict.fromkeys(bandwidths["dev_class"]))
    subsets = list(dict.fromkeys(bandwidths["subset"]))
    params = list(dict.fromkeys(bandwidths["parameter"]))
    rules = ", ".join(f"``{r}``" for r in dict.fromkeys(bandwidths["bandwidth_rule"].astype(str)))
    wide = bandwidths.pivot_table(index="parameter", columns=["subset", "dev_class"], values="bandwidth",
                                  dropna=False, aggfunc="first")
    cols = [(sub, c) for sub in subsets for c in classes]
    header = ["parameter", *[_label(c, CLASS_LABELS) + ("" if sub == "all" else f", {sub}") for sub, c in cols]]

    def cell(p, col):
        v = wide.loc[p, col] if col in wide.columns else np.nan
        return f"{v:.4f}" if np.isfinite(v) else "-"

    rows = [[p, *(cell(p, col) for col in cols)] for p in params]
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    rule_line = "  ".join("=" * w for w in widths)

    def line(cells):
        return "  ".join(c.ljust(w) for c, w in zip(cells, widths)).rstrip()

    table = [rule_line, line(header), rule_line, *(line(r) for r in rows), rule_line]
    finite = bandwidths["bandwidth"].dropna()
    lo, hi = (finite.min(), finite.max()) if len(finite) else (float("nan"), float("nan"))
    extra = "".join(f"{n}\n\n" for n in notes)
    return (template.rstrip() + "\n\n" + extra + f"Bandwidth rule: {rules}; bandwidths h (units of the parameter) "
            f"from {lo:.4f} to {hi:.4f}:\n\n" + "\n".join(table) + "\n")


# ------------------------------------------------------------------ drawing


def _context():
    import matplotlib

    matplotlib.use("Agg", force=False)
    return figure_style("paper")


def _new_figure(figsize):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _palette(n):
    import seaborn as sns

    return sns.color_palette("colorblind", max(n, 1))


def _dodged(ax, summary, x, x_order, hue, hue_order, colors, labels, width=0.7):
    """Mean +- SD points per (x, hue), hues side by side; seaborn's pointplot layout."""
    n = max(len(hue_order), 1)
    step = width / n
    xs = np.arange(len(x_order))
    for h, (level, color) in enumerate(zip(hue_order, colors)):
        sub = summary[summary[hue] == level].set_index(x).reindex(x_order)
        pos = xs - width / 2 + step * (h + 0.5)
        ax.errorbar(pos, sub["mean"].to_numpy(float), yerr=np.nan_to_num(sub["sd"].to_numpy(float)),
                    fmt="o", ms=4, capsize=2.5, lw=1.0, color=color, label=_label(level, labels))
    ax.set_xticks(xs, [str(v) for v in x_order])
    ax.set_xlim(-0.6, len(x_order) - 0.4)


def plot_r2_by_joint(summary: pd.DataFrame) -> Figure:
    """Fig. 4 from `r2_by_joint_table`: per-joint R^2 mean +- SD by population."""
    pops = list(dict.fromkeys(summary["population"]))
    joints = [j for j in JOINTS if j in set(summary["joint"])]
    with _context():
        fig = _new_figure((7.5, 3.6))
        ax = fig.subplots()
        _dodged(ax, summary, "joint", joints, "population", pops, _palette(len(pops)), POPULATION_LABELS)
        ax.set_xticks(range(len(joints)), [JOINT_SHORT.get(j, j) for j in joints])
        lo = float(np.nanmin(summary["mean"] - summary["sd"].fillna(0))) if len(summary) else 0.9
        ax.set_ylim(min(0.9, lo - 0.01), 1.005)
        ax.set_ylabel("R$^2$ of the joint series")
        ax.set_xlabel("")
        ax.set_title("Reconstruction per joint (mean ± SD over trials)")
        ax.legend(title="population", fontsize="small", ncols=min(len(pops), 3), loc="lower center")
    return fig


def sweep_search_note(sweep_fit: dict, study_fit: dict, width: int = 110) -> str:
    """The sentence under Fig. 5 saying how the sweep fits: the fit options
    (`actiondecomp.gaussians.FitOptions` fields, complete dicts) in which the sweep's
    search differs from the decomposition's, wrapped to ``width`` characters."""
    def shown(v):
        return "auto" if v is None else v  # None: the library's choice for the N and series

    diff = [f"{k} {shown(sweep_fit[k])} (study {shown(study_fit.get(k))})"
            for k in sweep_fit if sweep_fit[k] != study_fit.get(k)]
    if not diff:
        text = "Sweep: every N fitted with the decomposition's own search (config sweep.fit)."
    else:
        text = ("Sweep: every N fitted with a lighter search than the decomposition's (config sweep.fit: "
                + ", ".join(diff) + "); it stops in worse minima more often, so its R² lie at or below "
                "the study's at the same N.")
    return textwrap.fill(text, width)


def plot_r2_vs_n(summary: pd.DataFrame, sweep_search: str | None = None) -> Figure:
    """Fig. 5 from `r2_vs_n_table`: trial R^2 mean +- SD against N from the sweep's
    fits, and the chosen N circled at the decomposition's own fit (its mean R^2
    written beside it) when the table has that row.  sweep_search: how the sweep
    fits (e.g. its fit options), said under the axes."""
    import seaborn as sns

    if "fit" not in summary.columns:
        summary = summary.assign(fit="sweep")
    with _context():
        fig = _new_figure((6.0, 3.9))
        ax = fig.subplots()
        color = _palette(1)[0]
        s = summary[summary["fit"] == "sweep"].sort_values("n_gaussians")
        ax.errorbar(s["n_gaussians"], s["mean"], yerr=np.nan_to_num(s["sd"].to_numpy(float)), fmt="none",
                    ecolor=color, capsize=3, lw=1.0)
        sns.lineplot(data=s, x="n_gaussians", y="mean", marker="o", color=color, ax=ax, label="sweep fits")
        chosen = summary[summary["chosen"].astype(bool)]
        for r in chosen.itertuples(index=False):
            own = r.fit == "decomposition"
            if own:
                ax.errorbar([r.n_gaussians], [r.mean], yerr=[np.nan_to_num(r.sd)], fmt="D", ms=5, capsize=3,
                            lw=1.0, color="tab:red", label="the study's decomposition")
            ax.plot([r.n_gaussians], [r.mean], "o", ms=16, mfc="none", mec="tab:red", mew=1.5)
            text = f"chosen N = {r.n_gaussians}" + (f"\nthe study's fit: R$^2$ {r.mean:.3f}" if own else "")
            # where the rising curve leaves room: below and right of the point (under the
            # plateau), or, at the right end, level with the point on its left (above the rise)
            ns = summary["n_gaussians"].to_numpy(float)
            right = ns.max() > ns.min() and (r.n_gaussians - ns.min()) / (ns.max() - ns.min()) > 0.6
            ax.annotate(text, (r.n_gaussians, r.mean), xytext=(-20, 0) if right else (14, -16),
                        textcoords="offset points", color="tab:red", fontsize="small",
                        va="center" if right else "top", ha="right" if right else "left",
                        bbox={"boxstyle": "square,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
        ax.set_xticks(s["n_gaussians"].to_numpy(int) if len(s) else summary["n_gaussians"].to_numpy(int))
        ax.set_xlabel("N (Gaussians per ST representation)")
        ax.set_ylabel("trial R$^2$ (mean over joints)")
        ax.set_title("Reconstruction against N (mean ± SD over trials)")
        ax.legend(loc="lower right", fontsize="small")
        if sweep_search:
            fig.supxlabel(sweep_search, fontsize="x-small", color="0.25")
    return fig


def plot_spatial_basis(summary: pd.DataFrame) -> Figure:
    """Fig. 6 from `spatial_basis_table`: SB-i coefficients per joint and population,
    and the explained variance per vector."""
    coef = summary[summary["quantity"] == "coefficient"]
    ev = summary[summary["quantity"] == "explained_variance"]
    vectors = list(dict.fromkeys(summary["vector"]))
    pops = list(dict.fromkeys(summary["population"]))
    colors = _palette(len(pops))
    n_panels = len(vectors) + 1
    ncols = 2
    nrows = -(-n_panels // ncols)
    with _context():
        fig = _new_figure((9.0, 3.2 * nrows))
        axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
        for ax, v in zip(axes, vectors):
            sub = coef[coef["vector"] == v]
            joints = [j for j in JOINTS if j in set(sub["joint"])]
            _dodged(ax, sub, "joint", joints, "population", pops, colors, POPULATION_LABELS)
            ax.set_xticks(range(len(joints)), [JOINT_SHORT.get(j, j) for j in joints])
            ax.axhline(0, color="0.3", lw=0.8)
            ax.set_ylim(-1.05, 1.05)
            ax.set_ylabel("coefficient")
            ax.set_title(f"{v} coefficients")
        ax = axes[len(vectors)]
        _dodged(ax, ev, "vector", vectors, "population", pops, colors, POPULATION_LABELS)
        ax.set_ylim(0, 1.02)
        ax.set_ylabel("explained variance ratio")
        ax.set_title("Explained variance per vector")
        ax.legend(title="population", fontsize="x-small", loc="upper right")
        for ax in axes[n_panels:]:
            ax.set_visible(False)
        fig.suptitle("Spatial basis (mean ± SD over trials)")
    return fig


def plot_st1(gaussians: pd.DataFrame, densities: pd.DataFrame, notes=()) -> Figure:
    """Fig. 7 from `st1_gaussians_table` and `actiondecomp.stats.kde.class_densities`
    (or `subset_densities`).

    One row per Gaussian j of ST-1: left, G_j at each class's mean tau_1,j with
    its width; centre, the density of tau_1,j per class; right, of c_1,j: solid
    over all trials, dashed over the unambiguous fits when ``densities`` has that
    subset.  Each density panel lists the all-trial bandwidths; the footer names
    the rule and range, then ``notes`` (`fig7_notes`).
    """
    import seaborn as sns
    from matplotlib.lines import Line2D

    if "subset" not in densities.columns:
        densities = densities.assign(subset="all")
    classes = list(dict.fromkeys(gaussians["dev_class"]))
    colors = dict(zip(classes, _palette(len(classes))))
    styles = {"all": "-", "unambiguous": "--"}
    subsets = [sub for sub in styles if (densities["subset"] == sub).any()]
    js = sorted(set(gaussians["gaussian"].astype(int)))
    u = np.linspace(0.0, 1.0, 200)
    with _context():
        fig = _new_figure((10.0, 1.85 * len(js) + 1.4 + 0.3 * len(notes)))
        axes = fig.subplots(len(js), 3, squeeze=False, sharex="col")
        for row, j in enumerate(js):
            ax_g, ax_t, ax_c = axes[row]
            for cl in classes:
                g = gaussians[(gaussians["dev_class"] == cl) & (gaussians["gaussian"] == j)]
                if g.empty or not np.isfinite(g["tau_mean"].iloc[0]):
                    continue
                tau, w = float(g["tau_mean"].iloc[0]), float(g["width"].iloc[0])
                ax_g.plot(u, np.exp(-0.5 * ((u - tau) / w) ** 2), color=colors[cl],
                          label=_label(cl, CLASS_LABELS))
            ax_g.set_ylim(0, 1.08)
            ax_g.set_ylabel(f"G{j}")
            for ax, prefix in ((ax_t, "tau"), (ax_c, "c")):
                name = f"{prefix}_1_{j}"
                sub = densities[densities["parameter"] == name]
                bws = []
                for subset in subsets:
                    for cl in classes:
                        d = sub[(sub["dev_class"] == cl) & (sub["subset"] == subset)]
                        if not d.empty and (d["bandwidth_rule"] == STRIP_RULE).all():
                            # too few values for a density: a strip of ticks, one row per class
                            level = 0.05 + 0.07 * classes.index(cl) + (0.035 if subset != "all" else 0.0)
                            ax.plot(d["x"].to_numpy(float), np.full(len(d), level), linestyle="none",
                                    marker="|", markersize=9 if subset == "all" else 6, color=colors[cl],
                                    alpha=1.0 if subset == "all" else 0.6, transform=ax.get_xaxis_transform())
                            if subset == "all":
                                bws.append(f"strip n={len(d)}")
                            continue
                        if d.empty or not np.isfinite(d["density"].to_numpy(float)).any():
                            continue
                        sns.lineplot(x=d["x"].to_numpy(float), y=d["density"].to_numpy(float), color=colors[cl],
                                     ax=ax, legend=False, linestyle=styles[subset],
                                     linewidth=1.5 if subset == "all" else 1.1)
                        if subset == "all":
                            bws.append(f"{d['bandwidth'].iloc[0]:.3f}")
                # above the axes, right (the column's title is on the left): no curve or legend reaches it
                ax.set_title("h = " + " / ".join(bws), loc="right", fontsize="x-small", color="0.25",
                             fontweight="normal")
                if ax.lines and all(line.get_linestyle() == "None" for line in ax.lines):
                    # strips alone: their height is a row per class, no density scale
                    ax.set_yticks([])
                    ax.set_ylim(0, 1)
                    ax.set_ylabel("values (strip)")
                else:
                    ax.set_ylabel("density")
            if row == 0:
                ax_g.set_title("Gaussians of ST-1 (mean τ, width)", loc="left")
                ax_t.set_title("τ$_{1,j}$ by class", loc="left")
                ax_c.set_title("c$_{1,j}$ by class", loc="left")
            ax_t.set_xlim(0, 1)
            ax_c.set_xlim(-1, 1)
            ax_g.set_xlim(0, 1)
        axes[-1][0].set_xlabel("normalised time")
        axes[-1][1].set_xlabel("τ (normalised time)")
        axes[-1][2].set_xlabel("c")
        handles, labels = axes[0][0].get_legend_handles_labels()
        if len(subsets) > 1:
            handles += [Line2D([], [], color="0.3", linestyle=styles[sub]) for sub in subsets]
            labels += [SUBSET_LABELS[sub] for sub in subsets]
        # outside the axes, above them: inside, it covered the curves and the bandwidths
        fig.legend(handles, labels, loc="outside upper center", ncols=len(handles), fontsize="small",
                   frameon=False)
        bw = densities[densities["subset"] == "all"].dropna(subset=["bandwidth"])
        rule = ", ".join(dict.fromkeys(bw["bandwidth_rule"].astype(str))) or "none"
        kde_rows = densities[densities["bandwidth_rule"] != STRIP_RULE]
        if bw.empty:
            footer = ("No kernel density drawn: every class has fewer than "
                      f"{MIN_KDE_VALUES} values (strips of the values instead).")
        else:
            kinds = set(kde_rows["boundary"]) if "boundary" in kde_rows.columns else {"none"}
            corrected = ("reflected at the bounds of τ [0, 1] and c [-1, 1]" if kinds == {"reflect"} else
                         "unbounded (mass past a bound is lost)" if "reflect" not in kinds else
                         "reflected at the bounds where every value lies inside them")
            footer = (f"Gaussian kernel densities ({corrected}) on "
                      f"{kde_rows.groupby(['subset', 'parameter', 'dev_class']).size().max()}-point "
                      f"grids; bandwidth rule: {rule}; bandwidths h (per panel, all trials, in class order "
                      f"{' / '.join(_label(c, CLASS_LABELS) for c in classes)}) within "
                      f"[{bw['bandwidth'].min():.3f}, {bw['bandwidth'].max():.3f}].")
        # wrapped to the figure's width: one long line was clipped at both edges
        footer = "\n".join(textwrap.fill(line, 150) for line in [footer, *notes])
        fig.supxlabel(footer, fontsize="x-small")
    return fig
