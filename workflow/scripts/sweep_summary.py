"""Fig. 5: trial R^2 against N, the chosen N marked at the decomposition's own fit (table + PNG + SVG)."""

from actiondecomp import figures
from actiondecomp.pipeline import read_table, run_script, write_csv
from actiondecomp.plotting import save_figure
from actiondecomp.populations import apply_populations


def main(smk):
    order, classes = smk.params.populations["order"], smk.params.populations["classes"]
    sweeps = [apply_populations(read_table(p), order, classes, where=p) for p in smk.input.sweeps]
    study = apply_populations(read_table(smk.input.table), order, classes, where=smk.input.table)
    summary = figures.r2_vs_n_table(sweeps, smk.params.chosen_n, study)
    write_csv(summary, smk.output.table)
    note = figures.sweep_search_note(smk.params.sweep_fit, smk.params.fit)
    save_figure(figures.plot_r2_vs_n(summary, note), smk.output.png, smk.output.svg, style="paper")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
