"""fit_gaussians as a search: recovery of the model's own parameters, determinism, the
cohort passes (never worse than alone; passes run over chunks with a pool from outside
equal the library's own), the recorded minima and `STFit.ambiguity`, argument checks."""

import dataclasses
import numba

import numpy as np
import pandas as pd
import pytest

import actiondecomp as ad
from actiondecomp.decompose import decomposition_pool
from actiondecomp.gaussians import AMBIGUOUS, ambiguity_ratio, cohort_pool
from actiondecomp.gaussians.state import CohortState
from actiondecomp.simulate import simulate_cohort


def model_series(tau, c, T, rng, noise=1e-4):
    z = ad.gaussian_basis(np.asarray(tau), T)[0] @ np.asarray(c)
    return z + noise * np.abs(z).max() * rng.standard_normal(T)


def spread_configuration(N, rng):
    """Means a permutation of evenly spread positions (jittered), weights +-U(0.3, 0.9)."""
    tau = rng.permutation(np.linspace(0.1, 0.9, N)) + rng.uniform(-0.03, 0.03, N)
    return tau, rng.choice([-1.0, 1.0], N) * rng.uniform(0.3, 0.9, N)


def recovered_where_unambiguous(zs, truth, fits):
    """(qualifying, recovered): the generator's own optimum (the LM polished from the
    generating means) qualifies when the fit found nothing lower and no recorded minimum
    with weights > 0.3 away has a residual within 1% of it; recovered = c within 0.05."""
    qualifying = recovered = 0
    for z, (tau, c), f in zip(zs, truth, fits):
        own = ad.fit_gaussians(z, tau.size, strategy="single", starts=tau[None])  # LM from tau alone
        r_own, c_own = own.residual_norm, own.c
        if f.residual_norm < r_own * (1 - 1e-6):
            continue  # the model's generating basin is not the lowest minimum of this series
        far = np.abs(f.minima_c - c_own).max(axis=1) > 0.3
        if np.any(far & (f.minima_residual <= 1.01 * r_own)):
            continue
        qualifying += 1
        recovered += bool(np.abs(f.c - c).max() < 0.05)
    return qualifying, recovered


def test_alone_the_fit_recovers_the_generating_weights_where_its_optimum_is_unambiguous():
    rng = np.random.default_rng(7)
    truth = [spread_configuration(3, rng) for _ in range(12)]
    zs = [model_series(tau, c, int(rng.integers(60, 100)), rng) for tau, c in truth]
    fits = [ad.fit_gaussians(z, 3) for z in zs]  # each series alone
    qualifying, recovered = recovered_where_unambiguous(zs, truth, fits)
    assert qualifying >= 8
    assert recovered == qualifying


def test_a_cohort_of_one_action_recovers_the_generating_weights_with_six_gaussians():
    """N = 6: alone, the default search misses the generating basin in ~15% of such series
    (it is reached by ~1 random start in 300); trials of one action share it through the
    cohort passes."""
    rng = np.random.default_rng(11)
    zs, truth = [], []
    for _family in range(4):
        tau0, c0 = spread_configuration(6, rng)
        for _trial in range(8):
            tau = np.clip(tau0 + rng.uniform(-0.02, 0.02, 6), 0, 1)
            c = np.clip(c0 + rng.uniform(-0.05, 0.05, 6), -0.95, 0.95)
            zs.append(model_series(tau, c, int(rng.integers(70, 90)), rng))
            truth.append((tau, c))
    fits = ad.fit_gaussians(zs)
    qualifying, recovered = recovered_where_unambiguous(zs, truth, fits)
    assert qualifying >= 24
    assert recovered == qualifying


@pytest.fixture(scope="module")
def jump_series():
    b = simulate_cohort(seed=3)
    return [ad.spatial_basis(b.angles[k]).scores[:, i] for k in range(8) for i in range(3)]


def test_same_input_and_seed_give_identical_results_whatever_the_thread_count(jump_series):
    zs = jump_series[:9]
    a = ad.fit_gaussians(zs, seed=4)
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        b = ad.fit_gaussians(zs, seed=4)
    finally:
        numba.set_num_threads(threads)
    for fa, fb in zip(a, b):
        assert np.array_equal(fa.tau, fb.tau) and np.array_equal(fa.c, fb.c)
        assert fa.ambiguity == fb.ambiguity and fa.n_iter == fb.n_iter
        assert np.array_equal(fa.minima_residual, fb.minima_residual)


def test_a_series_is_never_worse_in_a_cohort_than_alone(jump_series):
    cohort = ad.fit_gaussians(jump_series)
    alone = [ad.fit_gaussians(z) for z in jump_series]
    pass1 = ad.fit_gaussians(jump_series, cohort_rounds=0)
    better = 0
    for fc, fa, f1 in zip(cohort, alone, pass1):
        assert fc.residual_norm <= fa.residual_norm * (1 + 1e-12)
        # alone, the cohort passes find nothing new: the result is pass 1's
        assert np.array_equal(fa.tau, f1.tau) and np.array_equal(fa.c, f1.c)
        better += fc.residual_norm < fa.residual_norm * (1 - 1e-6)
    assert better >= 1  # the cohort passes do something on realistic series


def test_passes_over_chunks_with_an_outside_pool_equal_the_librarys_own(jump_series):
    zs = jump_series
    own = ad.fit_gaussians(zs)
    chunks = [slice(0, 5), slice(5, 17), slice(17, len(zs))]
    fits = [f for s in chunks for f in ad.fit_gaussians(zs[s], cohort_rounds=0)]
    for _ in range(2):  # the default cohort_rounds
        # the state of each chunk goes through plain arrays, as the workflow's files do
        fits = CohortState.from_arrays(CohortState.from_fits(fits).to_arrays())
        pool = fits.pool()
        fits = [f for s in chunks for f in ad.fit_gaussians(zs[s], previous=fits[s], pool=pool)]
    for a, b in zip(own, fits):
        assert np.array_equal(a.tau, b.tau) and np.array_equal(a.c, b.c)
        assert a.ambiguity == b.ambiguity and a.n_iter == b.n_iter and a.n_passes == b.n_passes == 3
        assert np.array_equal(a.minima_residual, b.minima_residual)


def test_series_of_one_length_sharing_a_screens_bases_each_get_their_own_groups_fit(jump_series):
    """A cohort pass visits the series by group and length, and neighbours that screen the
    same rows share each row's basis and Gram factor for their bounds on the rows' linear
    fits: each series must still get the bits it gets screening alone, its own group's
    rows and no other's."""
    T = min(z.size for z in jump_series)
    zs = [z[:T] for z in jump_series[:18]]  # one length: only the group tells the series' rows apart
    groups = np.arange(len(zs)) % 2
    # few rows screened by LM: the linear fits' ranking decides which (with more, every
    # row of these small pools would be screened whatever the ranking)
    options = {"pool_screen": 2, "pool_polish": 1}
    first = ad.fit_gaussians(zs, cohort_rounds=0, **options)
    pool = cohort_pool(first, groups=groups)
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)  # one chunk: every series of a group and length in one visit
        together = ad.fit_gaussians(zs, previous=first, pool=pool, groups=groups, **options)
    finally:
        numba.set_num_threads(threads)
    for z, f, g, t in zip(zs, first, groups, together):
        alone = ad.fit_gaussians([z], previous=[f], pool=pool, groups=[g], **options)[0]
        assert np.array_equal(alone.tau, t.tau) and np.array_equal(alone.c, t.c)
        assert alone.n_iter == t.n_iter and np.array_equal(alone.minima_residual, t.minima_residual)


def test_decompose_many_over_chunks_equals_one_call():
    b = simulate_cohort(seed=5)
    Ys = b.angles[:7]
    own = ad.decompose_many(Ys, estimator="lsq")
    chunks = [slice(0, 3), slice(3, 7)]
    decs = [d for s in chunks for d in ad.decompose_many(Ys[s], cohort_rounds=0)]
    for _ in range(2):
        pool = decomposition_pool(decs, 3)
        decs = [d for s in chunks for d in ad.decompose_many(Ys[s], previous=decs[s], pool=pool)]
    for a, d in zip(own, decs):
        assert np.array_equal(a.c, d.c) and np.array_equal(a.ambiguity, d.ambiguity)
        assert np.array_equal(a.reconstruction, d.reconstruction)


@pytest.mark.parametrize("batch_size", [2, 3, 7])
def test_chunked_decomposition_through_state_files_equals_one_call(tmp_path, batch_size):
    """actiondecomp.chunked, as the workflow runs it: pass 1 per chunk, then each cohort
    pass of a chunk from every chunk's state file; any chunking gives decompose_many's
    result on the whole cohort, bit for bit, and the last states hold its fits whole."""
    from actiondecomp import chunked

    Ys = simulate_cohort(seed=5).angles[:7]
    fit = ad.FitOptions(n_random_starts=60, n_perturb=8)
    own = ad.decompose_many(Ys, fit=fit)
    chunks = [Ys[a:a + batch_size] for a in range(0, len(Ys), batch_size)]
    paths = []
    assert fit.n_cohort_passes == 2
    for p in (1, 2, 3):
        before = [CohortState.load(x) for x in paths]
        paths = [tmp_path / f"pass{p}_{c}.npz" for c in range(len(chunks))]
        for c, chunk in enumerate(chunks):
            decs, state = chunked.run_pass(chunk, before, c, p=p, fit=fit, estimator="lsq")
            state.save(paths[c])
    state = CohortState.concat(CohortState.load(x) for x in paths)
    in_memory = chunked.decompose_in_chunks(Ys, batch_size, fit=fit)
    assert np.array_equal(state.group, np.tile(np.arange(3), len(Ys)))
    fits = state.fits()
    for a, f, m in zip(own, [fits[3 * t:3 * t + 3] for t in range(len(Ys))], in_memory):
        assert np.array_equal(a.c, m.c) and np.array_equal(a.tau, m.tau)
        assert np.array_equal(a.ambiguity, m.ambiguity) and np.array_equal(a.reconstruction, m.reconstruction)
        for x, y in zip(a.fits, f):
            for name in ("tau", "c", "fitted", "minima_residual", "minima_c", "minima_tau"):
                assert np.array_equal(getattr(x, name), getattr(y, name)), name
            assert (x.residual_norm, x.n_iter, x.status, x.ambiguity, x.n_passes) == (
                y.residual_norm, y.n_iter, y.status, y.ambiguity, y.n_passes)
    with pytest.raises(ValueError, match="run passes 1..1"):
        chunked.run_pass(chunks[0], [state], 0, p=2, fit={"strategy": "single"}, estimator="lsq")
    with pytest.raises(ValueError, match="chunk's index"):
        chunked.run_pass(chunks[0], [state], None, p=2, fit=fit, estimator="lsq")


def test_cohort_state_saves_every_field_exactly(jump_series, tmp_path):
    fits = ad.fit_gaussians(jump_series[:6], cohort_rounds=1, groups=np.arange(6) % 2)
    state = CohortState.from_fits(fits, groups=np.arange(6) % 2)
    state.save(tmp_path / "s.npz")
    back = CohortState.load(tmp_path / "s.npz")
    assert back.prior is None and np.array_equal(back.group, np.arange(6) % 2)
    for a, b in zip(fits, back):
        for name, field in a.__dataclass_fields__.items():
            x, y = getattr(a, name), getattr(b, name)
            assert type(x) is type(y), name
            assert np.array_equal(x, y, equal_nan=True) if isinstance(x, np.ndarray) else x == y, name
    # two chunks' states joined are the whole state, fitted padded to the longest series
    joined = CohortState.concat([CohortState.from_fits(fits[:2]), CohortState.from_fits(fits[2:])])
    assert all(np.array_equal(a.fitted, b.fitted) for a, b in zip(fits, joined))
    np.savez(tmp_path / "bad.npz", tau=np.zeros((2, 6)))
    with pytest.raises(ValueError, match="bad.npz: not a cohort state"):
        CohortState.load(tmp_path / "bad.npz")


def test_fit_options_are_one_frozen_record_checked_once():
    opts = ad.FitOptions.from_dict({"n_random_starts": 50, "cohort_rounds": 0})
    assert opts.n_random_starts == 50 and opts.n_polish == ad.FitOptions().n_polish
    with pytest.raises(dataclasses.FrozenInstanceError):
        opts.seed = 3
    assert ad.FitOptions.from_dict(opts.to_dict()) == opts
    assert opts.replace(seed=4).seed == 4 and opts.seed == 0
    with pytest.raises(ValueError, match="unknown key 'n_polsh'.*did you mean 'n_polish'"):
        ad.FitOptions.from_dict({"n_polsh": 3})
    with pytest.raises(ValueError, match="unknown key 'n_polsh'"):
        opts.replace(n_polsh=3)
    for bad, name in ((True, "n_polish"), (2.5, "n_polish"), (2**63, "max_iter"), (10**9, "n_random_starts")):
        with pytest.raises(ValueError, match=f"^{name} "):
            ad.FitOptions(**{name: bad})
    with pytest.raises(ValueError, match="^strategy must be one of"):
        ad.FitOptions(strategy="multi")
    # the record, a dict and keywords give the same fit
    z = [np.sin(np.linspace(0, 3, 40)), np.cos(np.linspace(0, 2, 50))]
    a = ad.fit_gaussians(z, options=opts)
    b = ad.fit_gaussians(z, options={"n_random_starts": 50, "cohort_rounds": 0})
    c = ad.fit_gaussians(z, n_random_starts=50, cohort_rounds=0)
    d = ad.fit_gaussians(z, options=ad.FitOptions(n_random_starts=9), n_random_starts=50, cohort_rounds=0)
    for x in (b, c, d):
        assert all(np.array_equal(f.c, g.c) and f.n_iter == g.n_iter for f, g in zip(a, x))


def test_the_default_budgets_are_fewer_where_the_atlas_holds_rows_for_n():
    from actiondecomp.pipeline.config import check_fit_section

    opts = ad.FitOptions()
    assert opts.atlas == "jumps" and opts.n_random_starts is None and opts.n_perturb is None
    with_atlas, without = opts.for_n(6), opts.for_n(4)  # the shipped atlas holds N = 6 only
    assert (with_atlas.n_random_starts, with_atlas.n_perturb) == (100, 30)
    assert (without.n_random_starts, without.n_perturb) == (398, 40)
    for off in (opts.replace(atlas="none"), opts.replace(atlas_rows=0)):
        assert (off.for_n(6).n_random_starts, off.for_n(6).n_perturb) == (398, 40)
    given = opts.replace(n_random_starts=7)
    assert (given.for_n(6).n_random_starts, given.for_n(6).n_perturb) == (7, 30)
    assert ad.FitOptions.from_dict(opts.to_dict()) == opts
    check_fit_section({"n_random_starts": None}, "decomposition.fit")
    with pytest.raises(ValueError, match="n_perturb: 30.0 is not an integer"):
        check_fit_section({"n_perturb": 30.0}, "decomposition.fit")
    # fit_gaussians runs the resolved budgets: the same fits as with them written out
    z = [np.sin(np.linspace(0, 3, 40)) * np.exp(-np.linspace(0, 2, 40)), np.cos(np.linspace(0, 2, 50))]
    cheap = {"swap_rounds": 0, "perturb_rounds": 1, "cohort_rounds": 0}
    for N, written in ((6, {"n_random_starts": 100, "n_perturb": 30}),
                       (3, {"n_random_starts": 398, "n_perturb": 40, "atlas": "none"})):
        auto, explicit = ad.fit_gaussians(z, N, **cheap), ad.fit_gaussians(z, N, **cheap, **written)
        assert all(np.array_equal(f.tau, g.tau) and f.n_iter == g.n_iter for f, g in zip(auto, explicit))
    # and not the budgets of an N without atlas rows
    at_6, unreduced = ad.fit_gaussians(z, 6, **cheap), ad.fit_gaussians(z, 6, **cheap, n_random_starts=398, n_perturb=40)
    assert any(f.n_iter != g.n_iter for f, g in zip(at_6, unreduced))


# ------------------------------------------------------------------ ambiguity
def antisymmetric_series(T=81):
    """z(1 - u) = -z(u): every minimum (tau, c) has a partner (1 - tau, -c) with the same
    residual (the basis is symmetric in time, the bounds in sign)."""
    u = np.arange(T) / (T - 1)
    return 0.8 * np.exp(-0.5 * ((u - 0.25) / 0.1) ** 2) - 0.8 * np.exp(-0.5 * ((u - 0.75) / 0.1) ** 2)


def test_two_equal_minima_of_different_weights_make_the_fit_ambiguous():
    z = antisymmetric_series()
    f = ad.fit_gaussians(z, 2)
    assert np.abs(f.c).max() > 0.15  # so the partner's weights differ by more than 0.3
    assert f.ambiguity < AMBIGUOUS and f.ambiguous
    # the minimum that makes it ambiguous is the mirror partner
    partner = np.abs(f.minima_c + f.c).max(axis=1) < 0.02
    assert partner.any()
    assert np.isclose(f.minima_residual[partner][0], f.residual_norm, rtol=1e-6)


def test_one_clear_minimum_is_not_ambiguous():
    rng = np.random.default_rng(2)
    z = model_series([0.5, 0.25], [0.7, -0.5], 80, rng, noise=1e-3)
    f = ad.fit_gaussians(z, 2)
    assert np.abs(f.c - [0.7, -0.5]).max() < 0.05
    assert f.ambiguity > 2 and not f.ambiguous


def test_ambiguity_is_the_documented_ratio_of_the_recorded_minima(jump_series):
    for f in ad.fit_gaussians(jump_series[:6]):
        assert f.ambiguity == pytest.approx(ambiguity_ratio(f.residual_norm, f.c, f.minima_residual, f.minima_c),
                                            rel=1e-9)
        assert np.all(np.diff(f.minima_residual) >= 0) and len(f.minima_residual) <= 12
        assert f.ambiguity >= 1 - 1e-9
    assert ambiguity_ratio(2.0, [0.0, 0.0], [2.0, 2.1, 3.0], [[0.1, 0.0], [0.5, 0.0], [-0.4, 0.0]]) == 1.05
    assert ambiguity_ratio(2.0, [0.0, 0.0], [2.0], [[0.1, 0.0]]) == np.inf


def test_decomposition_table_has_ambiguity_columns_after_the_existing_ones():
    b = simulate_cohort(seed=6)
    decs = ad.decompose_many(b.angles[:3], estimator="lsq")
    tab = ad.decomposition_table(b.trials.iloc[:3], decs)
    assert list(tab.columns[-4:]) == ["scale", "ambiguity_1", "ambiguity_2", "ambiguity_3"]
    assert np.array_equal(tab["ambiguity_1"].to_numpy(), [d.ambiguity[0] for d in decs])
    assert np.array_equal(decs[0].ambiguity, [f.ambiguity for f in decs[0].fits])


# ------------------------------------------------------------------ argument checks
@pytest.mark.parametrize("kw, name", [
    ({"n_random_starts": -1}, "n_random_starts"),
    ({"c_bounds": (-1, 0, 1)}, "c_bounds"),
    ({"c_bounds": (1, -1)}, "c_bounds"),
    ({"n_gaussians": 2.5}, "n_gaussians"),
    ({"n_gaussians": True}, "n_gaussians"),
    ({"n_polish": 0}, "n_polish"),
    ({"cohort_rounds": 1.5}, "cohort_rounds"),
    ({"ftol": -1.0}, "ftol"),
    ({"groups": [0, 1]}, "groups"),
    ({"pool": np.zeros((3, 6))}, "pool"),
    ({"previous": []}, "previous"),
])
def test_bad_fit_arguments_are_one_line_errors_naming_the_argument(kw, name):
    with pytest.raises(ValueError, match=f"^{name} ") as err:
        ad.fit_gaussians([np.sin(np.linspace(0, 3, 40))] * 3, **kw)
    assert "\n" not in str(err.value)


def test_overflowing_input_is_refused_not_a_nan_r2():
    Y = simulate_cohort(seed=1).angles[0]
    with pytest.raises(ValueError, match=r"^trial 0: angles of magnitude .* exceed 1e100"):
        ad.decompose(Y * 1e300)
    with pytest.raises(ValueError, match=r"^series 0: values of magnitude .* exceed 1e100"):
        ad.fit_gaussians(np.sin(np.linspace(0, 3, 40)) * 1e300)
    # scaled by powers of two the decomposition is the same, R^2 included (no under/overflow)
    d = ad.decompose(Y)
    for s in (2.0 ** -300, 2.0 ** 300):
        ds = ad.decompose(Y * s)
        assert np.all(np.isfinite(ds.r2)) and np.array_equal(ds.r2, d.r2) and np.array_equal(ds.c, d.c)


def test_decomposition_table_refuses_unnamed_joints_and_names_them_on_request():
    rng = np.random.default_rng(0)
    Y = np.cumsum(rng.standard_normal((80, 7)), axis=0) * 5
    d = ad.decompose(Y, n_random_starts=10, n_perturb=0)
    trials = pd.DataFrame({"trial_id": ["t"]})
    with pytest.raises(ValueError, match="^joints: the decompositions have 7 joints but 6 names"):
        ad.decomposition_table(trials, [d])
    names = [*ad.conventions.JOINTS, "l_toe"]
    tab = ad.decomposition_table(trials, [d], joints=names)
    assert "sb_1_l_toe" in tab and "r2_l_toe" in tab
    assert tab["r2_trial"][0] == pytest.approx(np.mean([tab[f"r2_{n}"][0] for n in names]))


# ------------------------------------------------------------------ the atlas screen
ATLAS_FIT = {"n_random_starts": 10, "n_perturb": 0, "atlas": "jumps", "atlas_screen": 16, "atlas_polish": 3}


def test_the_shipped_atlas_holds_means_in_the_box_from_seeds_the_bank_and_the_study_never_use():
    from pathlib import Path

    rows = ad.gaussians.atlas_screen_rows(6, "jumps")
    assert rows.ndim == 2 and rows.shape[1] == 6 and len(rows) >= 100
    assert rows.min() >= 0 and rows.max() <= 1
    with np.load(Path(ad.gaussians.__file__).with_name("atlas_jumps.npz")) as d:
        assert not set(d["seeds"].tolist()) & {7, 20240611}  # benchmarks/results/bank.npz and the study
    # an N the atlas does not hold: no rows
    assert ad.gaussians.atlas_screen_rows(3, "jumps").shape == (0, 3)
    assert ad.gaussians.atlas_screen_rows(6, "jumps", n_rows=5).shape == (5, 6)
    with pytest.raises(ValueError, match="^atlas must be one of"):
        ad.FitOptions(atlas="walks")


def test_the_atlas_screen_only_lowers_a_series_pass_1_residual(jump_series):
    zs = jump_series[:12]
    plain = ad.fit_gaussians(zs, **{**ATLAS_FIT, "atlas": "none", "cohort_rounds": 0})
    screened = ad.fit_gaussians(zs, **{**ATLAS_FIT, "cohort_rounds": 0})
    lower = 0
    for fp, fa in zip(plain, screened):
        assert fa.residual_norm <= fp.residual_norm * (1 + 1e-12)
        assert fa.n_passes == 1 and fa.n_iter > fp.n_iter
        lower += fa.residual_norm < fp.residual_norm * (1 - 1e-6)
    # the atlas finds lower minima than 12 random starts on realistic series
    assert lower >= 1


def test_with_the_atlas_screen_results_do_not_depend_on_threads_order_or_chunks(jump_series):
    screen_fit = ATLAS_FIT
    zs = jump_series
    own = ad.fit_gaussians(zs, **screen_fit)
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = ad.fit_gaussians(zs, **screen_fit)
    finally:
        numba.set_num_threads(threads)
    rev = ad.fit_gaussians(zs[::-1], **screen_fit)[::-1]
    chunks = [slice(0, 7), slice(7, len(zs))]
    fits = [f for s in chunks for f in ad.fit_gaussians(zs[s], **{**screen_fit, "cohort_rounds": 0})]
    for _ in range(2):
        fits = CohortState.from_arrays(CohortState.from_fits(fits).to_arrays())
        pool = fits.pool(screen_fit)
        fits = [f for s in chunks for f in ad.fit_gaussians(zs[s], previous=fits[s], pool=pool, **screen_fit)]
    for a, b, c, d in zip(own, one, fits, rev):
        for x in (b, c, d):
            assert np.array_equal(a.tau, x.tau) and np.array_equal(a.c, x.c)
            assert a.ambiguity == x.ambiguity and a.n_iter == x.n_iter
            assert np.array_equal(a.minima_residual, x.minima_residual)


def test_with_the_atlas_screen_a_series_is_never_worse_in_a_cohort_than_alone(jump_series):
    screen_fit = ATLAS_FIT
    cohort = ad.fit_gaussians(jump_series, **screen_fit)
    for z, fc in zip(jump_series, cohort):
        fa = ad.fit_gaussians(z, **screen_fit)
        assert fc.residual_norm <= fa.residual_norm * (1 + 1e-12)


def test_with_the_atlas_screen_series_of_the_model_itself_recover_their_generating_weights():
    screen_fit = ATLAS_FIT
    """Model series are not jumps: the atlas's rows are starts like any other there; a cohort of one action (4 configurations x 8
    trials, as for the default search) still recovers the generating optimum wherever
    it is the unambiguous lowest."""
    rng = np.random.default_rng(11)
    zs, truth = [], []
    for _family in range(4):
        tau0, c0 = spread_configuration(6, rng)
        for _trial in range(8):
            tau = np.clip(tau0 + rng.uniform(-0.02, 0.02, 6), 0, 1)
            c = np.clip(c0 + rng.uniform(-0.05, 0.05, 6), -0.95, 0.95)
            zs.append(model_series(tau, c, int(rng.integers(70, 90)), rng))
            truth.append((tau, c))
    fits = ad.fit_gaussians(zs, **{**screen_fit, "n_random_starts": 38, "screen_iter": 4, "n_polish": 4})
    qualifying, recovered = recovered_where_unambiguous(zs, truth, fits)
    assert qualifying >= 24
    assert recovered == qualifying
