"""Statistics for the population comparison of paper sec. 4.3.

The paper compares developmental classes by eye from kernel densities and treats
the 343 jumps as independent although they come from 37 people.  This package
gives the comparison the statistics a reviewer would ask for:

- `class_densities`, `subset_densities` (kde): the paper's Figure 7 densities,
  with the bandwidths, over all trials and over the unambiguous ST-1 fits.
- `compare_classes` (class_tests): mixed model with a random intercept per
  participant (mixedlm, mixed_model_tests: REML Wald F, and the ML
  likelihood-ratio test with a permutation p), participant-level rank tests
  (rank_tests), a participant bootstrap of effect sizes (bootstrap), and the
  naive trial-level ANOVA for contrast (naive_tests), on the `class_design`
  of each parameter (design), for all trials and for the trials whose ST fit
  is unambiguous (subsets: ``ambiguity_i >= 1.01``); `tests_markdown`
  (report) renders the table, opening with the design and its warnings.
- `calibration_batch` (calibration; its seeds: `actiondecomp.seeds`), `summarise_calibration`
  (calibration_rates), `plot_calibration` (calibration_plot, returns a Figure): false-positive
  rate and power of every test over simulated cohorts; ``actiondecomp calibration``
  (calibration_cli; also ``python -m actiondecomp.stats``) runs one.
- `discriminate`, `lopo_folds` (discrimination): leave-one-participant-out
  classification of developmental class with a shrinkage LDA.
- `synthetic_table` (synthetic): hierarchical parameter tables with known truth,
  for tests and quick calibrations without the decomposition.

Every function takes the decomposition table of docs/architecture.md (one row
per trial) and returns a tidy DataFrame (figures: a matplotlib Figure); nothing
keeps state between calls.
"""

from .._lazy import lazy_names

_LAZY = {
    "ClassDesign": "design",
    "DENSITY_COLUMNS": "kde",
    "DISCRIMINATION_COLUMNS": "discrimination",
    "MIN_PARTICIPANTS": "subsets",
    "OMNIBUS_TESTS": "calibration_rates",
    "SUBSETS": "subsets",
    "TEST_COLUMNS": "results",
    "balanced_accuracy": "discrimination",
    "calibration_batch": "calibration",
    "class_densities": "kde",
    "class_design": "design",
    "compare_classes": "class_tests",
    "default_feature_sets": "discrimination",
    "discriminate": "discrimination",
    "exclusion_counts": "subsets",
    "lopo_folds": "discrimination",
    "lopo_predict": "discrimination",
    "matlab_normal_reference_bandwidth": "kde",
    "plot_calibration": "calibration_plot",
    "simulated_table": "calibration",
    "subset_densities": "kde",
    "subset_trials": "subsets",
    "summarise_calibration": "calibration_rates",
    "synthetic_table": "synthetic",
    "tests_markdown": "report",
}

__all__ = [
    "ClassDesign",
    "DENSITY_COLUMNS",
    "DISCRIMINATION_COLUMNS",
    "MIN_PARTICIPANTS",
    "OMNIBUS_TESTS",
    "SUBSETS",
    "TEST_COLUMNS",
    "balanced_accuracy",
    "calibration_batch",
    "class_densities",
    "class_design",
    "compare_classes",
    "default_feature_sets",
    "discriminate",
    "exclusion_counts",
    "lopo_folds",
    "lopo_predict",
    "matlab_normal_reference_bandwidth",
    "plot_calibration",
    "simulated_table",
    "subset_densities",
    "subset_trials",
    "summarise_calibration",
    "synthetic_table",
    "tests_markdown",
]

__getattr__, __dir__ = lazy_names(__name__, _LAZY, submodules=True)
