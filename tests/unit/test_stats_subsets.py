"""The unambiguous-fit subset and the design checks of the class statistics.

Synthetic tables (`synthetic_table`) carry an ``ambiguity_1`` column the way the
decomposition table does once the fit records its ambiguity; without
``ambiguous_fraction`` they have none, like a table decomposed before that.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from actiondecomp import figures
from actiondecomp.stats.class_tests import compare_classes, design_warnings, one_class_message
from actiondecomp.stats import class_tests  # tests_markdown by attribute: pytest would collect test*
from actiondecomp.stats.discrimination import discriminate
from actiondecomp.stats.kde import subset_densities
from actiondecomp.stats.subsets import (
    exclusion_counts,
    parameter_component,
    subset_trials,
    unambiguous_mask,
)
from actiondecomp.stats.synthetic import PAPER_PARTICIPANTS, synthetic_table

# A difference that lives only in the ambiguous fits: adults' ambiguous trials
# land in another minimum whose c_1_6 is 0.5 higher; unambiguous fits carry no
# class difference at all (effects "none").
PLANTED = {"c_1_6": {"adult": 0.5}}


def _omnibus(result, test="mixedlm_wald"):
    rows = result[(result["contrast"] == "omnibus") & (result["test"] == test)]
    return rows.set_index("subset")


def test_difference_planted_in_ambiguous_fits_disappears_in_the_unambiguous_subset():
    rejected = {"all": 0, "unambiguous": 0}
    effects = {"all": [], "unambiguous": []}
    n_tables = 12
    for seed in range(n_tables):
        t = synthetic_table(seed, "none", ambiguous_fraction=0.4, ambiguous_effects=PLANTED)
        r = compare_classes(t, parameters=["c_1_6"], n_boot=0, lrt=False).table
        omni = _omnibus(r)
        wald = r[(r["test"] == "mixedlm_wald") & (r["contrast"] == "adult vs td_child")].set_index("subset")
        for subset in rejected:
            rejected[subset] += omni.loc[subset, "p"] < 0.05
            effects[subset].append(wald.loc[subset, "effect"])
        # the subset is exactly the trials with ambiguity_1 >= 1.01
        assert omni.loc["unambiguous", "n_trials"] == int((t["ambiguity_1"] >= 1.01).sum())
    # all trials: the planted shift (0.4 x 0.5 = 0.2 on adults' participant means) is found
    assert rejected["all"] >= n_tables - 2
    assert np.mean(effects["all"]) > 0.12
    # unambiguous fits: no difference left; about alpha of the tables reject
    assert rejected["unambiguous"] <= 2
    assert abs(np.mean(effects["unambiguous"])) < 0.05


def test_unambiguous_mask_threshold_inf_and_nan():
    t = pd.DataFrame({"ambiguity_1": [1.0, 1.009999, 1.01, 1.5, np.inf, np.nan]})
    np.testing.assert_array_equal(unambiguous_mask(t), [False, False, True, True, True, False])
    np.testing.assert_array_equal(unambiguous_mask(t, threshold=1.2), [False, False, False, True, True, False])
    assert unambiguous_mask(t, component=2) is None
    rows, reason = subset_trials(t, "unambiguous", 2)
    assert rows is None and "no ambiguity_2 column" in reason and "not possible" in reason
    assert subset_trials(t, "all")[0] is t
    with pytest.raises(ValueError, match="subset"):
        subset_trials(t, "clean")
    assert [parameter_component(p) for p in ("c_1_2", "tau_2_6", "sb_3_l_hip", "ambiguity_1")] == [1, 2, 3, 1]
    with pytest.raises(ValueError, match="parameter"):
        parameter_component("r2_trial")


def test_exclusions_per_class_in_the_markdown():
    t = synthetic_table(3, "default", ambiguous_fraction={"adult": 0.1, "td_child": 0.5, "dcd_child": 0.3})
    counts = exclusion_counts(t, ["adult", "td_child", "dcd_child"]).set_index("class")
    for cls in counts.index:
        sub = t[t["dev_class"] == cls]
        assert counts.loc[cls, "n_trials_excluded"] == int((sub["ambiguity_1"] < 1.01).sum())
        kept = sub[sub["ambiguity_1"] >= 1.01]
        assert counts.loc[cls, "n_participants_unambiguous"] == kept["participant"].nunique()
    assert counts.loc["td_child", "n_trials_excluded"] > counts.loc["adult", "n_trials_excluded"]
    result = compare_classes(t, n_boot=50)
    r = result.table
    md = class_tests.tests_markdown(result)
    for cls in counts.index:
        c = counts.loc[cls]
        assert (f"| {cls} | {c['n_participants']} | {c['n_trials']} | {c['n_participants_unambiguous']} "
                f"| {c['n_trials_unambiguous']} | {c['n_trials_excluded']} |") in md
        assert f"{cls} {c['n_trials_excluded']} of {c['n_trials']}" in md
    assert "## Unambiguous ST fits (ambiguity_1 >= 1.01)" in md
    assert set(r["subset"]) == {"all", "unambiguous"} and not (r["test"] == "not_run").any()


def test_subset_leaving_a_class_with_two_participants_warns():
    # all but two DCD participants' trials ambiguous
    t = synthetic_table(4, "none", ambiguous_fraction=0.0)
    dcd = sorted(t.loc[t["dev_class"] == "dcd_child", "participant"].unique())
    t.loc[t["participant"].isin(dcd[2:]), "ambiguity_1"] = 1.001
    result = compare_classes(t, parameters=["c_1_2"], n_boot=100)
    r = result.table
    warnings = [w for w in result.warnings if w.startswith("Warning")]
    assert len(warnings) == 1
    assert "unambiguous" in warnings[0] and "dcd_child keeps 2 of 7 participants" in warnings[0]
    boot = r[(r["test"] == "bootstrap_participants")].set_index(["subset", "contrast"])
    assert np.isnan(boot.loc[("unambiguous", "adult vs dcd_child"), "ci_low"])
    assert "dcd_child has 2 participants" in boot.loc[("unambiguous", "adult vs dcd_child"), "note"]
    assert np.isfinite(boot.loc[("all", "adult vs dcd_child"), "ci_low"])
    assert np.isfinite(boot.loc[("unambiguous", "adult vs td_child"), "ci_low"])
    md = class_tests.tests_markdown(result)
    assert warnings[0] in md.splitlines()


def test_one_dcd_participant_warns_and_marks_bootstrap_and_lopo():
    t = synthetic_table(1, "default", participants={**PAPER_PARTICIPANTS, "dcd_child": 1})
    result = compare_classes(t, n_boot=300)
    r = result.table
    md = class_tests.tests_markdown(result)
    lines = [ln for ln in md.splitlines() if ln.startswith("Warning")]
    assert len(lines) == 1 and "dcd_child has 1 participant" in lines[0]
    # the design comes first, the warning right after it, before any test
    assert md.index("## Design") < md.index(lines[0]) < md.index("## All trials")
    boot = r[r["test"] == "bootstrap_participants"]
    with_dcd = boot["contrast"].str.contains("dcd_child")
    assert with_dcd.sum() == 4  # 2 parameters x 2 pairs (the unambiguous subset did not run)
    assert boot.loc[with_dcd, ["ci_low", "ci_high"]].isna().all().all()
    assert boot.loc[with_dcd, "note"].str.contains("dcd_child has 1 participant").all()
    assert np.isfinite(boot.loc[with_dcd, "effect"]).all()
    assert boot.loc[~with_dcd, ["ci_low", "ci_high"]].notna().all().all()
    # LOPO: the single DCD child is left out and the note says so
    d = discriminate(t, n_permutations=10, n_boot=50)
    assert (d["classes"] == "adult;td_child").all() and (d["chance"] == 0.5).all()
    assert d["note"].str.contains("dcd_child (1 participant)", regex=False).all()
    assert np.isfinite(d["balanced_accuracy"]).all()


def test_one_class_says_what_was_not_run():
    t = synthetic_table(2, "none")
    adults = t[t["dev_class"] == "adult"]
    for classes in (["adult"], ["adult", "td_child", "dcd_child"]):
        result = compare_classes(adults, classes=classes, n_boot=100)
        r = result.table
        assert (r["test"] == "not_run").all() and len(r) == 4  # 2 subsets x 2 parameters
        assert r["p"].isna().all()
        note = r["note"].iloc[0]
        assert note.startswith("not run:") and "adult" in note and "at least two" in note
        md = class_tests.tests_markdown(result)
        assert "| adult | 11 |" in md and "Not run:" in md
        assert "### c_1_2" not in md
    assert one_class_message(["adult"], ["adult"]).startswith("not run: one developmental class (adult)")
    d = discriminate(adults, classes=["adult"], n_permutations=5, n_boot=10)
    assert d["balanced_accuracy"].isna().all() and d["note"].str.contains("one developmental class").all()
    notes = figures.fig7_notes(["adult"], {})
    assert len(notes) == 1 and "One developmental class (adult)" in notes[0]


def test_design_warnings_by_hand():
    counts = pd.DataFrame({"class": ["a", "b", "c"], "n_participants": [5, 2, 0], "n_trials": [40, 9, 0],
                           "n_participants_unambiguous": [1, 2, 0], "n_trials_unambiguous": [3, 9, 0],
                           "n_trials_excluded": [37, 0, 0]})
    w = design_warnings(counts)
    assert len(w) == 3 and all(x.startswith("Warning: ") for x in w)
    assert "b has 2 participants (fewer than 3)" in w[0]
    assert "c has no trials" in w[1]
    assert "a keeps 1 of 5 participants" in w[2]


def test_fig7_densities_per_subset():
    t = synthetic_table(5, "default", ambiguous_fraction=0.3)
    d, missing = subset_densities(t, ["c_1_6"], classes=["adult", "td_child", "dcd_child"], grid_points=50)
    assert missing == {} and list(d["subset"].unique()) == ["all", "unambiguous"]
    n = d.groupby(["subset", "dev_class"])["n_trials"].first()
    kept = t[t["ambiguity_1"] >= 1.01].groupby("dev_class").size()
    for cls in kept.index:
        assert n[("unambiguous", cls)] == kept[cls]
        assert n[("all", cls)] == (t["dev_class"] == cls).sum()
    d0, missing0 = subset_densities(synthetic_table(5, "default"), ["c_1_6"], grid_points=50)
    assert set(d0["subset"]) == {"all"} and "no ambiguity_1 column" in missing0["unambiguous"]
    notes = figures.fig7_notes(["adult", "td_child"], missing0)
    assert notes and notes[0].startswith("Densities of unambiguous ST-1 fits not drawn")
    bw = figures.bandwidth_table(d)
    assert list(bw.columns) == list(figures.BANDWIDTH_COLUMNS) and len(bw) == 2 * 3
    caption = figures.bandwidth_caption("**Fig. 7.**", bw, figures.fig7_notes(["adult"] * 2, {}, 1.01))
    assert "DCD children, unambiguous" in caption and "Dashed: trials whose ST-1 fit is unambiguous" in caption
