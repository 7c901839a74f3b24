"""The paper's fixed-width Gaussian spatio-temporal model and its batched fit.

    from actiondecomp.gaussians import fit_gaussians, gaussian_basis
    fits = fit_gaussians(zs, n_gaussians=6, c_bounds=(-1, 1))

Modules: `basis` (widths, basis, model callable, RIDGE, MAGNITUDE, series R^2),
`options` (`FitOptions`, the frozen, validated options of the fit), `fit`
(`fit_gaussians`, `STFit`, the cohort passes' `cohort_pool`, `CohortPool`, the atlas
screen's `atlas_screen_rows` (the shipped basin atlas, `_atlas`),
`default_starts`, `perturbation_table`,
`check_series`: the fits run the compiled kernels, `_kernels`),
`reference` (the numpy reference engine, `fit_gaussians_numpy`, and its batched
building blocks), `cohort` (the cohort estimator: `estimate_prior`, `fit_with_prior`,
`fit_cohort`, `CohortPrior`, `shipped_prior`; numpy, no compiled kernel), `state`
(`CohortState`: a cohort's fits as arrays with the cohort estimator's prior, the
record that passes between the steps of a cohort fit and is saved exactly). The local
solver of the reference engine is the generic `actiondecomp.lm.projected_lm`.
"""


from .._lazy import lazy_names

_LAZY = {
    "MAGNITUDE": "basis",
    "MAX_GAUSSIANS": "basis",
    "check_n_gaussians": "basis",
    "min_samples": "basis",
    "RIDGE": "basis",
    "gaussian_basis": "basis",
    "gaussian_model": "basis",
    "gaussian_widths": "basis",
    "series_r2": "basis",
    "AMBIGUOUS": "fit",
    "DISTINCT_C": "fit",
    "CohortPool": "fit",
    "STFit": "fit",
    "ambiguity_ratio": "fit",
    "atlas_screen_rows": "fit",
    "check_series": "fit",
    "cohort_pool": "fit",
    "default_starts": "fit",
    "fit_gaussians": "fit",
    "perturbation_table": "fit",
    "FIT_OPTION_NAMES": "options",
    "FitOptions": "options",
    "SeriesBatch": "reference",
    "box_lsq": "reference",
    "fit_gaussians_numpy": "reference",
    "CohortPrior": "cohort",
    "estimate_prior": "cohort",
    "fit_cohort": "cohort",
    "fit_with_prior": "cohort",
    "shipped_prior": "cohort",
    "CohortState": "state",
}

__all__ = [
    "AMBIGUOUS", "DISTINCT_C", "FIT_OPTION_NAMES", "MAGNITUDE", "MAX_GAUSSIANS", "RIDGE", "CohortPool", "FitOptions", "STFit", "SeriesBatch", "ambiguity_ratio", "atlas_screen_rows", "box_lsq",
    "check_n_gaussians", "check_series", "cohort_pool", "default_starts", "fit_gaussians", "fit_gaussians_numpy",
    "gaussian_basis", "gaussian_model", "gaussian_widths", "min_samples",
    "perturbation_table", "series_r2", "CohortPrior", "estimate_prior", "fit_cohort",
    "fit_with_prior", "shipped_prior", "CohortState",
]

__getattr__, __dir__ = lazy_names(__name__, _LAZY)
