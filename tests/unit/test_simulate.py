"""The cohort simulator: design, determinism, null mode, shape, physiology, variability."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.interpolate import PchipInterpolator

from actiondecomp.bundle import TRIAL_COLUMNS, read_bundle, write_bundle
from actiondecomp.conventions import JOINTS, POPULATION_CLASS, POPULATIONS
from actiondecomp.simulate import (
    PAPER_DESIGN,
    REFERENCE_CURVES,
    REFERENCE_FRACTIONS,
    SimulationConfig,
    simulate_cohort,
    simulate_trial_curves,
    truth_keyframes,
)

L_KNEE, R_KNEE, L_ANKLE, R_ANKLE = (JOINTS.index(j) for j in ("l_knee", "r_knee", "l_ankle", "r_ankle"))
LEGS = (("l", L_KNEE, L_ANKLE), ("r", R_KNEE, R_ANKLE))
# Many trials per participant so that within-participant SDs are estimated to
# a few percent (the paper-sized cohort gives ~10% standard errors).
BIG = {p: (12, 240) for p in POPULATIONS}


@pytest.fixture(scope="module")
def cohort():
    return simulate_cohort()


@pytest.fixture(scope="module")
def big():
    return simulate_cohort(design=BIG)


@pytest.fixture(scope="module")
def big_null():
    return simulate_cohort(design=BIG, effects="none")


def landing_peak_knee(bundle) -> np.ndarray:
    """Knee flexion at the final peak (last frame), both legs averaged (n,) deg."""
    return np.array([a[-1, [L_KNEE, R_KNEE]].mean() for a in bundle.angles])


def within_participant_sd(bundle, values: np.ndarray) -> pd.Series:
    """Pooled within-participant SD of ``values`` per developmental class."""
    df = bundle.trials.assign(x=values)
    var = df.groupby(["dev_class", "participant"])["x"].var(ddof=1)
    return var.groupby("dev_class").mean() ** 0.5


# --- design -----------------------------------------------------------------

def test_default_design_matches_paper(cohort):
    t = cohort.trials
    assert list(t.columns[: len(TRIAL_COLUMNS)]) == list(TRIAL_COLUMNS)
    assert len(cohort) == len(t) == 343 and t["participant"].nunique() == 37
    for pop, (n_p, n_t) in PAPER_DESIGN.items():
        sub = t[t["population"] == pop]
        assert len(sub) == n_t, pop
        assert sub["participant"].nunique() == n_p, pop
    per_participant = t.groupby("participant").size()
    assert per_participant.min() >= 1 and per_participant.nunique() > 1  # varies around the mean
    assert t["dev_class"].tolist() == [POPULATION_CLASS[p] for p in t["population"]]
    assert (t["frame_rate"] == 100.0).all() and (t["source"] == "simulated").all() and (t["notes"] == "").all()
    assert t["n_frames"].tolist() == [len(a) for a in cohort.angles]
    assert t["trial_id"].str.fullmatch(r"[a-z_]+_p\d{2}_t\d{2}").all()
    assert (t["trial_id"].str.rsplit("_", n=1).str[0] == t["participant"]).all()
    assert (t["participant"].str.rsplit("_", n=1).str[0] == t["population"]).all()
    assert t.loc[t.population.str.endswith("female"), "sex"].eq("F").all()
    assert t.loc[t.population.str.endswith("_male"), "sex"].eq("M").all()
    dcd = t[t.population == "dcd_child"].groupby("participant")["sex"].agg(["nunique", "first"])
    assert (dcd["nunique"] == 1).all() and set(dcd["first"]) <= {"M", "F"}
    adults = t["dev_class"] == "adult"
    assert t.loc[adults, "age"].between(20, 24).all()
    assert t.loc[~adults, "age"].between(6, 14).all()
    assert (t.groupby("participant")["age"].nunique() == 1).all()


def test_custom_design_counts():
    design = {"adult_male": (2, 7), "dcd_child": (3, 3), "td_child_female": (4, 25)}
    b = simulate_cohort(seed=3, design=design)
    t = b.trials
    assert set(t["population"]) == set(design)
    for pop, (n_p, n_t) in design.items():
        sub = t[t["population"] == pop]
        assert len(sub) == n_t and sub["participant"].nunique() == n_p
    assert (t.groupby("participant").size() >= 1).all()
    assert len(b.truth) == len(t) and (b.truth["trial_id"] == t["trial_id"]).all()


def test_config_validation():
    with pytest.raises(ValueError, match="bogus"):
        SimulationConfig.from_dict({"seed": 1, "bogus": 2})
    with pytest.raises(ValueError, match="bogus"):
        simulate_cohort(bogus=1)
    with pytest.raises(ValueError, match="effects"):
        SimulationConfig.from_dict({"effects": "some"})
    with pytest.raises(ValueError, match="martian"):
        SimulationConfig.from_dict({"design": {"martian": [1, 2]}})
    with pytest.raises(ValueError, match="adult_male"):
        SimulationConfig.from_dict({"design": {"adult_male": [5, 3]}})
    cfg = SimulationConfig.from_dict({"seed": 5, "design": {"adult_male": [2, 4]}, "child_age_range": [7, 9]})
    assert cfg.design == {"adult_male": (2, 4)} and cfg.child_age_range == (7.0, 9.0)
    assert SimulationConfig.from_dict(cfg.to_dict()) == cfg
    assert SimulationConfig.from_dict({}) == SimulationConfig()


# --- determinism ------------------------------------------------------------

def test_same_seed_same_bytes_other_seed_differs(tmp_path):
    design = {"adult_female": (2, 9), "dcd_child": (2, 8)}
    a = write_bundle(simulate_cohort(seed=11, design=design), tmp_path / "a")
    b = write_bundle(simulate_cohort(SimulationConfig(seed=11, design=design)), tmp_path / "b")
    c = write_bundle(simulate_cohort(seed=12, design=design), tmp_path / "c")
    names = sorted(p.name for p in a.iterdir())
    assert names == ["angles.csv", "angles.index.csv", "bundle.json", "trials.csv", "truth.csv"]
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert (a / "angles.csv").read_bytes() != (c / "angles.csv").read_bytes()
    assert (a / "truth.csv").read_bytes() != (c / "truth.csv").read_bytes()


def test_chunking_does_not_change_result(cohort):
    small = simulate_cohort(chunk=7)
    assert all(np.array_equal(x, y) for x, y in zip(cohort.angles, small.angles))
    pd.testing.assert_frame_equal(cohort.truth, small.truth)


def test_other_populations_unaffected_by_one_population_design(cohort):
    design = dict(PAPER_DESIGN, adult_male=(8, 30))
    other = simulate_cohort(design=design)
    for pop in POPULATIONS:
        if pop == "adult_male":
            continue
        i = np.flatnonzero(cohort.trials["population"] == pop)
        j = np.flatnonzero(other.trials["population"] == pop)
        assert len(i) == len(j)
        assert all(np.array_equal(cohort.angles[a], other.angles[b]) for a, b in zip(i, j)), pop


def test_bundle_round_trip(cohort, tmp_path):
    back = read_bundle(write_bundle(cohort, tmp_path / "sim"))
    pd.testing.assert_frame_equal(back.trials[list(TRIAL_COLUMNS)].drop(columns="notes"),
                                  cohort.trials[list(TRIAL_COLUMNS)].drop(columns="notes"), check_dtype=False)
    assert all(np.allclose(x, y, atol=1e-6) for x, y in zip(back.angles, cohort.angles))
    assert back.truth is not None and list(back.truth["trial_id"]) == list(cohort.trials["trial_id"])
    assert back.meta["producer"] == "actiondecomp.simulate"
    assert SimulationConfig.from_dict(back.meta["simulation"]) == SimulationConfig()


# --- ground truth -----------------------------------------------------------

POP_COLUMNS = ["pop_duration_s", "pop_trial_sd_scale", "pop_landing_hip_deg", "pop_landing_knee_deg",
               "pop_propulsion_shift", "pop_propulsion_sd", "pop_seq_lag", "pop_seq_lag_sd"]


def test_null_mode_has_one_population_distribution():
    b = simulate_cohort(effects="none")
    truth = b.truth
    for col in POP_COLUMNS:
        assert truth[col].nunique() == 1, col
    assert (truth.filter(like="effect_").to_numpy() == 0).all()
    assert (truth["effects"] == "none").all()
    # Participant random effects remain.
    assert truth.groupby("participant")["part_offset_knee_deg"].first().std() > 1.0


def test_default_mode_has_documented_differences(cohort):
    cfg = SimulationConfig()
    pop = cohort.truth.groupby("population")[POP_COLUMNS + list(cohort.truth.filter(like="effect_"))].first()
    for p in POPULATIONS:
        cls = POPULATION_CLASS[p]
        child = cls != "adult"
        assert pop.loc[p, "pop_trial_sd_scale"] == (cfg.child_trial_sd_scale if child else 1.0)
        assert pop.loc[p, "pop_landing_knee_deg"] == (0.0 if child else cfg.adult_landing_knee_deg)
        assert pop.loc[p, "pop_landing_hip_deg"] == (0.0 if child else cfg.adult_landing_hip_deg)
        assert pop.loc[p, "effect_child_variability"] == child
        assert pop.loc[p, "effect_adult_landing"] == (not child)
        dcd = cls == "dcd_child"
        assert pop.loc[p, "pop_propulsion_shift"] == (cfg.dcd_propulsion_shift if dcd else 0.0)
        assert pop.loc[p, "pop_seq_lag"] == pytest.approx(cfg.seq_lag * (cfg.dcd_seq_lag_scale if dcd else 1.0))
        assert pop.loc[p, "effect_dcd_propulsion"] == dcd == pop.loc[p, "effect_dcd_sequencing"]
    assert pop.loc["dcd_child", "pop_propulsion_sd"] >= 3 * pop.loc["adult_male", "pop_propulsion_sd"]


def test_truth_regenerates_the_curves(cohort):
    t, v = truth_keyframes(cohort.truth)
    resid = []
    for i, a in enumerate(cohort.angles):
        clean = simulate_trial_curves(t[i : i + 1], v[i : i + 1], np.arange(len(a)))[0]
        resid.append(a - clean)
    resid = np.concatenate(resid)
    assert 0.4 < resid.std() < 0.6  # the measurement noise, ~0.5 deg
    assert np.abs(resid).max() < 3.0
    quiet = simulate_cohort(noise_sd_deg=0.0, design={"adult_female": (2, 5)})
    tq, vq = truth_keyframes(quiet.truth)
    for i, a in enumerate(quiet.angles):
        clean = simulate_trial_curves(tq[i : i + 1], vq[i : i + 1], np.arange(len(a)))[0]
        np.testing.assert_allclose(a, clean, atol=1e-9)


def test_interpolation_is_scipy_pchip():
    rng = np.random.default_rng(0)
    x = np.sort(rng.uniform(-10, 90, (4, 6, 12)), axis=-1)
    y = rng.normal(0, 30, (4, 6, 12))
    y[0, 0, 3:6] = 5.0  # flat stretch and repeated values
    q = np.linspace(-20.0, 100.0, 97)  # beyond the knots: end values are held
    out = simulate_trial_curves(x, y, q)
    for i in range(4):
        for c in range(6):
            qq = np.clip(q, x[i, c, 0], x[i, c, -1])
            np.testing.assert_allclose(out[i, :, c], PchipInterpolator(x[i, c], y[i, c])(qq), rtol=0, atol=1e-9)


# --- shape ------------------------------------------------------------------

def test_trials_span_peak_to_peak_knee_flexion(cohort):
    for tid, a, (_, tr) in zip(cohort.trials["trial_id"], cohort.angles, cohort.truth.iterrows()):
        for side, knee, _ in LEGS:
            k = a[:, knee]
            assert k[0] >= k[1] and k[-1] >= k[-2], (tid, side)
            lo = np.argmin(k)
            assert 0 < lo < len(k) - 1, (tid, side)
            assert tr[f"{side}_takeoff_frame"] <= lo <= tr[f"{side}_touchdown_frame"], (tid, side)


def test_physiological_ranges(cohort):
    truth = cohort.truth
    assert cohort.trials["n_frames"].between(70, 90).all()
    assert (cohort.trials["frame_rate"] == 100.0).all()
    for a, (_, tr) in zip(cohort.angles, truth.iterrows()):
        for side, knee, ankle in LEGS:
            to, td = tr[f"{side}_takeoff_frame"], tr[f"{side}_touchdown_frame"]
            assert -50 <= a[int(round(to)), ankle] <= -30
            flight = a[int(np.ceil(to)) : int(np.floor(td)) + 1, knee]
            assert flight.min() >= 5 and flight.max() <= 25
    knees = [L_KNEE, R_KNEE]
    cm = np.array([a[0, knees].mean() for a in cohort.angles])
    land = landing_peak_knee(cohort)
    assert land.mean() < cm.mean()
    per_pop = pd.DataFrame({"cm": cm, "land": land, "pop": cohort.trials["population"]}).groupby("pop").mean()
    assert (per_pop["land"] < per_pop["cm"]).all()
    # Take-off near 0.3 and touchdown near 0.8 of the trial.
    assert truth["takeoff_u"].mean() == pytest.approx(0.3, abs=0.03)
    assert truth["touchdown_u"].mean() == pytest.approx(0.8, abs=0.03)


def _real_drop_jumps() -> list[np.ndarray]:
    """The three OpenCap drop jumps of tests/data/real at their hand cuts, (T_i, 6) degrees each."""
    from actiondecomp.importer import read_trial

    root = Path(__file__).resolve().parents[1] / "data" / "real"
    cuts = pd.read_csv(root / "cuts.csv")
    cuts = cuts[cuts["file"].str.startswith("opencap/")]
    return [read_trial(root / r.file, start_frame=int(r.start_frame), end_frame=int(r.end_frame)).angles
            for r in cuts.itertuples()]


def test_shape_follows_the_real_jumps(cohort):
    """Adult mean curves stay near the real adult CMJ (hip, knee: RMS < 8 deg) and, every joint at every
    tenth of the segment, within 10 deg of the band spanned by the real jumps (the adult CMJ and child SJ
    of REFERENCE_CURVES and the three drop jumps of tests/data/real).  The ankle is deliberately not held
    to the one CMJ: its flight stays plantarflexed as in the other four real jumps."""
    from actiondecomp.realism import normalised_curves

    adults = [a for a, c in zip(cohort.angles, cohort.trials["dev_class"]) if c == "adult"]
    sim = normalised_curves(adults, len(REFERENCE_FRACTIONS)).mean(axis=0)
    real = np.concatenate([np.stack(list(REFERENCE_CURVES.values())),
                           normalised_curves(_real_drop_jumps(), len(REFERENCE_FRACTIONS))])
    cmj = REFERENCE_CURVES["adult CMJ"]
    for j in (0, 1):
        assert np.sqrt(np.mean((sim[:, j] - cmj[:, j]) ** 2)) < 8.0, j
    lo, hi = real.min(axis=0), real.max(axis=0)
    assert np.all(sim > lo - 10.0) and np.all(sim < hi + 10.0), (sim.round(0), lo, hi)


def test_proximal_to_distal_sequencing(cohort):
    """Propulsion is sequenced hip -> knee -> ankle by the population's lag (weaker for DCD); on top
    of it, whole-trajectory joint lags move the hip and the ankle against the knee both ways."""
    truth = cohort.truth
    span = truth["span_frames"]
    td = (truth["population"] != "dcd_child").to_numpy()
    for side in "lr":
        t = {j: truth[f"kf_{side}_{j}_to_t"] for j in ("hip", "knee", "ankle")}
        # The propulsion lead without the whole-trajectory lags (truth lag_* in fractions of the segment).
        knee_after_hip = (t["knee"] - t["hip"]) / span + truth["lag_hip"]
        ankle_after_knee = (t["ankle"] - t["knee"]) / span - truth["lag_ankle"]
        seq = truth["pop_seq_lag"]
        assert (knee_after_hip > -1e-9).all() and (ankle_after_knee > -1e-9).all()
        assert abs(knee_after_hip[td].mean() - seq[td].mean()) < 0.005
        assert abs(ankle_after_knee[td].mean() - seq[td].mean()) < 0.005
        # DCD: weaker sequencing.
        assert ankle_after_knee[~td].mean() < 0.5 * ankle_after_knee[td].mean()
        # The observed order goes both ways, proximal-to-distal on average.
        observed = (t["ankle"] - t["hip"]) / span
        assert 0.01 < observed[td].mean() < 0.1
        assert 0.02 < (observed < 0).mean() < 0.5
    lags = truth.groupby("participant")[["part_lag_hip", "part_lag_ankle"]].first()
    assert ((lags > 0).mean() > 0.25).all() and ((lags < 0).mean() > 0.25).all()
    assert (lags.abs().mean() < 0.05).all()


# --- variability ------------------------------------------------------------

def test_children_more_variable_within_participant(big):
    sd = within_participant_sd(big, landing_peak_knee(big))
    for cls in ("td_child", "dcd_child"):
        assert 1.5 <= sd[cls] / sd["adult"] <= 2.0, (cls, sd.to_dict())


def test_null_mode_has_no_population_differences_in_data(big_null):
    land = landing_peak_knee(big_null)
    sd = within_participant_sd(big_null, land)
    for cls in ("td_child", "dcd_child"):
        assert 0.85 <= sd[cls] / sd["adult"] <= 1.18, (cls, sd.to_dict())
    # Class means differ only through participant random effects: within a
    # few standard errors of the participant means.
    per_part = big_null.trials.assign(x=land).groupby(["dev_class", "participant"])["x"].mean()
    m, se = per_part.groupby("dev_class").mean(), per_part.groupby("dev_class").sem()
    for cls in ("td_child", "dcd_child"):
        assert abs(m[cls] - m["adult"]) < 3.5 * np.hypot(se[cls], se["adult"]), (cls, m.to_dict())


def test_default_landing_difference_in_data(big):
    """Adults land with more knee flexion than children (the late-phase effect)."""
    land = pd.Series(landing_peak_knee(big)).groupby(big.trials["dev_class"]).mean()
    assert land["adult"] - land["td_child"] > 4.0


def test_decomposition_reconstructs_every_population(cohort):
    from actiondecomp.gaussians.options import SEARCHES

    dmod = pytest.importorskip("actiondecomp.decompose")
    # the light search (calibration.search: light), 5 s instead of 34: what is tested is
    # the simulator's trials, which the model reconstructs with any search that finds a
    # good basin (measured on this cohort: the population-joint means of the light and
    # the study search agree to 3 decimals, 0.996-0.998)
    decs = dmod.decompose_many(cohort.angles, 3, 6, fit=SEARCHES["light"])
    r2 = pd.DataFrame([d.r2 for d in decs], columns=JOINTS).groupby(cohort.trials["population"]).mean()
    assert (r2.to_numpy() > 0.95).all(), r2


def test_realism_figure_is_stable(cohort, tmp_path):
    from actiondecomp.plotting import save_figure
    from actiondecomp.realism import plot_realism

    for suffix in (".png", ".svg"):
        paths = [tmp_path / f"{name}{suffix}" for name in "ab"]
        for path in paths:
            fig = plot_realism(cohort)
            assert len(fig.axes) == 3
            save_figure(fig, path, style="realism", dpi=120)
        a, b = (p.read_bytes() for p in paths)
        assert len(a) > 10_000
        assert a == b, suffix
