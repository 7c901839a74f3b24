import warnings
import zlib

import numpy as np
import pytest
from statsmodels.regression.mixed_linear_model import MixedLM
from statsmodels.stats.multitest import multipletests

from actiondecomp.stats.class_tests import (
    TEST_COLUMNS,
    compare_classes,
    fit_random_intercept,
    holm,
)
from actiondecomp.stats import class_tests  # tests_markdown by attribute: pytest would collect test*
from actiondecomp.stats.bootstrap import bootstrap_rows
from actiondecomp.stats.design import class_design
from actiondecomp.stats.mixed_model_tests import lrt_rows, wald_rows
from actiondecomp.stats.naive_tests import naive_trial_rows
from actiondecomp.stats.rank_tests import rank_test_rows
from actiondecomp.stats.synthetic import PAPER_PARTICIPANTS, synthetic_table

PAIRS = ["adult vs td_child", "adult vs dcd_child", "td_child vs dcd_child"]


def _design(table, parameter):
    y = table[parameter].to_numpy(float)
    k = table["dev_class"].map({"adult": 0, "td_child": 1, "dcd_child": 2}).to_numpy()
    X = np.column_stack([np.ones_like(y), k == 1, k == 2]).astype(float)
    return y, X, table["participant"].to_numpy()


@pytest.fixture(scope="module")
def planted():
    return synthetic_table(1, "default")


@pytest.fixture(scope="module")
def planted_comparison(planted):
    return compare_classes(planted, n_boot=500, seed=0)


@pytest.fixture(scope="module")
def planted_result(planted_comparison):
    return planted_comparison.table


def test_table_columns_and_rows(planted_result):
    r = planted_result
    assert tuple(r.columns) == TEST_COLUMNS
    # no ambiguity_1 column: the unambiguous subset is one not_run row per parameter
    assert list(r["subset"].unique()) == ["all", "unambiguous"]
    unamb = r[r["subset"] == "unambiguous"]
    assert list(unamb["test"]) == ["not_run", "not_run"] and unamb["p"].isna().all()
    assert unamb["note"].str.contains("no ambiguity_1 column").all()
    r = r[r["subset"] == "all"]
    for parameter in ("c_1_2", "c_1_6"):
        sub = r[r["parameter"] == parameter]
        counts = sub.groupby("test", sort=False).size().to_dict()
        assert counts == {"mixedlm_wald": 4, "mixedlm_lrt": 1, "naive_lrt_chi2": 1,
                          "kruskal_wallis_participants": 1, "mann_whitney_participants": 3,
                          "bootstrap_participants": 3, "naive_anova_trials": 1, "naive_t_trials": 3}
        assert list(sub.loc[sub["test"] == "bootstrap_participants", "contrast"]) == PAIRS
        omni = sub[sub["contrast"] == "omnibus"]
        assert (omni["n_participants"] == 37).all()
    wald = r[(r["test"] == "mixedlm_wald") & (r["contrast"] == "omnibus")]
    assert (wald["df"] == "2, 34").all()


def test_mixed_model_finds_planted_difference(planted_result):
    r = planted_result[planted_result["subset"] == "all"].set_index(["parameter", "test", "contrast"])
    for parameter in ("c_1_2", "c_1_6"):
        assert r.loc[(parameter, "mixedlm_wald", "omnibus"), "p"] < 0.01
        assert r.loc[(parameter, "mixedlm_wald", "adult vs td_child"), "p_adjusted"] < 0.01
        # Planted adult - td_child = -0.24 (c_1_2) and -0.4 (c_1_6): the sign must come out.
        assert r.loc[(parameter, "mixedlm_wald", "adult vs td_child"), "effect"] < 0


def test_holm_matches_statsmodels():
    p = np.array([0.01, 0.04, 0.03, np.nan, 0.2, 0.0001])
    ok = np.isfinite(p)
    expected = multipletests(p[ok], method="holm")[1]
    got = holm(p)
    np.testing.assert_allclose(got[ok], expected, rtol=1e-12)
    assert np.isnan(got[3])


def test_fit_agrees_with_statsmodels_default_optimizer():
    t = synthetic_table(5, "default", participant_sd=0.2)
    y, X, g = _design(t, "c_1_6")
    for reml in (True, False):
        ours = fit_random_intercept(y, X, g, reml=reml)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref = MixedLM(y, X, groups=g).fit(reml=reml)
        assert ours.llf >= ref.llf - 1e-7
        np.testing.assert_allclose(ours.fe_params, ref.fe_params, rtol=1e-5, atol=1e-7)
        assert ours.re_var == pytest.approx(float(np.asarray(ref.cov_re)[0, 0]), rel=1e-3)
        np.testing.assert_allclose(np.sqrt(np.diag(ours.cov_fe)), ref.bse_fe, rtol=1e-3)
        assert not ours.boundary


def test_boundary_fit_is_ols_and_does_not_crash():
    # No participant variance at all: the REML/ML optimum is s_u^2 = 0.
    import statsmodels.api as sm

    boundary_seen = 0
    for seed in range(4):
        t = synthetic_table(seed, "none", participant_sd=0.0, clip=False)
        y, X, g = _design(t, "c_1_2")
        fit = fit_random_intercept(y, X, g, reml=False)
        assert np.all(np.isfinite(fit.fe_params)) and np.isfinite(fit.llf)
        if fit.boundary:
            boundary_seen += 1
            ols = sm.OLS(y, X).fit()
            assert fit.llf == pytest.approx(ols.llf, abs=1e-5)
            np.testing.assert_allclose(fit.fe_params, ols.params, atol=1e-7)
        res = compare_classes(t, parameters=["c_1_2"], n_boot=0, subsets=["all"]).table
        assert np.isfinite(res["p"]).all()
    assert boundary_seen >= 1


def test_naive_anova_rejects_far_more_often_under_null_with_participant_effects():
    naive = mixed = kruskal = 0
    n_tables = 20
    for seed in range(n_tables):
        t = synthetic_table(100 + seed, "none", participant_sd=0.2, trial_sd=0.1, clip=False)
        r = compare_classes(t, parameters=["c_1_6"], n_boot=0, lrt=False).table
        p = r[r["contrast"] == "omnibus"].set_index("test")["p"]
        naive += p["naive_anova_trials"] < 0.05
        mixed += p["mixedlm_wald"] < 0.05
        kruskal += p["kruskal_wallis_participants"] < 0.05
    # Design effect ~ 1 + (9 - 1) * 0.8 = 7: the naive test's size is ~0.5.
    assert naive >= 8
    assert mixed <= 4 and kruskal <= 4
    assert naive >= mixed + 5


def test_bootstrap_ci_covers_known_effect():
    truth = {"adult vs td_child": -0.4, "adult vs dcd_child": -0.2, "td_child vs dcd_child": 0.2}
    covered = total = 0
    for seed in range(20):
        t = synthetic_table(200 + seed, "default", clip=False)
        r = compare_classes(t, parameters=["c_1_6"], n_boot=400, seed=seed, lrt=False).table
        boot = r[r["test"] == "bootstrap_participants"].set_index("contrast")
        for contrast, value in truth.items():
            lo, hi = boot.loc[contrast, ["ci_low", "ci_high"]]
            assert lo < boot.loc[contrast, "effect"] < hi
            covered += lo <= value <= hi
            total += 1
    # Nominal 95 %; percentile intervals from 7-19 participants undercover a little.
    assert covered / total >= 0.8


def test_bootstrap_is_deterministic_and_independent_of_parameter_order(planted):
    a = compare_classes(planted, parameters=["c_1_2", "c_1_6"], n_boot=200, seed=3, lrt=False).table
    b = compare_classes(planted, parameters=["c_1_6"], n_boot=200, seed=3, lrt=False).table
    pick = lambda r: r[(r["test"] == "bootstrap_participants") & (r["parameter"] == "c_1_6")][["ci_low", "ci_high"]]
    np.testing.assert_array_equal(pick(a).to_numpy(), pick(b).to_numpy())
    c = compare_classes(planted, parameters=["c_1_6"], n_boot=200, seed=4, lrt=False).table
    assert not np.array_equal(pick(b).to_numpy(), pick(c).to_numpy())


def test_missing_class_and_bad_input(planted):
    t = planted[planted["dev_class"] != "dcd_child"]
    result = compare_classes(t, parameters=["c_1_6"], n_boot=100, subsets=["all"])
    r = result.table
    wald = r[r["test"] == "mixedlm_wald"].set_index("contrast")
    assert wald.loc["omnibus", "df"] == "1, 28"
    assert np.isfinite(wald.loc["adult vs td_child", "p"])
    assert np.isnan(wald.loc["adult vs dcd_child", "p"])
    assert wald.loc["adult vs dcd_child", "note"] == "no trials of dcd_child"
    assert any(w.startswith("Warning: dcd_child has no trials") for w in result.warnings)
    bad = planted.copy()
    bad.loc[bad.index[0], "dev_class"] = "dcd_child" if bad.loc[bad.index[0], "dev_class"] != "dcd_child" else "adult"
    with pytest.raises(ValueError, match="more than one class"):
        compare_classes(bad, parameters=["c_1_6"], n_boot=0)
    with pytest.raises(KeyError):
        compare_classes(planted, parameters=["nope"])


def test_markdown_summary(planted_comparison):
    md = class_tests.tests_markdown(planted_comparison)
    assert "### c_1_2 (37 participants" in md and "### c_1_6" in md
    assert "NAIVE one-way ANOVA, trials treated as independent" in md
    assert "NAIVE likelihood-ratio test on chi2" in md
    assert md.count("| Mixed model (REML)") == 8
    # opens with the design: participants and trials per class
    assert md.startswith("# Class comparisons of c_1_2, c_1_6\n\n## Design")
    counts = planted_comparison.design[1]
    for row in counts:
        assert f"| {row['class']} | {row['n_participants']} | {row['n_trials']} |" in md
    assert "| adult | 11 |" in md and "| dcd_child | 7 |" in md
    assert not [ln for ln in md.splitlines() if ln.startswith("Warning")]
    assert "The unambiguous-fit analysis was not possible: the decomposition table has no ambiguity_1" in md


def test_design_counts_participants_and_trials_per_class(planted):
    design = class_design(planted, "c_1_6")
    counts = design.class_counts()
    expected = planted.groupby("dev_class").agg(n_participants=("participant", "nunique"),
                                                 n_trials=("participant", "size"))
    assert list(counts.index) == ["adult", "td_child", "dcd_child"]
    assert counts.to_dict() == expected.loc[list(counts.index)].to_dict()
    # The paper's cohort: 11 adults, 19 TD children, 7 DCD children.
    assert list(counts["n_participants"]) == [11, 19, 7] and sum(PAPER_PARTICIPANTS.values()) == 37
    assert design.n_participants == 37 and design.n_trials == len(planted)
    assert design.pair_counts((0, 2)) == (int(counts["n_trials"].iloc[[0, 2]].sum()), 18)
    # Participant means: one per participant, in name order.
    means = planted.groupby("participant")["c_1_6"].mean()
    np.testing.assert_allclose(design.means, means.to_numpy())


def test_design_without_a_class_keeps_the_others(planted):
    design = class_design(planted[planted["dev_class"] != "td_child"], "c_1_2")
    assert design.n_classes == 2 and list(design.present) == [0, 2]
    assert design.class_counts().loc["td_child"].tolist() == [0, 0]
    assert design.pair_codes((0, 1)) is None and design.pair_codes((0, 2)) == (0, 1)
    assert design.pair_counts((1, 2)) == (0, 0)


def test_each_test_runs_on_its_own_and_compare_classes_composes_them(planted, planted_result, planted_comparison):
    design = class_design(planted, "c_1_6")
    wald, info = wald_rows(design)
    seed = [0, zlib.crc32(b"lrt"), zlib.crc32(b"all"), zlib.crc32(b"c_1_6")]
    pieces = [*wald, *lrt_rows(design, 999, seed), *rank_test_rows(design), *bootstrap_rows(design, 500, 0),
              *naive_trial_rows(design)]
    whole = planted_result[(planted_result["parameter"] == "c_1_6") & (planted_result["subset"] == "all")]
    whole = whole.reset_index(drop=True)
    assert [r["test"] for r in pieces] == list(whole["test"])
    for row, (_, expected) in zip(pieces, whole.iterrows()):
        for column in TEST_COLUMNS:
            if isinstance(row[column], float) and np.isnan(row[column]):
                assert np.isnan(expected[column]), (row["test"], column)
            else:
                assert row[column] == expected[column], (row["test"], column)
    assert info == planted_comparison.mixedlm["all"]["c_1_6"]
    assert info["n_participants"] == 37 and info["n_trials"] == len(planted)
