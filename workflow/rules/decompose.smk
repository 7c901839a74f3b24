# Decomposition (k, N in the path) in chunks of decomposition.batch_size trials,
# pass by pass (actiondecomp.chunked.run_pass), one state per chunk and pass: the
# cohort estimator (the default) estimates its prior from the whole cohort (pass 0),
# then fits each chunk toward it; least squares (decomposition.estimator: lsq) fits
# each chunk's trials alone (pass 1), then each cohort pass refits every chunk from
# the pool of every chunk's state. The last pass writes the chunk's table and state,
# and the tables are merged. What crosses chunks is the whole cohort's, so params.csv
# does not depend on batch_size.
DECOMPOSE_PARAMS = dict(
    n_components=lambda wc: int(wc.k),
    n_gaussians=lambda wc: int(wc.n),
    rows=chunk_rows,
    chunk=chunk_index,
    preprocessing=STUDY.preprocessing,
    c_bounds=STUDY.c_bounds,
    fit=STUDY.fit,
    estimator=STUDY.estimator,
)


# priority 2: the decomposition is the head of the longest chain (tables, statistics,
# figures, the QC page, the comparison of the study's N), so it runs before the sweep
# and the comparison's other fits take the cores (priority 1: the comparison's fits,
# the longest jobs); the cohort estimator is numpy on one core: a 2-thread job would
# wait for both cores
rule decompose_pass:
    input:
        bundle=BUNDLE,
        before=pass_states,
    output:
        state=f"{PASSES}/pass{{p}}/rows{{start}}-{{stop}}.npz",
    log:
        f"{LOGS}/decompose/k{{k}}_N{{n}}_pass{{p}}_rows{{start}}-{{stop}}.log",
    benchmark:
        f"{BENCH}/decompose/k{{k}}_N{{n}}_pass{{p}}_rows{{start}}-{{stop}}.tsv"
    priority: 2
    conda:
        ENV
    threads: 1 if STUDY.estimator == "cohort" else 2
    params:
        **DECOMPOSE_PARAMS,
        p=lambda wc: int(wc.p),
    script:
        "../scripts/decompose_pass.py"


rule decompose_chunk:
    input:
        bundle=BUNDLE,
        before=pass_states,
    output:
        table=f"{DECOMPOSITION}/chunks/rows{{start}}-{{stop}}.csv",
        state=f"{DECOMPOSITION}/chunks/rows{{start}}-{{stop}}.npz",
    log:
        f"{LOGS}/decompose/k{{k}}_N{{n}}_rows{{start}}-{{stop}}.log",
    benchmark:
        f"{BENCH}/decompose/k{{k}}_N{{n}}_rows{{start}}-{{stop}}.tsv"
    priority: 2
    conda:
        ENV
    threads: 1 if STUDY.estimator == "cohort" else 2
    params:
        **DECOMPOSE_PARAMS,
        p=None if WHOLE_COHORT else LAST_PASS,
    script:
        "../scripts/decompose_pass.py"


rule merge_decomposition:
    input:
        bundle=BUNDLE,
        chunks=decomposition_chunks,
    output:
        report(
            f"{DECOMPOSITION}/params.csv",
            caption="../report/decomposition.rst",
            category="Tables",
            subcategory="Decomposition",
            labels={"table": "decomposition (one row per trial)"},
        ),
    log:
        f"{LOGS}/merge_decomposition/k{{k}}_N{{n}}.log",
    benchmark:
        f"{BENCH}/merge_decomposition/k{{k}}_N{{n}}.tsv"
    priority: 2
    conda:
        ENV
    script:
        "../scripts/merge_decomposition.py"
