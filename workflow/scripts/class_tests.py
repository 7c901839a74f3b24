"""Between-class tests of the configured parameters, all trials and unambiguous fits (tests.csv + markdown)."""

from actiondecomp.stats.class_tests import compare_classes, tests_markdown
from actiondecomp.pipeline import read_study_table, run_script, write_csv, write_text


def main(smk):
    pops = smk.params.populations
    p = smk.params
    table = read_study_table(smk.input.table, pops)
    missing = [c for c in p.parameters if c not in table.columns]
    if missing:
        raise ValueError(f"{smk.input.table}: no column(s) {missing} for config tests.parameters")
    result = compare_classes(table, parameters=p.parameters, classes=pops["class_order"], n_boot=p.n_boot,
                             seed=p.seed, lrt=p.lrt, subsets=p.subsets, ambiguity_threshold=p.ambiguity_threshold,
                             lrt_permutations=p.lrt_permutations)
    for line in [*result.warnings, *result.not_run.values()]:
        print(line)
    write_csv(result.table, smk.output.table)
    write_text(tests_markdown(result), smk.output.markdown)


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
