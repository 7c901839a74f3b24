"""The simulated cohort's spatial basis (paper Fig. 6) against the paper's text and real jumps.

Targets: the paper's text on Fig. 6 (sec. 4.3): SB-2 "almost zero-centered" with
"high variances, in special left and right ankle", SB-1 over 50% of the variance;
and the real jumps shipped in tests/data/real (benchmarks/realism_check.py): SB-1
SD about 0.06 at hips and ankles, SB-2 SD (signs as produced) 0.38 / 0.24 / 0.56
at hips / knees / ankles, SB-1 explained variance 0.96.  Everything decomposed
with the library defaults, signs as produced (sum_positive).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from actiondecomp.conventions import JOINTS
from actiondecomp.decompose import decompose_many, decomposition_table
from actiondecomp.plotting import save_figure
from actiondecomp.realism import (
    STAT_COLUMNS,
    align_signs,
    common_axes,
    plot_realism,
    plot_spatial_realism,
    spatial_statistics,
)
from actiondecomp.simulate import simulate_cohort
from actiondecomp.spatial import spatial_basis

SEED = 20240611
SB1 = [f"sb_1_{j}" for j in JOINTS]
SB2 = [f"sb_2_{j}" for j in JOINTS]


@pytest.fixture(scope="module")
def cohort():
    return simulate_cohort(seed=SEED)


# The tests below read the spatial basis (SVD) and the explained variance, which do not
# depend on the Gaussian fit, so the table's ST columns come from the cheapest search
# (two starts, no swaps, perturbations, atlas screen or cohort passes) instead of the study's.
CHEAP_FIT = {"n_random_starts": 0, "n_polish": 1, "swap_rounds": 0, "n_perturb": 0, "cohort_rounds": 0, "atlas": "none"}


@pytest.fixture(scope="module")
def table(cohort):
    return decomposition_table(cohort.trials, decompose_many(cohort.angles, fit=CHEAP_FIT))


def test_sb2_is_zero_centred_at_every_joint(table):
    means = table[SB2].mean()
    assert (means.abs() <= 0.15).all(), means.round(3).to_dict()


def test_sb2_varies_most_at_the_ankles(table):
    sd = table[SB2].std()
    assert (sd[["sb_2_l_ankle", "sb_2_r_ankle"]] >= 0.35).all(), sd.round(3).to_dict()
    assert sd[["sb_2_l_ankle", "sb_2_r_ankle"]].min() > sd.drop(["sb_2_l_ankle", "sb_2_r_ankle"]).max()


def test_sb1_varies_at_hips_and_ankles(table):
    sd = table[SB1].std()
    assert (sd[["sb_1_l_hip", "sb_1_r_hip", "sb_1_l_ankle", "sb_1_r_ankle"]] >= 0.05).all(), sd.round(3).to_dict()


def test_sb1_explains_most_of_the_variance(table):
    assert 0.94 <= table["evr_1"].mean() <= 0.99, table["evr_1"].describe()


def test_every_population_has_a_variable_sb2(table):
    """The SB-2 pattern is no longer one fixed sign per cohort: it flips within every population."""
    for pop, sub in table.groupby("population"):
        positive = (sub[["sb_2_l_ankle", "sb_2_r_ankle"]].mean(axis=1) > 0).mean()
        assert 0.2 < positive < 0.8, (pop, positive)


def test_zero_centring_holds_beyond_one_seed():
    """Four more cohorts pooled (148 participants): SB-2 means within +-0.10 (the spatial part of the
    library defaults; SB-i does not depend on the Gaussian fit)."""
    V = []
    for seed in (1, 2, 3, 4):
        V += [spatial_basis(a, 3).basis[1] for a in simulate_cohort(seed=seed).angles]
    means = np.mean(V, axis=0)
    assert np.all(np.abs(means) <= 0.10), dict(zip(JOINTS, means.round(3)))


# --- the statistics and the figures ---------------------------------------------

def _toy_table(rows, evr=(0.9, 0.08, 0.02), r2=0.99):
    out = []
    for k, (v1, v2, v3) in enumerate(rows):
        row = {"trial_id": f"t{k}"}
        for i, v in enumerate((v1, v2, v3), start=1):
            row |= {f"sb_{i}_{j}": x for j, x in zip(JOINTS, v)}
            row[f"evr_{i}"] = evr[i - 1]
        row |= {f"r2_{j}": r2 for j in JOINTS}
        out.append(row)
    return pd.DataFrame(out)


E = np.eye(6)


def test_spatial_statistics_by_hand():
    a = np.full(6, 1 / np.sqrt(6))
    p = np.array([-1, -1, 0, 0, 1, 1]) / 2.0
    q = np.array([1, 1, -1, -1, 0, 0]) / 2.0
    sim = _toy_table([(a, p, q), (a, -p, q), (a, p, -q)], evr=(0.9, 0.08, 0.02))
    real = _toy_table([(a, p, q), (a, p, q)], evr=(0.96, 0.03, 0.01), r2=0.98)
    stats = spatial_statistics({"sim": sim, "real": real})
    assert tuple(stats.columns) == STAT_COLUMNS
    s = stats.set_index(["set", "quantity", "vector", "joint", "signs"])
    # as produced: SB-2 at the ankle is +0.5, -0.5, +0.5
    assert s.loc[("sim", "coefficient", "SB-2", "l_ankle", "as produced"), "mean"] == pytest.approx(0.5 / 3)
    assert s.loc[("sim", "coefficient", "SB-2", "l_ankle", "as produced"), "sd"] == pytest.approx(
        np.std([0.5, -0.5, 0.5], ddof=1))
    # aligned: all three agree with the common axis (+-p), so the SD vanishes
    aligned = s.loc[("sim", "coefficient", "SB-2", "l_ankle", "aligned")]
    assert abs(aligned["mean"]) == pytest.approx(0.5) and aligned["sd"] == pytest.approx(0.0, abs=1e-12)
    assert s.loc[("real", "explained_variance", "SB-1", "", ""), "mean"] == pytest.approx(0.96)
    assert s.loc[("real", "r2", "", "r_knee", ""), "mean"] == pytest.approx(0.98)
    assert s.loc[("real", "coefficient", "SB-1", "l_hip", "as produced"), "n_trials"] == 2


def test_align_signs_flips_against_the_axis():
    axes = {2: E[4]}
    t = _toy_table([(E[0], E[4], E[1]), (E[0], -E[4], E[1])])
    out = align_signs(t, axes)
    assert out["sb_2_l_ankle"].tolist() == [1.0, 1.0]
    assert out["sb_1_l_hip"].tolist() == t["sb_1_l_hip"].tolist()  # components without an axis untouched
    ax = common_axes({"a": t})
    assert ax[2][4] == pytest.approx(1.0)  # the largest coefficient of an axis is positive


def test_figures_are_figures_and_byte_stable(cohort, table, tmp_path):
    real = table.iloc[:5].reset_index(drop=True)
    stats = spatial_statistics({"simulated": table, "real": real})
    blobs = []
    for name in "ab":
        fig = plot_spatial_realism(stats)
        assert len(fig.axes) == 8
        save_figure(fig, tmp_path / f"{name}.png", style="realism", dpi=80)
        blobs.append((tmp_path / f"{name}.png").read_bytes())
    assert blobs[0] == blobs[1] and len(blobs[0]) > 10_000
    plain = plot_realism(cohort)
    overlaid = plot_realism(cohort, real={"one": cohort.angles[0], "two": cohort.angles[1]})
    assert len(overlaid.axes[0].lines) == len(plain.axes[0].lines) + 2
