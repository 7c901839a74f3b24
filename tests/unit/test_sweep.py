"""actiondecomp.sweep: the R^2 table of one N of Fig. 5's sweep."""

import numpy as np
import pytest

import actiondecomp as ad
from actiondecomp.conventions import JOINTS
from actiondecomp.sweep import sweep_table


@pytest.fixture(scope="module")
def bundle():
    return ad.simulate_cohort(seed=3, design={"adult_male": (1, 2), "dcd_child": (1, 2)})


def test_sweep_table_is_the_decompositions_r2_of_every_trial(bundle):
    fit = {"n_random_starts": 4, "n_perturb": 0}
    out = sweep_table(bundle, 2, 3, fit=fit)
    assert list(out.columns) == ["trial_id", "participant", "population", "dev_class", "n_gaussians",
                                 *(f"r2_{j}" for j in JOINTS), "r2_trial", "st_r2_1", "st_r2_2"]
    assert (out["n_gaussians"] == 3).all() and list(out["trial_id"]) == list(bundle.trials["trial_id"])
    # the least-squares fits at N = 3 whatever the library's default estimator
    want = ad.decomposition_table(bundle.trials, ad.decompose_many(bundle.angles, 2, 3, estimator="lsq", fit=fit))
    cols = [c for c in out.columns if c.startswith(("r2_", "st_r2_"))]
    np.testing.assert_array_equal(out[cols].to_numpy(), want[cols].to_numpy())
