"""Fits of one job's temporal models and orders on the study's spatial basis, to one file:
the Gaussian models (fixed and free widths; rule compare_gaussians) or the linear ones
(Fourier, B-spline, PCA; rule compare_linear)."""

from actiondecomp import models as M
from actiondecomp.pipeline import atomic_path, run_script, set_threads
from actiondecomp.preprocessing import Preprocessing


def main(smk):
    set_threads(smk.threads)
    p = smk.params
    bundle, _ = M.comparison_cohort(smk.input.bundle, p.populations)
    orders = {m: [int(o) for o in os_] for m, os_ in dict(p.orders).items()}
    timings = {}
    # the decomposition's fits are the comparison's fixed-width fits of its N when both
    # ran on the same trials (a cohort cut to fewer populations pools differently)
    shared = list(getattr(smk.input, "decomposition", []))
    fixed = M.shared_fixed_fits(shared, bundle, int(p.n_components), int(p.n_gaussians)) if shared else {}
    if fixed:
        print(f"gaussian_fixed order {p.n_gaussians}: the decomposition's fits ({len(shared)} chunk files)")
    fits = M.fit_models(bundle.angles, orders, int(p.n_components), tuple(p.c_bounds), fixed_fits=fixed,
                        width_bounds=tuple(p.width_bounds), fourier_closed=p.fourier_closed,
                        spline_degree=p.spline_degree, free_width_options=dict(p.free_width), timings=timings,
                        preprocessing=Preprocessing.from_dict(p.preprocessing), fit=dict(p.fit))
    for (model, order), sec in timings.items():
        print(f"{model} order {order}: {sec:.2f} s")
    with atomic_path(smk.output[0]) as tmp:  # a killed job leaves no half-written file under the real name
        M.save_model_fits(tmp, fits)


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
