"""The options of the fixed-width Gaussian ST fit: one frozen, validated record.

`FitOptions` is what `fit_gaussians` runs with and what the workflow's
``decomposition.fit`` and ``sweep.fit`` sections are checked by (as
``ingest.options`` is by `actiondecomp.importer.ImportOptions`). It holds the
search strategy, its budgets and the LM tolerances; the model itself (the number
of Gaussians N and the weight bounds) and the data of one call (`groups`, `pool`,
`previous`) are arguments of `fit_gaussians`, not options.

    opts = FitOptions.from_dict({"n_random_starts": 50, "cohort_rounds": 0})
    fits = fit_gaussians(zs, 6, (-1, 1), options=opts)
    fits = fit_gaussians(zs, 6, (-1, 1), n_random_starts=50, cohort_rounds=0)  # the same

Every field is checked once, when the record is made (`FitOptions(...)`,
`from_dict`, `replace`); an unknown key is refused by name.
"""

from __future__ import annotations

import dataclasses
import difflib
import numbers
from dataclasses import dataclass

import numpy as np

__all__ = ["FitOptions", "FIT_OPTION_NAMES", "INTEGER_OPTIONS", "AUTO_COUNTS", "STRATEGIES", "JACOBIANS", "SWAP_PAIRS", "ATLASES", "SEARCHES", "int_argument"]

STRATEGIES = ("multistart", "single")
JACOBIANS = ("golub-pereyra", "kaufman")
SWAP_PAIRS = ("adjacent", "all")
ATLASES = ("none", "jumps")  # the shipped basin atlases (actiondecomp.gaussians._atlas)

# The two budgets whose default depends on N: the random starts and the perturbations
# of a round are fewer where the atlas screen has shipped rows for N (it supplies the
# starts they would find). field -> (with atlas rows, without). On the reference bank at
# N = 6: 83.1% of series within 1% of the best-known optimum at 25.1 ms a series with
# the atlas, 100 starts and 30 perturbations, against 79.2% at 27.9 ms with 398 and 40
# and no atlas (docs/benchmarks.md, "Start strategy"); where the atlas holds no rows
# (every N but 6) the search is the earlier default's.
AUTO_COUNTS = {"n_random_starts": (100, 398), "n_perturb": (30, 40)}

# Largest iteration count or budget accepted: far above any useful value, and low
# enough that the kernels' int64 counters and the start tables cannot overflow.
_MAX_COUNT = 10**6


def int_argument(name: str, value, minimum: int = 0) -> int:
    """value as an int if it is an integer (Python or numpy int, or an integral float; not
    bool) >= minimum, else a one-line ValueError naming the argument (2.5 is refused,
    never floored)."""
    ok = isinstance(value, (numbers.Integral, np.integer)) or (
        isinstance(value, (float, np.floating)) and np.isfinite(value) and float(value).is_integer())
    if isinstance(value, (bool, np.bool_)) or not ok or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _tolerance(name, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = np.nan
    if isinstance(value, (bool, np.bool_)) or not (np.isfinite(v) and v >= 0):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return v


def _choice(name, value, allowed) -> str:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}, not {value!r}")
    return value


def _starts(value):
    """None, or the starting means as a tuple of equal-length tuples of finite floats."""
    if value is None:
        return None
    a = np.asarray(value, dtype=float)
    a = a[None] if a.ndim == 1 else a
    if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0 or not np.all(np.isfinite(a)):
        raise ValueError(f"starts must be finite means, one row of N values per start, got shape {a.shape}")
    if a.min() < 0 or a.max() > 1:
        raise ValueError(f"starts must be means in normalised time [0, 1], got values from {a.min():g} to "
                         f"{a.max():g}")
    return tuple(tuple(float(x) for x in row) for row in a)


# field -> (minimum) for the integer options
_INT_MINIMA = {
    "n_random_starts": 0, "screen_iter": 1, "n_polish": 1, "swap_rounds": 0, "n_perturb": 0,
    "perturb_rounds": 0, "cohort_rounds": 0, "pool_size": 1, "pool_screen": 1,
    "pool_screen_iter": 1, "pool_polish": 1, "pool_per_series": 1, "atlas_rows": 0,
    "atlas_screen": 1, "atlas_polish": 1, "seed": 0, "max_iter": 1,
}


INTEGER_OPTIONS = tuple(_INT_MINIMA)
"""The integer fields of `FitOptions` (a config writes them without a decimal point)."""


@dataclass(frozen=True)
class FitOptions:
    """Options of `fit_gaussians` (defaults: the library's default search).

    strategy: "multistart" (pass 1 alone, then cohort passes) or "single" (LM to
        convergence from each start, the best wins; with the start j/(N+1) alone, the
        paper's varpro.m set-up).
    n_random_starts [None]: uniform random starts besides j/(N+1) and its reverse;
        None: 100 where the atlas screen has rows of the shipped atlas for N (below;
        the default atlas holds N = 6), else 398 (`for_n` resolves it).
    screen_iter [3]: LM iterations of every start's screening; n_polish [10]: the
        screened starts that continue to convergence.
    swap_rounds [3], swap_pairs ["all" | "adjacent"]: swap moves.
    n_perturb [None], perturb_rounds [3]: iterated local search; n_perturb None: 30
        where the atlas screen has shipped rows for N, else 40. A swap or perturbation is
        polished for at most 200 LM iterations (`fit.EXPLORE_ITER`).
    cohort_rounds [2]: cohort passes after pass 1; pool_size [512], pool_screen [64],
        pool_screen_iter [3], pool_polish [4], pool_per_series [1]: their pool.
    atlas ["jumps" | "none"], atlas_rows [1024], atlas_screen [32], atlas_polish [6]:
        the atlas screen, the last step of pass 1 (skipped when it has no rows): the
        bounded linear fit at the first `atlas_rows` rows of the shipped atlas (`atlas`,
        "jumps": best minima of simulated jump series, N = 6 only; rows ordered most
        covering first); the `atlas_screen` lowest run `pool_screen_iter` LM iterations,
        the `atlas_polish` best converge, and the lowest replaces the fit only if lower.
    starts [None]: starting means (S, N) in [0, 1] (others are refused) instead of the
        deterministic `default_starts`; stored as a tuple of tuples.
    seed [0]: seed of the random starts and perturbations.
    max_iter [200], ftol [1e-10]: LM cap and relative cost-reduction tolerance of
        every polish that can become the result; explore_ftol [1e-6]: the looser
        tolerance of exploratory polishes (raised to ftol if below it).
    jacobian ["golub-pereyra" | "kaufman"].

    The meaning of each is in `fit_gaussians`' docstring.
    """

    strategy: str = "multistart"
    n_random_starts: int | None = None
    screen_iter: int = 3
    n_polish: int = 10
    swap_rounds: int = 3
    swap_pairs: str = "all"
    n_perturb: int | None = None
    perturb_rounds: int = 3
    cohort_rounds: int = 2
    pool_size: int = 512
    pool_screen: int = 64
    pool_screen_iter: int = 3
    pool_polish: int = 4
    pool_per_series: int = 1
    atlas: str = "jumps"
    atlas_rows: int = 1024
    atlas_screen: int = 32
    atlas_polish: int = 6
    starts: tuple | None = None
    seed: int = 0
    max_iter: int = 200
    ftol: float = 1e-10
    explore_ftol: float = 1e-6
    jacobian: str = "golub-pereyra"

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)

        put("strategy", _choice("strategy", self.strategy, STRATEGIES))
        put("swap_pairs", _choice("swap_pairs", self.swap_pairs, SWAP_PAIRS))
        put("jacobian", _choice("jacobian", self.jacobian, JACOBIANS))
        put("atlas", _choice("atlas", self.atlas, ATLASES))
        for name, minimum in _INT_MINIMA.items():
            if name in AUTO_COUNTS and getattr(self, name) is None:
                continue
            value = int_argument(name, getattr(self, name), minimum)
            if value > _MAX_COUNT and name != "seed":
                raise ValueError(f"{name} must be at most {_MAX_COUNT:,}, got {value!r}")
            put(name, value)
        if self.seed >= 2**63:
            raise ValueError(f"seed must be below 2**63, got {self.seed!r}")
        put("ftol", _tolerance("ftol", self.ftol))
        put("explore_ftol", _tolerance("explore_ftol", self.explore_ftol))
        put("starts", _starts(self.starts))

    @classmethod
    def from_dict(cls, options=None) -> "FitOptions":
        """FitOptions from a mapping of field names (None or {}: the defaults), or a
        FitOptions as it is. An unknown key is refused by name (with the nearest known
        one), a bad value by `FitOptions`' own checks: one-line ValueError."""
        if options is None:
            return cls()
        if isinstance(options, cls):
            return options
        if not isinstance(options, dict):
            raise TypeError(f"fit options must be a dict or FitOptions, got {type(options).__name__}")
        unknown = [k for k in options if k not in FIT_OPTION_NAMES]
        if unknown:
            hint = difflib.get_close_matches(str(unknown[0]), FIT_OPTION_NAMES, n=1)
            hint = f"; did you mean {hint[0]!r}?" if hint else ""
            raise ValueError(f"unknown key{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))} "
                             f"(known keys: {', '.join(FIT_OPTION_NAMES)}){hint}")
        return cls(**options)

    @classmethod
    def from_any(cls, options=None, keywords=None) -> "FitOptions":
        """`from_dict(options)` with the `keywords` (a dict of field names) replacing its values."""
        base = cls.from_dict(options)
        return base.replace(**keywords) if keywords else base

    def replace(self, **changes) -> "FitOptions":
        """A copy with `changes` (field names) applied and checked."""
        unknown = [k for k in changes if k not in FIT_OPTION_NAMES]
        if unknown:
            self.from_dict(dict.fromkeys(unknown))  # raises, naming them
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """The options as plain values (starts as a list of lists), e.g. for a config or JSON."""
        d = dataclasses.asdict(self)
        if d["starts"] is not None:
            d["starts"] = [list(row) for row in d["starts"]]
        return d

    def has_atlas_rows(self, n_gaussians: int) -> bool:
        """Whether the atlas screen tries rows of the shipped atlas at N = n_gaussians."""
        from ._atlas import atlas_rows

        return self.atlas_rows > 0 and len(atlas_rows(self.atlas, int_argument("n_gaussians", n_gaussians, 1))) > 0

    def for_n(self, n_gaussians: int) -> "FitOptions":
        """These options with every None budget (`AUTO_COUNTS`) resolved for N = n_gaussians:
        what `fit_gaussians` runs with."""
        auto = [name for name in AUTO_COUNTS if getattr(self, name) is None]
        if not auto:
            return self
        which = 0 if self.has_atlas_rows(n_gaussians) else 1
        return dataclasses.replace(self, **{name: AUTO_COUNTS[name][which] for name in auto})

    def starts_array(self) -> np.ndarray | None:
        """starts as an (S, N) float array, or None."""
        return None if self.starts is None else np.array(self.starts, dtype=float)

    @property
    def n_cohort_passes(self) -> int:
        """Cohort passes this search runs after pass 1 (none for strategy "single")."""
        return 0 if self.strategy == "single" else self.cohort_rounds


FIT_OPTION_NAMES = tuple(f.name for f in dataclasses.fields(FitOptions))
"""The fields of `FitOptions`, in order: every key a config's fit section may hold."""


# Named searches, as overrides of a study's fit options ({} keeps them). "light" is
# the cheaper search a calibration can run instead of the study's (the workflow's
# calibration.search): the atlas screen and one cohort pass, without random starts,
# swaps or perturbations, ~7 ms a series in a 343-trial cohort. Against the study's
# search of the time (400 random starts, no atlas screen, ~38 ms) it gave the class
# tests similar false-positive rates on the same cohorts but a higher power (its c
# vary less between trials), so it does not calibrate the study's fit
# (docs/benchmarks.md, "Calibration with a lighter search").
SEARCHES = {
    "study": {},
    "light": {"atlas": "jumps", "atlas_rows": 512, "atlas_screen": 16, "atlas_polish": 4,
              "n_random_starts": 0, "n_polish": 2, "swap_rounds": 0, "n_perturb": 0,
              "perturb_rounds": 0, "cohort_rounds": 1, "pool_screen": 32, "pool_polish": 2},
}

