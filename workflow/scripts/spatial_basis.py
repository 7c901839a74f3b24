"""Fig. 6: spatial-basis coefficients and explained variance by population."""

from actiondecomp import figures
from actiondecomp.pipeline import read_study_table, run_script, write_csv
from actiondecomp.plotting import save_figure


def main(smk):
    order = smk.params.populations["order"]
    table = read_study_table(smk.input.table, smk.params.populations)
    summary = figures.spatial_basis_table(table, order)
    write_csv(summary, smk.output.table)
    save_figure(figures.plot_spatial_basis(summary), smk.output.png, smk.output.svg, style="paper")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
