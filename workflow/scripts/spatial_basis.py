"""Fig. 6: spatial-basis coefficients and explained variance by population."""

from actiondecomp import figures
from actiondecomp.pipeline import read_table, run_script, write_csv
from actiondecomp.plotting import save_figure
from actiondecomp.populations import apply_populations


def main(smk):
    order, classes = smk.params.populations["order"], smk.params.populations["classes"]
    table = apply_populations(read_table(smk.input.table), order, classes, where=smk.input.table)
    summary = figures.spatial_basis_table(table, order)
    write_csv(summary, smk.output.table)
    save_figure(figures.plot_spatial_basis(summary), smk.output.png, smk.output.svg, style="paper")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
