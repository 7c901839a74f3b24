"""actiondecomp.models: each temporal model recovers its own family, parameter counts, the
shared spatial part, free widths never worse than fixed, discrimination wiring, figure bytes."""

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

import actiondecomp as ad
from actiondecomp import models as A
from actiondecomp.conventions import JOINTS
from actiondecomp.plotting import save_figure
from actiondecomp.gaussians.reference import SeriesBatch
from actiondecomp.simulate import simulate_cohort
from actiondecomp.stats.discrimination import discriminate
from actiondecomp.varpro import linear_solve, vp_jacobian

SMALL_DESIGN = {"adult_female": [2, 5], "adult_male": [2, 5], "td_child_female": [2, 5],
                "td_child_male": [2, 5], "dcd_child": [2, 5]}
SMALL_ORDERS = {"gaussian_fixed": [2, 4], "gaussian_free": [2], "fourier": [1, 3], "bspline": [4, 6],
                "pca": [1, 2, 3]}
FAST = {"n_random_starts": 2, "n_polish": 1, "swap_rounds": 0}


@pytest.fixture(scope="module")
def small():
    b = simulate_cohort(seed=3, design=SMALL_DESIGN)
    fits = A.fit_models(b.angles, SMALL_ORDERS, 3, **FAST)
    return b, fits, A.comparison_table(b.trials, fits)


# ------------------------------------------------------------ own family, series level
@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("T,K", [(70, 1), (83, 4), (90, 9)])
def test_fourier_recovers_its_own_family(T, K, closed):
    rng = np.random.default_rng(T + K)
    coef = rng.uniform(-1, 1, 2 * K + 1)
    z = A.fourier_design(T, K, closed) @ coef
    f = A.fit_fourier(z, K, closed=closed)
    assert f.r2 > 0.999
    np.testing.assert_allclose(f.params, coef, atol=1e-9)
    assert f.names == A.fourier_names(K) and len(f.names) == 2 * K + 1


def test_fourier_conventions_differ_at_the_end_of_the_trial():
    # with u = i/(T-1) the first and last frames share a phase, with u = i/T they do not
    A_open, A_closed = A.fourier_design(50, 3, False), A.fourier_design(50, 3, True)
    np.testing.assert_allclose(A_closed[0], A_closed[-1], atol=1e-12)
    assert not np.allclose(A_open[0], A_open[-1])
    # and the open grid's columns are orthogonal (the DFT's)
    G = A_open.T @ A_open
    np.testing.assert_allclose(G - np.diag(np.diag(G)), 0, atol=1e-9)


@pytest.mark.parametrize("T,n", [(60, 4), (80, 9), (88, 20)])
def test_bspline_recovers_its_own_family(T, n):
    rng = np.random.default_rng(n)
    coef = rng.uniform(-1, 1, n)
    D = A.bspline_design(T, n)
    assert D.shape == (T, n)
    np.testing.assert_allclose(D.sum(axis=1), 1.0, atol=1e-12)  # partition of unity: constants are in the span
    f = A.fit_bspline(D @ coef, n)
    assert f.r2 > 0.999
    np.testing.assert_allclose(f.params, coef, atol=1e-9)


FREE_CASES = [
    (np.array([0.3, 0.6, 0.85]), np.array([0.2, 0.07, 0.1]), np.array([-0.7, 0.9, 0.4])),
    (np.array([0.5, 0.35, 0.62, 0.1]), np.array([0.35, 0.04, 0.06, 0.15]), np.array([0.9, -0.5, 0.6, 0.3])),
]


@pytest.mark.parametrize("engine", ["batched", "varpro"])
@pytest.mark.parametrize("case", range(len(FREE_CASES)))
def test_free_width_gaussians_recover_their_own_family(case, engine):
    tau, w, c = FREE_CASES[case]
    T, N = 80, tau.size
    z = A.free_width_basis(tau, w, T)[0] @ c
    fixed = ad.fit_gaussians(z, N)
    assert fixed.r2 < 0.99  # widths away from T/(2j): the paper's model cannot fit this series
    f = A.fit_free_width_gaussians(z, N, starts=[fixed], engine=engine)
    assert f.r2 > 0.999
    order = np.argsort(-w)  # reported widest first
    np.testing.assert_allclose(f.params, np.r_[tau[order], w[order], c[order]], atol=1e-5)


def test_fixed_width_series_is_in_the_free_width_family():
    T, tau, c = 75, np.array([0.2, 0.55, 0.8]), np.array([0.6, -0.8, 0.5])
    z = ad.gaussian_basis(tau, T)[0] @ c
    f = A.fit_free_width_gaussians(z, 3)
    assert f.r2 > 0.999
    np.testing.assert_allclose(f.params[3:6], 1.0 / (2.0 * np.arange(1, 4)), atol=1e-5)


def test_free_width_jacobian_matches_the_generic_golub_pereyra_one():
    rng = np.random.default_rng(1)
    T, N = 64, 3
    tau, w = np.array([0.25, 0.5, 0.7]), np.array([0.3, 0.1, 0.06])
    z = np.sin(np.linspace(0, 3, T)) + 0.1 * rng.standard_normal(T)
    for c_bounds in (None, (-0.4, 0.4)):  # the tight box leaves some weights on their bounds
        phi, dphi = A.free_width_basis(tau, w, T)
        c, free = linear_solve(phi, z, c_bounds)
        J_ref = vp_jacobian(phi, dphi, c, z - phi @ c, free)
        lo, hi = (None, None) if c_bounds is None else (np.full(N, c_bounds[0]), np.full(N, c_bounds[1]))
        evaluate, jacobian = A.free_width_callbacks(SeriesBatch([z], N), lo, hi)
        cb, rb, _, parts = evaluate(np.r_[tau, np.log(w)][None], None)
        np.testing.assert_allclose(cb[0], c, atol=1e-8)
        np.testing.assert_allclose(jacobian(cb, rb, parts)[0], J_ref, atol=1e-7)
    assert not free.all()


def test_free_widths_never_worse_than_fixed(small):
    b, fits, df = small
    fixed = df[(df.model == "gaussian_fixed") & (df.order == 2)].reset_index(drop=True)
    free = df[(df.model == "gaussian_free") & (df.order == 2)].reset_index(drop=True)
    for i in (1, 2, 3):
        assert np.all(free[f"st_r2_{i}"] >= fixed[f"st_r2_{i}"] - 1e-10)
    assert free["r2_trial"].mean() > fixed["r2_trial"].mean()
    # the free-width optimum is not simply the fixed one: widths move
    w = np.stack([f.params[:, 2:4] for f in fits[("gaussian_free", 2)]])
    assert np.abs(w - np.array([0.5, 0.25])).max() > 0.01


# ------------------------------------------------------------ own family, trial level
def _trial_from(Z, seed=0):
    """Y (T, 6) degrees with radians projections exactly Z (T, k) on orthonormal rows."""
    rng = np.random.default_rng(seed)
    V, _ = np.linalg.qr(rng.standard_normal((6, Z.shape[1])))
    V = V.T
    V[0] = np.abs(V[0])
    return np.rad2deg(Z @ V) + rng.uniform(-20, 60, 6)


def test_trials_from_each_family_are_reconstructed_exactly():
    rng = np.random.default_rng(5)
    T = 80
    # Fourier / spline: rank-3 trials; the SVD rotates the projections, which stay in the
    # (linear) family, and centering only moves the constant term, also in the family
    Yf = _trial_from(A.fourier_design(T, 3) @ rng.uniform(-1, 1, (7, 3)))
    Ys = _trial_from(A.bspline_design(T, 8) @ rng.uniform(-1, 1, (8, 3)))
    # Gaussians: rank 1 (a rotation would mix Gaussian families), weights chosen so that
    # the series has zero mean and centering leaves it in the family
    tau = np.array([0.5, 0.3, 0.75, 0.15])
    phi = ad.gaussian_basis(tau, T)[0]
    c = np.array([0.0, 0.9, -0.3, 0.8])
    c[0] = -(phi[:, 1:].mean(0) @ c[1:]) / phi[:, 0].mean()
    assert abs(c[0]) < 1
    Yg = _trial_from((phi @ c)[:, None])
    cases = [(Yf, 3, "fourier", 3), (Ys, 3, "bspline", 8), (Yg, 1, "gaussian_fixed", 4),
             (Yg, 1, "gaussian_free", 4), (Yf, 3, "pca", 3)]
    for Y, k, model, order in cases:
        fits = A.fit_models([Y], {model: [order]}, k, scaling="none")
        r2 = fits[(model, order)][0].r2
        assert np.all(r2 > 0.999), (model, r2)
    # and a model from another family does not fit them exactly
    assert A.fit_models([Yg], {"fourier": [2]}, 1, scaling="none")[("fourier", 2)][0].r2.min() < 0.99


def test_spatial_part_and_reconstruction_are_decompose_s(small):
    b, fits, df = small
    decs = ad.decompose_many(b.angles, 3, 4, **FAST)
    for d, f in zip(decs, fits[("gaussian_fixed", 4)]):
        np.testing.assert_allclose(f.spatial_basis, d.spatial_basis, atol=1e-12)
        np.testing.assert_allclose(f.params[:, :4], d.tau, atol=1e-12)
        np.testing.assert_allclose(f.params[:, 4:], d.c, atol=1e-12)
        np.testing.assert_allclose(f.reconstruction, d.reconstruction, atol=1e-9)
        np.testing.assert_allclose(f.r2, d.r2, atol=1e-12)


def test_pca_truncation_is_the_upper_bound(small):
    b, fits, df = small
    for t, Y in enumerate(b.angles):
        sse = {key: float(((Y - fl[t].reconstruction) ** 2).sum()) for key, fl in fits.items()}
        for (model, order), v in sse.items():
            if model != "pca":
                assert v >= sse[("pca", 3)] * (1 - 1e-9), (model, order)
        assert sse[("pca", 1)] >= sse[("pca", 2)] >= sse[("pca", 3)]
    full = A.pca_truncation(b.angles[0], 6)
    assert np.all(full.r2 > 1 - 1e-12)


# ------------------------------------------------------------ parameter counts
def test_parameter_counts():
    # the paper's kJ + 2 sum N_i at k = 3, J = 6, N = 6
    assert A.n_parameters("gaussian_fixed", 6, 3, 6) == 3 * 6 + 2 * 18 == 54
    assert A.n_parameters("gaussian_free", 4, 3, 6) == 18 + 3 * 12
    assert A.n_parameters("fourier", 5, 3, 6) == 18 + 3 * 11
    assert A.n_parameters("bspline", 12, 3, 6) == 18 + 3 * 12
    assert A.n_parameters("pca", 2, n_joints=6, n_frames=80) == 2 * 6 + 2 * 80
    with pytest.raises(ValueError):
        A.n_parameters("pca", 2)
    with pytest.raises(ValueError):
        A.n_parameters("wavelets", 2)


def test_counts_match_the_fitted_parameters(small):
    b, fits, df = small
    per = {"gaussian_fixed": lambda o: 2 * o, "gaussian_free": lambda o: 3 * o, "fourier": lambda o: 2 * o + 1,
           "bspline": lambda o: o}
    for (model, order), fl in fits.items():
        for Y, f in zip(b.angles, fl):
            k = 3 if model != "pca" else order
            p = per[model](order) if model != "pca" else len(Y)
            assert f.params.shape == (k, p) and len(f.names) == p
            assert f.spatial_basis.shape == (k, 6)
            # spatial kJ plus every temporal number the model actually stores
            assert f.n_params == k * len(JOINTS) + f.params.size
    assert set(df.columns) >= {"trial_id", "model", "order", "n_params", "r2_trial", "temporal_per_component"}
    np.testing.assert_array_equal(df["n_params"], df["n_components"] * 6 + df["n_components"] *
                                  df["temporal_per_component"])
    assert len(df) == len(b) * sum(len(v) for v in SMALL_ORDERS.values())


def test_matched_orders_pick_the_largest_within_budget():
    m = A.matched_orders({"gaussian_fixed": [4, 6, 8], "gaussian_free": [2, 4, 6], "fourier": [4, 5, 6],
                          "bspline": [10, 12, 14], "pca": [3]}, 12)
    assert m == {"gaussian_fixed": 6, "gaussian_free": 4, "fourier": 5, "bspline": 12}


# ------------------------------------------------------------ discrimination, tables
def test_discrimination_uses_each_model_s_st1_parameters(small):
    b, fits, df = small
    sel = {"gaussian_fixed": 4, "fourier": 3}
    table, sets = A.discrimination_features(b.trials, fits, sel)
    assert set(sets) == {"gaussian_fixed N=4", "fourier K=3", "sb1"}
    P = np.stack([f.params[0] for f in fits[("fourier", 3)]])
    np.testing.assert_array_equal(table[sets["fourier K=3"]].to_numpy(), P)
    # the paper's set gives the same accuracy as the decomposition table's st1 columns
    decs = ad.decompose_many(b.angles, 3, 4, **FAST)
    dt = ad.decomposition_table(b.trials, decs)
    st1 = [f"tau_1_{j}" for j in range(1, 5)] + [f"c_1_{j}" for j in range(1, 5)]
    ref = discriminate(dt, {"st1": st1}, n_permutations=0, n_boot=0)
    res = A.compare_discrimination(b.trials, fits, target=8, n_permutations=0, n_boot=0)
    ours = res[res.feature_set == "gaussian_fixed N=4"]
    np.testing.assert_allclose(ours["balanced_accuracy"].to_numpy(), ref["balanced_accuracy"].to_numpy())
    assert set(res["feature_set"]) == {"gaussian_fixed N=4", "gaussian_free N=2", "fourier K=3", "bspline n=6",
                                       "sb1"}
    assert res.loc[res.feature_set == "fourier K=3", "n_features"].iloc[0] == 7


def test_summary_and_phase_tables(small):
    b, fits, df = small
    s = A.summarise_comparison(df)
    assert len(s) == sum(len(v) for v in SMALL_ORDERS.values())
    assert list(s["model"].drop_duplicates()) == [m for m in A.MODELS if m in SMALL_ORDERS]
    row = s[(s.model == "fourier") & (s.order == 3)].iloc[0]
    sub = df[(df.model == "fourier") & (df.order == 3)]["r2_trial"]
    assert row.r2_mean == pytest.approx(sub.mean()) and row.r2_min == pytest.approx(sub.min())
    ph = A.residual_by_phase(b.angles, fits, n_bins=5)
    assert len(ph) == 5 * len(fits)
    tot = ph.groupby(["model", "order"])["share"].sum()
    np.testing.assert_allclose(tot.to_numpy(), 1.0)
    sse = ph[(ph.model == "pca") & (ph.order == 3)]["sse"].sum()
    ref = sum(float(((Y - f.reconstruction) ** 2).sum()) for Y, f in zip(b.angles, fits[("pca", 3)]))
    assert sse == pytest.approx(ref)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="unknown models"):
        A.fit_models([np.zeros((40, 6))], {"wavelets": [3]})
    with pytest.raises(ValueError, match="width_bounds"):
        A.fit_free_width_gaussians(np.ones(40), 4, width_bounds=(0.2, 1.0))
    with pytest.raises(ValueError, match="at least 4"):
        A.fit_bspline(np.ones(40), 3)
    with pytest.raises(ValueError, match="pca order"):
        A.fit_models([np.random.default_rng(0).standard_normal((40, 6))], {"pca": [4]}, 3)


# ------------------------------------------------------------ figure
def _save(fig, path):
    save_figure(fig, path, style="comparison", dpi=120)


def test_figure_is_returned_and_its_bytes_are_stable(small, tmp_path):
    b, fits, df = small
    disc = A.compare_discrimination(b.trials, fits, target=8, n_permutations=0, n_boot=50)
    fig = A.plot_model_comparison(df, disc)
    assert isinstance(fig, Figure) and len(fig.axes) == 3
    assert not list(tmp_path.iterdir())  # drawing writes nothing
    for ext in ("png", "svg"):
        p1, p2 = tmp_path / f"a.{ext}", tmp_path / f"b.{ext}"
        _save(A.plot_model_comparison(df, disc), p1)
        _save(A.plot_model_comparison(df, disc), p2)
        assert p1.read_bytes() == p2.read_bytes()
        assert p1.stat().st_size > 10_000
    assert b"Date" not in (tmp_path / "a.svg").read_bytes()
    assert len(A.plot_model_comparison(pd.concat([df])).axes) == 2  # no discrimination panel
