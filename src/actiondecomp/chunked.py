"""One cohort's decomposition over chunks of trials, pass by pass, with a `CohortState` between passes.

`decompose_many` fits every projection of the trials it is given as one cohort. A
cohort too large for one job is cut into chunks, and the passes run per chunk with
only what the whole cohort shares crossing chunks (`run_pass`):

- the cohort estimator: pass 0 estimates the prior of the whole cohort (a state with
  the prior and no fits); pass 1 fits every chunk toward it;
- least squares: pass 1 fits every chunk's projections alone; pass p > 1 is one
  cohort pass of a chunk from its state after pass p - 1 and the pool of every
  chunk's state after that pass (`CohortState.pool`), 1 + `FitOptions.n_cohort_passes`
  passes in all.

Every trial's result equals, bit for bit, `decompose_many` on the whole cohort in
one call, for any split into chunks (`decompose_in_chunks` runs the loop in memory
and is tested against it). The workflow runs each pass of each chunk as a job
(workflow/scripts/decompose_pass.py) and keeps the states as files
(`CohortState.save`); the last pass's state is the chunk's fits whole, which the
quality-control page and the model comparison read.
"""

from __future__ import annotations

from .decompose import Decomposition, decompose_many, decomposition_prior
from .gaussians import FitOptions
from .gaussians.options import int_argument
from .gaussians.state import CohortState

__all__ = ["run_pass", "decompose_in_chunks"]


def run_pass(Ys, before=(), chunk: int | None = None, n_components: int = 3, n_gaussians: int = 6,
             c_bounds=(-1.0, 1.0), *, p: int | None = None, preprocessing=None, fit: FitOptions | dict | None = None,
             estimator: str = "cohort") -> tuple[list[Decomposition], CohortState]:
    """Pass p of one chunk of a cohort: (the chunk's decompositions, its state after the pass).

    Ys: the chunk's (T_i, J) trials in degrees; before: the states of pass p - 1, in
    cohort order (`CohortState`): every chunk's (least squares, p > 1; the chunk's own
    is ``before[chunk]``), or the prior's (the cohort estimator, p = 1); none for a
    first pass. p: the pass (above and the module docstring); None: the chunk is the
    whole cohort and every pass runs here. The other arguments as in `decompose_many`
    (fit: the least-squares search's options, estimator "cohort" or "lsq"). Pass 0 of
    the cohort estimator returns no decompositions, and the prior of ``Ys`` (all the
    cohort's trials) as a state without fits.
    """
    kw = dict(preprocessing=preprocessing)
    before = list(before)
    if estimator == "cohort":
        if p not in (None, 0, 1):
            raise ValueError(f"the cohort estimator runs passes 0 (its prior) and 1, not {p}")
        if p == 1 and len(before) != 1:
            raise ValueError("pass 1 of the cohort estimator needs the state of its prior (pass 0)")
        prior = before[0].prior if p == 1 else decomposition_prior(Ys, n_components, n_gaussians, c_bounds, **kw)
        if p == 0:
            return [], CohortState.from_fits([], prior=prior)
        decs = decompose_many(Ys, n_components, n_gaussians, c_bounds, prior=prior, **kw)
        return decs, CohortState.from_fits(decs, prior=prior)
    fit = FitOptions.from_dict(fit)
    if p is None:
        decs = decompose_many(Ys, n_components, n_gaussians, c_bounds, fit=fit, estimator="lsq", **kw)
    elif p == 1:
        decs = decompose_many(Ys, n_components, n_gaussians, c_bounds, fit=fit.replace(cohort_rounds=0),
                              estimator="lsq", **kw)
    else:
        if not 1 < p <= 1 + fit.n_cohort_passes:
            raise ValueError(f"fit options with strategy {fit.strategy!r} and cohort_rounds {fit.cohort_rounds} "
                             f"run passes 1..{1 + fit.n_cohort_passes}, not {p}")
        if chunk is None or not 0 <= chunk < len(before):
            raise ValueError(f"a cohort pass needs every chunk's state after pass {p - 1} and the chunk's index "
                             f"among them, got chunk {chunk} of {len(before)} states")
        pool = CohortState.concat(before).pool(fit)
        decs = decompose_many(Ys, n_components, n_gaussians, c_bounds, fit=fit, estimator="lsq",
                              previous=before[chunk], pool=pool, **kw)
    return decs, CohortState.from_fits(decs)


def decompose_in_chunks(Ys, batch_size: int, n_components: int = 3, n_gaussians: int = 6, c_bounds=(-1.0, 1.0),
                        *, preprocessing=None, fit: FitOptions | dict | None = None,
                        estimator: str | None = None) -> list[Decomposition]:
    """`decompose_many(Ys, ...)` computed chunk by chunk (`batch_size` trials each) with
    `run_pass`, as the workflow runs it: the same decompositions, bit for bit.
    estimator None: "lsq" when fit options are given, else "cohort" (as `decompose_many`)."""
    Ys = list(Ys)
    batch_size = int_argument("batch_size", batch_size, 1)
    if estimator is None:
        estimator = "lsq" if fit else "cohort"
    if estimator == "cohort" and fit:
        raise ValueError("fit options are the least-squares search's; pass estimator='lsq' with them")
    if not Ys:
        return []
    chunks = [Ys[a:a + batch_size] for a in range(0, len(Ys), batch_size)]
    kw = dict(preprocessing=preprocessing, fit=fit, estimator=estimator)
    args = (n_components, n_gaussians, c_bounds)
    if estimator == "cohort":
        before = [run_pass(Ys, (), None, *args, p=0, **kw)[1]]
        return [d for c in chunks for d in run_pass(c, before, None, *args, p=1, **kw)[0]]
    passes = [run_pass(c, (), i, *args, p=1, **kw) for i, c in enumerate(chunks)]
    for p in range(2, 2 + FitOptions.from_dict(fit).n_cohort_passes):
        states = [s for _, s in passes]
        passes = [run_pass(c, states, i, *args, p=p, **kw) for i, c in enumerate(chunks)]
    return [d for decs, _ in passes for d in decs]
