"""What small designs cannot support, said in the rows: one trial per participant
(participant and residual variance not separable), too few participants for the
between-participant df, densities of fewer than ten values, and the MixedLM/GLS
agreement check measured in standard errors."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from actiondecomp import figures
from actiondecomp.stats import class_tests
from actiondecomp.stats.class_tests import compare_classes
from actiondecomp.stats.kde import MIN_KDE_VALUES, class_densities, strip_note
from actiondecomp.stats.mixedlm import check_agreement, fit_random_intercept

CLASSES = ["drop", "cmj"]


def _one_trial_each(n_per_class=(4, 3), seed=1):
    rng = np.random.default_rng(seed)
    rows = []
    for cls, n in zip(CLASSES, n_per_class):
        for i in range(n):
            rows.append({"trial_id": f"{cls}{i}", "participant": f"{cls}_p{i}", "dev_class": cls,
                         "c_1_2": rng.normal(0.3 if cls == "drop" else -0.2, 0.2),
                         "c_1_6": rng.normal(0.0, 0.3)})
    return pd.DataFrame(rows)


def _has_numbers(r) -> bool:
    return any(np.isfinite(r[k]) for k in ("statistic", "p", "effect"))


def test_one_trial_per_participant_says_the_variances_are_not_separable():
    table = _one_trial_each()
    result = compare_classes(table, parameters=["c_1_2"], classes=CLASSES, n_boot=200, lrt_permutations=99,
                             subsets=["all"])
    warn = [w for w in result.warnings if "one trial per participant" in w]
    assert len(warn) == 1 and "not separable" in warn[0] and "class means" in warn[0]
    info = result.mixedlm["all"]["c_1_2"]
    assert info["separable"] is False and np.isnan(info["re_var"])
    rows = result.table
    omni = rows[(rows["test"] == "mixedlm_wald") & (rows["contrast"] == "omnibus")].iloc[0]
    assert "not separable" in omni["note"] and "class means of participant means" in omni["note"]
    # what it can estimate: the one-way ANOVA of the participants' values
    groups = [table.loc[table["dev_class"] == c, "c_1_2"].to_numpy() for c in CLASSES]
    F, p = sps.f_oneway(*groups)
    assert omni["statistic"] == pytest.approx(F, rel=1e-6) and omni["p"] == pytest.approx(p, rel=1e-6)
    md = class_tests.tests_markdown(result)
    assert "not separable" in md and "Random-intercept variance" not in md
    for r in rows.to_dict("records"):
        assert _has_numbers(r) or r["note"], r


def test_fit_random_intercept_with_single_trials_is_ols():
    table = _one_trial_each()
    y = table["c_1_2"].to_numpy()
    X = np.column_stack([np.ones(len(y)), table["dev_class"].eq("cmj").to_numpy(float)])
    fit = fit_random_intercept(y, X, table["participant"].to_numpy())
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    assert not fit.separable and not fit.boundary and np.isnan(fit.re_var)
    assert np.allclose(fit.fe_params, beta, atol=1e-8)
    resid = y - X @ beta
    assert fit.resid_var == pytest.approx(resid @ resid / (len(y) - 2), rel=1e-5)
    assert not [m for m in fit.messages if "not estimated" in m]


def test_too_few_participants_for_the_df_say_why_in_every_row():
    # one participant per class, two trials each: R - K = 0 between-participant df
    rows = [{"trial_id": f"{c}{t}", "participant": f"{c}_p", "dev_class": c, "c_1_2": v}
            for c, base in zip(CLASSES, (0.1, -0.1)) for t, v in enumerate((base, base + 0.05))]
    result = compare_classes(pd.DataFrame(rows), parameters=["c_1_2"], classes=CLASSES, n_boot=100,
                             lrt_permutations=9, subsets=["all"]).table
    wald = result[result["test"] == "mixedlm_wald"]
    assert wald["p"].isna().all()
    assert wald["note"].str.contains("no between-participant degrees of freedom").all()
    for r in result.to_dict("records"):
        assert _has_numbers(r) or r["note"], r


def test_agreement_is_measured_in_standard_errors():
    se = np.array([0.05, 0.01])
    # the difference the absolute check refused (4e-8 on estimates of SE 0.01-0.05) is rounding
    assert check_agreement([-0.87788463, -0.01681273], [-0.87788467, -0.01681269], se, 1e7) < 1e-3
    with pytest.raises(np.linalg.LinAlgError) as err:
        check_agreement([0.5, 0.0], [0.5, 0.001], se, 2.0)
    text = str(err.value)
    assert "0.1 standard errors" in text and "MixedLM 0" in text and "GLS 0.001" in text
    assert "tolerance 0.001 SE" in text


def test_fewer_than_ten_values_are_a_strip_not_a_density(tmp_path):
    rng = np.random.default_rng(3)
    table = pd.DataFrame({"dev_class": ["drop"] * 4 + ["cmj"] * 25,
                          "tau_1_1": rng.uniform(0.2, 0.8, 29), "c_1_1": rng.uniform(-0.5, 0.5, 29)})
    d = class_densities(table, ["tau_1_1", "c_1_1"], classes=CLASSES)
    few = d[d["dev_class"] == "drop"]
    assert (few["bandwidth_rule"] == "strip").all() and few["density"].isna().all()
    assert sorted(few.loc[few["parameter"] == "tau_1_1", "x"]) == sorted(table["tau_1_1"][:4])
    many = d[d["dev_class"] == "cmj"]
    assert len(many) == 200 and np.isfinite(many["density"]).all() and MIN_KDE_VALUES == 10
    note = strip_note(d)
    assert note and "drop (4 values)" in note and "cmj" not in note
    notes = figures.fig7_notes(CLASSES, {}, None, densities=d)
    assert note in notes
    gauss = pd.DataFrame({"dev_class": CLASSES, "gaussian": [1, 1], "tau_mean": [0.4, 0.5], "tau_sd": 0.1,
                          "width": 0.1, "c_mean": 0.1, "c_sd": 0.1, "n_trials": [4, 25]})
    fig = figures.plot_st1(gauss, d, notes)
    ticks = [ln for ax in fig.axes for ln in ax.lines if ln.get_marker() == "|"]
    assert len(ticks) == 2 and all(len(ln.get_xdata()) == 4 for ln in ticks)
    assert strip_note(class_densities(table.assign(dev_class="cmj"), ["tau_1_1"], classes=CLASSES)) is None
