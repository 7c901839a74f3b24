# The paper's Figs 4-7, each with the tidy table it draws.


rule reconstruction_quality:
    input:
        table=chosen_decomposition,
    output:
        **report_outputs(
            figure_outputs("fig4_r2_by_joint"),
            caption="../report/fig4.rst",
            category="Fig. 4 Reconstruction",
            figure="Fig. 4",
        ),
    log:
        f"{LOGS}/reconstruction_quality.log",
    benchmark:
        f"{BENCH}/reconstruction_quality.tsv"
    conda:
        ENV
    params:
        populations=POPULATIONS,
    script:
        "../scripts/reconstruction_quality.py"


rule spatial_basis:
    input:
        table=chosen_decomposition,
    output:
        **report_outputs(
            figure_outputs("fig6_spatial_basis"),
            caption="../report/fig6.rst",
            category="Fig. 6 Spatial basis",
            figure="Fig. 6",
        ),
    log:
        f"{LOGS}/spatial_basis.log",
    benchmark:
        f"{BENCH}/spatial_basis.tsv"
    conda:
        ENV
    params:
        populations=POPULATIONS,
    script:
        "../scripts/spatial_basis.py"


rule sweep_summary:
    input:
        sweeps=sweep_tables,
        # the chosen N drawn at the study's own fit (the sweep's search is lighter)
        table=chosen_decomposition,
    output:
        **report_outputs(
            figure_outputs("fig5_r2_vs_n"),
            caption="../report/fig5.rst",
            category="Fig. 5 R2 against N",
            figure="Fig. 5",
        ),
    log:
        f"{LOGS}/sweep_summary.log",
    benchmark:
        f"{BENCH}/sweep_summary.tsv"
    conda:
        ENV
    params:
        chosen_n=N,
        populations=POPULATIONS,
        sweep_fit=STUDY.sweep_fit,
        fit=STUDY.fit,
    script:
        "../scripts/sweep_summary.py"


# Fig. 7's caption lists every bandwidth, so the rule writes it; report() takes
# a fixed path, hence absolute (the report is built from the same directory).
FIG7_CAPTION = os.path.abspath(
    figure("fig7_st1_caption", "rst").format(dataset=DATASET)
)


rule st1_densities:
    input:
        table=chosen_decomposition,
        bundle=BUNDLE,
        caption_template=os.path.join(workflow.basedir, "workflow/report/fig7.rst"),
    output:
        **report_outputs(
            {
                "gaussians": (
                    figure("fig7_st1_gaussians", "csv"),
                    "Gaussians table (CSV)",
                ),
                "densities": (
                    figure("fig7_st1_densities", "csv"),
                    "densities table (CSV)",
                ),
                "bandwidths": (
                    figure("fig7_st1_bandwidths", "csv"),
                    "bandwidths table (CSV)",
                ),
                "png": (figure("fig7_st1", "png"), FILE_LABELS["png"]),
                "svg": (figure("fig7_st1", "svg"), FILE_LABELS["svg"]),
            },
            caption=FIG7_CAPTION,
            category="Fig. 7 ST-1 by class",
            figure="Fig. 7",
        ),
        caption=figure("fig7_st1_caption", "rst"),
    log:
        f"{LOGS}/st1_densities.log",
    benchmark:
        f"{BENCH}/st1_densities.tsv"
    conda:
        ENV
    params:
        populations=POPULATIONS,
        bandwidth=STUDY.kde.bandwidth,
        grid_points=STUDY.kde.grid_points,
        boundary=STUDY.kde.boundary,
        subsets=STUDY.test_subsets,
        ambiguity_threshold=STUDY.tests.ambiguity_threshold,
    script:
        "../scripts/st1_densities.py"
