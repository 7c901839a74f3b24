# Alternative temporal models on the study's spatial basis: reconstruction R^2
# against parameters per trial, and LOPO discrimination of each model's ST-1
# parameters. Settings: config key compare (workflow/schemas/config.schema.yaml).
# The fits run in jobs of their own beside the rest of the study: the Gaussian
# models' orders split into COMPARE_JOBS jobs of about equal cost (a free-width N
# with the fixed-width N it starts from), one job for the linear models;
# compare_models assembles the tables, the discrimination and the figure from
# their files (actiondecomp.models.store). The split: compare_gaussian_jobs in
# common.smk.
COMPARE_PARAMS = dict(
    n_components=STUDY.compare.n_components,
    # the study's preprocessing and fixed-width fit, so gaussian_fixed N is the study's model
    preprocessing=STUDY.preprocessing,
    c_bounds=STUDY.c_bounds,
    fit=STUDY.fit,
    width_bounds=STUDY.compare.width_bounds,
    free_width=STUDY.compare.free_width,
    fourier_closed=STUDY.compare.fourier_closed,
    spline_degree=STUDY.compare.spline_degree,
    populations=POPULATIONS,
)


rule compare_gaussians:
    input:
        bundle=BUNDLE,
        decomposition=shared_fixed_fits,
    output:
        COMPARE_GAUSSIANS,
    log:
        f"{LOGS}/compare/gaussians{{job}}.log",
    benchmark:
        f"{BENCH}/compare/gaussians{{job}}.tsv"
    priority: 1
    conda:
        ENV
    # one thread each: the two jobs run side by side (and beside the sweep) on 2 cores
    threads: 1
    params:
        **COMPARE_PARAMS,
        orders=lambda wc: compare_gaussian_jobs()[int(wc.job)],
        n_gaussians=N,
    script:
        "../scripts/compare_gaussians.py"


rule compare_linear:
    input:
        bundle=BUNDLE,
    output:
        COMPARE_LINEAR,
    log:
        f"{LOGS}/compare/linear.log",
    benchmark:
        f"{BENCH}/compare/linear.tsv"
    conda:
        ENV
    params:
        **COMPARE_PARAMS,
        orders={m: STUDY.compare.orders[m] for m in ("fourier", "bspline", "pca")},
    # the script of the Gaussian jobs: without the decomposition's fits it fits what it is given
    script:
        "../scripts/compare_gaussians.py"


rule compare_models:
    input:
        bundle=BUNDLE,
        fits=compare_fit_files,
    output:
        **report_outputs(
            {
                "table": (
                    f"{COMPARE_DIR}/comparison.csv",
                    "R2 per trial and model (CSV)",
                ),
                "summary": (
                    f"{COMPARE_DIR}/summary.csv",
                    "summary per model and order (CSV)",
                ),
                "phases": (
                    f"{COMPARE_DIR}/residual_by_phase.csv",
                    "residual by trial phase (CSV)",
                ),
                "discrimination": (
                    f"{COMPARE_DIR}/discrimination.csv",
                    "discrimination (CSV)",
                ),
                "png": (f"{COMPARE_DIR}/comparison.png", "figure (PNG)"),
                "svg": (f"{COMPARE_DIR}/comparison.svg", "figure (SVG)"),
            },
            caption="../report/compare.rst",
            category="Model comparison",
        ),
    log:
        f"{LOGS}/compare_models.log",
    benchmark:
        f"{BENCH}/compare_models.tsv"
    conda:
        ENV
    params:
        orders=STUDY.compare.orders,
        # temporal parameters per component at which the models' ST-1 sets are compared
        target=STUDY.compare.target,
        phase_bins=STUDY.compare.phase_bins,
        n_permutations=STUDY.compare.n_permutations,
        n_boot=STUDY.compare.n_boot,
        seed=STUDY.compare.seed,
        populations=POPULATIONS,
    script:
        "../scripts/compare_models.py"
