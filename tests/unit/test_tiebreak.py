"""The label-free cohort tie-break among near-equal minima (actiondecomp.gaussians.tiebreak)."""

import numpy as np
import pytest

from actiondecomp.gaussians import STFit, cohort_tie_break, fit_gaussians, gaussian_basis

T, N = 80, 2


def _minimum(z, tau, c):
    fitted = gaussian_basis(np.asarray(tau, float), T)[0] @ np.asarray(c, float)
    return float(np.linalg.norm(z - fitted)), fitted


def _fit(z, minima):
    """An STFit whose answer is minima[0] (lowest residual first), with every minimum recorded."""
    minima = sorted(((_minimum(z, t, c)[0], t, c) for t, c in minima), key=lambda m: m[0])
    r, tau, c = minima[0]
    fitted = _minimum(z, tau, c)[1]
    return STFit(tau=np.array(tau, float), c=np.array(c, float), fitted=fitted, residual_norm=r, r2=0.9,
                 status=1, minima_residual=np.array([m[0] for m in minima]),
                 minima_c=np.array([m[2] for m in minima], float),
                 minima_tau=np.array([m[1] for m in minima], float))


def _two_answer_series(delta):
    """A series fitted by answer A (tau far from the cohort's) and answer B (tau near it), B's
    residual a factor (1 + delta) above A's: z is a weighted average of the two curves."""
    ta, ca = (0.80, 0.30), (0.9, -0.2)
    tb, cb = (0.30, 0.55), (0.1, 0.6)
    fa = gaussian_basis(np.array(ta), T)[0] @ np.array(ca)
    fb = gaussian_basis(np.array(tb), T)[0] @ np.array(cb)
    # ||z - fa|| = (1 - w) ||fa - fb|| and ||z - fb|| = w ||fa - fb||: the ratio is w / (1 - w)
    w = (1 + delta) / (2 + delta)
    z = w * fa + (1 - w) * fb
    return z, [(ta, ca), (tb, cb)]


def _cohort(delta):
    """Five series with one clear answer near tau = (0.3, 0.55) and one series with two answers."""
    rng = np.random.default_rng(0)
    zs, fits = [], []
    for _ in range(5):
        tau = (0.30 + rng.normal(0, 0.01), 0.55 + rng.normal(0, 0.01))
        c = (0.1, 0.6)
        z = gaussian_basis(np.array(tau), T)[0] @ np.array(c) + rng.normal(0, 0.01, T)
        zs.append(z)
        fits.append(_fit(z, [(tau, c)]))
    z, minima = _two_answer_series(delta)
    zs.append(z)
    fits.append(_fit(z, minima))
    return zs, fits


def test_an_ambiguous_series_takes_the_answer_nearest_the_cohort():
    zs, fits = _cohort(delta=0.005)
    assert np.allclose(fits[-1].tau, (0.80, 0.30))  # the fit's own answer is the far one
    out = cohort_tie_break(zs, fits)
    assert np.allclose(out[-1].tau, (0.30, 0.55)) and np.allclose(out[-1].c, (0.1, 0.6))
    # the new fitted curve and residual are those of the chosen minimum, within the tolerance
    assert np.isclose(out[-1].residual_norm, np.linalg.norm(zs[-1] - out[-1].fitted), rtol=1e-12)
    assert out[-1].residual_norm <= 1.01 * fits[-1].residual_norm
    assert out[-1].ambiguity < 1.0  # a better minimum was passed over
    # series with one answer are returned as given
    assert all(o is f for o, f in zip(out[:5], fits[:5]))


def test_a_minimum_beyond_the_tolerance_is_never_taken():
    zs, fits = _cohort(delta=0.02)
    out = cohort_tie_break(zs, fits, tolerance=1.01)
    assert out[-1] is fits[-1]
    out = cohort_tie_break(zs, fits, tolerance=1.03)
    assert np.allclose(out[-1].tau, (0.30, 0.55))


def test_typical_means_are_taken_within_each_group():
    zs, fits = _cohort(delta=0.005)
    # alone in its group, the two-answer series has no cohort to lean on: its median is its own fit
    groups = [0] * 5 + [1]
    out = cohort_tie_break(zs, fits, groups=groups)
    assert out[-1] is fits[-1]


def test_deterministic_and_order_free():
    zs, fits = _cohort(delta=0.005)
    a = cohort_tie_break(zs, fits)
    b = cohort_tie_break(zs[::-1], fits[::-1])[::-1]
    for x, y in zip(a, b):
        assert np.array_equal(x.tau, y.tau) and np.array_equal(x.c, y.c)


def test_on_real_fits_residuals_stay_within_the_tolerance():
    rng = np.random.default_rng(3)
    t = np.linspace(0, 1, T)
    zs = [np.sin(2 * np.pi * (t - rng.uniform(0, 0.2))) * rng.uniform(0.5, 1) + rng.normal(0, 0.03, T)
          for _ in range(12)]
    fits = fit_gaussians(zs, 6, (-1, 1))
    out = cohort_tie_break(zs, fits)
    for z, f, o in zip(zs, fits, out):
        best = min(f.residual_norm, float(np.min(f.minima_residual)))
        assert o.residual_norm <= 1.01 * best * (1 + 1e-12)
        assert np.isclose(o.residual_norm, np.linalg.norm(z - o.fitted), rtol=1e-9)


@pytest.mark.parametrize("kwargs, match", [
    ({"tolerance": 0.99}, "tolerance"),
    ({"tolerance": np.inf}, "tolerance"),
    ({"max_rounds": 0}, "max_rounds"),
    ({"groups": [0, 1]}, "groups"),
])
def test_bad_arguments_are_refused(kwargs, match):
    zs, fits = _cohort(delta=0.005)
    with pytest.raises(ValueError, match=match):
        cohort_tie_break(zs, fits, **kwargs)
