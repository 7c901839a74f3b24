"""Concatenate the chunk tables into the decomposition table, in bundle order, each
trial with the study's class of its population (config populations.classes)."""

import pandas as pd

from actiondecomp.bundle import read_trials_table
from actiondecomp.pipeline import read_table, run_script, write_csv
from actiondecomp.populations import label_classes


def main(smk):
    trials = read_trials_table(smk.input.bundle)
    parts = [read_table(p) for p in smk.input.chunks]
    table = pd.concat(parts, ignore_index=True)
    got, want = list(table["trial_id"]), list(trials["trial_id"])
    if got != want:
        missing = sorted(set(want) - set(got))
        raise ValueError(f"{smk.input.bundle}: the decomposition chunks do not cover the bundle's trials "
                         f"in order ({len(got)} rows for {len(want)} trials; missing {missing[:3]})")
    write_csv(label_classes(table, smk.params.populations["classes"]), smk.output[0])
    print(f"merged {len(parts)} chunk(s), {len(table)} trials")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
