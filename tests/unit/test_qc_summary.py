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
from actiondecomp.gaussians.state import CohortState
from actiondecomp.qc import alternative_fits, near_equal_alternative, qc_order, qc_page, trial_fit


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
    # drawn full size (its text legible when a click opens it), shown as a thumbnail
    assert img.size == (1100, 360)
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


def test_the_alternative_drawn_is_the_minimum_that_set_the_ambiguity_flag(cohort):
    """alternative_fits reads the decomposition's state: for every ST-1 fit with a
    distinct recorded minimum, the one whose residual over the fit's is its ambiguity."""
    bundle, _, _ = cohort
    decs = ad.decompose_many(bundle.angles, 3, 6, n_random_starts=8, n_perturb=0, swap_rounds=0, cohort_rounds=0)
    table = ad.decomposition_table(bundle.trials, decs)
    state = CohortState.from_fits(decs)
    # every fit with a distinct minimum counts as ambiguous here
    alternatives = alternative_fits(bundle.trials, state, table, ambiguity_threshold=np.inf)
    finite = [str(t) for t, d in zip(bundle.trials["trial_id"], decs) if np.isfinite(d.ambiguity[0])]
    assert finite and sorted(alternatives) == sorted(finite)
    for tid, d in zip(bundle.trials["trial_id"].astype(str), decs):
        if tid not in alternatives:
            continue
        f = d.fits[0]
        tau, c = alternatives[tid]
        i = [k for k in range(len(f.minima_tau)) if np.array_equal(f.minima_tau[k], tau)]
        assert len(i) == 1 and np.array_equal(f.minima_c[i[0]], c) and np.abs(c - f.c).max() > 0.3
        assert f.minima_residual[i[0]] / f.residual_norm == pytest.approx(f.ambiguity, rel=1e-9)
    # a table without the flag (the cohort estimator's) has none; a state of other trials is refused
    assert alternative_fits(bundle.trials, state, table.drop(columns=["ambiguity_1"])) == {}
    with pytest.raises(ValueError, match="ST-1 fits of 9 trials"):
        alternative_fits(bundle.trials, state[3:], table)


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


# ------------------------------------------------ the QC page as a person reads it

@pytest.fixture(scope="module")
def small_page(cohort):
    """The page of the cohort's first four trials, one of them with hostile names and a
    long import warning: (page, index, the hostile trial's id, the warning)."""
    bundle, decs, table = cohort
    trials = bundle.trials.iloc[:4].copy()
    hostile = '<script>alert("x")</script>$\\frac$'
    warning = ("trial cut at the recording's end: the rebound-landing peak lies at or beyond the last frame "
               "of the recording, so the cut ends at the recording's edge (jump_type given or the default): "
               "the trial may lack part of the jump")
    trials.loc[trials.index[0], ["trial_id", "participant"]] = [hostile, "P<1>&2"]
    trials = trials.assign(notes=[warning, "", "", ""])
    tab = table.iloc[:4].copy()
    tab.loc[tab.index[0], ["trial_id", "participant"]] = [hostile, "P<1>&2"]
    page, index = qc_page(trials, bundle.angles[:4], tab, title="QC <b>study</b>")
    return page, index, hostile, warning


def test_every_panel_opens_full_size_on_a_click(small_page):
    import re

    page, index, _, _ = small_page
    ids = re.findall(r'<figure id="(p\d+)"', page)
    assert len(ids) == len(index) == 4 and len(set(ids)) == 4
    for pid in ids:
        # the thumbnail links to its own panel, which the :target style shows full size
        assert f'<a href="#{pid}" title="enlarge"><img' in page
    assert "figure:target{position:fixed" in page and "figure:target img{width:auto;max-width:100%" in page
    assert "<script" not in page.lower().replace("&lt;script", "")  # no script of its own either


def test_the_page_has_a_legend_of_the_joint_colours_and_line_styles(small_page):
    from actiondecomp.conventions import JOINT_SHORT, JOINTS
    from actiondecomp.qc import _JOINT_COLORS

    page = small_page[0]
    legend = page.split('<div class="legend">', 1)[1].split('<p>', 1)[0]
    for joint, colour in zip(JOINTS, _JOINT_COLORS):
        assert f'border-top-color:{colour};border-top-style:solid"></i>{JOINT_SHORT[joint]}' in legend
    for line in ("reconstruction", "ST-1 fit", "near-equal alternative", "cut at the recording&#x27;s edge"):
        assert line in legend


def test_warnings_are_captioned_whole(small_page):
    import html

    page, index, _, warning = small_page
    assert html.escape(warning) in page and len(warning) > 140
    assert index.loc[index["warnings"] != "", "warnings"].tolist() == [warning]


def test_names_reach_the_page_escaped_and_the_panel_as_plain_text(small_page, cohort):
    import html

    page, index, hostile, _ = small_page
    assert hostile not in page and "<b>study</b>" not in page and "P<1>" not in page
    assert html.escape(hostile) in page and "P&lt;1&gt;&amp;2" in page and "QC &lt;b&gt;study&lt;/b&gt;" in page
    # a "$" pair in a trial id is not mathtext: the panel draws (an unbalanced \frac would raise)
    bundle, _, table = cohort
    from actiondecomp.qc import qc_panel_png

    png = qc_panel_png(bundle.angles[0], trial_fit(bundle.angles[0], table.iloc[0]), title=hostile)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_summary_names_its_setting_and_reads_its_files(cohort, tmp_path):
    bundle, _, table = cohort
    res = tmp_path / "results" / "study"
    write_bundle(bundle, res / "ingest" / "bundle")
    (res / "stats" / "k3_N8").mkdir(parents=True)
    (res / "stats" / "k3_N8" / "tests.md").write_text("Warning: from the N = 8 tests.\n")
    (res / "stats" / "tests.md").write_text("Warning: not this setting's.\n")
    s = run_summary(res, table=None, setting=(3, 8))
    md = summary_markdown(s)
    assert md.startswith("# Run summary: study, k3_N8\n")
    assert "- k3_N8: k = 3 spatial basis vectors, N = 8 Gaussians per ST representation" in md
    assert "Warning: from the N = 8 tests. [tests.md]" in md and "not this setting's" not in md


def test_the_report_landing_page_shows_names_as_text(cohort, tmp_path):
    import jinja2
    from docutils.core import publish_parts

    from actiondecomp.pipeline.summary import summary_rst

    bundle, _, _ = cohort
    hostile = "{{ 7 * 7 }}_<script>x</script> `a`_ *b*"
    bundle.trials["population"] = bundle.trials["population"].where(bundle.trials.index > 0, hostile)
    res = tmp_path / "results" / "study"
    write_bundle(bundle, res / "ingest" / "bundle")
    s = run_summary(res, table=None, setting=(3, 6))
    text = summary_rst(s, "About: {{ snakemake.config['dataset'] }}")
    # the report renders captions as Jinja templates, then as reStructuredText
    rendered = jinja2.Environment().from_string(text).render(snakemake={"config": {"dataset": "study"}})
    body = publish_parts(rendered, writer="html")["html_body"]
    assert "Run summary: study, k3_N6" in body and "About: study" in body
    assert "{{ 7 * 7 }}_&lt;script&gt;x&lt;/script&gt; `a`_ *b*" in body
    assert "<script>" not in body and "49" not in body and "problematic" not in body
