# The run summary (actiondecomp.pipeline.summary): trials imported, cuts at the
# recordings' edges, jump-type warnings, trials left out, ambiguous ST-1 fits
# and design warnings of one decomposition setting, in
# results/<dataset>/summary_k{k}_N{n}.md (at the top of the report) and on the
# console when the run ends.


rule run_summary:
    input:
        bundle=BUNDLE,
        table=chosen_decomposition,
        tests=f"{STATS}/tests.md",
        spm=f"{SPM_STATS}/spm.md",
        fig7_caption=figure("fig7_st1_caption", "rst"),
        intro=os.path.join(workflow.basedir, "workflow/report/workflow.rst"),
    output:
        summary=report(
            SUMMARY,
            caption="../report/summary.rst",
            category="Checks",
            subcategory="Run summary",
        ),
        # the HTML report's landing page: this summary, then the workflow's description
        landing=LANDING,
    log:
        f"{LOGS}/run_summary.log",
    benchmark:
        f"{BENCH}/run_summary.tsv"
    conda:
        ENV
    params:
        populations=POPULATIONS,
        ambiguity_threshold=STUDY.tests.ambiguity_threshold,
        setting=[K, N],
    script:
        "../scripts/run_summary.py"


onsuccess:
    print_summary(SUMMARY.format(dataset=DATASET))
