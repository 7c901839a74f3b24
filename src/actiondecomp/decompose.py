"""Action decomposition (paper sec. 3): SVD spatial basis + Gaussian ST fits.

A trial Y (T, J) in degrees is preprocessed (`actiondecomp.preprocessing`), its
top-k right singular vectors v_1..v_k form the spatial basis
(`actiondecomp.spatial`), each scaled projection z_i = X v_i / scale is fitted with
N fixed-width Gaussians (`fit_gaussians`), and the trial is reconstructed as

    Y_hat = mean + unit * scale * sum_i (Phi(tau_i) c_i) v_i^T

The paper is silent on units, centering and scaling; every choice is a field of
`Preprocessing` with a default chosen to reproduce the paper's reported facts
(docs/method.md, "Reproduction notes").

The Gaussian fits of all projections of all trials given to `decompose_many` run as
one cohort, per component (groups = component index). The cohort estimator (the
default, `actiondecomp.gaussians.cohort`) fits every projection toward a template and
prior estimated from the cohort's projections; `decomposition_prior` estimates that
prior alone, so that chunks of a cohort fitted with ``prior=`` give the same result.
The least-squares estimator (``estimator="lsq"``, `actiondecomp.gaussians.fit_gaussians`)
fits every projection alone, then cohort passes let each projection z_i try the best
means of the other trials' z_i; a trial's result depends on the other trials through
that pool only, and is never worse (in residual) than alone; `decomposition_pool` and
the `pool=` / `previous=` fit options run the passes over chunks of a cohort with the
same result.

Public names: `decompose`, `decompose_many`, `Decomposition`, `decomposition_table`,
`decomposition_pool`, `decomposition_prior`. `actiondecomp.chunked` runs the same
cohort over chunks, pass by pass, with the fits between passes in one record
(`actiondecomp.gaussians.state.CohortState`), as the workflow does.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .conventions import JOINTS
from .gaussians import MAGNITUDE, FitOptions, STFit, cohort_pool, fit_gaussians
from .gaussians.cohort import CohortPrior, NoPriorError, estimate_prior, fit_cohort
from .gaussians.options import int_argument
from .preprocessing import Preprocessing, resolve_preprocessing
from .spatial import check_trial, joint_r2, mean_r2, spatial_basis


@dataclass
class Decomposition:
    """One trial's representation.

    spatial_basis (k, J): unit vectors v_i (rows), signs fixed by the sign convention;
    explained_variance_ratio (k,): s_i^2 / sum_all s^2 of the preprocessed matrix;
    tau (k, N) Gaussian means in normalised time; c (k, N) weights;
    mean (J,) joint means removed by centering, degrees; scale: the factor the
    preprocessed matrix was divided by (in `units`); reconstruction (T, J) degrees;
    r2 (J,) per-joint R^2 = 1 - SS_res/SS_tot about the joint mean (NaN for a constant joint:
    R^2 is undefined there; the table's r2_trial averages the joints where it is defined);
    st_r2 (k,) R^2 of each projection's Gaussian fit (NaN for a constant projection); residual_norms (k,) of the ST fits;
    singular_values (k,) of the preprocessed matrix (in `units`);
    ambiguity (k,): each ST fit's `STFit.ambiguity` (another local minimum whose weights
    differ by > 0.3 max abs has a residual this many times the fit's; inf: none found;
    < 1.01: ambiguous; NaN: not assessed, the cohort estimator); fits: the k STFit
    (minima, iterations, status); estimator: "cohort" or "lsq", the fit that ran.
    """

    spatial_basis: np.ndarray
    explained_variance_ratio: np.ndarray
    tau: np.ndarray
    c: np.ndarray
    mean: np.ndarray
    scale: float
    reconstruction: np.ndarray
    r2: np.ndarray
    st_r2: np.ndarray
    residual_norms: np.ndarray
    singular_values: np.ndarray
    ambiguity: np.ndarray = None
    fits: list = None
    estimator: str = "lsq"

    def __post_init__(self):
        if self.ambiguity is None:
            self.ambiguity = np.full(len(self.tau), np.inf)


def decompose_many(
    Ys,
    n_components: int = 3,
    n_gaussians: int = 6,
    c_bounds=(-1.0, 1.0),
    *,
    preprocessing: Preprocessing | None = None,
    units: str | None = None,
    center: bool | None = None,
    scaling=None,
    sign_convention: str | None = None,
    fit: FitOptions | dict | None = None,
    estimator: str | None = None,
    prior=None,
    previous=None,
    pool=None,
    **fit_keywords,
) -> list[Decomposition]:
    """Decompose many trials at once: the Gaussian fits of all projections of all trials
    run as one batch and one cohort (module docstring). Ys: list of (T_i, J) arrays in
    degrees. Keywords as in `decompose`; `fit` (a `FitOptions`, or a dict of its fields)
    and `fit_keywords` (FitOptions fields, replacing fit's) go to `fit_gaussians`,
    whose `groups` are set here (the component index). For a cohort pass over a chunk
    of a larger cohort (`actiondecomp.chunked` does this): `previous=` the chunk's
    decompositions from `decompose_many(..., cohort_rounds=0)` (or their fits, flat, k
    per trial, or their `CohortState`), `pool=` `decomposition_pool` of the whole
    cohort's previous decompositions (or fits, or state).

    estimator: "cohort" (the default, the study's) fits the cohort's projections toward a
    template and prior estimated from them, per component (`actiondecomp.gaussians.cohort`;
    `prior=` a `CohortPrior` to fit toward instead, e.g. a reference cohort's or
    `shipped_prior(N)`); a component with fewer than 20 trials, and a single trial,
    use the shipped prior for N = 6. "lsq": the paper's per-trial least squares (the
    search of `fit_gaussians` with `fit`, the cohort passes and the ambiguity flag).
    Where the cohort estimator has no prior for N (few trials at N != 6), the trials are
    fitted by "lsq" with a warning; `Decomposition.estimator` says which ran. None: "lsq"
    when fit options, `previous` or `pool` are given (they are the search's), else "cohort".
    """
    estimator = _check_estimator(estimator, prior, previous, pool, fit, fit_keywords)
    if "groups" in fit_keywords:
        raise ValueError("groups is set by decompose_many (the component index); do not pass it")
    if not isinstance(Ys, (list, tuple)) and not (isinstance(Ys, np.ndarray) and Ys.ndim == 3):
        raise TypeError(f"Ys must be a list of (T, J) trials, got {type(Ys).__name__}")
    n_components = int_argument("n_components", n_components, 1)
    n_gaussians = int_argument("n_gaussians", n_gaussians, 1)
    fit = FitOptions.from_any(fit, fit_keywords)
    p = resolve_preprocessing(preprocessing, units=units, center=center, scaling=scaling,
                              sign_convention=sign_convention)
    Ys, spatial, zs, groups = _projections(Ys, n_components, n_gaussians, p)
    if previous is not None:
        previous = _flat_fits(previous, len(Ys), n_components)
    if estimator == "cohort" and zs:
        try:
            fits, prior = fit_cohort(zs, n_gaussians, c_bounds, groups=groups, prior=prior)
        except NoPriorError as e:
            warnings.warn(f"{e}; these trials are fitted by least squares (estimator 'lsq')", stacklevel=2)
            estimator = "lsq"
    if estimator == "lsq" or not zs:
        fits = fit_gaussians(zs, n_gaussians, c_bounds, options=fit, groups=groups, pool=pool,
                             previous=previous) if zs else []
    out = []
    for k, (Y, sb) in enumerate(zip(Ys, spatial)):
        f = fits[k * n_components : (k + 1) * n_components]
        Yhat = sb.reconstruct(np.stack([fi.fitted for fi in f], axis=1))
        # R^2 of Y and Yhat scaled by a power of two: exact, and no overflow of the squares
        e = np.frexp(max(float(np.abs(Y).max()), float(np.abs(Yhat).max()), 1e-300))[1]
        out.append(Decomposition(
            spatial_basis=sb.basis,
            explained_variance_ratio=sb.explained_variance_ratio,
            tau=np.stack([fi.tau for fi in f]),
            c=np.stack([fi.c for fi in f]),
            mean=sb.mean,
            scale=sb.scale,
            reconstruction=Yhat,
            r2=joint_r2(np.ldexp(Y, -e), np.ldexp(Yhat, -e)),
            st_r2=np.array([fi.r2 for fi in f]),
            residual_norms=np.array([fi.residual_norm for fi in f]),
            singular_values=sb.singular_values,
            ambiguity=np.array([fi.ambiguity for fi in f]),
            fits=list(f),
            estimator=estimator,
        ))
    return out


ESTIMATORS = ("cohort", "lsq")


def _check_estimator(estimator, prior, previous, pool, fit, fit_keywords) -> str:
    if estimator is None:
        searching = bool(fit) or bool(fit_keywords) or previous is not None or pool is not None
        estimator = "lsq" if searching and prior is None else "cohort"
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {', '.join(map(repr, ESTIMATORS))}, not {estimator!r}")
    if estimator == "cohort":
        if previous is not None or pool is not None:
            raise ValueError("previous= and pool= are the least-squares search's cohort passes; pass "
                             "estimator='lsq' with them")
        if fit or fit_keywords:
            raise ValueError("fit options are the least-squares search's; pass estimator='lsq' with them "
                             "(the cohort estimator takes prior=)")
        if prior is not None and not isinstance(prior, CohortPrior):
            raise TypeError(f"prior must be a CohortPrior, got {type(prior).__name__}")
    elif prior is not None:
        raise ValueError("prior= is the cohort estimator's; the least-squares fit does not take it")
    return estimator


def _projections(Ys, n_components, n_gaussians, p):
    """(checked trials, their SpatialBasis, the k projections z_i of every trial, trial-major,
    and each projection's group = component index): what the ST fits of a cohort take."""
    Ys = [_check_magnitude(check_trial(Y, n_components, n_gaussians, where=f"trial {k}"), k)
          for k, Y in enumerate(Ys)]
    spatial = [spatial_basis(Y, n_components, p) for Y in Ys]
    zs = [sb.scores[:, i] for sb in spatial for i in range(n_components)]
    return Ys, spatial, zs, np.tile(np.arange(n_components, dtype=np.int64), len(Ys))


def decomposition_prior(Ys, n_components: int = 3, n_gaussians: int = 6, c_bounds=(-1.0, 1.0), *,
                        preprocessing: Preprocessing | None = None) -> CohortPrior:
    """The cohort estimator's prior (`CohortPrior`, group = component index) of the cohort
    Ys (list of (T_i, J) trials in degrees): what `decompose_many(Ys)` estimates itself.
    Chunks of the cohort then run ``decompose_many(chunk, prior=prior)``, with the same
    result as the whole cohort in one call (`actiondecomp.chunked`)."""
    n_components = int_argument("n_components", n_components, 1)
    n_gaussians = int_argument("n_gaussians", n_gaussians, 1)
    _, _, zs, groups = _projections(Ys, n_components, n_gaussians, resolve_preprocessing(preprocessing))
    return estimate_prior(zs, n_gaussians, c_bounds, groups=groups)


def _check_magnitude(Y, k):
    m = float(np.abs(Y).max()) if Y.size else 0.0
    if m > MAGNITUDE:
        raise ValueError(f"trial {k}: angles of magnitude {m:.3g} exceed 1e100, where sums of squares overflow; "
                         f"check the unit")
    return Y


def _flat_fits(previous, n_trials, k) -> list[STFit]:
    """k fits per trial, in trial order, from decompositions or a flat list of STFit (or a CohortState)."""
    previous = list(previous)
    flat = [f for d in previous for f in d.fits] if previous and isinstance(previous[0], Decomposition) \
        else previous
    if len(flat) != n_trials * k or not all(isinstance(f, STFit) for f in flat):
        raise ValueError(f"previous must be the {n_trials} trials' decompositions (or their {n_trials * k} fits, "
                         f"k = {k} per trial), got {len(previous)} items")
    return flat


def decomposition_pool(previous, n_components: int = 3, pool_size: int | None = None,
                       pool_per_series: int | None = None):
    """The cohort pool (`actiondecomp.gaussians.CohortPool`, group = component index) of a
    cohort's decompositions (or their fits, flat, k per trial, or their `CohortState`,
    or the (n_trials k, N) means), in cohort order: what `decompose_many` builds itself before a cohort pass.
    pool_size, pool_per_series: as the fit options of that name (None: their defaults)."""
    defaults = FitOptions()
    pool_size = defaults.pool_size if pool_size is None else pool_size
    pool_per_series = defaults.pool_per_series if pool_per_series is None else pool_per_series
    if isinstance(previous, np.ndarray):
        taus = previous
    else:
        previous = list(previous)
        taus = [f for d in previous for f in d.fits] if previous and isinstance(previous[0], Decomposition) \
            else previous
    n = len(taus)
    if n % n_components:
        raise ValueError(f"previous holds {n} fits, not a multiple of n_components = {n_components}")
    groups = np.tile(np.arange(n_components, dtype=np.int64), n // n_components)
    return cohort_pool(taus, groups, pool_size, pool_per_series)


def decompose(
    Y,
    n_components: int = 3,
    n_gaussians: int = 6,
    c_bounds=(-1.0, 1.0),
    *,
    preprocessing: Preprocessing | None = None,
    units: str | None = None,
    center: bool | None = None,
    scaling=None,
    sign_convention: str | None = None,
    fit: FitOptions | dict | None = None,
    estimator: str | None = None,
    prior=None,
    **fit_keywords,
) -> Decomposition:
    """Decompose one trial Y (T, J), joint angles in degrees.

    preprocessing: a `Preprocessing` (units, center, scaling, sign_convention; see
        `actiondecomp.preprocessing`), default Preprocessing(). The four may instead
        be given as keywords (a keyword that contradicts `preprocessing` is a
        ValueError):
    units: "radians" (default) or "degrees" for the SVD and the fits.
    center: subtract each joint's temporal mean before the SVD (default True).
    scaling: "sb1_peak" (default) divides the preprocessed matrix by max_t |z_1(t)|;
        "none"; or a positive number (in `units`).
    sign_convention: "sum_positive" (default) or "max_abs_positive"
        (`actiondecomp.spatial.fix_signs`).
    c_bounds: (lo, hi) for every weight, None for unbounded.
    fit: the ST fit's options, a `FitOptions` or a dict of its fields (None: the
        defaults); fit_keywords: FitOptions fields replacing fit's
        (``decompose(Y, n_random_starts=50)``), with estimator="lsq".
    estimator: "cohort" (the default; "lsq" when fit options are given) fits the trial toward `prior` (a `CohortPrior`, e.g.
        of a reference cohort: `decompose_many`'s estimate), by default the shipped
        prior of jump trials (N = 6; `actiondecomp.gaussians.cohort.shipped_prior`);
        "lsq": the paper's per-trial least squares. Without a prior for N the trial is
        fitted by "lsq" with a warning.
    """
    return decompose_many([Y], n_components, n_gaussians, c_bounds, preprocessing=preprocessing, units=units,
                          center=center, scaling=scaling, sign_convention=sign_convention, fit=fit,
                          estimator=estimator, prior=prior, **fit_keywords)[0]


def decomposition_table(trials: pd.DataFrame, decs: list[Decomposition], joints=None) -> pd.DataFrame:
    """One row per trial: metadata (trial_id, participant, population, dev_class, sex, age and
    jump_type, those the trials have) + evr_i, sb_i_joint, tau_i_j, c_i_j, r2_joint, r2_trial,
    st_r2_i, scale, ambiguity_i (in that order; i = 1..k, j = 1..N; ambiguity_i only where the
    fits are least squares, estimator "lsq").

    joints: the names of the decompositions' J joints for the sb_* and r2_* columns,
    default `actiondecomp.conventions.JOINTS` (the 6 sagittal angles); decompositions
    with another number of joints are refused (a ValueError) unless joints names them,
    so no joint's column is ever dropped while r2_trial averages it.
    """
    if not isinstance(trials, pd.DataFrame):
        raise TypeError(f"trials must be a DataFrame with one row per trial, got {type(trials).__name__}")
    if len(trials) != len(decs):
        raise ValueError(f"{len(trials)} trials but {len(decs)} decompositions")
    names = list(JOINTS if joints is None else joints)
    for d in decs:
        J = d.spatial_basis.shape[1]
        if J != len(names):
            raise ValueError(f"joints: the decompositions have {J} joints but {len(names)} names are given "
                             f"({', '.join(names)}); pass joints= with {J} names")
    meta_cols = [c for c in ("trial_id", "participant", "population", "dev_class", "sex", "age", "jump_type")
                 if c in trials]
    # the ambiguity flag is the least-squares search's: the cohort estimator searches no minima
    searched = any(d.estimator == "lsq" for d in decs)
    rows = []
    for d in decs:
        k, N = d.tau.shape
        row = {}
        for i in range(k):
            row[f"evr_{i + 1}"] = d.explained_variance_ratio[i]
        for i in range(k):
            for j, name in enumerate(names):
                row[f"sb_{i + 1}_{name}"] = d.spatial_basis[i, j]
        for i in range(k):
            for j in range(N):
                row[f"tau_{i + 1}_{j + 1}"] = d.tau[i, j]
        for i in range(k):
            for j in range(N):
                row[f"c_{i + 1}_{j + 1}"] = d.c[i, j]
        for j, name in enumerate(names):
            row[f"r2_{name}"] = d.r2[j]
        row["r2_trial"] = float(mean_r2(d.r2))
        for i in range(k):
            row[f"st_r2_{i + 1}"] = d.st_r2[i]
        row["scale"] = d.scale
        if searched:
            for i in range(k):
                row[f"ambiguity_{i + 1}"] = d.ambiguity[i]
        rows.append(row)
    return pd.concat([trials[meta_cols].reset_index(drop=True), pd.DataFrame(rows)], axis=1)
