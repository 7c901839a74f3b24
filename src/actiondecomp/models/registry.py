"""The temporal models the comparison knows, in table and figure order.

`REGISTRY` maps a model name to its `ModelSpec` (fitter, parameters per component,
label, order symbol). A new model is a module with a `SPEC` added here.
"""

from __future__ import annotations

from . import bspline, fourier, gaussian_fixed, gaussian_free, pca
from .base import ModelSpec

REGISTRY: dict[str, ModelSpec] = {m.SPEC.name: m.SPEC for m in (gaussian_fixed, gaussian_free, fourier, bspline, pca)}

MODELS: tuple[str, ...] = tuple(REGISTRY)
MODEL_LABELS = {name: spec.label for name, spec in REGISTRY.items()}
ORDER_SYMBOL = {name: spec.order_symbol for name, spec in REGISTRY.items()}

# Default orders per model (pca: 1 .. n_components), also the workflow's: its config's
# compare.orders fills a model it leaves out from here (actiondecomp.pipeline.study).
DEFAULT_ORDERS: dict[str, tuple[int, ...]] = {
    "gaussian_fixed": (1, 2, 3, 4, 5, 6, 8),
    # the slow model (multistart nonlinear fits): N = 4 matches the paper's budget of
    # 12 per component; N = 6 (the paper's number of Gaussians) costs ~28 s on the
    # study cohort and is left out, pass it in `orders` to fit it
    "gaussian_free": (2, 4),
    "fourier": (1, 2, 3, 4, 5, 6, 7, 8, 9),
    "bspline": (4, 5, 6, 7, 8, 10, 12, 14, 16, 18, 20),
}


def model_spec(model: str) -> ModelSpec:
    """The registered `ModelSpec` of `model`; ValueError naming the known ones."""
    if model not in REGISTRY:
        raise ValueError(f"unknown model {model!r}; one of {MODELS}")
    return REGISTRY[model]


def n_parameters(model: str, order: int, n_components: int = 3, n_joints: int = 6, n_frames: int | None = None) -> int:
    """Parameters per trial: spatial kJ + k * temporal-per-component (`actiondecomp.models.base`).

    For "pca", order is k' (it replaces n_components) and n_frames T is required.
    """
    spec = model_spec(model)
    if spec.n_temporal is None:
        if n_frames is None:
            raise ValueError(f"{model}: the parameter count kJ + kT needs n_frames")
        return order * n_joints + order * int(n_frames)
    return n_components * n_joints + n_components * spec.n_temporal(order)
