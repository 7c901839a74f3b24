"""The model comparison fitted in pieces through files (the workflow's compare jobs)
gives exactly the fits of one `fit_models` call."""

from __future__ import annotations

import numpy as np
import pytest

from actiondecomp import models as M

CHEAP_FIT = {"n_random_starts": 4, "n_polish": 1, "swap_rounds": 1, "n_perturb": 2, "perturb_rounds": 1,
             "cohort_rounds": 1}
FREE = {"n_random_starts": 2, "screen_iter": 5, "max_iter": 40}
ORDERS = {"gaussian_fixed": [1, 2], "gaussian_free": [2], "fourier": [2], "bspline": [5], "pca": [1, 2]}


def assert_same_fits(a, b):
    assert list(a) == list(b)
    for key in a:
        assert len(a[key]) == len(b[key]), key
        for fa, fb in zip(a[key], b[key]):
            assert (fa.model, fa.order, fa.names, fa.n_params) == (fb.model, fb.order, fb.names, fb.n_params), key
            for name in ("params", "spatial_basis", "reconstruction", "r2", "st_r2"):
                x, y = getattr(fa, name), getattr(fb, name)
                assert x.shape == y.shape and x.tobytes() == y.tobytes(), (key, name)


@pytest.fixture(scope="module")
def whole(jumps):
    return M.fit_models(jumps[:3], ORDERS, 2, fit=CHEAP_FIT, free_width_options=FREE)


def test_fits_in_pieces_through_files_equal_one_call(jumps, whole, tmp_path):
    Ys = jumps[:3]
    pieces = {}
    # one piece per fixed-width N (keeping its fixed-width fits), the free widths from the file of their N
    for n in ORDERS["gaussian_fixed"]:
        fixed = {}
        fits = M.fit_models(Ys, {"gaussian_fixed": [n]}, 2, fit=CHEAP_FIT, fixed_fits=fixed)
        M.save_model_fits(tmp_path / f"fixed{n}.npz", fits, fixed=fixed)
    for n in ORDERS["gaussian_free"]:
        fixed = M.load_fixed_fits(tmp_path / f"fixed{n}.npz")
        assert list(fixed) == [n]
        fits = M.fit_models(Ys, {"gaussian_free": [n]}, 2, fit=CHEAP_FIT, free_width_options=FREE, fixed_fits=fixed)
        M.save_model_fits(tmp_path / f"free{n}.npz", fits)
    linear = {m: ORDERS[m] for m in ("fourier", "bspline", "pca")}
    M.save_model_fits(tmp_path / "linear.npz", M.fit_models(Ys, linear, 2))
    for path in sorted(tmp_path.glob("*.npz")):
        pieces.update(M.load_model_fits(path))
    assembled = {(m, o): pieces[(m, o)] for m in M.MODELS for o in ORDERS.get(m, ())}
    assert_same_fits(whole, assembled)


def test_fixed_fits_given_are_used_not_refitted(jumps, whole):
    # a fixed-width fit handed in is the one the free widths start from: a wrong one changes the answer
    Ys = jumps[:3]
    fixed = {}
    M.fit_models(Ys, {"gaussian_fixed": [2]}, 2, fit=CHEAP_FIT, fixed_fits=fixed)
    moved = {2: [f.__class__(**{**f.__dict__, "tau": np.clip(f.tau[::-1] + 0.05, 0, 1),
                                "minima_tau": f.minima_tau[:0]}) for f in fixed[2]]}
    fits = M.fit_models(Ys, {"gaussian_free": [2]}, 2, fit=CHEAP_FIT, free_width_options={**FREE, "n_random_starts": 0,
                                                                                          "max_iter": 1},
                        fixed_fits=moved)
    ref = M.fit_models(Ys, {"gaussian_free": [2]}, 2, fit=CHEAP_FIT, free_width_options={**FREE, "n_random_starts": 0,
                                                                                         "max_iter": 1},
                       fixed_fits=fixed)
    assert any(a.params.tobytes() != b.params.tobytes()
               for a, b in zip(fits[("gaussian_free", 2)], ref[("gaussian_free", 2)]))


def test_store_round_trip_is_exact_for_trials_of_different_lengths(whole, tmp_path):
    lengths = {f.reconstruction.shape[0] for f in whole[("pca", 1)]}
    assert len(lengths) > 1  # PCA's parameters (the scores) differ in size per trial
    M.save_model_fits(tmp_path / "all.npz", whole)
    assert_same_fits(whole, M.load_model_fits(tmp_path / "all.npz"))


def test_the_decompositions_chunk_fits_are_the_comparisons_fixed_width_fits(jumps, tmp_path, monkeypatch):
    from actiondecomp import chunked
    from actiondecomp.bundle import Bundle
    from actiondecomp.gaussians.state import CohortState

    # the workflow's decomposition: chunks of 2 trials, cohort passes, one fits file per chunk
    Ys, k, n = jumps, 2, 3
    decs = chunked.decompose_in_chunks(Ys, 2, k, n, fit=CHEAP_FIT)
    paths = []
    for a in range(0, len(Ys), 2):
        paths.append(tmp_path / f"rows{a}.npz")
        CohortState.from_fits(decs[a:a + 2]).save(paths[-1])
    trials = __import__("pandas").DataFrame({"trial_id": [f"t{i}" for i in range(len(Ys))]})
    shared = M.shared_fixed_fits(paths, Bundle(trials, list(Ys), None, {}), k, n)
    assert list(shared) == [n] and len(shared[n]) == k * len(Ys)
    orders = {"gaussian_fixed": [n], "gaussian_free": [n]}
    fitted = M.fit_models(Ys, orders, k, fit=CHEAP_FIT, free_width_options=FREE)
    with monkeypatch.context() as m:  # given the decomposition's fits, N is not fitted again
        m.setattr("actiondecomp.models.comparison.fit_gaussians", _no_fit)
        reused = M.fit_models(Ys, orders, k, fit=CHEAP_FIT, free_width_options=FREE, fixed_fits=shared)
    assert_same_fits(reused, fitted)
    # a comparison of fewer trials (populations left out) fits its own: a cohort pass pools
    # over the trials it is given, so the decomposition's fits are not its fits
    fewer = Bundle(trials.iloc[1:], list(Ys[1:]), None, {})
    assert M.shared_fixed_fits(paths, fewer, k, n) == {}
    assert M.shared_fixed_fits(paths, Bundle(trials, list(Ys), None, {}), k, n + 1) == {}


def _no_fit(*args, **kwargs):
    raise AssertionError("fit_gaussians called")
