"""Fig. 4: per-joint reconstruction R^2 by population (table + PNG + SVG)."""

from actiondecomp import figures
from actiondecomp.pipeline import read_study_table, run_script, write_csv
from actiondecomp.plotting import save_figure


def main(smk):
    order = smk.params.populations["order"]
    table = read_study_table(smk.input.table, smk.params.populations)
    summary = figures.r2_by_joint_table(table, order)
    write_csv(summary, smk.output.table)
    save_figure(figures.plot_r2_by_joint(summary), smk.output.png, smk.output.svg, style="paper")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
