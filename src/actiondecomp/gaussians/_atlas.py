"""The basin atlas shipped with the library: starting means that the atlas screen of
`fit_gaussians` tries on every series for the cost of a bounded linear fit each.

An atlas is a set of Gaussian-mean configurations tau (M, N) in [0, 1]: the best
minima found for a training bank of series by a search far heavier than the
library's default, thinned so that no two rows are within a small max-abs distance
(benchmarks/build_atlas.py writes it and says which series, seeds and search). The
configurations are in normalised time, so one atlas serves every series length.

"jumps" (atlas_jumps.npz, beside this module): z_1..z_3 of simulated vertical jumps
(`actiondecomp.simulate.simulate_cohort` with seeds that neither the study nor the
reference bank of benchmarks/ uses), N = 6 only. For another N the atlas is empty
and the atlas screen is skipped.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

ATLAS_FILES = {"jumps": "atlas_jumps.npz"}
"""Atlas name -> file beside this module (key ``tau_n{N}`` holds the (M, N) rows for N)."""


@lru_cache(maxsize=None)
def _load(name: str, n_gaussians: int) -> np.ndarray:
    path = Path(__file__).with_name(ATLAS_FILES[name])
    with np.load(path) as d:
        key = f"tau_n{n_gaussians}"
        rows = np.array(d[key], float) if key in d.files else np.zeros((0, n_gaussians))
    rows = np.ascontiguousarray(np.clip(rows, 0.0, 1.0))
    rows.flags.writeable = False
    return rows


def atlas_rows(name: str, n_gaussians: int) -> np.ndarray:
    """The atlas `name`'s configurations (M, N) for N = n_gaussians (read-only; (0, N)
    when the atlas holds none for that N, or name is "none")."""
    if name == "none":
        return np.zeros((0, n_gaussians))
    if name not in ATLAS_FILES:
        raise ValueError(f"atlas must be 'none' or one of {', '.join(map(repr, ATLAS_FILES))}, got {name!r}")
    return _load(name, int(n_gaussians))
