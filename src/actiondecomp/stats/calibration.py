"""False-positive rate and power of the class tests over simulated cohorts.

A calibration draws M0 cohorts in null mode (no population effects, participant
random effects kept) and M1 with the planted effects, runs `compare_classes` on
each (without the bootstrap, which has no p-value) on every subset of trials
(all, and the unambiguous ST-1 fits when the decomposition table has
``ambiguity_1``), and counts rejections of the omnibus tests at alpha.  The work is split so that a workflow can run it as
a few jobs::

    null = calibration_batch(range(0, 100), "null")       # job 1
    null2 = calibration_batch(range(100, 200), "null")    # job 2 ...
    eff = calibration_batch(range(0, 200), "effect")
    summary = summarise_calibration(pd.concat([null, null2]), eff, alpha=0.05)
    fig = plot_calibration(summary)                        # a matplotlib Figure

A cohort is, by default, `actiondecomp.simulate.simulate_cohort(seed=s,
effects="none"|"default")` decomposed by `actiondecomp.decompose.decompose_many`
(6 Gaussians and least-squares fits with the library's defaults, or the
decomposition settings given) into the decomposition table; ``table_fn``
replaces that with any seed -> table function (e.g. `synthetic_table`, for
tests).  The workflow's batches (``snakemake calibration``) and the command line
(``actiondecomp calibration``) both run `calibration_batch`, with the study's
settings or the command line's.

Monte-Carlo uncertainty: the FPR estimated from M0 cohorts has SE
sqrt(0.05 * 0.95 / M0): 0.015 at M0 = 200, 0.007 at M0 = 1000 (then a test
with a true rate of 0.05 lands in [0.035, 0.065] with probability ~0.97); the
summary carries Wilson 95 % intervals.  `actiondecomp.seeds.calibration_jobs`
splits M0 null and M1 effect seeds into the workflow's batch jobs.

This module runs the cohorts (`calibration_batch`, `simulated_table`); the rates
are computed in `calibration_rates` (`summarise_calibration`), the figure is drawn by
`calibration_plot` (`plot_calibration`), both re-exported here.

Command line (`calibration_cli`; writes the summary CSV, the raw per-cohort
p-values and the figure; ``python -m actiondecomp.stats`` is the same command)::

    actiondecomp calibration --n-cohorts 200 \
        --csv docs/calibration.csv --figure docs/figures/calibration.png
"""

from __future__ import annotations

import traceback
from collections.abc import Callable, Iterable, Sequence

import numpy as np
import pandas as pd

from ..gaussians.fit import AMBIGUOUS
from ..conventions import DEV_CLASSES
from .class_tests import compare_classes
from .subsets import SUBSETS
from .calibration_plot import plot_calibration
from .calibration_rates import OMNIBUS_TESTS, SUMMARY_COLUMNS, summarise_calibration, wilson_interval

__all__ = [
    "BATCH_COLUMNS",
    "OMNIBUS_TESTS",
    "SUMMARY_COLUMNS",
    "calibration_batch",
    "components_needed",
    "plot_calibration",
    "search_options",
    "simulated_table",
    "summarise_calibration",
    "wilson_interval",
]

BATCH_COLUMNS = (
    "seed", "mode", "subset", "parameter", "test", "contrast", "statistic", "p", "p_adjusted",
    "n_trials", "n_participants", "boundary", "error",
)
_MODES = {"null": "null", "none": "null", "effect": "effect", "default": "effect"}
_SIM_EFFECTS = {"null": "none", "effect": "default"}


def _mode(mode: str) -> str:
    try:
        return _MODES[mode]
    except KeyError:
        raise ValueError(f"mode must be 'null' or 'effect' (or 'none'/'default'), not {mode!r}") from None


def components_needed(parameters: Sequence[str]) -> int:
    """Largest component index i named by columns like c_{i}_{j}, tau_{i}_{j}, sb_{i}_{joint}, evr_{i}."""
    needed = 1
    for name in parameters:
        parts = name.split("_")
        for prefix, pos in (("c", 1), ("tau", 1), ("sb", 1), ("evr", 1), ("st", 2)):
            if parts[0] == prefix and len(parts) > pos and parts[pos].isdigit():
                needed = max(needed, int(parts[pos]))
                break
    return needed


def search_options(search: str):
    """`FitOptions` of the named search of `actiondecomp.gaussians.options.SEARCHES`
    ("study": the library's defaults; "light": the calibration's lighter search)."""
    from ..gaussians.options import SEARCHES, FitOptions

    if search not in SEARCHES:
        raise ValueError(f"search must be one of {', '.join(map(repr, SEARCHES))}, got {search!r}")
    return FitOptions().replace(**SEARCHES[search])


def simulated_table(
    seed: int,
    mode: str,
    *,
    config=None,
    n_components: int = 3,
    n_gaussians: int = 6,
    c_bounds=(-1.0, 1.0),
    preprocessing=None,
    estimator: str | None = "lsq",
    fit=None,
) -> pd.DataFrame:
    """Decomposition table (one row per trial) of one simulated cohort.

    mode "null" simulates effects="none", "effect" effects="default"; config: an
    optional `SimulationConfig` whose seed/effects are replaced.  n_components,
    n_gaussians, c_bounds, preprocessing, estimator, fit: as in
    `actiondecomp.decompose_many` (fit: `FitOptions` of the least-squares search,
    e.g. `search_options` of a named search), except that the estimator is "lsq"
    unless given (the workflow passes the study's).
    SB-i and ST-i of a trial do not depend on how many components are kept (the
    SVD's i-th vector and the fit of z_i are the same), so a table for ST-1 tests
    can be made with n_components=1 at a third of the cost; the ST-1 parameters
    then agree with a 3-component run to the fit tolerance (~1e-7, tested).
    """
    # Imported here so that the statistics work on any table without the simulator.
    from ..decompose import decompose_many, decomposition_table
    from ..simulate import simulate_cohort

    effects = _SIM_EFFECTS[_mode(mode)]
    if config is None:
        bundle = simulate_cohort(seed=int(seed), effects=effects)
    else:
        bundle = simulate_cohort(config, seed=int(seed), effects=effects)
    decs = decompose_many(bundle.angles, n_components=n_components, n_gaussians=n_gaussians, c_bounds=c_bounds,
                          preprocessing=preprocessing, estimator=estimator, fit=fit)
    return decomposition_table(bundle.trials, decs)


def calibration_batch(
    seeds: Iterable[int],
    mode: str,
    *,
    table_fn: Callable[[int, str], pd.DataFrame] | None = None,
    config=None,
    n_gaussians: int = 6,
    c_bounds=(-1.0, 1.0),
    preprocessing=None,
    estimator: str | None = "lsq",
    fit=None,
    parameters: Sequence[str] = ("c_1_2", "c_1_6"),
    classes: Sequence[str] = DEV_CLASSES,
    lrt: bool = True,
    subsets: Sequence[str] = SUBSETS,
    ambiguity_threshold: float = AMBIGUOUS,
    lrt_permutations: int = 999,
) -> pd.DataFrame:
    """Per-cohort p-values of every test for the given seeds, one mode.

    table_fn(seed, mode) -> decomposition table; default `simulated_table` with
    config and the decomposition settings (n_gaussians, c_bounds, preprocessing,
    estimator, fit), keeping only as many components as ``parameters`` name
    (`components_needed`: 1 for the ST-1 defaults) because the decomposition is
    ~97 % of a cohort's cost.  subsets, ambiguity_threshold,
    lrt_permutations: as in `compare_classes` (the LRT's permutations are seeded
    by the cohort's seed).  Returns `BATCH_COLUMNS`: one row per (seed,
    subset, parameter, test, contrast) with p and Holm p_adjusted, ``boundary``
    whether that cohort's REML fit had zero participant variance; a subset that
    could not run (no ambiguity column) gives ``not_run`` rows with NaN p.  A cohort that fails
    (simulation, decomposition or tests raise) gives one row with test "error" and
    the exception text in ``error``, so one bad seed does not lose a whole job;
    `summarise_calibration` reports how many cohorts each rate is based on.
    Saved as CSV, read it back with ``pd.read_csv(path, keep_default_na=False,
    na_values=[""])``: by default pandas turns the mode "null" into NaN.
    """
    mode = _mode(mode)
    if table_fn is None:
        k = components_needed(parameters)

        def table_fn(seed, m):
            return simulated_table(seed, m, config=config, n_components=k, n_gaussians=n_gaussians,
                                   c_bounds=c_bounds, preprocessing=preprocessing, estimator=estimator, fit=fit)
    frames = []
    for seed in seeds:
        seed = int(seed)
        try:
            table = table_fn(seed, mode)
            res = compare_classes(table, parameters=parameters, classes=classes, n_boot=0, seed=seed, lrt=lrt,
                                  subsets=subsets, ambiguity_threshold=ambiguity_threshold,
                                  lrt_permutations=lrt_permutations)
        except Exception as exc:  # noqa: BLE001 - recorded, see docstring
            msg = f"{type(exc).__name__}: {exc} | " + traceback.format_exc(limit=2).replace("\n", " ")
            frames.append(pd.DataFrame([{
                "seed": seed, "mode": mode, "subset": "", "parameter": "", "test": "error", "contrast": "",
                "statistic": np.nan, "p": np.nan, "p_adjusted": np.nan, "n_trials": 0,
                "n_participants": 0, "boundary": False, "error": msg[:500],
            }]))
            continue
        info, res = res.mixedlm, res.table
        boundary = [bool(info.get(sub, {}).get(p, {}).get("boundary", False))
                    for sub, p in zip(res["subset"], res["parameter"])]
        res = res.drop(columns=["df", "effect", "ci_low", "ci_high", "note"]).copy()
        res.insert(0, "mode", mode)
        res.insert(0, "seed", seed)
        res["boundary"] = boundary
        res["error"] = ""
        frames.append(res)
    if not frames:
        return pd.DataFrame(columns=list(BATCH_COLUMNS))
    return pd.concat(frames, ignore_index=True)[list(BATCH_COLUMNS)]



