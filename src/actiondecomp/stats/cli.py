"""False-positive rate and power of the class tests over simulated cohorts.

The command line: ``python -m actiondecomp.stats`` runs a whole calibration in
one process (see `calibration`): null and effect cohorts, the summary of
`rates`, and optionally the summary CSV, the raw per-cohort p-values and the
figure of `plot`::

    python -m actiondecomp.stats --n-cohorts 200 \
        --csv docs/calibration.csv --figure docs/figures/calibration.png
"""

from __future__ import annotations

import argparse
import contextlib
import math
import time
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from ..gaussians.options import SEARCHES
from ..tempnames import atomic_file
from .calibration import calibration_batch
from .plot import SAVE_RC, plot_calibration
from .rates import summarise_calibration
from .synthetic import synthetic_table

# Deterministic file metadata per format: no software, date or producer fields.
_METADATA = {
    ".png": {"Software": None},
    ".svg": {"Date": None},
    ".pdf": {"CreationDate": None, "Producer": None, "Creator": None},
}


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
    if path.suffix.lower() not in _METADATA:
        raise argparse.ArgumentTypeError(f"{text}: unsupported figure type (use .png, .svg or .pdf)")
    return path


@contextlib.contextmanager
def _atomic(path: Path):
    """A temporary sibling of ``path`` renamed into place when the block succeeds."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as tmp:
        yield tmp


def _save_figure(fig, path: Path) -> None:
    # The command line writes its own figure: the workflow saves through its pipeline instead.
    import matplotlib

    suffix = path.suffix.lower()
    if suffix not in _METADATA:
        raise ValueError(f"unsupported figure type {suffix!r} (png, svg or pdf)")
    with matplotlib.rc_context(SAVE_RC), _atomic(path) as tmp:
        if suffix == ".png":
            fig.savefig(tmp, format="png", dpi=150, metadata=_METADATA[suffix])
        else:
            fig.savefig(tmp, format=suffix[1:], metadata=_METADATA[suffix])


def main(argv: Sequence[str] | None = None) -> int:
    """Run a whole calibration in one process; ``argv`` as on the command line (see module doc)."""
    parser = argparse.ArgumentParser(prog="python -m actiondecomp.stats", description=__doc__.split("\n")[0])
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
    args = parser.parse_args(argv)
    outputs = [p for p in (args.csv, args.raw, args.figure) if p is not None]
    if len({p.resolve() for p in outputs}) < len(outputs):
        parser.error("--csv, --raw and --figure must be different files")

    table_fn = None
    if args.source == "synthetic":
        def table_fn(seed, mode):
            return synthetic_table(seed, "none" if mode == "null" else "default")
    seeds = range(args.start, args.start + args.n_cohorts)
    n_null = args.n_cohorts if args.n_null_cohorts is None else args.n_null_cohorts
    t0 = time.process_time()
    null = calibration_batch(range(args.start, args.start + n_null), "null", table_fn=table_fn,
                             lrt=not args.no_lrt, search=args.search)
    t1 = time.process_time()
    eff = calibration_batch(seeds, "effect", table_fn=table_fn, lrt=not args.no_lrt, search=args.search)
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
        _save_figure(plot_calibration(summary), args.figure)
    return 0
