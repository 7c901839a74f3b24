"""The batched fixed-width Gaussian ST fit (`fit_gaussians`), its result type and its cohort passes.

Each series z (T,) is fitted as Phi(tau) c (`actiondecomp.gaussians.basis`) by
bounded variable projection. What runs is compiled (`_kernels`, numba): per series,
a projected Levenberg-Marquardt on the means tau in [0, 1]^N whose residual is
z - Phi(tau) c(tau), c(tau) the bounded least-squares weights (active-set BVLS on
the N x N normal equations, tiny ridge for rank deficiency), with the exact
Golub-Pereyra Jacobian on the free columns (or Kaufman's approximation), inside a
start strategy (below). `actiondecomp.gaussians.reference` holds a numpy
implementation of the same local solver, kept to cross-check the kernels.

The fit is strongly multimodal (docs/method.md, "The solver"), so the default strategy is a
search in two parts:

1. pass 1, every series alone: screened multistart, swap moves, perturbation rounds
   (iterated local search), swaps again;
2. cohort passes (`cohort_rounds`): the series given together are a cohort (one
   action, whose series share their basins). The pool is the current best means of
   every series of a group (`cohort_pool`, thinned to `pool_size` rows); each series
   screens its group's pool, polishes the best candidates and keeps its own result
   unless one is lower (then swaps follow).

What a fit depends on: its series, the options (including `seed`), and, through the
pool, the other series of the same call and their `groups`; nothing else (not the
thread count, not the position in the list, not how a cohort is cut into batches as
long as the pool is the whole cohort's: `pool=` and `previous=` let a caller run the
passes itself, in chunks, with the same result). A cohort pass only accepts lower
residuals, so a series' result in a cohort is never worse than alone.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..lm import STATUS_MESSAGES
from .basis import MAGNITUDE, check_n_gaussians, gaussian_basis, gaussian_widths, series_r2
from .options import FitOptions, int_argument

N_MINIMA = 12  # converged minima kept per series (lowest first, one per distinct weight vector)
DISTINCT_C = 0.3  # minima whose weights differ by more than this (max abs) are different answers
AMBIGUOUS = 1.01  # a fit is ambiguous when another answer's residual is within 1% of its own


@dataclass
class STFit:
    """One series' spatio-temporal fit.

    tau (N,) Gaussian means in normalised time [0, 1], sorted by Gaussian index j
    (widths sigma_j = T/(2j) samples); c (N,) weights; fitted (T,) = Phi(tau) c;
    residual_norm = ||z - fitted||; r2 = 1 - SS_res/SS_tot about the series mean
    (NaN for a constant series: SS_tot = 0 leaves R^2 undefined).
    n_iter: LM iterations spent on the series (every start, polish, swap, perturbation
    and cohort pass).
    status, message: why the LM that produced the returned means stopped, codes as in
    `actiondecomp.lm.STATUS_MESSAGES`: 0 max_iter, 1 gtol, 2 ftol, 3 xtol, 4 damping
    limit (no cost-decreasing step found); -1 when not recorded (an STFit built by
    hand). message defaults to the status's text.
    minima_residual (m,), minima_c (m, N), minima_tau (m, N): the converged local minima
    met during the search (LM status 1-4), lowest residual first, at most N_MINIMA = 12,
    one per weight vector (minima whose c agree within 0.02 max abs are one entry, the
    lower kept); the fit itself is among them when its LM converged.
    ambiguity: (lowest residual among the recorded minima whose c differs from this
    fit's by more than DISTINCT_C = 0.3 in max abs) / residual_norm; inf when there is
    none. Below AMBIGUOUS = 1.01 (`ambiguous`) the data do not tell the two answers
    apart (docs/method.md, "Ambiguity": the threshold read as a likelihood ratio). It is a
    property of the minima found, so it can miss a near-tie the search did not meet.
    n_passes: passes that produced the fit (1 = alone, + 1 per cohort pass).
    """

    tau: np.ndarray
    c: np.ndarray
    fitted: np.ndarray
    residual_norm: float
    r2: float
    n_iter: int = 0
    status: int = -1
    message: str = ""
    minima_residual: np.ndarray = field(default_factory=lambda: np.zeros(0))
    minima_c: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    minima_tau: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    ambiguity: float = np.inf
    n_passes: int = 1

    def __post_init__(self):
        if not self.message:
            self.message = STATUS_MESSAGES.get(self.status, "")

    @property
    def ambiguous(self) -> bool:
        """ambiguity < AMBIGUOUS (1.01): another answer fits within 1%."""
        return bool(self.ambiguity < AMBIGUOUS)


def ambiguity_ratio(residual_norm: float, c, minima_residual, minima_c) -> float:
    """(lowest minima_residual whose c differs from c by > DISTINCT_C max abs) / residual_norm, inf if none."""
    minima_residual = np.asarray(minima_residual, float)
    if minima_residual.size == 0:
        return np.inf
    far = np.abs(np.asarray(minima_c, float) - np.asarray(c, float)[None]).max(axis=1) > DISTINCT_C
    if not far.any():
        return np.inf
    other = float(minima_residual[far].min())
    if residual_norm > 0:
        return other / residual_norm
    return 1.0 if other <= 0 else np.inf


class CohortPool(NamedTuple):
    """The means a cohort pass screens: tau (M, N) rows, group (M,) int labels (a series
    screens the rows of its own group)."""

    tau: np.ndarray
    group: np.ndarray


def cohort_pool(fits, groups=None, size: int = 512, per_series: int = 1) -> CohortPool:
    """The pool of a cohort pass, from the current fits of the whole cohort, in order.

    fits: list of P STFit, the cohort in its order (or an array (P, N) of their means);
    groups: (P,) int labels (default all 0); size: rows kept per group; per_series: rows
    each series contributes, its fit's means then those of its lowest other recorded
    minima (`STFit.minima_tau`, needs STFit input).
    Per group, the rows in list order (series by series), exact repeats (rounded to 1e-9)
    dropped, thinned to `size` rows by taking rows floor(i n / size), i = 0..size-1:
    deterministic, a function of the whole cohort only.
    """
    size = int_argument("pool_size", size, 1)
    per_series = int_argument("pool_per_series", per_series, 1)
    if isinstance(fits, np.ndarray):
        taus = np.asarray(fits, float)
        extra = None
    else:
        taus = np.asarray([f.tau for f in fits], float)
        extra = [f.minima_tau for f in fits] if per_series > 1 else None
    if taus.ndim != 2:
        raise ValueError(f"fits must be a list of STFit or a (P, N) array, got shape {taus.shape}")
    return _pool_rows(taus, extra, check_groups(groups, taus.shape[0]), size, per_series)


def _pool_rows(taus, extra, g, size, per_series) -> CohortPool:
    N = taus.shape[1]
    rows, labels = [], []
    for k in range(taus.shape[0]):
        rows.append(taus[k])
        labels.append(g[k])
        if extra is not None:
            n = 1
            for t in extra[k]:
                if n >= per_series:
                    break
                if np.abs(t - taus[k]).max() > 1e-9:
                    rows.append(t)
                    labels.append(g[k])
                    n += 1
    rows = np.array(rows, float).reshape(-1, N)
    labels = np.array(labels, dtype=np.int64)
    out_t, out_g = [], []
    for label in np.unique(labels):
        t = rows[labels == label]
        _, first = np.unique(np.round(t, 9), axis=0, return_index=True)
        t = t[np.sort(first)]
        if len(t) > size:
            t = t[(np.arange(size) * len(t)) // size]
        out_t.append(t)
        out_g.append(np.full(len(t), label, dtype=np.int64))
    return CohortPool(np.ascontiguousarray(np.vstack(out_t)) if out_t else np.zeros((0, N)),
                      np.concatenate(out_g) if out_g else np.zeros(0, dtype=np.int64))


def check_groups(groups, P):
    """(P,) int64 group labels of P series (None: all 0); ValueError unless non-negative integers."""
    if groups is None:
        return np.zeros(P, dtype=np.int64)
    g = np.asarray(groups)
    if g.shape != (P,) or (P and not np.issubdtype(g.dtype, np.integer)) or (P and g.min() < 0):
        raise ValueError(f"groups must be {P} non-negative integer labels, one per series, got {groups!r:.60}")
    return g.astype(np.int64)


def check_series(zs) -> tuple[list[np.ndarray], bool]:
    """(list of finite 1-D float series of >= 2 samples, single?) from one series
    (T,) or many (a list, or a 2-D array of rows). ValueError naming the series."""
    single = False
    if zs is None or isinstance(zs, (str, bytes, dict, numbers.Number)):
        raise TypeError(f"zs must be one series (T,) or a list of series, got {type(zs).__name__}")
    if isinstance(zs, np.ndarray) and zs.ndim == 1:
        zs, single = [zs], True
    elif isinstance(zs, np.ndarray) and zs.ndim == 2:
        zs = list(zs)
    else:
        zs = list(zs)
        if zs and np.ndim(zs[0]) == 0:
            zs, single = [zs], True  # one series given as a list of numbers
    out = []
    for k, z in enumerate(zs):
        if np.iscomplexobj(z):
            raise ValueError(f"zs: series {k} has complex values; the series must be real")
        try:
            z = np.asarray(z, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"zs: series {k} is not numbers, got {type(z).__name__} {z!r:.40}") from None
        if z.ndim != 1:
            raise ValueError(f"series {k}: expected a 1-D series, got shape {z.shape}")
        if z.size < 2:
            raise ValueError(f"series {k}: needs at least 2 samples, got {z.size}")
        if not np.all(np.isfinite(z)):
            raise ValueError(f"series {k}: contains NaN or inf")
        m = float(np.abs(z).max())
        if m > MAGNITUDE:
            raise ValueError(f"series {k}: values of magnitude {m:.3g} exceed 1e100, where sums of squares "
                             f"overflow; rescale the series (c is in its unit)")
        out.append(z)
    return out, single


def default_starts(n_gaussians: int, n_random: int = 398, seed: int = 0) -> np.ndarray:
    """Deterministic starting means (S, N) in [0, 1]: the evenly spaced j/(N+1)
    (varpro.m's usual start), the same reversed, and `n_random` uniform draws from a
    fixed seed (so a fit never depends on global random state)."""
    N = n_gaussians
    even = np.arange(1, N + 1) / (N + 1)
    rng = np.random.default_rng(seed)
    return np.vstack([even, even[::-1], rng.uniform(0.0, 1.0, (n_random, N))])


MOVES = ("relocate1", "relocate2", "jitter", "colocate")
_MOVES_IN_USE = MOVES


def perturbation_table(n_gaussians: int, n_rows: int, seed: int = 0, moves=MOVES):
    """The perturbations of the iterated local search, the same for every series:
    kinds (n_rows, N) int (per mean: 0 keep, 1 replace by vals, 2 add vals, 3 + i put it
    at mean i + vals) and vals (n_rows, N). Rows cycle through `moves`: "relocate1" one
    mean uniform in [0, 1], "relocate2" two, "jitter" all + normal(0, 0.08),
    "colocate" one mean next to another (+ normal(0, 0.03): neighbouring Gaussians of
    opposite weights make the difference-of-Gaussians shapes the best fits often use).
    Drawn from `seed` (stream 1, apart from the starts')."""
    N = n_gaussians
    rng = np.random.default_rng([seed, 1])
    kinds = np.zeros((n_rows, N), dtype=np.int64)
    vals = np.zeros((n_rows, N))
    for q in range(n_rows):
        move = moves[q % len(moves)]
        if N < 2 and move in ("relocate2", "colocate"):
            move = "relocate1"
        if move == "relocate1":
            j = rng.integers(N)
            kinds[q, j], vals[q, j] = 1, rng.uniform()
        elif move == "relocate2":
            js = rng.choice(N, 2, replace=False)
            kinds[q, js], vals[q, js] = 1, rng.uniform(size=2)
        elif move == "jitter":
            kinds[q], vals[q] = 2, rng.normal(0.0, 0.08, N)
        elif move == "colocate":
            j, i = rng.choice(N, 2, replace=False)
            kinds[q, j], vals[q, j] = 3 + i, rng.normal(0.0, 0.03)
        else:
            raise ValueError(f"moves: unknown move {move!r}; choose from {MOVES}")
    return kinds, vals


def atlas_screen_rows(n_gaussians: int, atlas: str = "none", n_rows: int | None = None) -> np.ndarray:
    """The rows (M, N) the atlas screen of pass 1 tries on every series: the first
    `n_rows` (None: all) of the shipped atlas `atlas`'s configurations for N
    (`FitOptions.atlas`; none for an N it does not hold). The same for every series."""
    from ._atlas import atlas_rows

    N = int_argument("n_gaussians", n_gaussians, 1)
    rows = atlas_rows(atlas, N)
    if n_rows is not None:
        rows = rows[:int_argument("atlas_rows", n_rows, 0)]
    # a writable copy: the kernels are compiled for writable arrays (a read-only one is another type)
    return np.array(rows, dtype=float, order="C")


def check_c_bounds(c_bounds, N: int):
    """(lo, hi) each (N,) from c_bounds = None (unbounded) or (lo, hi), scalars or (N,) arrays
    (a side may be infinite: (0, inf) bounds the weights below only)."""
    if c_bounds is None:
        return np.full(N, -np.inf), np.full(N, np.inf)
    try:
        n_items = len(c_bounds)
    except TypeError:
        n_items = -1
    if n_items != 2:
        raise ValueError(f"c_bounds must be None or a pair (lo, hi), got {c_bounds!r}")
    try:
        # np.array copies: a broadcast (1,) view would be read-only, a kernel signature of its own
        lo, hi = (np.array(np.broadcast_to(np.asarray(v, float), (N,))) for v in c_bounds)
    except (ValueError, TypeError):
        raise ValueError(f"c_bounds must be (lo, hi) of numbers or ({N},) arrays, got {c_bounds!r}") from None
    if np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
        raise ValueError(f"c_bounds must satisfy lo <= hi, got {c_bounds!r}")
    if np.any(lo == np.inf) or np.any(hi == -np.inf):
        raise ValueError(f"c_bounds must leave the weights a value: lo below +inf and hi above -inf "
                         f"(None for unbounded), got {c_bounds!r}")
    return lo, hi


def _kernel_inputs(N: int, c_bounds, opts: FitOptions):
    """The kernels' inputs from checked arguments: bounds lo, hi (N,), starts (S, N), swap pairs (n, 2)."""
    lo, hi = check_c_bounds(c_bounds, N)
    starts = opts.starts_array()
    if starts is None:
        S0 = default_starts(N, opts.n_random_starts, opts.seed) if opts.strategy == "multistart" \
            else (np.arange(1, N + 1) / (N + 1))[None]
    else:
        if starts.shape[1] != N:
            raise ValueError(f"starts must have {N} columns (one per Gaussian), got shape {starts.shape}")
        S0 = np.clip(starts, 0.0, 1.0)
    if opts.swap_pairs == "adjacent":
        pairs = np.array([(j, j + 1) for j in range(N - 1)], dtype=np.int64).reshape(-1, 2)
    else:
        pairs = np.array([(a, b) for a in range(N) for b in range(a + 1, N)], dtype=np.int64).reshape(-1, 2)
    return lo, hi, np.ascontiguousarray(S0), pairs


EXPLORE_ITER = 200  # LM iterations of one exploratory polish (a swap or a perturbation) at most

# Each pass of the search -> its budgets: the fields of the kernels' record
# (`_kernels.Budget`) and the FitOptions field each is set from. The one place where the
# options reach the kernels; every pass also runs with max_iter, ftol, explore_ftol
# (raised to ftol if below it) and EXPLORE_ITER, and a field not named is 0.
PASS_BUDGETS = {
    # strategy "single": n_keep 0, every start to convergence, nothing after
    "single": {"screen_iter": "screen_iter"},
    # pass 1 of "multistart": screened starts, swaps, perturbation rounds
    "alone": {"screen_iter": "screen_iter", "n_keep": "n_polish", "swap_rounds": "swap_rounds",
              "n_perturb": "n_perturb", "perturb_rounds": "perturb_rounds"},
    # the atlas screen, the end of pass 1
    "atlas": {"screen_iter": "pool_screen_iter", "lin_keep": "atlas_screen", "n_keep": "atlas_polish",
              "swap_rounds": "swap_rounds"},
    # a cohort pass
    "cohort": {"screen_iter": "pool_screen_iter", "lin_keep": "pool_screen", "n_keep": "pool_polish",
               "swap_rounds": "swap_rounds"},
}


def _budget(kernels, kind: str, opts: FitOptions):
    """The kernels' Budget of the pass `kind` (`PASS_BUDGETS`) under opts."""
    return kernels.make_budget(max_iter=opts.max_iter, ftol=opts.ftol, explore_ftol=max(opts.explore_ftol, opts.ftol),
                               explore_iter=EXPLORE_ITER,
                               **{field: getattr(opts, name) for field, name in PASS_BUDGETS[kind].items()})


def fit_gaussians(
    zs,
    n_gaussians: int = 6,
    c_bounds=(-1.0, 1.0),
    *,
    options: FitOptions | dict | None = None,
    groups=None,
    pool: CohortPool | None = None,
    previous=None,
    **keywords,
):
    """Fit each series with N fixed-width Gaussians by bounded variable projection.

    zs: one 1-D series (T,) or a list of series (lengths may differ; each T >= 2N, `min_samples`,
        finite, |z| <= 1e100), in whatever unit the caller
        uses (c is in the same unit: the basis peaks at 1). A list is a cohort (below).
    n_gaussians: N (an integer, 1..`MAX_GAUSSIANS` = 20); Gaussian j = 1..N has width T/(2j) samples.
    c_bounds: (lo, hi) for every weight (scalars or (N,)), or None for unbounded.
    options: a `FitOptions` (or a dict of its fields; None: the defaults) for the search
        and the LM; `keywords` are FitOptions fields too, replacing the options' values
        (``fit_gaussians(zs, n_random_starts=50)``). All are checked once, by FitOptions.
    The options' meaning:
    strategy: "multistart" (default), pass 1 for every series alone:
        every start (`starts`, default `default_starts(N, n_random_starts, seed)`: 2 + 100
        where the atlas holds rows for N, else 2 + 398; `FitOptions.for_n`)
        runs `screen_iter` LM iterations, the `n_polish` best continue to convergence;
        the best goes through up to `swap_rounds` rounds of swap moves (the means of
        two Gaussians exchanged, re-polished, kept if lower; `swap_pairs` "all" pairs or
        "adjacent" widths j, j+1), then up to `perturb_rounds` rounds of iterated local
        search (`n_perturb` perturbations of the current means from
        `perturbation_table(N, n_perturb * perturb_rounds, seed)`, each polished; the
        round's best kept if lower, stop after a round without gain; each perturbation
        polished for at most `EXPLORE_ITER` (200) iterations, as is each swap, the
        round's best then to convergence), then one swap round if that helped; then the
        atlas screen (`atlas_screen_rows(N, atlas, atlas_rows)`, skipped when empty): the
        bounded linear fit at every row, the `atlas_screen` lowest run
        `pool_screen_iter` LM iterations, the `atlas_polish` best converge, the lowest
        replaces the fit only if lower (then swap rounds). Then `cohort_rounds` cohort
        passes (below). `PASS_BUDGETS` maps each pass to the options it runs with.
        "single": LM to convergence from each start, best wins, nothing else (with the
        default start j/(N+1) alone this is the paper's varpro.m setup).
    Cohort passes (multistart only): the series of one call are a cohort, split by
        `groups` ((P,) non-negative int labels, default one group; `decompose_many`
        passes the component index). Each pass builds `cohort_pool(fits, groups,
        pool_size)` from the current fits of the whole cohort; each series evaluates the
        bounded linear fit at every pool row of its group, the `pool_screen` best run
        `pool_screen_iter` LM iterations, the `pool_polish` best converge, and the
        lowest replaces the series' fit only if lower (then swap rounds). So a series'
        result never gets worse by being fitted in a cohort, and a cohort of one series
        gets exactly its pass-1 fit.
    pool, previous: run one cohort pass yourself (e.g. over chunks of a large cohort):
        `previous` = the fits of these series from an earlier call (or a
        `actiondecomp.gaussians.state.CohortState`, which iterates as its fits), `pool` =
        `cohort_pool` of the whole cohort's previous fits (`CohortState.pool`). With `pool`, exactly one pass runs with it (cohort_rounds is not used);
        with `previous`, pass 1 is not run again. So `fit_gaussians(zs)` equals
            f = fit_gaussians(zs, cohort_rounds=0)
            for _ in range(cohort_rounds):
                f = fit_gaussians(zs, previous=f, pool=cohort_pool(f, groups, pool_size))
        and the passes may run on any split of zs into chunks, with the pool built from
        all chunks' fits: every series' result is identical.
    jacobian: "golub-pereyra" (exact, default) or "kaufman".
    max_iter, ftol: LM iteration cap and relative cost-reduction tolerance of every
        polish that can become the result (the step tolerance is 1e-10 and the
        gradient tolerance 1e-12 x ||r||^2); explore_ftol: the looser tolerance of the
        exploratory polishes (swaps, perturbations), whose promising results are then
        polished with ftol.
    Returns one STFit for a single series, else a list of STFit (see `STFit` for
    n_iter, status, the recorded minima and `ambiguity`). Each result depends on its
    series, the options and seed, and the cohort only through the pool; not on the
    thread count or the series' position.
    """
    series, single = check_series(zs)
    N = int_argument("n_gaussians", n_gaussians, 1)
    opts = FitOptions.from_any(options, keywords).for_n(N)
    check_n_gaussians(N)
    for k, z in enumerate(series):
        check_n_gaussians(N, z.size, f"series {k}")
    lo, hi, S0, pairs = _kernel_inputs(N, c_bounds, opts)
    strategy = opts.strategy
    P = len(series)
    g = check_groups(groups, P)
    if pool is not None and strategy != "multistart":
        raise ValueError("pool is for the multistart strategy's cohort passes, not strategy='single'")
    if pool is not None:
        pool = _check_pool(pool, N)
    if previous is not None:
        previous = list(previous)
        bad = [type(f).__name__ for f in previous if not isinstance(f, STFit)]
        if bad:
            raise TypeError(f"previous must be STFit results (an earlier call's, or a CohortState), got {bad[0]}")
        if len(previous) != P or any(np.shape(f.tau) != (N,) for f in previous):
            raise ValueError(f"previous must hold one fit with {N} means per series ({P}), got {len(previous)}")
    if not series:
        return []
    run = _Run(series, N, lo, hi, pairs, opts)
    if previous is None:
        if strategy == "single":
            run.alone(S0, "single")
        else:
            kinds, vals = perturbation_table(N, opts.n_perturb * opts.perturb_rounds, opts.seed, _MOVES_IN_USE)
            run.alone(S0, "alone", kinds, vals)
            rows = atlas_screen_rows(N, opts.atlas, opts.atlas_rows)
            if len(rows):
                run.atlas_screen(rows)
    else:
        run.load(previous)
    if strategy == "multistart":
        if pool is not None:
            run.cohort_pass(pool, g)
        elif previous is None or opts.cohort_rounds:
            for _ in range(opts.cohort_rounds):
                run.cohort_pass(run.pool(g), g)
    out = run.fits()
    return out[0] if single else out


def _check_pool(pool, N) -> CohortPool:
    try:
        tau, group = pool
    except (TypeError, ValueError):
        raise ValueError("pool must be a CohortPool (tau (M, N), group (M,)), as cohort_pool returns") from None
    tau = np.ascontiguousarray(np.asarray(tau, float))
    group = np.asarray(group)
    if tau.ndim != 2 or tau.shape[1] != N or group.shape != (tau.shape[0],) or not np.all(np.isfinite(tau)):
        raise ValueError(f"pool must hold (M, {N}) finite means and (M,) group labels, got shapes "
                         f"{tau.shape} and {group.shape}")
    if group.size and (not np.issubdtype(group.dtype, np.integer) or group.min() < 0):
        raise ValueError("pool group labels must be non-negative integers")
    return CohortPool(np.clip(tau, 0.0, 1.0), group.astype(np.int64))


class _Run:
    """The state of one call's search over P series (kernel arrays), pass by pass."""

    def __init__(self, series, N, lo, hi, pairs, opts: FitOptions):
        self.k = _compiled_kernels()  # numba (~0.2 s to import) loads on the first fit, not with the package
        self.series, self.N, self.pairs, self.o = series, N, pairs, opts
        P = len(series)
        self.problem = self.k.Problem(*_pack(series, N), lo, hi, opts.jacobian == "kaufman")
        self.tau, self.c, self.cost = np.zeros((P, N)), np.zeros((P, N)), np.zeros(P)
        self.iters, self.status = np.zeros(P, dtype=np.int64), np.zeros(P, dtype=np.int64)
        self.passes = np.ones(P, dtype=np.int64)
        self.mres = np.full((P, N_MINIMA), np.inf)
        self.mc, self.mtau = np.zeros((P, N_MINIMA, N)), np.zeros((P, N_MINIMA, N))

    def _state(self):
        """The kernels' State record of the current fits (views: the kernels write into them)."""
        return self.k.State(self.tau, self.c, self.cost, self.iters, self.status, self.mres, self.mc, self.mtau)

    def alone(self, S0, kind, kinds=None, vals=None):
        """Pass 1 from the starts S0 (S, N): `kind` "single" or "alone" (`PASS_BUDGETS`),
        with the perturbation table kinds, vals (`perturbation_table`) for "alone"."""
        if kinds is None or not len(kinds):
            kinds, vals = np.zeros((1, self.N), dtype=np.int64), np.zeros((1, self.N))
        moves = self.k.Moves(self.pairs, np.ascontiguousarray(kinds), np.ascontiguousarray(vals))
        self.k.alone_batch(self.problem, S0, _budget(self.k, kind, self.o), moves, self._state())

    def load(self, previous):
        for k, f in enumerate(previous):
            self.tau[k] = f.tau
            self.iters[k], self.status[k], self.passes[k] = f.n_iter, f.status, f.n_passes
            m = min(len(f.minima_residual), N_MINIMA)
            self.mres[k, :m] = f.minima_residual[:m]
            self.mc[k, :m], self.mtau[k, :m] = f.minima_c[:m], f.minima_tau[:m]
        self.k.linear_batch(self.problem, np.clip(self.tau, 0.0, 1.0), np.arange(len(self.series), dtype=np.int64),
                            self.c, self.cost)

    def atlas_screen(self, rows):
        """The last step of pass 1: every series screens the same rows (one pool_batch
        over a single group), keeps its fit unless a polished row is lower; not a cohort
        pass (n_passes unchanged): the result depends on the series and the options only."""
        self._screen(rows, np.array([0, len(rows)], dtype=np.int64), np.zeros(len(self.series), dtype=np.int64),
                     "atlas")

    def cohort_pass(self, pool: CohortPool, groups):
        order = np.argsort(pool.group, kind="stable")
        ptau, pg = np.ascontiguousarray(pool.tau[order]), pool.group[order]
        n_groups = int(max(groups.max(initial=0), pg.max(initial=-1))) + 1
        start = np.searchsorted(pg, np.arange(n_groups + 1)).astype(np.int64)
        self._screen(ptau, start, groups, "cohort")
        self.passes += 1

    def _screen(self, rows, start, groups, kind):
        """One pool_batch: series p screens rows[start[g]:start[g + 1]], g = groups[p] (the
        bounded linear fit at each, the lin_keep lowest run screen_iter LM iterations, the
        n_keep best converge: the budget of `kind`, "atlas" or "cohort", `PASS_BUDGETS`),
        and keeps its fit unless a polished row is lower."""
        self.k.pool_batch(self.problem, rows, start, groups, _budget(self.k, kind, self.o), self.pairs, self._state())

    def pool(self, groups) -> CohortPool:
        """cohort_pool of the current fits (the same rows as `cohort_pool(self.fits(), ...)`)."""
        o = self.o
        extra = [self.mtau[k, :int(np.sum(np.isfinite(self.mres[k])))] for k in range(len(self.series))]
        return _pool_rows(self.tau, extra if o.pool_per_series > 1 else None, groups, o.pool_size, o.pool_per_series)

    def fits(self) -> list[STFit]:
        out = []
        for k, z in enumerate(self.series):
            phi, _ = gaussian_basis(self.tau[k], z.size)
            fitted = phi @ self.c[k]
            res = z - fitted
            r = float(np.linalg.norm(res))
            m = int(np.sum(np.isfinite(self.mres[k])))
            mr, mc, mt = self.mres[k, :m].copy(), self.mc[k, :m].copy(), self.mtau[k, :m].copy()
            out.append(STFit(tau=self.tau[k].copy(), c=self.c[k].copy(), fitted=fitted, residual_norm=r,
                             r2=series_r2(z, res), n_iter=int(self.iters[k]), status=int(self.status[k]),
                             minima_residual=mr, minima_c=mc, minima_tau=mt,
                             ambiguity=ambiguity_ratio(float(np.sqrt(2.0 * max(self.cost[k], 0.0))), self.c[k],
                                                       mr, mc),
                             n_passes=int(self.passes[k])))
        return out


def _compiled_kernels():
    """The compiled kernels module, compiled into numba's cache first if it is cold (once,
    however many processes start together: `_cache.compile_once`)."""
    from . import _cache, _kernels

    _cache.compile_once(run_every_kernel)
    return _kernels


def run_every_kernel() -> None:
    """Tiny fits through each kind of the compiled row loop (pass 1, a cohort pass, the
    linear fits of a fit from previous fits): what compiles it, or loads it from numba's
    cache (`actiondecomp.gaussians.warmup`). Every kind is one compiled function with one
    signature, so the first fit compiles it all."""
    zs = [np.sin(np.linspace(0.0, 3.0, 40)), np.cos(np.linspace(0.0, 2.0, 30))]
    fits = fit_gaussians(zs, 2, n_random_starts=2, n_perturb=1, perturb_rounds=1, cohort_rounds=1)  # pass 1, pool
    fit_gaussians(zs, 2, previous=fits, cohort_rounds=0)  # from previous fits


def _pack(series, N):
    """Series padded into Z (P, Tmax), lengths Ts (P,), widths sigmas (P, N)."""
    P = len(series)
    Ts = np.array([z.size for z in series], dtype=np.int64)
    Z = np.zeros((P, int(Ts.max()) if P else 1))
    for k, z in enumerate(series):
        Z[k, : z.size] = z
    sigmas = np.ascontiguousarray(Ts[:, None] / (2.0 * np.arange(1, N + 1))[None, :])
    return Z, Ts, sigmas
