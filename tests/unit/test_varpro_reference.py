"""The solver against the reference numbers of tests/data/varpro (varpro.m under GNU Octave 7.3, Osborne 2)."""

import json

import numpy as np
import pandas as pd
import pytest

import actiondecomp as ad
from actiondecomp.gaussians import _kernels, gaussian_model, gaussian_widths
from actiondecomp.gaussians.reference import SeriesBatch, batch_basis, gaussian_jacobian, linear_step
from actiondecomp.varpro import linear_solve, vp_jacobian

def osborne_model(t):
    def model(a):
        a5, a6, a7, a8, a9, a10, a11 = a
        Phi = np.stack([np.exp(-a5 * t), np.exp(-a6 * (t - a9) ** 2), np.exp(-a7 * (t - a10) ** 2),
                        np.exp(-a8 * (t - a11) ** 2)], 1)
        d = np.zeros((t.size, 4, 7))
        d[:, 0, 0] = -t * Phi[:, 0]
        for col, (w, m) in enumerate([(1, 4), (2, 5), (3, 6)], start=1):
            aw, am = a[w], a[m]
            d[:, col, w] = -(t - am) ** 2 * Phi[:, col]
            d[:, col, m] = 2 * aw * (t - am) * Phi[:, col]
        return Phi, d
    return model


@pytest.fixture(scope="module")
def gm(varpro_ref):
    p = json.loads((varpro_ref / "gm_T80_N6_problem.json").read_text())
    y = pd.read_csv(varpro_ref / "gm_T80_N6_y.csv")["y"].to_numpy()
    at0 = np.loadtxt(varpro_ref / "gm_at_tau0_c_and_wresid.csv", delimiter=",")
    Jg = np.loadtxt(varpro_ref / "gm_jacobian_at_tau0_golubpereyra.csv", delimiter=",")
    Jk = np.loadtxt(varpro_ref / "gm_jacobian_at_tau0_kaufman.csv", delimiter=",")
    res = json.loads((varpro_ref / "octave_varpro_results.json").read_text())
    return dict(p=p, y=y, c0=at0[:6, 0], r0=at0[:, 1], Jg=Jg, Jk=Jk, res=res,
                tau0=np.array(p["tau_init"]))


@pytest.mark.parametrize("jacobian", ["golub-pereyra", "kaufman"])
def test_osborne2_known_optimum(varpro_ref, jacobian):
    o = json.loads((varpro_ref / "osborne2.json").read_text())
    t, y, x0 = np.array(o["t"]), np.array(o["y"]), np.array(o["standard_start_x0"])
    res = ad.varpro(y, osborne_model(t), x0[4:], jacobian=jacobian)
    ssq = res.residual_norm**2
    assert abs(ssq - 4.01377e-2) / 4.01377e-2 < 1e-6
    assert np.allclose(res.c, o["known_optimum"]["x_star_5_digits"][:4], atol=1e-4)
    assert np.allclose(res.alpha, o["known_optimum"]["x_star_5_digits"][4:], atol=1e-3)
    assert np.allclose(res.residual, y - osborne_model(t)(res.alpha)[0] @ res.c)
    assert res.success


def test_gaussian_basis_matches_problem_definition(gm):
    p = gm["p"]
    phi, _ = ad.gaussian_basis(gm["tau0"], p["T"])
    i = np.arange(p["T"])[:, None]
    expect = np.exp(-0.5 * ((i - gm["tau0"] * (p["T"] - 1)) / np.array(p["sigma_samples"])) ** 2)
    assert np.allclose(ad.gaussian_widths(80, 6), p["sigma_samples"], rtol=0, atol=1e-12)
    assert np.allclose(phi, expect, rtol=0, atol=1e-14)


def test_generic_linear_step_and_jacobians_at_tau0(gm):
    model = gaussian_model(80, 6)
    Phi, dPhi = model(gm["tau0"])
    c, free = linear_solve(Phi, gm["y"])
    r = gm["y"] - Phi @ c
    assert np.abs(c - gm["c0"]).max() < 1e-10
    assert np.abs(r - gm["r0"]).max() < 1e-10
    for kaufman, ref in [(False, gm["Jg"]), (True, gm["Jk"])]:
        J = vp_jacobian(Phi, dPhi, c, r, free, kaufman=kaufman)
        assert np.abs(J - ref).max() / np.abs(ref).max() < 1e-8


def linearise(z, tau, kaufman):
    """The compiled engine's variable-projection step at the means tau, unbounded weights:
    c (N,), r (T,) = z - Phi(tau) c and J (T, N) = dr/dtau, exactly as the kernels' LM
    sees them (`_kernels.evaluate`)."""
    z, tau = np.array(z, dtype=float), np.array(tau, dtype=float)
    N, T = tau.size, z.size
    w = _kernels.make_work(T, N)
    _kernels.evaluate(z, T, N, np.asarray(gaussian_widths(T, N), float), tau, np.full(N, -np.inf),
                      np.full(N, np.inf), kaufman, True, True, w.now, w)
    return w.now.c.copy(), w.now.r.copy(), w.now.J.T.copy()


def test_compiled_kernel_linear_step_and_jacobians_at_tau0(gm):
    for kaufman, ref in [(False, gm["Jg"]), (True, gm["Jk"])]:
        c, r, J = linearise(gm["y"], gm["tau0"], kaufman)
        assert np.abs(c - gm["c0"]).max() < 1e-10
        assert np.abs(r - gm["r0"]).max() < 1e-10
        assert np.abs(J - ref).max() / np.abs(ref).max() < 1e-8


def test_numpy_reference_engine_jacobian_at_tau0(gm):
    b = SeriesBatch([gm["y"]], 6)
    phi, dphi = batch_basis(b, gm["tau0"][None])
    c, free, r, G = linear_step(phi, b.z, None, None)
    J = gaussian_jacobian(phi, dphi, c, free, r, G)
    assert np.abs(J[0] - gm["Jg"]).max() / np.abs(gm["Jg"]).max() < 1e-8


def test_fit_from_tau0_bounded_reaches_varpro_m(gm):
    target = gm["res"]["gm_TolFun1e-10_golubpereyra"]["resid_norm"]
    fit = ad.fit_gaussians(gm["y"], 6, (-1, 1))
    assert fit.residual_norm <= 0.0790741 * 1.001
    assert np.all(np.abs(fit.c) <= 1 + 1e-12) and np.all((fit.tau >= 0) & (fit.tau <= 1))
    assert np.isclose(fit.residual_norm, np.linalg.norm(gm["y"] - fit.fitted))
    # varpro.m's own path from tau0 (Kaufman) is reproduced by a single start
    k = ad.fit_gaussians(gm["y"], 6, (-1, 1), strategy="single", jacobian="kaufman")
    assert k.residual_norm <= target * (1 + 1e-6)
    assert np.allclose(k.fitted, gm["res"]["gm_TolFun1e-10_kaufman"]["y_est"], atol=1e-5)


def test_single_start_gp_lands_on_a_stationary_point(gm):
    """From tau0 the exact-Jacobian path goes to another local minimum (0.0806, as
    scipy's trf does too): the fit is multimodal, which is why the default strategy
    uses several starts. That minimum must still be a genuine one."""
    fit = ad.fit_gaussians(gm["y"], 6, (-1, 1), strategy="single")
    generic = ad.varpro(gm["y"], gaussian_model(80, 6), gm["tau0"], alpha_bounds=(0, 1),
                        c_bounds=(-1, 1))
    assert abs(fit.residual_norm - generic.residual_norm) / generic.residual_norm < 1e-6
