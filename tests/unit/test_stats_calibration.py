import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure
from statsmodels.stats.proportion import proportion_confint

from actiondecomp.stats.calibration import (
    BATCH_COLUMNS,
    OMNIBUS_TESTS,
    SUMMARY_COLUMNS,
    calibration_batch,
    components_needed,
    summarise_calibration,
)
from actiondecomp.seeds import batch_seeds, calibration_jobs
from actiondecomp.plotting import save_figure
from actiondecomp.stats.calibration_plot import plot_calibration
from actiondecomp.stats.synthetic import synthetic_table


def _synthetic(seed, mode):
    return synthetic_table(seed, "none" if mode == "null" else "default", participant_sd=0.2)


@pytest.fixture(scope="module")
def batches():
    null = calibration_batch(range(6), "null", table_fn=_synthetic, parameters=["c_1_6"])
    eff = calibration_batch(range(6), "effect", table_fn=_synthetic, parameters=["c_1_6"])
    return null, eff


def test_batch_table(batches):
    null, eff = batches
    assert tuple(null.columns) == BATCH_COLUMNS
    assert set(null["seed"]) == set(range(6)) and (null["mode"] == "null").all()
    assert (eff["mode"] == "effect").all()
    omni = null[null["contrast"] == "omnibus"]
    assert set(omni["test"]) == set(OMNIBUS_TESTS)
    assert len(omni) == 6 * len(OMNIBUS_TESTS)
    assert not (null["test"] == "bootstrap_participants").any()


def test_summary_columns_and_values(batches):
    null, eff = batches
    s = summarise_calibration(null, eff, alpha=0.05)
    assert tuple(s.columns[:7]) == ("test", "parameter", "subset", "alpha", "fpr", "power", "n_cohorts")
    assert tuple(s.columns) == SUMMARY_COLUMNS
    assert list(s["test"]) == list(OMNIBUS_TESTS)
    assert (s["n_cohorts"] == 6).all() and (s["n_cohorts_effect"] == 6).all()
    # The planted c_1_6 effect (adult -0.2, TD +0.2) is large for 37 participants.
    assert (s.set_index("test").loc[["mixedlm_wald", "kruskal_wallis_participants"], "power"] >= 5 / 6).all()


def test_summary_counts_by_hand():
    def fake(mode, ps):
        return pd.DataFrame({"seed": range(len(ps)), "mode": mode, "parameter": "c_1_2",
                             "test": "mixedlm_wald", "contrast": "omnibus", "p": ps})
    null = fake("null", [0.01, 0.2, 0.5, 0.04, np.nan, 0.9, 0.06, 0.049999])
    eff = fake("effect", [0.001, 0.3])
    s = summarise_calibration(null, eff, alpha=0.05).iloc[0]
    assert s["n_cohorts"] == 7 and s["fpr"] == pytest.approx(3 / 7)
    assert s["power"] == 0.5 and s["n_cohorts_effect"] == 2
    lo, hi = proportion_confint(3, 7, method="wilson")
    assert (s["fpr_ci_low"], s["fpr_ci_high"]) == pytest.approx((lo, hi))


def test_failed_cohort_is_recorded_not_fatal():
    def flaky(seed, mode):
        if seed == 1:
            raise RuntimeError("decomposition exploded")
        return _synthetic(seed, mode)

    out = calibration_batch([0, 1, 2], "null", table_fn=flaky, parameters=["c_1_2"], lrt=False)
    err = out[out["test"] == "error"]
    assert list(err["seed"]) == [1] and "decomposition exploded" in err["error"].iloc[0]
    s = summarise_calibration(out, out, alpha=0.05)
    assert (s["n_cohorts"] == 2).all()
    with pytest.raises(ValueError):
        calibration_batch([0], "sideways", table_fn=flaky)


def test_batch_reports_the_unambiguous_subset():
    def with_ambiguity(seed, mode):
        effects = "none" if mode == "null" else "default"
        return synthetic_table(seed, effects, participant_sd=0.2, ambiguous_fraction=0.3)

    null = calibration_batch(range(3), "null", table_fn=with_ambiguity, parameters=["c_1_2"],
                             lrt_permutations=49)
    eff = calibration_batch(range(3), "effect", table_fn=with_ambiguity, parameters=["c_1_2"],
                            lrt_permutations=49)
    assert tuple(null.columns) == BATCH_COLUMNS
    omni = null[null["contrast"] == "omnibus"]
    assert omni.groupby("subset").size().to_dict() == {"all": 3 * len(OMNIBUS_TESTS),
                                                       "unambiguous": 3 * len(OMNIBUS_TESTS)}
    kept = [int((with_ambiguity(s, "null")["ambiguity_1"] >= 1.01).sum()) for s in range(3)]
    wald = omni[(omni["subset"] == "unambiguous") & (omni["test"] == "mixedlm_wald")]
    assert list(wald["n_trials"]) == kept
    s = summarise_calibration(null, eff)
    assert set(zip(s["test"], s["subset"])) == {(t, sub) for t in OMNIBUS_TESTS for sub in ("all", "unambiguous")}
    assert (s["n_cohorts"] == 3).all()
    assert list(s["subset"][:2]) == ["all", "unambiguous"]
    # without the ambiguity column the subset is recorded as not run, never counted
    plain = calibration_batch([0], "null", table_fn=_synthetic, parameters=["c_1_2"], lrt=False)
    assert list(plain.loc[plain["subset"] == "unambiguous", "test"]) == ["not_run"]
    assert set(summarise_calibration(plain, plain)["subset"]) == {"all"}


def test_calibration_jobs_split_null_and_effect_seeds():
    jobs = calibration_jobs(10, 3, 4, start=5)
    assert len(jobs) == 4
    assert [j["null"] for j in jobs] == [[5, 6, 7], [8, 9, 10], [11, 12], [13, 14]]
    assert [j["effect"] for j in jobs] == [[5], [6], [7], []]
    assert calibration_jobs(1000, 200, 8)[7] == {"null": list(range(875, 1000)), "effect": list(range(175, 200))}


def test_batch_seeds_and_components():
    assert batch_seeds(10, 3) == [[0, 1, 2, 3], [4, 5, 6], [7, 8, 9]]
    assert batch_seeds(2, 5, start=100) == [[100], [101]]
    assert batch_seeds(1, 1, start=7) == [[7]]
    assert components_needed(["c_1_2", "c_1_6"]) == 1
    assert components_needed(["tau_1_3", "sb_2_l_hip", "evr_3"]) == 3


@pytest.mark.parametrize("n_cohorts, n_batches", [(0, 4), (10, 0), (-1, 1)])
def test_batch_seeds_refuses_no_cohorts_or_no_batches(n_cohorts, n_batches):
    with pytest.raises(ValueError, match=r"n_cohorts >= 1 and n_batches >= 1") as err:
        batch_seeds(n_cohorts, n_batches)
    message = str(err.value)
    assert "\n" not in message and f"got {n_cohorts} and {n_batches}" in message


def _save(fig, path):
    save_figure(fig, path, style="calibration")
    return path.read_bytes()


def test_plot_is_a_figure_and_byte_stable(batches, tmp_path):
    s = summarise_calibration(*batches, alpha=0.05)
    fig = plot_calibration(s)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()][0] == "Mixed model\nWald F"
    a = _save(fig, tmp_path / "a.png")
    b = _save(plot_calibration(s), tmp_path / "b.png")
    assert a[:8] == b"\x89PNG\r\n\x1a\n"
    assert a == b
    assert b"Software" not in a
    sa = _save(plot_calibration(s), tmp_path / "a.svg")
    sb = _save(plot_calibration(s), tmp_path / "b.svg")
    assert sa == sb and b"<dc:date>" not in sa
    # Only the six required columns: the CIs are recomputed.
    assert isinstance(plot_calibration(s[list(SUMMARY_COLUMNS[:7])]), Figure)


def test_simulated_cohort_end_to_end():
    pytest.importorskip("actiondecomp.simulate")
    pytest.importorskip("actiondecomp.decompose")
    from actiondecomp.simulate import SimulationConfig
    from actiondecomp.stats.calibration import simulated_table

    design = {"adult_female": (2, 6), "td_child_male": (2, 6), "dcd_child": (2, 6)}
    cfg = SimulationConfig(design=design)
    one = simulated_table(4, "null", config=cfg, n_components=1)
    three = simulated_table(4, "null", config=cfg, n_components=3)
    assert len(one) == 18 and set(one["dev_class"]) == {"adult", "td_child", "dcd_child"}
    cols = [f"c_1_{j}" for j in range(1, 7)] + [f"tau_1_{j}" for j in range(1, 7)]
    # Keeping one component must not change ST-1 (the calibration relies on it).
    np.testing.assert_allclose(one[cols].to_numpy(), three[cols].to_numpy(), atol=1e-5)
    out = calibration_batch([4], "null", config=cfg)
    assert (out["test"] != "error").all()
    assert np.isfinite(out.loc[out["contrast"] == "omnibus", "p"]).all()


def test_an_unknown_search_is_refused():
    from actiondecomp.stats.calibration import search_options

    with pytest.raises(ValueError, match="search must be one of 'study', 'light', got 'quick'"):
        search_options("quick")


def test_command_line_writes_summary_and_figure(tmp_path):
    from actiondecomp.cli import main

    csv, fig = tmp_path / "out" / "calibration.csv", tmp_path / "fig" / "calibration.png"
    assert main(["calibration", "--n-cohorts", "2", "--source", "synthetic", "--no-lrt", "--csv", str(csv),
                 "--figure", str(fig)]) == 0
    summary = pd.read_csv(csv)
    assert tuple(summary.columns) == SUMMARY_COLUMNS
    assert set(summary["test"]) == set(OMNIBUS_TESTS) - {"mixedlm_lrt", "naive_lrt_chi2"}
    assert (summary["n_cohorts"] == 2).all()
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
