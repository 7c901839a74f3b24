"""The state of a cohort's Gaussian fits: every series' fit as arrays, and the cohort estimator's prior.

A cohort's fits pass through a few steps: the least-squares search's pass 1 (every
series alone), then cohort passes, each screening the pool of the whole cohort's
current means (`pool`); or the cohort estimator's prior of the whole cohort, then
every series fitted toward it. Between steps, and between the jobs of a cohort cut
into chunks, the fits are one record, `CohortState`: what `STFit` carries for each
of P series, as (P, ...) arrays, with the series' group (the component index in a
decomposition) and, for the cohort estimator, the `CohortPrior` they were fitted
toward. `CohortState.save` / `CohortState.load` write and read it exactly (.npz);
iterating a state gives its `STFit` (what `fit_gaussians(previous=...)` and
`actiondecomp.decompose_many(previous=...)` take), `CohortState.from_fits` makes one
from fits or decompositions, and `CohortState.concat` joins the chunks of a cohort,
in cohort order.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .cohort import CohortPrior
from .fit import N_MINIMA, CohortPool, STFit, check_groups, cohort_pool
from .options import FitOptions

__all__ = ["CohortState"]

_ARRAYS = ("group", "tau", "c", "fitted", "n_samples", "residual_norm", "r2", "n_iter", "status", "ambiguity",
           "n_passes", "minima_residual", "minima_c", "minima_tau")
_PRIOR = "prior_"  # the prior's arrays in a state file: prior_<name of CohortPrior.to_arrays>


@dataclass
class CohortState:
    """The fits of P series with N Gaussians each, as arrays (row p: series p, in cohort order).

    group (P,) int: each series' group (a cohort pass screens its own group's pool;
    `actiondecomp.decompose_many` uses the component index, k per trial, trial-major);
    tau (P, N) means in normalised time [0, 1]; c (P, N) weights; fitted (P, T_max)
    Phi(tau) c, NaN after each series' own n_samples (P,) samples; residual_norm (P,)
    ||z - fitted||; r2 (P,) (NaN for a constant series); n_iter (P,) LM iterations;
    status (P,) LM stop codes (`actiondecomp.lm.STATUS_MESSAGES`); ambiguity (P,)
    (`STFit.ambiguity`; NaN for the cohort estimator, which searches no minima);
    n_passes (P,) passes that produced the fit; minima_residual (P, N_MINIMA) the
    recorded local minima's residuals, lowest first, inf after the series' last one;
    minima_c, minima_tau (P, N_MINIMA, N) their weights and means (0 where unused);
    prior: the `CohortPrior` the fits were made toward (the cohort estimator), else
    None. A state of the cohort estimator's prior alone has P = 0.

    Every field of `STFit` is kept (the message is its status's text), so
    ``list(CohortState.from_fits(fits))`` equals ``fits`` field for field.
    """

    group: np.ndarray
    tau: np.ndarray
    c: np.ndarray
    fitted: np.ndarray
    n_samples: np.ndarray
    residual_norm: np.ndarray
    r2: np.ndarray
    n_iter: np.ndarray
    status: np.ndarray
    ambiguity: np.ndarray
    n_passes: np.ndarray
    minima_residual: np.ndarray
    minima_c: np.ndarray
    minima_tau: np.ndarray
    prior: CohortPrior | None = None

    @property
    def n_gaussians(self) -> int:
        return int(self.tau.shape[1])

    def __len__(self) -> int:
        return int(self.tau.shape[0])

    def __iter__(self):
        """The P fits, as `STFit` (exact copies of the arrays)."""
        for k in range(len(self)):
            m = int(np.sum(np.isfinite(self.minima_residual[k])))
            yield STFit(tau=self.tau[k].copy(), c=self.c[k].copy(),
                        fitted=self.fitted[k, :int(self.n_samples[k])].copy(),
                        residual_norm=float(self.residual_norm[k]), r2=float(self.r2[k]),
                        n_iter=int(self.n_iter[k]), status=int(self.status[k]),
                        minima_residual=self.minima_residual[k, :m].copy(), minima_c=self.minima_c[k, :m].copy(),
                        minima_tau=self.minima_tau[k, :m].copy(), ambiguity=float(self.ambiguity[k]),
                        n_passes=int(self.n_passes[k]))

    def __getitem__(self, rows: slice) -> CohortState:
        """The state of the series ``rows`` (a slice: a chunk of the cohort), with the prior."""
        if not isinstance(rows, slice):
            raise TypeError(f"a state is indexed by a slice of its series, got {type(rows).__name__}")
        return CohortState(**{name: getattr(self, name)[rows] for name in _ARRAYS}, prior=self.prior)

    def fits(self) -> list[STFit]:
        """The P fits as a list of `STFit`."""
        return list(self)

    @classmethod
    def from_fits(cls, fits, groups=None, prior: CohortPrior | None = None,
                  n_gaussians: int | None = None) -> CohortState:
        """The state of `fits`: a list of `STFit` (groups (P,) their group labels, default
        all 0), or of decompositions (objects with ``fits``, k per trial: the groups are
        then the component index). n_gaussians: N when there are no fits (default the
        prior's)."""
        fits = list(fits)
        if fits and not isinstance(fits[0], STFit) and hasattr(fits[0], "fits"):
            if groups is not None:
                raise ValueError("the groups of decompositions' fits are their component index; do not pass groups")
            groups = [i for d in fits for i in range(len(d.fits))]
            fits = [f for d in fits for f in d.fits]
        bad = [type(f).__name__ for f in fits if not isinstance(f, STFit)]
        if bad:
            raise TypeError(f"fits must be STFit results or decompositions, got {bad[0]}")
        P = len(fits)
        if P:
            N = fits[0].tau.size
        elif n_gaussians is not None:
            N = int(n_gaussians)
        else:
            N = prior.n_gaussians if prior is not None else 0
        if any(f.tau.size != N or f.c.size != N for f in fits):
            raise ValueError(f"every fit must hold {N} means and weights")
        n_samples = np.array([f.fitted.size for f in fits], np.int64)
        fitted = np.full((P, int(n_samples.max(initial=0))), np.nan)
        mr, mc, mt = np.full((P, N_MINIMA), np.inf), np.zeros((P, N_MINIMA, N)), np.zeros((P, N_MINIMA, N))
        for k, f in enumerate(fits):
            fitted[k, :f.fitted.size] = f.fitted
            m = min(len(f.minima_residual), N_MINIMA)
            mr[k, :m], mc[k, :m], mt[k, :m] = f.minima_residual[:m], f.minima_c[:m], f.minima_tau[:m]
        return cls(group=check_groups(None if groups is None else np.asarray(groups, np.int64), P),
                   tau=np.array([f.tau for f in fits], float).reshape(P, N),
                   c=np.array([f.c for f in fits], float).reshape(P, N), fitted=fitted, n_samples=n_samples,
                   residual_norm=np.array([f.residual_norm for f in fits], float),
                   r2=np.array([f.r2 for f in fits], float), n_iter=np.array([f.n_iter for f in fits], np.int64),
                   status=np.array([f.status for f in fits], np.int64),
                   ambiguity=np.array([f.ambiguity for f in fits], float),
                   n_passes=np.array([f.n_passes for f in fits], np.int64), minima_residual=mr, minima_c=mc,
                   minima_tau=mt, prior=prior)

    @classmethod
    def concat(cls, states) -> CohortState:
        """The chunks' states joined, in the order given (the cohort's). Their prior is
        the first's (the chunks of one cohort are fitted toward one prior)."""
        states = list(states)
        if not states:
            raise ValueError("concat needs at least one state")
        if len({s.n_gaussians for s in states}) > 1:
            raise ValueError("the states hold fits of different numbers of Gaussians")
        width = max(s.fitted.shape[1] for s in states)
        parts = {}
        for name in _ARRAYS:
            arrays = [getattr(s, name) for s in states]
            if name == "fitted":
                arrays = [np.pad(a, ((0, 0), (0, width - a.shape[1])), constant_values=np.nan) for a in arrays]
            parts[name] = np.concatenate(arrays)
        return cls(**parts, prior=next((s.prior for s in states if s.prior is not None), None))

    def pool(self, fit: FitOptions | dict | None = None) -> CohortPool:
        """The pool a cohort pass screens after this state (`cohort_pool` of its fits and
        groups; fit: the options' pool_size and pool_per_series). For a cohort cut into
        chunks, the pool of ``CohortState.concat`` of every chunk's state."""
        fit = FitOptions.from_dict(fit)
        return cohort_pool(self.fits(), self.group, fit.pool_size, fit.pool_per_series)

    def to_arrays(self) -> dict:
        """Plain arrays (np.savez-able, exact): the fields, and the prior's as prior_*."""
        out = {name: getattr(self, name) for name in _ARRAYS}
        if self.prior is not None:
            out.update({_PRIOR + name: a for name, a in self.prior.to_arrays().items()})
        return out

    @classmethod
    def from_arrays(cls, arrays) -> CohortState:
        try:
            fields = {name: np.array(arrays[name]) for name in _ARRAYS}
        except KeyError as e:
            raise ValueError(f"not a cohort state: no {e.args[0]!r} array") from None
        prior = {name[len(_PRIOR):]: arrays[name] for name in arrays if name.startswith(_PRIOR)}
        return cls(**fields, prior=CohortPrior.from_arrays(prior) if prior else None)

    def save(self, path: str | os.PathLike) -> None:
        """Write the state to ``path`` (.npz, exact; the name is kept as given)."""
        with open(path, "wb") as fh:
            np.savez(fh, **self.to_arrays())

    @classmethod
    def load(cls, path: str | os.PathLike) -> CohortState:
        """The state `save` wrote to ``path``."""
        with np.load(path, allow_pickle=False) as arrays:
            try:
                return cls.from_arrays(arrays)
            except ValueError as e:
                raise ValueError(f"{path}: {e}") from None
