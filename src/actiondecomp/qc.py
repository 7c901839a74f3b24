"""Quality control by eye: one small panel per trial, on one HTML page.

Before trusting a table a researcher checks each cut and each fit.  `qc_page`
draws, per trial, four small axes:

- the knee-flexion curve of the source recording (both knees' mean, degrees)
  with the trial's cut shaded and its first and last frames marked (red when the
  cut lies at the recording's edge), when the bundle records the source frames
  (imported trials; a simulated trial shows its own frames);
- the six joint angles (degrees) and their reconstruction from the
  decomposition table (dashed), with the trial's R^2;
- z_1, the scaled SB-1 projection, with its ST-1 fit Phi(tau_1) c_1 and, for an
  ambiguous fit (``ambiguity_1`` below the threshold), the near-equal
  alternative (dotted) when one is given; beside it the weights c_1,j of the
  fit and of the alternative (a near-tie's curves overlap, its weights differ).

Panels are PNG images embedded in one self-contained HTML page, grouped by
population (in the study's order) and sorted worst fit first within each
(lowest trial R^2, ties by ST-1 R^2), each captioned, in full, with the
trial's id, participant, jump type, R^2, ST-1 ambiguity and every import
warning.  Each is drawn once at full size (default 1100 x 360 px, text 8-9 pt,
a legend of the joint colours and line styles in the angles' axis) and shown
as a thumbnail in the grid; a click on it opens it full size over the page
(a CSS ``:target`` view, no script: it works in the HTML report too), the
"close" link or the browser's Back closes it.  The page opens with a legend of
every colour and line style.  Images are lazily loaded, so a page of a few
hundred trials opens in seconds.  Every name on the page (trial, participant,
population, jump type, warnings) is HTML-escaped, and drawn as plain text in
the image (no mathtext: a ``$`` in a trial id is a dollar sign).

Reconstruction: the spatial basis is recomputed from the trial's angles with
the decomposition's preprocessing (`actiondecomp.spatial.spatial_basis`,
deterministic), the temporal fits come from the table (tau_i_j, c_i_j), so
Y_hat = mean + unit * scale * sum_i Phi(tau_i) c_i v_i^T as in
`actiondecomp.decompose`.
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Sequence

import numpy as np
import pandas as pd

from .conventions import JOINT_SHORT, JOINTS
from .gaussians import AMBIGUOUS, DISTINCT_C, gaussian_basis
from .importer.segment import knee_flexion_curve
from .jumps import trial_jump_types
from .preprocessing import Preprocessing
from .spatial import spatial_basis

__all__ = ["QC_COLUMNS", "trial_fit", "qc_order", "qc_panel_png", "qc_page", "qc_legend", "near_equal_alternative",
           "least_squares_fits"]

QC_COLUMNS = ("trial_id", "participant", "population", "jump_type", "r2_trial", "st_r2_1", "ambiguity_1",
              "ambiguous", "edge_cut", "warnings")
_JOINT_COLORS = ("#1f77b4", "#aec7e8", "#d62728", "#ff9896", "#2ca02c", "#98df8a")
_FIT, _ALT = "#ff7f0e", "#9467bd"
# The panel at full size (inches, dpi) and its thumbnail's width on the page (px).
PANEL_SIZE, PANEL_DPI, THUMBNAIL_WIDTH = (11.0, 3.6), 100, 440


def _params(row: pd.Series, prefix: str, i: int) -> np.ndarray:
    cols = sorted((c for c in row.index if c.startswith(f"{prefix}_{i}_") and c.split("_")[-1].isdigit()),
                  key=lambda c: int(c.split("_")[-1]))
    return row[cols].to_numpy(float)


def trial_fit(angles: np.ndarray, row: pd.Series, preprocessing: Preprocessing | None = None) -> dict:
    """z_1 (T,), its ST-1 fit (T,), its weights c_1 (N,) and the reconstruction (T, 6) degrees of one trial.

    angles: (T, 6) degrees; row: the trial's decomposition-table row (tau_i_j,
    c_i_j for i = 1..k); preprocessing: the decomposition's.
    """
    k = 0
    while f"tau_{k + 1}_1" in row.index:
        k += 1
    if k == 0:
        raise KeyError("decomposition table has no tau_1_j columns")
    sb = spatial_basis(angles, k, preprocessing)
    T = len(angles)
    fits = np.column_stack([gaussian_basis(_params(row, "tau", i), T)[0] @ _params(row, "c", i)
                            for i in range(1, k + 1)])
    return {"z1": sb.scores[:, 0], "z1_fit": fits[:, 0], "reconstruction": sb.reconstruct(fits),
            "c1": _params(row, "c", 1)}


def near_equal_alternative(minima_tau, minima_c, minima_residual, c, distinct: float = 0.3):
    """(tau (N,), c (N,)) of the lowest-residual recorded minimum whose weights differ
    from ``c`` by more than ``distinct`` (max abs), or None.  minima_*: (m, N), (m,)."""
    mr = np.asarray(minima_residual, float)
    if mr.size == 0:
        return None
    mc = np.asarray(minima_c, float)
    far = np.isfinite(mr) & (np.abs(mc - np.asarray(c, float)[None]).max(axis=1) > distinct)
    if not far.any():
        return None
    i = int(np.flatnonzero(far)[np.argmin(mr[far])])
    return np.asarray(minima_tau, float)[i], mc[i]


def qc_order(table: pd.DataFrame, order: Sequence[str] | None = None) -> pd.DataFrame:
    """The table's rows grouped by population (``order``, then any other in
    appearance order) and worst fit first within each (r2_trial, then st_r2_1)."""
    pops = list(order or []) + [p for p in dict.fromkeys(table["population"].astype(str)) if p not in (order or [])]
    rank = {p: i for i, p in enumerate(pops)}
    keys = table.assign(_pop=table["population"].astype(str).map(rank),
                        _r2=table.get("r2_trial", pd.Series(np.nan, index=table.index)).astype(float),
                        _st=table.get("st_r2_1", pd.Series(np.nan, index=table.index)).astype(float))
    return keys.sort_values(["_pop", "_r2", "_st", "trial_id"], kind="stable",
                            na_position="last").drop(columns=["_pop", "_r2", "_st"])


def qc_panel_png(angles, fit: dict, *, source_knee=None, cut=None, edges=(False, False), alternative=None,
                 title: str = "", size=PANEL_SIZE, dpi: int = PANEL_DPI) -> bytes:
    """One trial's panel as PNG bytes (module doc).

    angles (T, 6) degrees; fit: `trial_fit`; source_knee (S,): the recording's
    knee flexion, degrees, with cut (first, last) source frames and edges
    (start_edge, end_edge); alternative: {'fitted' (T,), 'c' (N,)} of the
    near-equal alternative ST-1 fit, or None.  A fourth axis shows the ST-1
    weights c_1,j (and the alternative's beside them: the fitted curves of a
    near-tie overlap, their weights do not).
    """
    return _Thumbnail(size, dpi).png(angles, fit, source_knee=source_knee, cut=cut, edges=edges,
                                     alternative=alternative, title=title)


class _Thumbnail:
    """One figure of four axes, cleared and drawn again for each panel.

    Building the axes and their ticks was ~45 % of a panel's drawing time; a
    panel drawn here after others is the same PNG, byte for byte, as one drawn
    on a new figure (tests/unit/test_qc_summary.py).
    """

    def __init__(self, size=PANEL_SIZE, dpi: int = PANEL_DPI):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.ticker import MaxNLocator

        fig = Figure(figsize=size, dpi=dpi)
        FigureCanvasAgg(fig)
        self.axes = fig.subplots(1, 4, gridspec_kw={"width_ratios": [1, 1.2, 1, 0.7]})
        for ax in self.axes:
            ax.tick_params(labelsize=8, length=3, pad=2)
            # a few ticks per axis: the panel needs the range, and ticks are most of the drawing time
            ax.xaxis.set_major_locator(MaxNLocator(4, integer=ax is self.axes[3]))
            ax.yaxis.set_major_locator(MaxNLocator(4))
        ax_k, ax_a, ax_z, ax_c = self.axes
        ax_k.set_ylabel("knee flexion (deg)", fontsize=8, labelpad=1)
        ax_a.set_xlabel("% of the trial", fontsize=8, labelpad=1)
        ax_a.set_ylabel("angle (deg)", fontsize=8, labelpad=1)
        ax_z.set_xlabel("% of the trial", fontsize=8, labelpad=1)
        ax_c.set_xlabel("Gaussian j", fontsize=8, labelpad=1)
        # the legends are the same on every panel: made once, outside the axes' artists that _clear removes
        joints = [Line2D([], [], color=c, lw=1.5) for c in _JOINT_COLORS]
        styles = [Line2D([], [], color="0.3", lw=1), Line2D([], [], color="0.3", lw=1, ls="--")]
        fig.legend(joints + styles, [JOINT_SHORT[j] for j in JOINTS] + ["recorded", "reconstruction"],
                   loc="lower center", ncols=8, fontsize=8, frameon=False, bbox_to_anchor=(0.5, 0.0),
                   handlelength=1.8, columnspacing=1.2)
        self.suptitle = fig.suptitle("", fontsize=10, y=0.985)
        self.suptitle.set_parse_math(False)  # a trial id is text: "$" is a dollar sign
        fig.subplots_adjust(left=0.05, right=0.99, bottom=0.2, top=0.82, wspace=0.28)
        self.fig, self.dpi = fig, dpi

    def _clear(self) -> None:
        for ax in self.axes:
            for container in list(ax.containers):
                container.remove()
            for artist in [*ax.lines, *ax.patches, *ax.texts]:
                artist.remove()
            ax.relim()  # data limits from nothing: the next panel's artists alone set them

    def png(self, angles, fit: dict, *, source_knee=None, cut=None, edges=(False, False), alternative=None,
            title: str = "") -> bytes:
        """The panel's PNG bytes (`qc_panel_png`)."""
        self._clear()
        ax_k, ax_a, ax_z, ax_c = self.axes
        if source_knee is not None and cut is not None:
            s = np.arange(len(source_knee))
            ax_k.plot(s, source_knee, color="0.2", lw=1)
            a, b = cut
            ax_k.axvspan(a, b, color="#9ecae1", alpha=0.5, lw=0)
            for f, edge in zip((a, b), edges):
                ax_k.axvline(f, color="#d62728" if edge else "#08519c", lw=1.2, ls="-" if edge else "--")
            _title(ax_k, "recording's knee, the cut shaded")
            ax_k.set_xlabel("source frame", fontsize=8, labelpad=1)
        else:
            ax_k.plot(knee_flexion_curve(angles), color="0.2", lw=1)
            _title(ax_k, "knee flexion (the trial)")
            ax_k.set_xlabel("trial frame", fontsize=8, labelpad=1)
        t = np.linspace(0, 100, len(angles))
        for j, name in enumerate(JOINTS):
            ax_a.plot(t, angles[:, j], color=_JOINT_COLORS[j], lw=1)
            ax_a.plot(t, fit["reconstruction"][:, j], color=_JOINT_COLORS[j], lw=0.9, ls="--")
        _title(ax_a, "six angles (solid), reconstruction (dashed)")
        ax_z.plot(t, fit["z1"], color="0.2", lw=1.2, label="z1")
        ax_z.plot(t, fit["z1_fit"], color=_FIT, lw=1.1, label="ST-1")
        j = np.arange(1, len(fit["c1"]) + 1)
        if alternative is not None:
            name = alternative.get("label", "alternative")
            ax_z.plot(t, alternative["fitted"], color=_ALT, lw=1.1, ls=":", label=name)
            _title(ax_z, f"z1, ST-1 fit, {name} (dotted)")
            ax_c.bar(j - 0.2, fit["c1"], width=0.4, color=_FIT)
            ax_c.bar(j + 0.2, alternative["c"], width=0.4, color=_ALT)
            _title(ax_c, f"c1,j: fit | {name}")
        else:
            _title(ax_z, "z1 (black) and ST-1 fit (orange)")
            ax_c.bar(j, fit["c1"], width=0.6, color=_FIT)
            _title(ax_c, "ST-1 weights c1,j")
        ax_c.axhline(0, color="0.5", lw=0.5)
        self.suptitle.set_text(title)
        self.fig.canvas.draw()
        return _palette_png(np.asarray(self.fig.canvas.buffer_rgba()))


def _palette_png(rgba: np.ndarray, colours: int = 128) -> bytes:
    """PNG bytes of the drawn canvas (H, W, 4) with its colours reduced to a palette of
    ``colours`` (no dithering): a line panel keeps its look at a third of the bytes
    (~21 kB instead of ~75 kB at 1100 x 360 px), so a page of 343 trials stays under
    10 MB; no metadata, so the bytes depend on the drawing alone."""
    from PIL import Image

    image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]))
    out = io.BytesIO()
    image.quantize(colours, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE).save(out, format="png")
    return out.getvalue()


def _title(ax, text: str) -> None:
    # a plain text above the axes: set_title would re-measure its position on every draw
    ax.text(0.5, 1.03, text, transform=ax.transAxes, ha="center", va="bottom", fontsize=9)


def _import_warnings(notes: str) -> list[str]:
    words = ("lies at or", "fits a", "ignored", "looks flexion-negative", "implausible", "inferred")
    return [n.strip() for n in str(notes or "").split(";")
            if any(w in n for w in words) and not n.strip().startswith("trial = source frames")]


def qc_page(trials: pd.DataFrame, angles: Sequence[np.ndarray], table: pd.DataFrame, *,
            preprocessing: Preprocessing | None = None, order: Sequence[str] | None = None,
            sources: dict | None = None, alternatives: dict | None = None,
            least_squares: dict | None = None,
            ambiguity_threshold: float = AMBIGUOUS, title: str = "Quality control",
            processes: int = 1) -> tuple[str, pd.DataFrame]:
    """The QC page (HTML text) and its index table (`QC_COLUMNS`, page order).

    trials: the bundle's trials table; angles: its (T_i, 6) arrays in the same
    order; table: the decomposition table (trial_id, r2_trial, st_r2_1,
    ambiguity_1, tau_i_j, c_i_j); order: populations in the study's order;
    sources: {trial_id: (knee (S,), (first, last), (start_edge, end_edge))} of
    the source recordings; alternatives: {trial_id: (tau (N,), c (N,))} of
    near-equal ST-1 alternatives; least_squares: {trial_id: (tau (N,), c (N,))} of
    each trial's own least-squares ST-1 fit, drawn beside a cohort-estimator fit
    (`least_squares_fits`).  Trials of the table only (left-out
    populations are not drawn).  processes: panels are drawn in that many
    worker processes (drawing is ~0.2 CPU-s a panel and holds the GIL); the
    page is the same byte for byte whatever the number.
    """
    sources, alternatives = sources or {}, alternatives or {}
    by_id = {tid: i for i, tid in enumerate(trials["trial_id"].astype(str))}
    meta = trials.assign(jump_type=trial_jump_types(trials)).set_index(trials["trial_id"].astype(str))
    rows = qc_order(table.assign(trial_id=table["trial_id"].astype(str)), order)
    index, panels, figures = [], [], []
    for _, r in rows.iterrows():
        tid = r["trial_id"]
        Y = np.asarray(angles[by_id[tid]], float)
        fit = trial_fit(Y, r, preprocessing)
        amb = float(r.get("ambiguity_1", np.inf))
        ambiguous = bool(amb < ambiguity_threshold)
        alt = None
        if ambiguous and tid in alternatives:
            tau, c = alternatives[tid]
            alt = {"fitted": gaussian_basis(np.asarray(tau, float), len(Y))[0] @ np.asarray(c, float),
                   "c": np.asarray(c, float)}
        elif least_squares and tid in least_squares:
            tau, c = least_squares[tid]
            alt = {"fitted": gaussian_basis(np.asarray(tau, float), len(Y))[0] @ np.asarray(c, float),
                   "c": np.asarray(c, float), "label": "least squares"}
        src = sources.get(tid)
        notes = meta.loc[tid, "notes"] if "notes" in meta.columns else ""
        warns = _import_warnings(notes)
        edge = bool(src and any(src[2]))
        label = (f"{tid}  R2 {r.get('r2_trial', np.nan):.3f}  ST-1 R2 {r.get('st_r2_1', np.nan):.3f}"
                 + (f"  AMBIGUOUS {amb:.4f}" if ambiguous else ""))
        panels.append((Y, fit, dict(source_knee=src[0] if src else None, cut=src[1] if src else None,
                                    edges=src[2] if src else (False, False), alternative=alt, title=label)))
        pop = str(r["population"])
        caption = [f"{html.escape(tid)} ({html.escape(str(r.get('participant', '')))}; "
                   f"{html.escape(str(meta.loc[tid, 'jump_type']))})"]
        if ambiguous:
            caption.append("ambiguous ST-1 fit" + ("" if alt is not None else ": alternative not recorded"))
        caption += [html.escape(w) for w in warns]  # whole: a cut warning is read to its end
        n = len(figures) + 1
        figures.append((pop, f'<figure id="p{n}" class="{"warn" if (warns or ambiguous) else "ok"}">'
                        f'<a href="#p{n}" title="enlarge"><img loading="lazy" width="{THUMBNAIL_WIDTH}" '
                        f'alt="{html.escape(tid)}" src="data:image/png;base64,',
                        f'"></a><figcaption>{"<br>".join(caption)}</figcaption>'
                        f'<a class="close" href="#_">close</a></figure>'))
        index.append({"trial_id": tid, "participant": r.get("participant", ""), "population": pop,
                      "jump_type": meta.loc[tid, "jump_type"], "r2_trial": r.get("r2_trial", np.nan),
                      "st_r2_1": r.get("st_r2_1", np.nan), "ambiguity_1": amb, "ambiguous": ambiguous,
                      "edge_cut": edge, "warnings": " | ".join(warns)})
    blocks = {}
    for (pop, head, tail), png in zip(figures, _draw_panels(panels, processes)):
        blocks.setdefault(pop, []).append(head + base64.b64encode(png).decode() + tail)
    idx = pd.DataFrame(index, columns=list(QC_COLUMNS))
    anchors = {p: f"pop{i + 1}" for i, p in enumerate(blocks)}
    nav = " · ".join(f'<a href="#{anchors[p]}">{html.escape(p)} ({len(b)})</a>' for p, b in blocks.items())
    body = [f'<h1 id="top">{html.escape(title)}</h1>',
            f"<p>{len(idx)} trials; {int(idx['ambiguous'].sum())} ambiguous ST-1 fits; "
            f"{int(idx['edge_cut'].sum())} cut at a recording's edge; "
            f"{int((idx['warnings'] != '').sum())} with import warnings. "
            f"Grouped by population, worst fit (lowest trial R<sup>2</sup>) first; framed in orange: a warning. "
            f"Click a panel to see it full size (close: the close link or the browser's Back).</p>",
            qc_legend(), f"<p>{nav}</p>"]
    for pop, figs in blocks.items():
        body += [f'<h2 id="{anchors[pop]}">{html.escape(pop)} ({len(figs)} trials)</h2>',
                 '<div class="grid">', *figs, "</div>"]
    page = ("<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>" + html.escape(title) +
            f"</title><style>{_STYLE}</style></head><body>" + "\n".join(body) + "</body></html>\n")
    return page, idx


# The page's style: a grid of thumbnails; the panel whose id is the URL's fragment
# (:target, set by a click on it) shown full size over the page.
_STYLE = ("body{font-family:sans-serif;margin:12px}.grid{display:flex;flex-wrap:wrap;gap:6px}"
          f"figure{{margin:0;width:{THUMBNAIL_WIDTH}px;font-size:12px;border:2px solid #eee;background:#fff}}"
          "figure.warn{border-color:#e6550d}figcaption{padding:2px 4px;overflow-wrap:anywhere}"
          "figure img{display:block;width:100%;height:auto;cursor:zoom-in}"
          "figure .close{display:none}"
          "figure:target{position:fixed;inset:0;z-index:10;width:auto;border:0;overflow:auto;padding:16px;"
          "background:rgba(20,20,20,.92);display:flex;flex-direction:column;align-items:center}"
          "figure:target img{width:auto;max-width:100%;max-height:82vh;cursor:default}"
          "figure:target figcaption{color:#fff;font-size:15px;max-width:1100px;padding:8px 0}"
          "figure:target .close{display:block;position:fixed;top:8px;right:16px;color:#fff;font-size:18px}"
          ".legend{display:flex;flex-wrap:wrap;gap:4px 18px;font-size:13px;margin:6px 0 10px}"
          ".legend span{white-space:nowrap}.legend i{display:inline-block;width:26px;height:0;"
          "margin-right:5px;vertical-align:middle;border-top:3px solid}")


def qc_legend() -> str:
    """The page's legend (HTML): the colour of each joint and every line style of the panels."""
    def item(colour, text, style="solid"):
        return f'<span><i style="border-top-color:{colour};border-top-style:{style}"></i>{html.escape(text)}</span>'

    joints = [item(c, JOINT_SHORT[j]) for j, c in zip(JOINTS, _JOINT_COLORS)]
    lines = [item("#555", "recorded angle"), item("#555", "reconstruction", "dashed"),
             item("#333", "z1 (SB-1 projection)"), item(_FIT, "ST-1 fit; its weights c1,j (bars)"),
             item(_ALT, "near-equal alternative fit and its weights (least squares); the trial's own "
                  "least-squares fit and weights beside a cohort-estimator fit", "dotted"),
             item("#9ecae1", "the cut (shaded)"), item("#08519c", "cut's first and last frame", "dashed"),
             item("#d62728", "cut at the recording's edge")]
    return ('<div class="legend"><b>Joints:</b> ' + " ".join(joints) + '</div><div class="legend"><b>Lines:</b> '
            + " ".join(lines) + "</div>")


_WORKER_THUMBNAIL = None  # a pool worker's own figure (`_draw_panels`)


def _panel(args) -> bytes:
    global _WORKER_THUMBNAIL
    if _WORKER_THUMBNAIL is None:
        _WORKER_THUMBNAIL = _Thumbnail()
    angles, fit, keywords = args
    return _WORKER_THUMBNAIL.png(angles, fit, **keywords)


def _draw_panels(panels: list, processes: int) -> list[bytes]:
    """PNG bytes of each (angles, fit, keywords) panel, in order, in ``processes`` workers."""
    if processes <= 1 or len(panels) < 2:
        thumbnail = _Thumbnail()
        return [thumbnail.png(angles, fit, **keywords) for angles, fit, keywords in panels]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # fork: the workers start from this process's imports (matplotlib loaded once);
    # a fixed chunk size keeps the work split the same from run to run
    with ProcessPoolExecutor(min(processes, len(panels)), mp_context=multiprocessing.get_context("fork")) as pool:
        return list(pool.map(_panel, panels, chunksize=max(1, len(panels) // (4 * processes))))


def source_knees(meta: dict, trial_ids=None) -> dict:
    """{trial_id: (knee (S,), (first, last), (start_edge, end_edge))} of imported trials,
    re-read from their recordings at the source rate (``bundle.json`` of an
    importer bundle: manifest, settings and per-trial source, options and cut).
    A recording that cannot be read again (moved since) is left out."""
    from pathlib import Path

    from .importer import TrialImportError, read_trial
    from .importer.manifest import resolve_path

    import warnings

    manifest = meta.get("manifest")
    if not manifest or "trials" not in meta:
        return {}
    base = dict(meta.get("settings", {}))
    out = {}
    for tid, d in meta["trials"].items():
        if trial_ids is not None and tid not in trial_ids:
            continue
        opts = {**base, **d.get("options", {}), "segment": False, "target_rate": None,
                "start_frame": None, "end_frame": None, "max_trial_seconds": 1e6}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                whole = read_trial(resolve_path(Path(manifest), d["source"]), opts, trial_id=tid)
        except (TrialImportError, OSError, KeyError):
            continue
        cut = d.get("cut", {})
        out[tid] = (knee_flexion_curve(whole.angles), tuple(d["segment"]),
                    (bool(cut.get("start_edge")), bool(cut.get("end_edge"))))
    return out


def alternative_fits(trials: pd.DataFrame, state, table: pd.DataFrame, *,
                     ambiguity_threshold: float = AMBIGUOUS) -> dict:
    """{trial_id: (tau (N,), c (N,))} of the near-equal alternative of each ambiguous
    ST-1 fit: the recorded minimum that set its ambiguity flag (the lowest-residual
    minimum whose weights differ from the fit's by more than DISTINCT_C = 0.3,
    `near_equal_alternative`), read from the decomposition's state.

    state: the decomposition's `actiondecomp.gaussians.state.CohortState` (its chunks'
    last states joined in row order), k fits per trial of ``trials`` in their order, the
    ST-1 fit of each trial the first of its k (group 0); table: the decomposition table
    (its ambiguity_1 column says which fits are ambiguous; none without it).
    """
    if "ambiguity_1" not in table.columns:
        return {}
    first = np.flatnonzero(np.asarray(state.group) == 0)
    if len(first) != len(trials):
        raise ValueError(f"the decomposition's state holds the ST-1 fits of {len(first)} trials, "
                         f"not of the {len(trials)} trials of the bundle")
    row = {str(t): int(i) for t, i in zip(trials["trial_id"].astype(str), first)}
    out = {}
    for tid in table.loc[table["ambiguity_1"].to_numpy(float) < ambiguity_threshold, "trial_id"].astype(str):
        k = row[tid]
        alt = near_equal_alternative(state.minima_tau[k], state.minima_c[k], state.minima_residual[k], state.c[k],
                                     DISTINCT_C)
        if alt is not None:
            out[tid] = alt
    return out


def least_squares_fits(trials: pd.DataFrame, angles, table: pd.DataFrame, *,
                       preprocessing: Preprocessing | None = None, c_bounds=(-1.0, 1.0), fit=None) -> dict:
    """{trial_id: (tau (N,), c (N,))}: each trial's z_1 fitted by the paper's per-trial least
    squares (`fit_gaussians` with `fit`, default the light search `SEARCHES["light"]`: the
    page shows what the cohort estimator changed, ~3 ms a trial), for the trials of the table."""
    from .gaussians import FitOptions, fit_gaussians
    from .gaussians.options import SEARCHES

    options = FitOptions.from_dict(SEARCHES["light"] if fit is None else fit)
    by_id = {str(t): i for i, t in enumerate(trials["trial_id"].astype(str))}
    ids = [str(t) for t in table["trial_id"].astype(str) if str(t) in by_id]
    if not ids:
        return {}
    N = sum(1 for c in table.columns if c.startswith("c_1_"))
    zs = [spatial_basis(np.asarray(angles[by_id[t]], float), 1, preprocessing).scores[:, 0] for t in ids]
    fits = fit_gaussians(zs, N, tuple(c_bounds) if c_bounds is not None else None, options=options)
    return {t: (f.tau, f.c) for t, f in zip(ids, fits)}
