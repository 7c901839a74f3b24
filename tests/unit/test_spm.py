"""Statistical parametric mapping of curves (actiondecomp.stats.spm).

Synthetic participants: smooth random curves (white noise through a Gaussian
filter of known width, so the field's smoothness is known) sampled on each
trial's own frames, with or without a planted class difference on a known
stretch of the jump.  The random-field thresholds of spm1d are checked against
the expected Euler characteristic of 1D t and F fields written out here
(Worsley et al. 1996, Hum Brain Mapp 4:58-73, Table 2; Friston et al. 1994).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import special, stats
from scipy.ndimage import gaussian_filter1d

from actiondecomp.conventions import JOINTS
from actiondecomp.pipeline import read_table, write_csv
from actiondecomp.stats.spm import (
    CLUSTER_COLUMNS,
    CURVE_COLUMNS,
    SPM_TEST_COLUMNS,
    STATISTIC_COLUMNS,
    participant_curves,
    posthoc_alpha,
    spm_analysis,
    spm_class_tests,
    time_normalise,
    trial_curves,
)
from actiondecomp.stats.spm_plot import plot_spm
from actiondecomp.stats.spm_report import spm_markdown

GRID = np.linspace(0.0, 1.0, 401)  # fine normalised time on which the synthetic curves live
SIGMA = 0.05  # SD of the smoothing kernel, fraction of the jump (FWHM 11.8 % of the jump)


def smooth_curves(rng, n, sd=1.0):
    """n smooth random curves (n, len(GRID)), pointwise SD ~ sd."""
    w = rng.standard_normal((n, GRID.size + 400))
    s = gaussian_filter1d(w, SIGMA * (GRID.size - 1), axis=1)[:, 200:-200]
    return sd * s / s.std()


def plateau(lo, hi, ramp=0.01):
    """1 on [lo, hi] (fractions of the jump), linear ramps of width ``ramp`` outside, 0 elsewhere."""
    return np.clip(np.minimum(GRID - (lo - ramp), (hi + ramp) - GRID) / ramp, 0.0, 1.0)


def make_trials(rng, design, effect=None, trial_sd=0.3, joints=JOINTS):
    """Trials of participants: design {class: [n_trials per participant]};
    effect {class: curve on GRID} added to that class.  Every trial has its own
    length T in 60..95 frames and all six joint columns carry the curve (plus an
    offset per joint, so the z_1 projection is defined)."""
    rows, angles = [], []
    for cls, counts in design.items():
        base = smooth_curves(rng, len(counts))
        for p, n in enumerate(counts):
            curve = base[p] + (effect[cls] if effect and cls in effect else 0.0)
            for t in range(n):
                T = int(rng.integers(60, 96))
                u = np.linspace(0, 1, T)
                y = np.interp(u, GRID, curve + trial_sd * smooth_curves(rng, 1)[0])
                Y = np.column_stack([y * (1 + 0.1 * j) + 10 * j for j in range(len(joints))])
                rows.append({"trial_id": f"{cls}_{p}_{t}", "participant": f"{cls}_{p}", "dev_class": cls})
                angles.append(Y)
    return pd.DataFrame(rows), angles


# ------------------------------------------------------------------ time normalisation

def test_time_normalise_keeps_the_ends_and_is_linear():
    y = np.column_stack([np.linspace(3.0, 7.0, 83), np.linspace(0.0, -1.0, 83) ** 2])
    out = time_normalise(y, 101)
    assert out.shape == (101, 2)
    assert np.allclose(out[:, 0], np.linspace(3.0, 7.0, 101))
    assert out[0, 1] == y[0, 1] and out[-1, 1] == y[-1, 1]
    assert np.allclose(time_normalise(np.arange(5.0), 9), np.arange(0, 4.5, 0.5))
    with pytest.raises(ValueError, match="n_points"):
        time_normalise(y, 1)
    with pytest.raises(ValueError, match="T >= 2"):
        time_normalise(np.ones((1, 6)))


def test_trial_curves_shapes_and_z1():
    rng = np.random.default_rng(1)
    _, angles = make_trials(rng, {"a": [2]})
    c = trial_curves(angles, 51)
    assert c.shape == (2, 51, 7)
    for i, Y in enumerate(angles):
        assert np.allclose(c[i, :, :6], time_normalise(Y, 51))
    # z_1 of the default preprocessing is unit-peak (sb1_peak scaling)
    assert np.allclose(np.abs(c[:, :, 6]).max(axis=1), 1.0, atol=0.05)
    with pytest.raises(ValueError, match="variables"):
        trial_curves(angles, variables=["l_hip", "elbow"])


# ------------------------------------------------------------------ known window, null

@pytest.mark.parametrize("window", [(0.40, 0.60), (0.75, 0.90)])
def test_cluster_covers_the_planted_window(window):
    rng = np.random.default_rng(11)
    design = {"adult": [3] * 12, "td_child": [3] * 12}
    trials, angles = make_trials(rng, design, effect={"adult": 3.0 * plateau(*window)})
    res = spm_analysis(trials, angles, ["adult", "td_child"], variables=["l_knee", "r_ankle"])
    assert res.ran and res.n_pairs == 1 and res.alpha_posthoc == pytest.approx(0.05)
    for joint in ("l_knee", "r_ankle"):
        for contrast in ("omnibus", "adult vs td_child"):
            cl = res.clusters[(res.clusters["joint"] == joint) & (res.clusters["contrast"] == contrast)]
            # the cluster over the window (the random curves may give a chance one elsewhere)
            over = cl[(cl["end"] > 100 * window[0]) & (cl["start"] < 100 * window[1])]
            assert len(over) == 1, (joint, contrast, cl)
            r = over.iloc[0]
            assert abs(r["start"] - 100 * window[0]) <= 3.0 and abs(r["end"] - 100 * window[1]) <= 3.0, r
            assert 100 * window[0] <= r["peak_at"] <= 100 * window[1]
            assert r["p"] < 0.05
        t = res.clusters[(res.clusters["joint"] == joint) & (res.clusters["contrast"] != "omnibus")]
        assert (t["direction"] == "adult > td_child").all() and (t["peak"] > 0).all()


def test_a_seeded_null_set_gives_no_cluster():
    rng = np.random.default_rng(2024)
    trials, angles = make_trials(rng, {"adult": [3] * 10, "td_child": [2] * 10, "dcd_child": [4] * 10})
    res = spm_analysis(trials, angles, ["adult", "td_child", "dcd_child"], variables=["l_hip"])
    assert res.ran and len(res.tests) == 4
    assert res.clusters.empty and not res.tests["reject"].any()
    assert (res.tests["p_max"] > res.tests["alpha"]).all()


def test_null_false_positive_rate_is_near_alpha():
    # 150 null sets of two classes, 10 participant curves each: the RFT threshold
    # should reject in about alpha of them (binomial 99.8 % band around 0.05)
    rng = np.random.default_rng(7)
    pct = np.linspace(0, 100, 101)
    hits = 0
    n_sets = 150
    for _ in range(n_sets):
        y = smooth_curves(rng, 20)
        curves = np.stack([np.interp(pct / 100, GRID, c) for c in y])[:, :, None]
        pc = _curves(curves, ["a"] * 10 + ["b"] * 10)
        res = spm_class_tests(pc, ["a", "b"])
        hits += bool(res.tests.loc[res.tests["contrast"] == "omnibus", "reject"].iloc[0])
    lo, hi = stats.binom.ppf([0.001, 0.999], n_sets, 0.05)
    assert lo <= hits <= hi, hits


def _curves(curves, classes):
    from actiondecomp.stats.spm import ParticipantCurves

    n = len(classes)
    return ParticipantCurves(curves, np.array([f"p{i}" for i in range(n)]), np.array(classes),
                             np.ones(n, int), ("l_hip",))


# ------------------------------------------------------------------ participants, not trials

def test_participant_with_20_trials_weighs_as_one_with_2():
    rng = np.random.default_rng(5)
    bump = 4.0 * plateau(0.3, 0.7)
    rows, angles = [], []
    # adults: one participant 20 trials at +bump, one 2 trials at -bump, one at 0;
    # TD children: three participants at 0.  Pooling trials would put the adult
    # mean at +0.82 bump; averaging participants first puts it at 0.
    for pid, cls, n, shift in (("a1", "adult", 20, 1.0), ("a2", "adult", 2, -1.0), ("a3", "adult", 5, 0.0),
                               ("t1", "td_child", 4, 0.0), ("t2", "td_child", 6, 0.0),
                               ("t3", "td_child", 3, 0.0)):
        for t in range(n):
            T = int(rng.integers(70, 90))
            y = np.interp(np.linspace(0, 1, T), GRID, shift * bump + 0.2 * smooth_curves(rng, 1)[0])
            rows.append({"participant": pid, "dev_class": cls})
            angles.append(np.column_stack([y + j for j in range(6)]))
    trials = pd.DataFrame(rows)
    pc = participant_curves(trials, angles, variables=["l_hip"])
    assert list(pc.participants) == ["a1", "a2", "a3", "t1", "t2", "t3"]
    assert list(pc.n_trials) == [20, 2, 5, 4, 6, 3]
    res = spm_class_tests(pc, ["adult", "td_child"])
    adult = res.curves[(res.curves["dev_class"] == "adult")].set_index("percent")
    pooled = np.mean([time_normalise(a[:, 0]) for a, c in zip(angles, trials["dev_class"]) if c == "adult"],
                     axis=0)
    assert pooled[50] > 2.5  # what pooling the trials would give mid-window
    assert abs(adult.loc[50.0, "mean"]) < 0.5
    assert adult["n_participants"].iloc[0] == 3 and adult["n_trials"].iloc[0] == 27
    # and the test sees participants: no difference in the window
    assert res.clusters.empty
    assert (res.tests["n_participants"] == 6).all()


def test_a_participant_in_two_classes_is_refused():
    rng = np.random.default_rng(0)
    trials, angles = make_trials(rng, {"adult": [2, 2], "td_child": [2, 2]})
    trials.loc[0, "dev_class"] = "td_child"
    with pytest.raises(ValueError, match="more than one class"):
        participant_curves(trials, angles)


# ------------------------------------------------------------------ spm1d against the formulas

def _ec_p_max(stat, u, df, resels):
    """P(max > u) of a 1D field from the expected Euler characteristic of its
    excursion set, E = rho_0(u) + R rho_1(u) (Worsley et al. 1996; R resels =
    length / FWHM), with the Poisson clumping step of SPM: P = 1 - exp(-E)."""
    if stat == "t":
        v = df[1]
        rho0 = stats.t.sf(u, v)
        rho1 = np.sqrt(4 * np.log(2)) / (2 * np.pi) * (1 + u ** 2 / v) ** (-(v - 1) / 2)
    else:
        k, v = df
        rho0 = stats.f.sf(u, k, v)
        rho1 = (np.sqrt(4 * np.log(2) / (2 * np.pi))
                * np.exp(special.gammaln((v + k - 1) / 2) - special.gammaln(v / 2) - special.gammaln(k / 2))
                * np.sqrt(2) * (k * u / v) ** ((k - 1) / 2) * (1 + k * u / v) ** (-(v + k - 2) / 2))
    return 1.0 - np.exp(-(rho0 + resels * rho1))


def test_statistics_thresholds_and_smoothness_match_the_formulas():
    rng = np.random.default_rng(3)
    pct = np.linspace(0, 100, 101)
    y = np.stack([np.interp(pct / 100, GRID, c) for c in smooth_curves(rng, 36)])
    y[:12, 40:60] += 0.8
    classes = ["a"] * 12 + ["b"] * 10 + ["c"] * 14
    pc = _curves(y[:, :, None], classes)
    res = spm_class_tests(pc, ["a", "b", "c"], alpha=0.05)
    stat = res.statistic.set_index(["contrast", "percent"])["value"]
    F = stats.f_oneway(y[:12], y[12:22], y[22:], axis=0).statistic
    assert np.allclose(stat.loc["omnibus"].to_numpy(), F, rtol=1e-8)
    t = stats.ttest_ind(y[:12], y[12:22], axis=0).statistic
    assert np.allclose(stat.loc["a vs b"].to_numpy(), t, rtol=1e-8)
    for r in res.tests.itertuples(index=False):
        resels = 100.0 / r.fwhm  # (n_points - 1) nodes / FWHM in nodes; fwhm is in % of 100
        assert r.resels == pytest.approx(resels, rel=1e-9)
        tail = r.alpha / 2 if r.statistic == "t" else r.alpha
        assert _ec_p_max(r.statistic, r.threshold, (r.df1, r.df2), resels) == pytest.approx(tail, rel=2e-3)
        # the true smoothness: a Gaussian kernel of SD sigma has FWHM sigma sqrt(8 ln 2)
        assert r.fwhm == pytest.approx(100 * SIGMA * np.sqrt(8 * np.log(2)), rel=0.25)
    assert res.alpha_posthoc == pytest.approx(1 - 0.95 ** (1 / 3))
    assert (res.tests.loc[res.tests["contrast"] != "omnibus", "alpha"] == res.alpha_posthoc).all()


def test_posthoc_alpha_keeps_the_family_level():
    for m in (1, 2, 3, 6):
        a = posthoc_alpha(0.05, m, "sidak")
        assert 1 - (1 - a) ** m == pytest.approx(0.05)
        assert posthoc_alpha(0.05, m, "bonferroni") == pytest.approx(0.05 / m)
    with pytest.raises(ValueError, match="correction"):
        posthoc_alpha(0.05, 3, "holm")
    with pytest.raises(ValueError, match="alpha"):
        posthoc_alpha(1.5, 3)


def test_cluster_p_family_agrees_with_the_pairwise_level():
    rng = np.random.default_rng(11)
    trials, angles = make_trials(rng, {"adult": [2] * 8, "td_child": [2] * 8, "dcd_child": [2] * 8},
                                 effect={"adult": 2.5 * plateau(0.2, 0.4), "dcd_child": -2.0 * plateau(0.6, 0.8)})
    for correction in ("sidak", "bonferroni"):
        res = spm_analysis(trials, angles, ["adult", "td_child", "dcd_child"], variables=["l_knee"],
                           correction=correction)
        pairs = res.clusters[res.clusters["contrast"] != "omnibus"]
        assert len(pairs) >= 2
        assert (pairs["alpha"] == res.alpha_posthoc).all()
        # a cluster significant at the pairwise level is significant after correction at alpha
        assert ((pairs["p"] < res.alpha_posthoc) == (pairs["p_family"] < res.alpha)).all()


@pytest.mark.parametrize("pinned", [slice(0, 24), slice(0, 12)], ids=["everyone", "one class"])
def test_points_without_variance_at_the_ends_are_left_out(pinned):
    rng = np.random.default_rng(11)
    pct = np.linspace(0, 100, 101)
    y = np.stack([np.interp(pct / 100, GRID, c) for c in smooth_curves(rng, 24)])
    y[:12] += 3.0 * np.interp(pct / 100, GRID, plateau(0.4, 0.6))
    y[pinned, :3] = 1.0  # these participants at the same value on the first three points
    res = spm_class_tests(_curves(y[:, :, None], ["a"] * 12 + ["b"] * 12), ["a", "b"])
    assert res.tests["note"].str.startswith("field 3-100 %").all()
    cl = res.clusters[res.clusters["contrast"] == "a vs b"].iloc[0]
    assert abs(cl["start"] - 40) <= 3 and abs(cl["end"] - 60) <= 3
    s = res.statistic[res.statistic["contrast"] == "omnibus"]
    assert s["value"].iloc[:3].isna().all() and s["value"].iloc[3:].notna().all()


# ------------------------------------------------------------------ design checks

def test_small_class_is_warned_about_and_a_single_participant_left_out():
    rng = np.random.default_rng(4)
    trials, angles = make_trials(rng, {"adult": [2] * 5, "td_child": [2] * 2, "dcd_child": [3]})
    res = spm_analysis(trials, angles, ["adult", "td_child", "dcd_child"], variables=["l_hip"])
    warn = [w for w in res.warnings if w.startswith("Warning")]
    assert any("td_child" in w and "2 participants" in w for w in warn)
    assert any("dcd_child" in w and "left out" in w for w in warn)
    assert not any("adult" in w for w in warn)
    assert res.ran and res.classes == ["adult", "td_child"]
    assert set(res.tests["contrast"]) == {"omnibus", "adult vs td_child"}
    md = spm_markdown(res)
    assert all(w in md for w in warn)


def test_one_class_is_not_run_and_says_why():
    rng = np.random.default_rng(4)
    trials, angles = make_trials(rng, {"adult": [2] * 5})
    res = spm_analysis(trials, angles, ["adult", "td_child"], variables=["l_hip", "z_1"])
    assert not res.ran and "not run" in res.status and "adult (5)" in res.status
    assert res.clusters.empty and res.statistic.empty
    assert list(res.tests.columns) == list(SPM_TEST_COLUMNS) and len(res.tests) == 2
    assert res.tests["note"].str.startswith("not run").all()
    assert set(res.curves["dev_class"]) == {"adult"}
    assert "SPM not run" in spm_markdown(res)
    fig = plot_spm(res.curves, res.statistic, res.clusters, res.tests)
    assert len(fig.axes) == 2 * 3


def test_tables_round_trip_and_draw(tmp_path):
    rng = np.random.default_rng(11)
    trials, angles = make_trials(rng, {"adult": [2] * 6, "td_child": [2] * 6, "dcd_child": [2] * 4},
                                 effect={"adult": 3.0 * plateau(0.8, 1.0)})
    res = spm_analysis(trials, angles, ["adult", "td_child", "dcd_child"])
    for name, cols in (("tests", SPM_TEST_COLUMNS), ("clusters", CLUSTER_COLUMNS),
                       ("statistic", STATISTIC_COLUMNS), ("curves", CURVE_COLUMNS)):
        df = getattr(res, name)
        assert list(df.columns) == list(cols)
        write_csv(df, tmp_path / f"{name}.csv")
    back = {n: read_table(tmp_path / f"{n}.csv") for n in ("curves", "statistic", "clusters", "tests")}
    fig = plot_spm(**back)
    assert len(fig.axes) == 7 * 3
    assert len(res.tests) == 7 * 4 and len(res.curves) == 7 * 3 * 101
    md = spm_markdown(res)
    assert "| L hip flexion | adult vs td_child |" in md and "Sidak over 3 pairs" in md


def test_omnibus_alone_matches_the_full_run():
    rng = np.random.default_rng(8)
    trials, angles = make_trials(rng, {"adult": [2] * 6, "td_child": [2] * 6, "dcd_child": [2] * 6},
                                 effect={"dcd_child": 3.0 * plateau(0.1, 0.3)})
    full = spm_analysis(trials, angles, ["adult", "td_child", "dcd_child"], variables=["l_ankle"])
    omni = spm_analysis(trials, angles, ["adult", "td_child", "dcd_child"], variables=["l_ankle"],
                        posthoc=False)
    assert list(omni.tests["contrast"]) == ["omnibus"] and len(full.tests) == 4
    pd.testing.assert_frame_equal(omni.tests, full.tests.iloc[:1])
    assert (omni.clusters["contrast"] == "omnibus").all()
    assert len(omni.clusters) == (full.clusters["contrast"] == "omnibus").sum() >= 1


def _spm_null_figure(variables=None):
    rng = np.random.default_rng(12)
    trials, angles = make_trials(rng, {"adult": [2] * 5, "td_child": [2] * 5, "dcd_child": [2] * 4})
    kw = {} if variables is None else {"variables": variables}
    res = spm_analysis(trials, angles, ["adult", "td_child", "dcd_child"], **kw)
    return res, plot_spm(res.curves, res.statistic, res.clusters, res.tests, jump_types=("countermovement",))


def test_spm_x_labels_stay_inside_the_figure_and_apart():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from actiondecomp.jumps import axis_text
    from actiondecomp.plotting import rc_params

    res, fig = _spm_null_figure()
    with __import__("matplotlib").rc_context(rc_params("paper")):
        FigureCanvasAgg(fig).draw()
        renderer = fig.canvas.get_renderer()
        labels = [ax.xaxis.label for ax in fig.axes if ax.xaxis.label.get_text()]
        boxes = [label.get_window_extent(renderer) for label in labels]
        sup = fig._supxlabel.get_window_extent(renderer)
    assert len(labels) == 7
    for i, a in enumerate(boxes):
        assert a.x0 >= fig.bbox.x0 and a.x1 <= fig.bbox.x1
        assert not any(a.overlaps(b) for b in boxes[i + 1:])
    # the events at 0 % and 100 % are said once, under the figure, within its width
    assert " ".join(fig.get_supxlabel().split()) == axis_text(("countermovement",))
    assert sup.x0 >= fig.bbox.x0 and sup.x1 <= fig.bbox.x1


def test_an_empty_spm_t_panel_says_why():
    res, fig = _spm_null_figure(variables=["l_knee"])
    assert res.clusters.empty  # a null cohort: no cluster anywhere
    ax_p = fig.axes[2]
    texts = [t.get_text() for t in ax_p.texts]
    pairs = res.tests[res.tests["contrast"] != "omnibus"]
    assert len(texts) == len(pairs) == 3
    for text, thr in zip(texts, pairs["threshold"]):
        assert text == f"no cluster: |t| < t* = {thr:.2f}"
    # a pair that did not run shows its note instead
    tests = res.tests.copy()
    tests.loc[tests.index[1], "note"] = "not run: a class without between-participant variance"
    fig2 = plot_spm(res.curves, res.statistic, res.clusters, tests)
    assert "not run: a class without between-participant variance" in [t.get_text() for t in fig2.axes[2].texts]
