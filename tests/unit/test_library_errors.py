"""The library's own checks: a trial the decomposition cannot take is refused with a
message naming the problem; a degenerate but valid trial decomposes without NaN;
the generic variable projection and the calibration command line refuse bad
arguments, bad models and overflow in one line."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import actiondecomp as ad
from actiondecomp.cli import main as cli_main
from conftest import run_in_process


def calibration_main(argv):
    """``actiondecomp calibration ARGV``, in this process."""
    return cli_main(["calibration", *argv])


@pytest.mark.parametrize(
    "Y, kw, needle",
    [
        (np.zeros((5, 6)), {}, "too few"),                     # shorter than the basis can fit
        (np.zeros((20, 6)), {"n_gaussians": 15}, "too few"),   # N larger than T allows (T >= 2N)
        (np.zeros((80, 6)), {"n_components": 7}, "n_components"),
        (np.where(np.arange(6) == 2, np.nan, 1.0) * np.ones((80, 6)), {}, "joint 2"),
    ],
    ids=["short trial", "N > T", "k > J", "all-NaN joint"],
)
def test_library_errors_name_the_problem(Y, kw, needle):
    with pytest.raises(ValueError, match=needle):
        ad.decompose(Y, **kw)


def test_constant_joints_decompose_without_nan(jumps):
    Y = jumps[0].copy()
    Y[:, 4:] = 12.0  # ankles fixed (e.g. a brace)
    d = ad.decompose(Y)
    # R^2 of a joint that does not vary is undefined: NaN there, defined elsewhere
    assert np.all(np.isfinite(d.reconstruction)) and np.all(np.isfinite(d.r2[:4]))
    assert np.all(np.isnan(d.r2[4:]))
    assert np.allclose(d.reconstruction[:, 4:], 12.0, atol=1e-6)


# ------------------------------------------------------------------ generic variable projection

T_VP, N_VP = 30, 2
Y_VP = np.sin(np.linspace(0.0, 3.0, T_VP))


def _model(a):
    from actiondecomp.gaussians import gaussian_model

    return gaussian_model(T_VP, N_VP)(a)


VARPRO_MODELS = {
    "1-D Phi": (lambda a: (np.ones(T_VP), np.ones((T_VP, 1, N_VP))),
                "model returned Phi of shape (30,), expected (30, n)"),
    "Phi of the wrong length": (lambda a: (np.ones((T_VP + 1, 2)), np.ones((T_VP + 1, 2, N_VP))),
                                "model returned Phi of shape (31, 2), expected (30, n)"),
    "dPhi of the wrong shape": (lambda a: (_model(a)[0], np.ones((T_VP, 2))),
                                "model returned dPhi of shape (30, 2), expected (30, 2, 2)"),
    "NaN in Phi": (lambda a: (np.full((T_VP, 2), np.nan), _model(a)[1]), "model returned NaN or inf at alpha = "),
    "inf in dPhi": (lambda a: (_model(a)[0], np.full((T_VP, 2, N_VP), np.inf)),
                    "model returned NaN or inf at alpha = "),
    "NaN away from the start": (lambda a: _model(a) if np.allclose(a, [0.3, 0.6])
                                else (np.full((T_VP, 2), np.nan), _model(a)[1]),
                                "model returned NaN or inf at alpha = "),
    "not a pair": (lambda a: _model(a)[0], "model must return (Phi, dPhi)"),
}


@pytest.mark.parametrize("case", list(VARPRO_MODELS))
def test_varpro_refuses_a_bad_model_in_one_line(case):
    model, message = VARPRO_MODELS[case]
    with pytest.raises(ValueError) as err:
        ad.varpro(Y_VP, model, [0.3, 0.6], alpha_bounds=(0, 1))
    assert str(err.value).startswith(message) and "\n" not in str(err.value), str(err.value)


VARPRO_ARGUMENTS = {
    "y 2-D": (dict(y=np.ones((T_VP, 2))), "y must be 1-D, got shape (30, 2)"),
    "y text": (dict(y="abc"), "y must be numeric, got str"),
    "y empty": (dict(y=np.array([])), "y is empty"),
    "weights of another length": (dict(weights=np.ones(T_VP + 1)), "weights must have the shape of y (30,), got (31,)"),
    "alpha0 2-D": (dict(alpha0=np.ones((2, 2))), "alpha0 must be 1-D, got shape (2, 2)"),
    "alpha0 NaN": (dict(alpha0=[np.nan, 0.5]), "alpha0 contains NaN or inf"),
    "alpha bounds equal": (dict(alpha_bounds=(0.5, 0.5)), "alpha_bounds must satisfy lo < hi"),
    "alpha bounds of the wrong size": (dict(alpha_bounds=([0, 0, 0], [1, 1, 1])), "alpha_bounds must be (lo, hi)"),
    "c bounds reversed": (dict(c_bounds=(1, -1)), "c_bounds must satisfy lo <= hi"),
    "c bounds not a pair": (dict(c_bounds=(0,)), "c_bounds must be (lo, hi)"),
    "ftol 0": (dict(ftol=0), "ftol must be a number in (0, 1), got 0"),
    "max_nfev 0": (dict(max_nfev=0), "max_nfev must be a positive integer or None, got 0"),
    "unknown jacobian": (dict(jacobian="numeric"), "jacobian must be 'golub-pereyra' or 'kaufman'"),
    "model not callable": (dict(model=3), "model must be callable, got int"),
    "y that overflows": (dict(y=Y_VP * 1e300), "the linear weights or the residual overflow at alpha = "),
}


@pytest.mark.parametrize("case", list(VARPRO_ARGUMENTS))
def test_varpro_refuses_bad_arguments_in_one_line(case):
    kw, message = VARPRO_ARGUMENTS[case]
    args = {"y": Y_VP, "model": _model, "alpha0": [0.3, 0.6], "alpha_bounds": (0, 1), **kw}
    with pytest.raises(ValueError) as err:
        ad.varpro(**args)
    assert str(err.value).startswith(message) and "\n" not in str(err.value), str(err.value)


def test_linear_solve_and_jacobian_name_their_arguments():
    from actiondecomp.varpro import linear_solve, vp_jacobian

    Phi, dPhi = _model(np.array([0.3, 0.6]))
    with pytest.raises(ValueError, match=r"^Phi has 30 rows but y has 29 samples$"):
        linear_solve(Phi, Y_VP[:-1])
    with pytest.raises(ValueError, match=r"^c_bounds must satisfy lo <= hi"):
        linear_solve(Phi, Y_VP, (1, 0))
    c, free = linear_solve(Phi, Y_VP)
    r = Y_VP - Phi @ c
    with pytest.raises(ValueError, match=r"^dPhi must have shape \(30, 2, q\)"):
        vp_jacobian(Phi, dPhi[:, :1], c, r)
    with pytest.raises(ValueError, match=r"^free must be a boolean mask of shape \(2,\)"):
        vp_jacobian(Phi, dPhi, c, r, free=[True])
    assert vp_jacobian(Phi, dPhi, c, r, free).shape == (T_VP, N_VP)


# ------------------------------------------------------------------ the calibration command line

@pytest.mark.parametrize("argv, message", [
    (["--n-cohorts", "0"], "argument --n-cohorts: must be >= 1, got 0"),
    (["--n-null-cohorts", "-3"], "argument --n-null-cohorts: must be >= 1, got -3"),
    (["--n-cohorts", "two"], "argument --n-cohorts: expected an integer, got 'two'"),
    (["--alpha", "1.5"], "argument --alpha: must be in (0, 1), got 1.5"),
    (["--start", "-1"], "argument --start: must be >= 0, got -1"),
    (["--figure", "out.jpg"], "argument --figure: out.jpg: unsupported figure type"),
    (["--csv", "same.csv", "--raw", "same.csv"], "--csv, --raw and --figure must be different files"),
], ids=["0 cohorts", "negative null cohorts", "text", "alpha", "negative seed", "jpg figure", "same file"])
def test_calibration_cli_refuses_bad_arguments_before_any_work(tmp_path, argv, message):
    check_refused(run_in_process(calibration_main, ["--source", "synthetic", *argv], cwd=tmp_path), message, tmp_path)


def test_the_calibration_program_refuses_a_bad_argument_before_any_work(tmp_path):
    """``python -m actiondecomp.stats`` as a program, in its own process."""
    proc = subprocess.run([sys.executable, "-m", "actiondecomp.stats", "--source", "synthetic", "--alpha", "1.5"],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    check_refused(proc, "argument --alpha: must be in (0, 1), got 1.5", tmp_path)


def check_refused(proc, message, folder):
    """Usage error: status 2, one error line holding message, no traceback, nothing written."""
    assert proc.returncode == 2, proc.stderr
    errors = [ln for ln in proc.stderr.splitlines() if "error:" in ln]
    assert len(errors) == 1 and message in errors[0], proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    assert list(folder.iterdir()) == []
