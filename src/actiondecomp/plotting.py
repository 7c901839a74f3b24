"""The style every figure of the package is drawn in, and the one way figures are saved.

Every figure is a `matplotlib.figure.Figure` on an Agg canvas (no pyplot state),
drawn by the ``plot_*`` function of its module (`actiondecomp.figures`: the
paper's Figs 4-7; `actiondecomp.stats.spm_plot`, `actiondecomp.stats.calibration_plot`,
`actiondecomp.models.comparison_plot`, `actiondecomp.realism`) under one of `STYLES`, and
saved by `save_figure` under the same style::

    with plotting.figure_style("paper"):
        fig = ...
    plotting.save_figure(fig, "fig.png", "fig.svg", style="paper")

Ticks and layout are computed again when a figure is saved, so the style must be
in force then too; matplotlib reads ``svg.hashsalt`` (the ids of clip paths and
markers, random by default) only when it writes an SVG.  Each style carries the
salt its figures have always been saved with, so that the SVG bytes of a figure
depend on its data alone.  `save_figure` writes without date or software
metadata (`FIGURE_METADATA`), atomically (`actiondecomp.tempnames`).
"""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path

from .tempnames import atomic_file, output_path, remove_temporary, stale_temporaries

__all__ = ["FIGURE_METADATA", "STYLES", "figure_style", "rc_params", "save_figure"]

# Metadata per file type that leaves the bytes depending on the figure alone:
# no software version, no date.
FIGURE_METADATA = {
    ".png": {"Software": None},
    # The SVG writer names its software field "Creator" and rejects "Software".
    ".svg": {"Date": None, "Creator": None},
    ".pdf": {"Creator": None, "Producer": None, "CreationDate": None},
}

# Under every style: text as paths keeps an SVG independent of the viewer's fonts.
_BASE = {"svg.hashsalt": "actiondecomp", "svg.fonttype": "path"}

STYLES = {
    # the paper's Figs 4-7 and the SPM figure: seaborn whitegrid at paper scale, bold titles
    "paper": {"seaborn": ("whitegrid", "paper", 1.1), "svg.hashsalt": "actiondecomp-figures",
              "axes.titleweight": "bold"},
    # the calibration figure (false-positive rate and power per test)
    "calibration": {"seaborn": ("whitegrid", "notebook", 0.8), "svg.hashsalt": "actiondecomp-calibration"},
    # the model comparison: its SVG has been saved with the base salt
    "comparison": {"seaborn": ("whitegrid", None, None), "path.simplify": False},
    # the realism figures of the simulated cohort (benchmarks/realism_check.py)
    "realism": {"seaborn": ("whitegrid", None, None), "svg.hashsalt": "actiondecomp-realism",
                "path.simplify": False},
}
"""{name: settings}: ``seaborn`` is (axes style, plotting context or None, font scale);
every other key is a matplotlib rcParam, on top of the base (text as paths, salt
"actiondecomp")."""


def rc_params(name: str | None) -> dict:
    """The matplotlib rcParams of the named style of `STYLES` (None: the base alone)."""
    if name is None:
        return dict(_BASE)
    try:
        settings = dict(STYLES[name])
    except (KeyError, TypeError):
        raise ValueError(f"style must be one of {', '.join(map(repr, STYLES))} or None, got {name!r}") from None
    axes, context, scale = settings.pop("seaborn")
    import seaborn as sns

    rc = dict(sns.axes_style(axes))
    if context is not None:
        rc.update(sns.plotting_context(context, font_scale=scale))
    return {**rc, **_BASE, **settings}


def figure_style(name: str | None):
    """A context manager with the named style's rcParams (`rc_params`) in force."""
    import matplotlib

    return matplotlib.rc_context(rc_params(name))


def save_figure(fig, *paths, style: str | None = None, dpi: int = 150) -> list[Path]:
    """Save a matplotlib Figure to every path (.png, .svg, .pdf), atomically, then close it.

    fig: `matplotlib.figure.Figure`.
    paths: output files, written in the given order (a figure's layout can move
        by a fraction of a point between its first and later draws, so the
        order is part of what makes the bytes reproducible).
    style: the name in `STYLES` the figure was drawn under (its rcParams are in
        force while saving), or None for the base alone.
    dpi: dots per inch of PNG outputs; SVG and PDF are written at the figure's
        own dpi.
    Every file is written to a temporary sibling (one an earlier, killed write
    left is deleted first); all are renamed into place only when all were drawn,
    so an error leaves no output and no temporary file.  A figure made with
    pyplot is closed (released from pyplot's registry).  Returns the paths.
    """
    import matplotlib

    if not paths:
        raise ValueError("save_figure: no output path given")
    paths = [output_path(p) for p in paths]
    bad = [str(p) for p in paths if p.suffix.lower() not in FIGURE_METADATA]
    if bad:
        raise ValueError(f"{bad[0]}: unsupported figure format (use one of {', '.join(FIGURE_METADATA)})")
    rc = rc_params(style)
    try:
        with matplotlib.rc_context(rc), contextlib.ExitStack() as outputs:
            for path in paths:
                suffix = path.suffix.lower()
                path.parent.mkdir(parents=True, exist_ok=True)
                for stale in stale_temporaries(path):
                    remove_temporary(stale)
                tmp = outputs.enter_context(atomic_file(path))
                kw = {"dpi": dpi} if suffix == ".png" else {}
                fig.savefig(tmp, format=suffix[1:], metadata=FIGURE_METADATA[suffix], **kw)
    finally:
        pyplot = sys.modules.get("matplotlib.pyplot")  # only if pyplot is in use: it may manage fig
        if pyplot is not None:
            pyplot.close(fig)
    return paths


