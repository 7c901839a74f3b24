# Provenance of a results folder.


rule provenance:
    input:
        # downstream of every result, so it is rewritten (with the git revision
        # of that moment) whenever any of them is regenerated
        results=provenance_results,
        captures=provenance_captures,
        # an imported bundle: provenance records the input hashes it holds
        bundle=lambda wc: (
            [BUNDLE.format(dataset=wc.dataset)] if STUDY.source == "manifest" else []
        ),
    output:
        f"{RESULTS}/provenance.json",
    log:
        f"{LOGS}/provenance.log",
    benchmark:
        f"{BENCH}/provenance.tsv"
    conda:
        ENV
    params:
        # the whole config as loaded (defaults filled): provenance reruns on any config change
        config=STUDY.config,
        # where the git revision is read (not the revision itself: a commit alone
        # must not relabel results made by older code)
        checkout=workflow.basedir,
    script:
        "../scripts/provenance.py"
