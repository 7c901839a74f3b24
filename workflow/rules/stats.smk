# Statistics on the decomposition table: class tests, discrimination, and the
# calibration of the tests (not in the default target: snakemake -j2 calibration).


rule class_tests:
    input:
        table=chosen_decomposition,
    output:
        **report_outputs(
            {
                "table": (f"{STATS}/tests.csv", "tests (CSV)"),
                "markdown": (f"{STATS}/tests.md", "tests summary (markdown)"),
            },
            caption="../report/tests.rst",
            category="Class comparisons",
            subcategory="Class tests",
            label_key="table",
        ),
    log:
        f"{LOGS}/class_tests.log",
    benchmark:
        f"{BENCH}/class_tests.tsv"
    conda:
        ENV
    params:
        parameters=STUDY.tests.parameters,
        n_boot=STUDY.tests.n_boot,
        seed=STUDY.tests.seed,
        lrt=STUDY.tests.lrt,
        lrt_permutations=STUDY.tests.lrt_permutations,
        subsets=STUDY.test_subsets,
        ambiguity_threshold=STUDY.tests.ambiguity_threshold,
        populations=POPULATIONS,
    script:
        "../scripts/class_tests.py"


rule discrimination:
    input:
        table=chosen_decomposition,
    output:
        **report_outputs(
            {"table": (f"{STATS}/discrimination.csv", "discrimination (CSV)")},
            caption="../report/discrimination.rst",
            category="Class comparisons",
            subcategory="Discrimination",
            label_key="table",
        ),
    log:
        f"{LOGS}/discrimination.log",
    benchmark:
        f"{BENCH}/discrimination.tsv"
    conda:
        ENV
    params:
        n_permutations=STUDY.discrimination.n_permutations,
        n_boot=STUDY.discrimination.n_boot,
        seed=STUDY.discrimination.seed,
        populations=POPULATIONS,
    script:
        "../scripts/discrimination.py"


rule calibration_batch:
    output:
        f"{CALIBRATION}/batches/batch{{batch}}.csv",
    log:
        f"{CALIBRATION}/logs/batch{{batch}}.log",
    benchmark:
        f"{CALIBRATION}/benchmarks/batch{{batch}}.tsv"
    conda:
        ENV
    # one thread each: the tests of a cohort are serial, so two batches side by side
    # keep both cores busy where one batch on two threads would not
    threads: 1
    params:
        seeds=lambda wc: STUDY.calibration_jobs[int(wc.batch)],
        simulation=STUDY.simulation,
        n_gaussians=N,
        preprocessing=STUDY.preprocessing,
        c_bounds=STUDY.c_bounds,
        fit=STUDY.calibration_fit,
        estimator=STUDY.estimator,
        parameters=STUDY.tests.parameters,
        class_order=POPULATIONS["class_order"],
        lrt=STUDY.tests.lrt,
        lrt_permutations=STUDY.tests.lrt_permutations,
        subsets=STUDY.test_subsets,
        ambiguity_threshold=STUDY.tests.ambiguity_threshold,
    script:
        "../scripts/calibration_batch.py"


rule calibration:
    input:
        batches=calibration_batches,
    output:
        **report_outputs(
            {
                "table": (f"{CALIBRATION}/calibration.csv", "calibration (CSV)"),
                "png": (f"{CALIBRATION}/calibration.png", "calibration (PNG)"),
            },
            caption="../report/calibration.rst",
            category="Class comparisons",
            subcategory="Calibration",
            label_key="table",
        ),
        svg=f"{CALIBRATION}/calibration.svg",
    log:
        f"{CALIBRATION}/logs/calibration.log",
    benchmark:
        f"{CALIBRATION}/benchmarks/calibration.tsv"
    conda:
        ENV
    params:
        alpha=STUDY.calibration.alpha,
    script:
        "../scripts/calibration.py"
