"""Reconstruction R^2 against the number of Gaussians N (the paper's Fig. 5).

`sweep_table` decomposes every trial of a bundle at one N and keeps what Fig. 5
reads: the per-joint and per-trial reconstruction R^2 and the R^2 of each ST
representation, one row per trial.  The workflow runs it once per N of
``sweep.n_gaussians`` (rule ``sweep``, ``results/<dataset>/sweep/N{n}/r2.csv``);
`actiondecomp.figures.r2_vs_n_table` summarises the tables and
`actiondecomp.figures.plot_r2_vs_n` draws them.

The sweep's fits are least-squares fits (estimator "lsq") whatever the study's
estimator, under the workflow's lighter ``sweep_fit`` search: R^2 is all it keeps
(the cohort estimator's template search costs about 20 s a job at N = 18-20, the
rule's comment in workflow/rules/sweep.smk).  Fig. 5 draws the study's own fit at
the study's N.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pandas as pd

from .conventions import JOINTS
from .decompose import decompose_many, decomposition_table

if TYPE_CHECKING:
    from .bundle import Bundle
    from .gaussians import FitOptions
    from .preprocessing import Preprocessing

__all__ = ["sweep_table"]

# the trial columns a sweep table keeps (those the bundle has), before n_gaussians
_ID_COLUMNS = ("trial_id", "participant", "population", "dev_class")


def sweep_table(bundle: Bundle, n_components: int, n_gaussians: int, c_bounds=(-1.0, 1.0), *,
                preprocessing: Preprocessing | None = None,
                fit: FitOptions | dict | None = None) -> pd.DataFrame:
    """R^2 of every trial of ``bundle`` decomposed with k = n_components and N = n_gaussians.

    bundle: trials with angles (T_i, 6) in the units of ``preprocessing``;
    c_bounds, preprocessing, fit: as in `actiondecomp.decompose_many` (least-squares
    fits, estimator "lsq").  Returns one row per trial in bundle order: the
    trial columns trial_id, participant, population and dev_class the trials
    have, ``n_gaussians``, ``r2_<joint>`` for every
    joint of `JOINTS`, ``r2_trial`` and ``st_r2_1`` .. ``st_r2_k`` (dimensionless).
    """
    decs = decompose_many(bundle.angles, n_components, n_gaussians, tuple(c_bounds),
                          preprocessing=preprocessing, estimator="lsq", fit=fit)
    table = decomposition_table(bundle.trials, decs)
    meta = [c for c in _ID_COLUMNS if c in table]
    r2 = [f"r2_{j}" for j in JOINTS] + ["r2_trial"] + [f"st_r2_{i + 1}" for i in range(n_components)]
    out = table[meta + r2].copy()
    out.insert(len(meta), "n_gaussians", n_gaussians)
    return out
