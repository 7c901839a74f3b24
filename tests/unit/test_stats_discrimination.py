import numpy as np
import pytest

from actiondecomp.stats.discrimination import (
    DISCRIMINATION_COLUMNS,
    _lda_posteriors,
    _ledoit_wolf,
    balanced_accuracy,
    default_feature_sets,
    discriminate,
    lopo_folds,
    lopo_predict,
)
from actiondecomp.stats.synthetic import synthetic_table

STRONG = {
    "c_1_2": {"adult": -0.3, "td_child": 0.3, "dcd_child": 0.0},
    "c_1_6": {"adult": -0.4, "td_child": 0.4, "dcd_child": 0.0},
    "tau_1_3": {"adult": 0.0, "td_child": 0.0, "dcd_child": 0.35},
    "c_1_4": {"adult": 0.0, "td_child": 0.0, "dcd_child": 0.5},
}


def _codes(table):
    return table["dev_class"].map({"adult": 0, "td_child": 1, "dcd_child": 2}).to_numpy()


def test_lopo_folds_never_share_a_participant():
    rng = np.random.default_rng(0)
    participants = rng.choice([f"S{i}" for i in range(9)], size=80)
    folds = lopo_folds(participants)
    assert len(folds) == 9
    tested = []
    for train, test in folds:
        assert len(np.intersect1d(train, test)) == 0
        assert len(train) + len(test) == 80
        held_out = set(participants[test])
        assert len(held_out) == 1
        assert held_out.isdisjoint(participants[train])
        assert set(test) == set(np.flatnonzero(participants == participants[test[0]]))
        tested.extend(test)
    assert sorted(tested) == list(range(80))


def test_held_out_predictions_ignore_the_held_out_labels():
    t = synthetic_table(2, STRONG)
    X = t[default_feature_sets(t)["st1"]].to_numpy()
    y = _codes(t)
    parts = t["participant"].to_numpy()
    base = lopo_predict(X, y, parts, 3)
    target = parts == parts[0]
    y2 = y.copy()
    y2[target] = (y2[target] + 1) % 3
    moved = lopo_predict(X, y2, parts, 3)
    # The relabelled participant's own predictions cannot change (no leakage) ...
    np.testing.assert_array_equal(base[target], moved[target])
    # ... while everyone else's model now sees the changed labels.
    assert not np.allclose(base[~target], moved[~target])
    np.testing.assert_allclose(base.sum(axis=1), 1.0)


def test_vectorised_folds_equal_fitting_each_fold_alone():
    t = synthetic_table(4, STRONG, participants={"adult_female": 3, "td_child_male": 4, "dcd_child": 1})
    X = t[default_feature_sets(t)["both"]].to_numpy()
    X[:, 0] = 0.5  # a constant feature must not produce NaNs
    y = _codes(t)
    parts = t["participant"].to_numpy()
    expected = np.empty((len(t), 3))
    for train, test in lopo_folds(parts):
        expected[test] = _lda_posteriors(X[train], y[train], X[test], 3)
    for block in (4_000_000, 500):  # all folds at once, and one fold per block
        np.testing.assert_allclose(lopo_predict(X, y, parts, 3, max_block=block), expected, atol=1e-10)
    # The single DCD participant's fold has no DCD training trial: that class gets probability 0.
    dcd = y == 2
    assert np.all(expected[dcd, 2] == 0)


def test_features_far_from_zero_give_the_posteriors_of_fitting_each_fold_alone():
    # A feature measured far from zero (an offset of 1e4, its spread 0.1) makes
    # E[x^2] - E[x]^2 lose about 8 of 16 digits; the folds' moments must not.
    t = synthetic_table(4, STRONG, participants={"adult_female": 3, "td_child_male": 4, "dcd_child": 3})
    X = t[default_feature_sets(t)["st1"]].to_numpy()
    X[:, 0] = 1e4 + 0.1 * X[:, 0]
    X[:, 1] -= 5e3
    y = _codes(t)
    parts = t["participant"].to_numpy()
    expected = np.empty((len(t), 3))
    for train, test in lopo_folds(parts):
        expected[test] = _lda_posteriors(X[train], y[train], X[test], 3)
    np.testing.assert_allclose(lopo_predict(X, y, parts, 3), expected, atol=1e-10)


def test_balanced_accuracy_by_hand():
    y = np.array([0, 0, 0, 0, 1, 1, 2])
    pred = np.array([0, 0, 0, 1, 1, 0, 2])
    assert balanced_accuracy(y, pred) == pytest.approx((3 / 4 + 1 / 2 + 1) / 3)


def test_ledoit_wolf_shrinks_towards_scaled_identity():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(15, 10))
    X -= X.mean(axis=0)
    S = X.T @ X / 15
    L = _ledoit_wolf(X)
    assert np.all(np.linalg.eigvalsh(L) > 0)
    mu = np.trace(S) / 10
    # A convex combination of S and mu I with the same trace.
    assert np.trace(L) == pytest.approx(np.trace(S))
    off = ~np.eye(10, dtype=bool)
    ratio = L[off] / S[off]
    assert np.allclose(ratio, ratio[0]) and 0 < ratio[0] < 1
    assert L[0, 0] == pytest.approx(ratio[0] * S[0, 0] + (1 - ratio[0]) * mu)


def test_strong_class_effects_beat_chance():
    t = synthetic_table(7, STRONG)
    r = discriminate(t, seed=0, n_permutations=30, n_boot=300)
    assert tuple(r.columns) == DISCRIMINATION_COLUMNS
    assert list(r["feature_set"]) == ["st1", "st1", "sb1", "sb1", "both", "both"]
    assert list(r["level"]) == ["trial", "participant"] * 3
    assert np.allclose(r["chance"], 1 / 3)
    assert (r["n_participants"] == 37).all() and (r["n_trials"] == len(t)).all()
    st1 = r[r["feature_set"] == "st1"].set_index("level")
    assert st1.loc["participant", "balanced_accuracy"] > 0.75
    assert st1.loc["trial", "balanced_accuracy"] > 0.6
    assert (st1["ci_low"] > 1 / 3).all()
    assert (st1["p_permutation"] <= 1 / 31 + 1e-12).all()
    assert ((r["ci_low"] <= r["balanced_accuracy"]) & (r["balanced_accuracy"] <= r["ci_high"])).all()


def test_null_data_is_near_chance():
    accs = []
    for seed in range(8):
        t = synthetic_table(300 + seed, "none")
        r = discriminate(t, feature_sets={"st1": default_feature_sets(t)["st1"]}, n_permutations=0, n_boot=0)
        accs.append(r.set_index("level").loc["participant", "balanced_accuracy"])
    assert 0.2 < np.mean(accs) < 0.45
    t = synthetic_table(300, "none")
    r = discriminate(t, feature_sets={"both": default_feature_sets(t)["both"]}, n_permutations=40,
                     n_boot=200, seed=1)
    assert (r["p_permutation"] > 0.05).all()
    assert (r["ci_low"] < 1 / 3 + 0.1).all()


def test_deterministic_in_seed():
    t = synthetic_table(9, STRONG)
    sets = {"sb1": default_feature_sets(t)["sb1"]}
    a = discriminate(t, sets, seed=5, n_permutations=10, n_boot=100)
    b = discriminate(t, sets, seed=5, n_permutations=10, n_boot=100)
    assert a.equals(b)
