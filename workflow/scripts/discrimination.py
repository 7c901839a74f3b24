"""Leave-one-participant-out discrimination of developmental class."""

from actiondecomp.stats.discrimination import discriminate
from actiondecomp.pipeline import read_study_table, run_script, write_csv


def main(smk):
    pops = smk.params.populations
    table = read_study_table(smk.input.table, pops)
    result = discriminate(table, seed=smk.params.seed, classes=pops["class_order"],
                          n_permutations=smk.params.n_permutations, n_boot=smk.params.n_boot)
    for note in dict.fromkeys(n for n in result["note"] if n):
        print(note)
    write_csv(result, smk.output[0])


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
