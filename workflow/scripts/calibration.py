"""False-positive rate and power of every test from the calibration batches."""

import pandas as pd

from actiondecomp.stats.calibration import summarise_calibration
from actiondecomp.stats.calibration_plot import plot_calibration
from actiondecomp.pipeline import read_table, run_script, write_csv
from actiondecomp.plotting import save_figure


def main(smk):
    raw = pd.concat([read_table(p) for p in smk.input.batches], ignore_index=True)
    summary = summarise_calibration(raw[raw["mode"] == "null"], raw[raw["mode"] == "effect"],
                                    alpha=smk.params.alpha)
    write_csv(summary, smk.output.table)
    save_figure(plot_calibration(summary), smk.output.png, smk.output.svg, style="calibration")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
