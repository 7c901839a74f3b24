"""Fig. 4: per-joint reconstruction R^2 by population (table + PNG + SVG)."""

from actiondecomp import figures
from actiondecomp.pipeline import read_table, run_script, write_csv
from actiondecomp.plotting import save_figure
from actiondecomp.populations import apply_populations


def main(smk):
    order, classes = smk.params.populations["order"], smk.params.populations["classes"]
    table = apply_populations(read_table(smk.input.table), order, classes, where=smk.input.table)
    summary = figures.r2_by_joint_table(table, order)
    write_csv(summary, smk.output.table)
    save_figure(figures.plot_r2_by_joint(summary), smk.output.png, smk.output.svg, style="paper")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
