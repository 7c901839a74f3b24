"""How a trial is prepared for the SVD: units, centering, scaling, sign convention.

The paper is silent on all four; the defaults reproduce its reported facts (docs/method.md,
"Reproduction notes"):

units: "radians" (default) or "degrees", the unit of the SVD and the fits.
center: subtract each joint's temporal mean first (default True; without it SB-1 is
    the mean posture and c in [-1, 1] cannot fit).
scaling: "sb1_peak" (default) divides the preprocessed matrix by max_t |z_1(t)| so
    ST-1 is fitted to a unit-peak series and the paper's bound c in [-1, 1] is
    rarely active; "none"; or a positive number (in `units`).
sign_convention: "sum_positive" (default) or "max_abs_positive"
    (`actiondecomp.spatial.fix_signs`).

`Preprocessing` holds the four, validated once; `preprocess` applies the first two
(scaling and signs need the SVD: `actiondecomp.spatial.spatial_basis`).
`time_normalise` resamples a trial or a series on normalised time (the SPM curves,
`actiondecomp.stats.spm`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from numbers import Real
from typing import Mapping

import numpy as np

UNITS = ("radians", "degrees")
SCALINGS = ("sb1_peak", "none")
SIGN_CONVENTIONS = ("sum_positive", "max_abs_positive")
PREPROCESSING_KEYS = ("units", "center", "scaling", "sign_convention")
"""The fields of `Preprocessing`, in order (also the config keys under ``decomposition``)."""


@dataclass(frozen=True)
class Preprocessing:
    """The preprocessing of one decomposition (module doc for each field).

    units: "radians" | "degrees"; center: bool; scaling: "sb1_peak" | "none" | a
    positive number (in `units`); sign_convention: "sum_positive" | "max_abs_positive".
    ValueError naming the field on a bad value.
    """

    units: str = "radians"
    center: bool = True
    scaling: str | float = "sb1_peak"
    sign_convention: str = "sum_positive"

    def __post_init__(self):
        if self.units not in UNITS:
            raise ValueError(f"units must be one of {UNITS}, got {self.units!r}")
        if not isinstance(self.center, (bool, np.bool_)):
            raise ValueError(f"center must be True or False, got {self.center!r}")
        s = self.scaling
        if isinstance(s, str):
            if s not in SCALINGS:
                raise ValueError(f"scaling must be one of {SCALINGS} or a positive number, got {s!r}")
        elif isinstance(s, (bool, np.bool_)) or not isinstance(s, Real) or not (np.isfinite(s) and float(s) > 0):
            raise ValueError(f"scaling must be 'sb1_peak', 'none' or a positive finite number, got {s!r}")
        if self.sign_convention not in SIGN_CONVENTIONS:
            raise ValueError(f"sign_convention must be one of {SIGN_CONVENTIONS}, got {self.sign_convention!r}")

    @classmethod
    def from_dict(cls, mapping: Mapping) -> Preprocessing:
        """From a mapping of some of the four fields (e.g. a config section); unknown keys are refused."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(mapping) - known)
        if unknown:
            raise ValueError(f"unknown preprocessing keys {unknown}; known: {sorted(known)}")
        return cls(**dict(mapping))

    def to_dict(self) -> dict:
        """{units, center, scaling, sign_convention}: `from_dict`'s inverse."""
        return asdict(self)


def preprocess(Y, preprocessing: Preprocessing | None = None, *, units=None, center=None):
    """Y (T, J) degrees -> X (T, J) in the preprocessing's units, centered per joint if
    asked; and the mean (J,) in degrees that was removed (zeros without centering).

    `preprocess(Y, *, units=, center=)` (no Preprocessing) is the older spelling:
    defaults "radians" and True.
    """
    if preprocessing is None:
        preprocessing = Preprocessing(units="radians" if units is None else units,
                                      center=True if center is None else center)
    elif units is not None or center is not None:
        raise ValueError("give either a Preprocessing or units=/center=, not both")
    Y = np.asarray(Y, dtype=float)
    mean = Y.mean(axis=0) if preprocessing.center else np.zeros(Y.shape[1])
    X = Y - mean
    if preprocessing.units == "radians":
        X = np.deg2rad(X)
    return X, mean


def resolve_preprocessing(preprocessing: Preprocessing | None = None, *, units=None, center=None, scaling=None,
                          sign_convention=None) -> Preprocessing:
    """The Preprocessing of a call that takes either one (`preprocessing=`) or the
    separate keywords `units=, center=, scaling=, sign_convention=` (None = not given).

    Keywords alone: a Preprocessing of them (defaults for the rest). Both: each given
    keyword must equal the Preprocessing's field, else ValueError naming it.
    """
    given = {k: v for k, v in (("units", units), ("center", center), ("scaling", scaling),
                               ("sign_convention", sign_convention)) if v is not None}
    if preprocessing is None:
        return Preprocessing(**given)
    if not isinstance(preprocessing, Preprocessing):
        raise ValueError(f"preprocessing must be a Preprocessing, got {type(preprocessing).__name__}")
    for k, v in given.items():
        if getattr(preprocessing, k) != v:
            raise ValueError(f"{k}={v!r} conflicts with preprocessing.{k}={getattr(preprocessing, k)!r}")
    return preprocessing


def time_normalise(y, n_points: int = 101) -> np.ndarray:
    """A trial resampled to ``n_points`` equally spaced points of normalised time.

    Parameters
    ----------
    y : array (T,) or (T, J)
        One series or a trial's columns, T >= 2 frames.
    n_points : int
        Points of the output, >= 2; point q sits at u = q / (n_points - 1) of
        the trial (first frame u = 0, last u = 1).

    Returns
    -------
    ndarray (n_points,) or (n_points, J)
        Linear interpolation of y on u = i / (T - 1).
    """
    y = np.asarray(y, dtype=float)
    if y.ndim not in (1, 2) or y.shape[0] < 2:
        raise ValueError(f"y must be a series (T,) or trial (T, J) with T >= 2, got shape {y.shape}")
    if int(n_points) != n_points or n_points < 2:
        raise ValueError(f"n_points must be an integer >= 2, got {n_points!r}")
    u = np.linspace(0.0, 1.0, y.shape[0])
    grid = np.linspace(0.0, 1.0, int(n_points))
    if y.ndim == 1:
        return np.interp(grid, u, y)
    return np.column_stack([np.interp(grid, u, y[:, j]) for j in range(y.shape[1])])
