# Quality control by eye (actiondecomp.qc): one panel per trial (a thumbnail that
# opens full size), of the configured setting (qc/k{k}_N{n}/), grouped by
# population and worst fit first, on one self-contained HTML page in the report.


rule qc_page:
    input:
        bundle=BUNDLE,
        table=chosen_decomposition,
        # the fits' recorded minima: the alternative that set each ambiguity flag
        states=chunk_states,
    output:
        html=report(
            f"{QC}/qc.html",
            caption="../report/qc.rst",
            category="Checks",
            subcategory="Quality control",
        ),
        index=f"{QC}/qc_index.csv",
    log:
        f"{LOGS}/qc_page.log",
    benchmark:
        f"{BENCH}/qc_page.tsv"
    conda:
        ENV
    threads: 2
    params:
        populations=POPULATIONS,
        preprocessing=STUDY.preprocessing,
        c_bounds=STUDY.c_bounds,
        ambiguity_threshold=config["tests"]["ambiguity_threshold"],
        setting=SETTING,
    script:
        "../scripts/qc_page.py"
