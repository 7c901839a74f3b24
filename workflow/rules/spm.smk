# Statistical parametric mapping of the time-normalised curves between
# developmental classes (where in the jump the classes differ). Settings:
# config key spm (workflow/schemas/config.schema.yaml).


rule spm:
    input:
        bundle=BUNDLE,
    output:
        **report_outputs(
            {
                "clusters": (f"{SPM_STATS}/spm_clusters.csv", "SPM clusters (CSV)"),
                "markdown": (f"{SPM_STATS}/spm.md", "SPM summary (markdown)"),
            },
            caption="../report/spm.rst",
            category="Class comparisons",
            subcategory="SPM",
            label_key="table",
        ),
        tests=f"{SPM_STATS}/spm_tests.csv",
        curves=figure("spm_curves", "csv", SPM_FIGURES),
        statistic=figure("spm_statistic", "csv", SPM_FIGURES),
    log:
        f"{LOGS}/spm.log",
    benchmark:
        f"{BENCH}/spm.tsv"
    conda:
        ENV
    params:
        alpha=STUDY.spm.alpha,
        n_points=STUDY.spm.n_points,
        correction=STUDY.spm.correction,
        variables=STUDY.spm.variables,
        min_participants=STUDY.spm.min_participants,
        preprocessing=STUDY.preprocessing,
        populations=POPULATIONS,
    script:
        "../scripts/spm.py"


rule spm_figure:
    input:
        curves=rules.spm.output.curves,
        statistic=rules.spm.output.statistic,
        clusters=rules.spm.output.clusters,
        tests=rules.spm.output.tests,
        # the trials' jump types name 0 % and 100 % of the x axis
        bundle=BUNDLE,
    output:
        **report_outputs(
            {"png": (figure("spm", "png", SPM_FIGURES), FILE_LABELS["png"])},
            caption="../report/spm.rst",
            category="Where in the jump (SPM)",
            figure="SPM",
        ),
        svg=figure("spm", "svg", SPM_FIGURES),
    log:
        f"{LOGS}/spm_figure.log",
    benchmark:
        f"{BENCH}/spm_figure.tsv"
    conda:
        ENV
    script:
        "../scripts/spm_figure.py"
