"""The cohort estimator (actiondecomp.gaussians.cohort): determinism, exact storage, what
it estimates, and how decompose / decompose_many / the chunked workflow use it."""

import warnings

import numpy as np
import pytest

import actiondecomp as ad
from actiondecomp import chunked
from actiondecomp.gaussians.state import CohortState
from actiondecomp.gaussians import cohort as C
from actiondecomp.gaussians.basis import gaussian_basis

TAU0 = np.array([0.9, 0.1, 0.55, 0.3, 0.2, 0.8])
C0 = np.array([0.8, -0.4, 0.3, 0.2, -0.15, 0.25])


def model_series(n=60, seed=0, noise=0.005, tau_sd=0.02, c_sd=0.08):
    """Series of the model itself: theta_s = (tau0, c0) + N(0, sd^2), T in 80..90, plus noise."""
    rng = np.random.default_rng(seed)
    zs, taus, cs = [], [], []
    for _ in range(n):
        T = int(rng.integers(80, 91))
        tau = np.clip(TAU0 + tau_sd * rng.standard_normal(6), 0, 1)
        c = np.clip(C0 + c_sd * rng.standard_normal(6), -1, 1)
        phi, _ = gaussian_basis(tau, T)
        zs.append(phi @ c + noise * rng.standard_normal(T))
        taus.append(tau)
        cs.append(c)
    return zs, np.array(taus), np.array(cs)


@pytest.fixture(scope="module")
def cohort():
    # one shared configuration (the wide Gaussians' means are barely identified one
    # series at a time: shifting them trades against the other weights)
    zs, taus, cs = model_series(tau_sd=0.0)
    start = C.CohortPrior(np.array([0]), TAU0[None] + 0.01, np.zeros((1, 12)), np.eye(12)[None], np.ones(1),
                          np.zeros(1, np.int64), source="given")
    prior = C.estimate_prior(zs, 6, start=start)
    return zs, taus, cs, prior


def test_prior_estimates_the_population(cohort):
    zs, taus, cs, prior = cohort
    assert prior.source == "cohort" and prior.n_series.tolist() == [len(zs)]
    np.testing.assert_allclose(prior.template[0], TAU0, atol=0.01)
    np.testing.assert_allclose(prior.mean[0, :6], TAU0, atol=0.01)
    np.testing.assert_allclose(prior.mean[0, 6:], cs.mean(0), atol=0.03)
    # Omega is a covariance (symmetric, positive definite) near the simulated spread
    cov = prior.cov[0]
    assert np.allclose(cov, cov.T) and np.linalg.eigvalsh(cov).min() > 0
    sd = np.sqrt(np.diag(cov))
    # below the first spread (0.1) everywhere; the wide Gaussians' means, weakly identified, shrink slowest
    assert np.all(sd[:6] < 0.06) and np.median(sd[:6]) < 0.03
    np.testing.assert_allclose(sd[6:], cs.std(0), rtol=0.5)
    # the residual variance is the noise's (0.005^2), within a factor of two
    assert 0.5 * 0.005**2 < prior.noise[0] < 2 * 0.005**2


def test_fits_recover_the_parameters_and_shrink_toward_the_mean(cohort):
    zs, taus, cs, prior = cohort
    fits = C.fit_with_prior(zs, prior)
    c = np.array([f.c for f in fits])
    assert np.mean([f.r2 for f in fits]) > 0.999
    assert np.abs(c - cs).mean() < 0.05
    free = C.fit_with_prior(zs, prior, strength=0.0)
    c_free = np.array([f.c for f in free])
    # the prior pulls every series toward mu: never farther from it than the unpenalised fit, on average
    mu = prior.mean[0, 6:]
    assert np.linalg.norm(c - mu, axis=1).mean() < np.linalg.norm(c_free - mu, axis=1).mean()
    assert all(np.isnan(f.ambiguity) and f.status in (0, 2, 4) and f.minima_residual.size == 0 for f in fits)


def test_results_do_not_depend_on_chunking_or_order(cohort):
    zs, _, _, prior = cohort
    whole = C.fit_with_prior(zs, prior)
    parts = C.fit_with_prior(zs[:17], prior) + C.fit_with_prior(zs[17:], prior)
    assert all(np.array_equal(a.c, b.c) and np.array_equal(a.tau, b.tau) for a, b in zip(whole, parts))
    perm = np.random.default_rng(3).permutation(len(zs))
    shuffled = C.estimate_prior([zs[i] for i in perm], 6, start=C.CohortPrior(
        np.array([0]), TAU0[None] + 0.01, np.zeros((1, 12)), np.eye(12)[None], np.ones(1), np.zeros(1, np.int64)))
    for name in ("template", "mean", "cov", "noise"):
        assert np.array_equal(getattr(shuffled, name), getattr(prior, name)), name


def test_prior_saves_and_loads_exactly(cohort, tmp_path):
    prior = cohort[3]
    # on its own, and as the cohort state of pass 0 (the prior, no fits)
    prior.save(tmp_path / "p.npz")
    CohortState.from_fits([], prior=prior).save(tmp_path / "state.npz")
    for back in (C.CohortPrior.load(tmp_path / "p.npz"), CohortState.load(tmp_path / "state.npz").prior):
        for name in ("groups", "template", "mean", "cov", "noise", "n_series"):
            assert np.array_equal(getattr(back, name), getattr(prior, name))
        assert (back.strength, back.source) == (prior.strength, prior.source)
    back = C.CohortPrior.load(tmp_path / "p.npz")
    for name in ("groups", "template", "mean", "cov", "noise", "n_series"):
        assert np.array_equal(getattr(back, name), getattr(prior, name))
    assert (back.strength, back.source) == (prior.strength, prior.source)
    np.savez(tmp_path / "bad.npz", tau=np.zeros(3))
    with pytest.raises(ValueError, match="not a cohort prior"):
        C.CohortPrior.load(tmp_path / "bad.npz")


def test_groups_get_priors_of_their_own():
    a, _, _ = model_series(30, seed=1)
    zs = a + [-z for z in a]
    groups = np.r_[np.zeros(30, int), np.ones(30, int)]
    start = C.CohortPrior(np.array([0, 1]), np.tile(TAU0, (2, 1)), np.zeros((2, 12)), np.tile(np.eye(12), (2, 1, 1)),
                          np.ones(2), np.zeros(2, np.int64))
    prior = C.estimate_prior(zs, 6, groups=groups, start=start)
    assert prior.groups.tolist() == [0, 1]
    # the second group is the first negated: its weights' mean is the negation
    np.testing.assert_allclose(prior.mean[1, 6:], -prior.mean[0, 6:], atol=0.05)


def test_too_few_series_without_a_prior_is_refused():
    zs, _, _ = model_series(5)
    with pytest.raises(C.NoPriorError, match="too few"):
        C.estimate_prior(zs, 7)


def test_strength_and_prior_are_checked(cohort):
    zs, _, _, prior = cohort
    with pytest.raises(ValueError, match="strength"):
        C.fit_with_prior(zs, prior, strength=-1)
    with pytest.raises(ValueError, match="no group 4"):
        C.fit_with_prior(zs, prior, groups=np.full(len(zs), 4))
    with pytest.raises(ValueError, match="N = 6"):
        C.fit_cohort(zs, 8, prior=prior)


@pytest.fixture(scope="module")
def trials():
    return ad.simulate_cohort(seed=11, design={"adult_male": [6, 30], "dcd_child": [2, 10]}).angles


def test_decompose_many_defaults_to_the_cohort_estimator(trials):
    decs = ad.decompose_many(trials)
    assert {d.estimator for d in decs} == {"cohort"}
    assert all(np.all(np.isnan(d.ambiguity)) for d in decs)
    lsq = ad.decompose_many(trials, estimator="lsq", cohort_rounds=0)
    assert {d.estimator for d in lsq} == {"lsq"} and all(np.all(np.isfinite(d.ambiguity) | np.isinf(d.ambiguity))
                                                         for d in lsq)
    # fit options mean the least-squares search
    assert ad.decompose(trials[0], n_random_starts=5).estimator == "lsq"


def test_decompose_many_argument_errors(trials):
    with pytest.raises(ValueError, match="estimator must be one of"):
        ad.decompose_many(trials, estimator="nlme")
    with pytest.raises(ValueError, match="fit options are the least-squares"):
        ad.decompose_many(trials, estimator="cohort", n_random_starts=3)
    with pytest.raises(ValueError, match="prior= is the cohort"):
        ad.decompose_many(trials, estimator="lsq", prior=C.shipped_prior(6))
    with pytest.raises(TypeError, match="CohortPrior"):
        ad.decompose_many(trials, prior={"tau": 1})


def test_chunked_cohort_equals_one_call(trials):
    whole = ad.decompose_many(trials)
    parts = chunked.decompose_in_chunks(trials, 7)
    assert all(np.array_equal(a.c, b.c) and np.array_equal(a.tau, b.tau) and np.array_equal(a.r2, b.r2)
               for a, b in zip(whole, parts))
    # the workflow's passes: the prior of every trial (pass 0), then a chunk toward it
    _, state = chunked.run_pass(trials, p=0)
    assert len(state) == 0 and np.array_equal(state.prior.cov, ad.decomposition_prior(trials).cov)
    again, chunk_state = chunked.run_pass(trials[7:14], [state], p=1)
    assert all(np.array_equal(a.c, b.c) for a, b in zip(whole[7:14], again))
    assert chunk_state.prior is state.prior and np.array_equal(chunk_state.c[::3], [d.c[0] for d in again])
    with pytest.raises(ValueError, match="passes 0"):
        chunked.run_pass(trials[7:14], [state], p=2)


def test_one_trial_uses_the_shipped_prior(trials):
    shipped = C.shipped_prior(6)
    assert shipped is not None and shipped.source == "shipped" and shipped.groups.tolist() == [0, 1, 2]
    d = ad.decompose(trials[0])
    assert d.estimator == "cohort"
    same = ad.decompose_many([trials[0]], prior=shipped)[0]
    assert np.array_equal(d.c, same.c)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        d8 = ad.decompose(trials[0], n_gaussians=8)
    assert d8.estimator == "lsq" and any("least squares" in str(w.message) for w in caught)
