"""The ``actiondecomp calibration`` command: false-positive rate and power of the class tests.

One process runs a whole calibration (`calibration.calibration_batch`): null and
effect cohorts, the summary of `calibration_rates`, and optionally the summary
CSV, the raw per-cohort p-values and the figure of `calibration_plot`
(``python -m actiondecomp.stats`` is the same command)::

    actiondecomp calibration --n-cohorts 200 \
        --csv docs/calibration.csv --figure docs/figures/calibration.png

The cohorts are decomposed with 6 Gaussians by the least-squares search
``--search`` names; the workflow's ``snakemake calibration`` runs the same
`calibration_batch` with the study's settings.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import time
from pathlib import Path

from ..gaussians.options import SEARCHES
from ..plotting import FIGURE_METADATA
from ..tempnames import atomic_file

__all__ = ["add_arguments", "run"]


def _int_at_least(lo: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < lo:
            raise argparse.ArgumentTypeError(f"must be >= {lo}, got {value}")
        return value
    return parse


def _alpha(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and 0 < value < 1):
        raise argparse.ArgumentTypeError(f"must be in (0, 1), got {text}")
    return value


def _figure_path(text: str) -> Path:
    path = Path(text)
    if path.suffix.lower() not in FIGURE_METADATA:
        raise argparse.ArgumentTypeError(f"{text}: unsupported figure type (use .png, .svg or .pdf)")
    return path


@contextlib.contextmanager
def _atomic(path: Path):
    """A temporary sibling of ``path`` renamed into place when the block succeeds."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as tmp:
        yield tmp


DESCRIPTION = "False-positive rate and power of the class tests over simulated cohorts."


def add_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The calibration's arguments on ``parser``; ``parser.error`` is called by `run` for
    outputs that clash."""
    parser.add_argument("--n-cohorts", type=_int_at_least(1), default=200, help="cohorts per mode (>= 1)")
    parser.add_argument("--n-null-cohorts", type=_int_at_least(1), default=None,
                        help="null cohorts, if different (a sharper false-positive rate)")
    parser.add_argument("--start", type=_int_at_least(0), default=0, help="first seed (>= 0)")
    parser.add_argument("--alpha", type=_alpha, default=0.05, help="significance level, in (0, 1)")
    parser.add_argument("--source", choices=("simulate", "synthetic"), default="simulate",
                        help="simulate + decompose, or synthetic parameter tables")
    parser.add_argument("--search", choices=tuple(SEARCHES), default="study",
                        help="ST search of the simulated cohorts (actiondecomp.gaussians.options.SEARCHES; "
                             "the workflow's calibration.search)")
    parser.add_argument("--no-lrt", action="store_true", help="skip the ML likelihood-ratio test")
    parser.add_argument("--csv", type=Path, help="summary table output")
    parser.add_argument("--raw", type=Path, help="per-cohort p-values output (csv)")
    parser.add_argument("--figure", type=_figure_path, help="figure output (.png/.svg/.pdf)")
    parser.set_defaults(usage_error=parser.error)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run a whole calibration in one process (module docstring); returns the exit status."""
    # the statistics load when a calibration runs, not when the command line is parsed
    import pandas as pd

    from ..plotting import save_figure
    from .calibration import calibration_batch, search_options
    from .calibration_plot import plot_calibration
    from .calibration_rates import summarise_calibration
    from .synthetic import synthetic_table

    outputs = [p for p in (args.csv, args.raw, args.figure) if p is not None]
    if len({p.resolve() for p in outputs}) < len(outputs):
        args.usage_error("--csv, --raw and --figure must be different files")

    table_fn = None
    if args.source == "synthetic":
        def table_fn(seed, mode):
            return synthetic_table(seed, "none" if mode == "null" else "default")
    fit = search_options(args.search)
    seeds = range(args.start, args.start + args.n_cohorts)
    n_null = args.n_cohorts if args.n_null_cohorts is None else args.n_null_cohorts
    t0 = time.process_time()
    null = calibration_batch(range(args.start, args.start + n_null), "null", table_fn=table_fn,
                             lrt=not args.no_lrt, fit=fit)
    t1 = time.process_time()
    eff = calibration_batch(seeds, "effect", table_fn=table_fn, lrt=not args.no_lrt, fit=fit)
    t2 = time.process_time()
    summary = summarise_calibration(null, eff, alpha=args.alpha)
    n_err = int((null["test"] == "error").sum() + (eff["test"] == "error").sum())
    print(summary.to_string(index=False))
    print(f"CPU time: null {t1 - t0:.1f} s, effect {t2 - t1:.1f} s; failed cohorts: {n_err}")
    if args.csv:
        with _atomic(args.csv) as tmp:
            summary.to_csv(tmp, index=False, float_format="%.6g")
    if args.raw:
        with _atomic(args.raw) as tmp:
            pd.concat([null, eff], ignore_index=True).to_csv(tmp, index=False, float_format="%.6g")
    if args.figure:
        save_figure(plot_calibration(summary), args.figure, style="calibration")
    return 0
