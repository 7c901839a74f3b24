"""Temporal models for the projections z_i, compared on the same spatial basis.

The paper (sec. 2) argues that localized Gaussians capture jump events that
Troje's sinusoids miss, but never measures it. This package fits several temporal
models to the *same* spatial basis and compares them at matched parameter budgets.
One module per model, each with a `SPEC` in `registry.REGISTRY`:

``gaussian_fixed``  the paper's: N Gaussians of fixed widths T/(2j) (2N per component)
``gaussian_free``   the same with free widths (3N)
``fourier``         Troje-style Fourier series with K harmonics (2K + 1)
``bspline``         n cubic B-splines on uniform knots (n)
``pca``             truncation to k' components, no temporal model (kJ + kT per trial)

`comparison` fits them all (`fit_models`) and tabulates, `comparison_plot` draws the figure,
`base` holds the result types and the model description, `store` writes and reads
fits so that the comparison can be fitted in pieces (the workflow's jobs).
"""

from .base import DEFAULT_WIDTH_BOUNDS, FitSettings, ModelFit, ModelSpec, TemporalFit
from .bspline import bspline_design, bspline_knots, fit_bspline
from .comparison import (
    compare_discrimination,
    compare_models,
    comparison_cohort,
    comparison_table,
    discrimination_features,
    feature_set_name,
    fit_models,
    matched_orders,
    residual_by_phase,
    summarise_comparison,
)
from .fourier import fit_fourier, fourier_design, fourier_names
from .gaussian_free import fit_free_width_gaussians, free_width_basis, free_width_callbacks
from .pca import pca_truncation
from .comparison_plot import plot_model_comparison
from .store import load_fixed_fits, load_model_fits, save_model_fits, shared_fixed_fits
from .registry import DEFAULT_ORDERS, MODEL_LABELS, MODELS, ORDER_SYMBOL, REGISTRY, model_spec, n_parameters

__all__ = [
    "DEFAULT_ORDERS", "FitSettings", "MODELS", "ModelFit", "ModelSpec",
    "ORDER_SYMBOL", "REGISTRY", "TemporalFit", "bspline_design", "compare_discrimination",
    "compare_models", "comparison_cohort", "comparison_table", "discrimination_features", "fit_bspline",
    "fit_fourier", "fit_free_width_gaussians", "fit_models", "fourier_design", "fourier_names",
    "free_width_basis", "free_width_callbacks", "load_fixed_fits", "load_model_fits", "shared_fixed_fits", "matched_orders", "n_parameters",
    "pca_truncation", "plot_model_comparison", "residual_by_phase", "save_model_fits", "summarise_comparison",
]
