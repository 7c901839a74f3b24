"""The quality-control page (actiondecomp.qc) and the run summary
(actiondecomp.pipeline.summary) on a small simulated cohort and its decomposition."""

from __future__ import annotations

import base64
import io

import numpy as np
import pandas as pd
import pytest

import actiondecomp as ad
from actiondecomp.bundle import write_bundle
from actiondecomp.pipeline.summary import run_summary, summary_markdown
from actiondecomp.qc import near_equal_alternative, qc_order, qc_page, trial_fit


@pytest.fixture(scope="module")
def cohort():
    bundle = ad.simulate_cohort(seed=3, effects="none",
                                design={"adult_female": [2, 5], "td_child_female": [2, 5]})
    decs = ad.decompose_many(bundle.angles, 3, 6, strategy="single", seed=0)
    return bundle, decs, ad.decomposition_table(bundle.trials, decs)


def test_the_reconstruction_from_the_table_is_the_decompositions(cohort):
    bundle, decs, table = cohort
    for i in (0, 5, len(decs) - 1):
        fit = trial_fit(bundle.angles[i], table.iloc[i])
        assert np.allclose(fit["reconstruction"], decs[i].reconstruction, atol=1e-6)
        assert np.allclose(fit["z1_fit"], decs[i].fits[0].fitted, atol=1e-8)


def test_the_page_has_one_panel_per_trial_grouped_and_worst_first(cohort):
    from PIL import Image

    bundle, decs, table = cohort
    table = table.assign(ambiguity_1=np.where(np.arange(len(table)) == 2, 1.001, np.inf))
    tid = str(table.loc[2, "trial_id"])
    alt_c = np.asarray(decs[2].c[0]) + 0.5
    page, index = qc_page(bundle.trials, bundle.angles, table, order=["td_child_female", "adult_female"],
                          alternatives={tid: (decs[2].tau[0], alt_c)})
    assert page.count("<figure") == len(table) == len(index)
    assert list(dict.fromkeys(index["population"])) == ["td_child_female", "adult_female"]
    for _, sub in index.groupby("population"):
        assert np.all(np.diff(sub["r2_trial"].to_numpy(float)) >= 0)
    assert list(index.loc[index["ambiguous"], "trial_id"]) == [tid]
    assert "alternative not recorded" not in page
    first = page.split("data:image/png;base64,", 1)[1].split('"', 1)[0]
    img = Image.open(io.BytesIO(base64.b64decode(first)))
    assert img.size == (330, 198)
    page2, _ = qc_page(bundle.trials, bundle.angles, table)
    assert "ambiguous ST-1 fit: alternative not recorded" in page2


def test_the_page_drawn_in_two_processes_is_the_same_byte_for_byte(cohort):
    bundle, decs, table = cohort
    table = table.assign(ambiguity_1=np.where(np.arange(len(table)) == 3, 1.001, np.inf))
    tid = str(table.loc[3, "trial_id"])
    kwargs = dict(order=["adult_female", "td_child_female"], alternatives={tid: (decs[3].tau[0], decs[3].c[0])})
    one, index_one = qc_page(bundle.trials, bundle.angles, table, **kwargs)
    two, index_two = qc_page(bundle.trials, bundle.angles, table, processes=2, **kwargs)
    assert two == one
    pd.testing.assert_frame_equal(index_two, index_one)
    # each panel is its own trial's: the panels are not all alike
    pngs = [chunk.split('"', 1)[0] for chunk in two.split("data:image/png;base64,")[1:]]
    assert len(pngs) == len(table) and len(set(pngs)) == len(pngs)


def test_a_panel_drawn_after_others_is_the_panel_drawn_alone(cohort):
    # the page draws every panel on one reused figure (qc._Thumbnail): nothing of a
    # panel drawn before (lines, the cut's span, bars, limits, titles) may remain
    from actiondecomp.importer.segment import knee_flexion_curve
    from actiondecomp.qc import _Thumbnail, qc_panel_png

    bundle, decs, table = cohort
    fits = [trial_fit(bundle.angles[i], table.iloc[i]) for i in range(3)]
    Y0 = bundle.angles[0]
    rich = dict(source_knee=knee_flexion_curve(np.vstack([Y0, 3 * Y0[::-1]])), cut=(4, len(Y0) - 3),
                edges=(True, False), title="with everything",
                alternative={"fitted": 2 * fits[0]["z1_fit"], "c": -np.asarray(fits[0]["c1"])})
    panels = [(Y0, fits[0], rich), (bundle.angles[1], fits[1], dict(title="plain")),
              (10 * bundle.angles[2], fits[2], dict(title="scaled", alternative={
                  "fitted": -fits[2]["z1_fit"], "c": np.asarray(fits[2]["c1"]) + 0.5}))]
    thumbnail = _Thumbnail()
    reused = [thumbnail.png(Y, fit, **kw) for Y, fit, kw in panels]
    assert reused == [qc_panel_png(Y, fit, **kw) for Y, fit, kw in panels]
    assert len(set(reused)) == 3


def test_near_equal_alternative_picks_the_lowest_distinct_minimum():
    tau = np.array([[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]])
    c = np.array([[0.5, 0.5], [0.1, 0.9], [-0.5, 0.5]])
    got = near_equal_alternative(tau, c, np.array([1.0, 1.004, 1.002]), c[0])
    assert np.array_equal(got[0], tau[2]) and np.array_equal(got[1], c[2])
    assert near_equal_alternative(tau[:1], c[:1], np.array([1.0]), c[0]) is None
    order = qc_order(pd.DataFrame({"trial_id": list("abcd"), "population": ["y", "x", "y", "x"],
                                   "r2_trial": [0.9, 0.8, 0.7, 0.95]}), ["x"])
    assert list(order["trial_id"]) == ["b", "d", "c", "a"]


def test_the_run_summary_gathers_the_results_folder(cohort, tmp_path):
    bundle, decs, table = cohort
    res = tmp_path / "results" / "study"
    meta = {"manifest": "data/trials.csv", "edge_cut_trials": [str(bundle.trials.loc[0, "trial_id"])],
            "jump_type_warnings": {str(bundle.trials.loc[1, "trial_id"]): "drop"},
            "trials": {str(bundle.trials.loc[0, "trial_id"]): {"cut": {"end_edge": True}, "source": "a.mot",
                                                               "jump_type": "countermovement", "notes": []},
                       str(bundle.trials.loc[1, "trial_id"]): {"cut": {}, "source": "b.mot",
                                                               "jump_type": "countermovement", "notes": []}}}
    bundle.meta = meta
    write_bundle(bundle, res / "ingest" / "bundle")
    (res / "stats").mkdir(parents=True)
    (res / "stats" / "tests.md").write_text("# x\n\nWarning: adult has 2 participants (fewer than 3).\n")
    params = tmp_path / "params.csv"
    table.assign(ambiguity_1=[1.0] + [np.inf] * (len(table) - 1)).to_csv(params, index=False)
    s = run_summary(res, {"order": ["adult_female"], "classes": {"adult_female": "adult"}}, table=params)
    md = summary_markdown(s)
    assert f"{len(table)} trials of" in md
    assert f"Warning: trial {bundle.trials.loc[0, 'trial_id']} cut at the recording's end" in md
    assert "fits a drop jump better" in md
    n_td = int((bundle.trials["population"] == "td_child_female").sum())
    assert f"Warning: {n_td} trials of populations ['td_child_female'] are left out" in md
    n_ad = len(table) - n_td
    ambiguous = 1 if table.loc[0, "population"] == "adult_female" else 0
    assert f"{ambiguous} of {n_ad} ST-1 fits ambiguous" in md
    assert "Warning: adult has 2 participants (fewer than 3). [tests.md]" in md
    assert "(spm.md not written: spm.md missing)" in md
    assert s.n_warnings == md.count("- Warning")
