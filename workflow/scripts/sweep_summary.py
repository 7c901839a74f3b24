"""Fig. 5: trial R^2 against N, the chosen N marked at the decomposition's own fit (table + PNG + SVG)."""

from actiondecomp import figures
from actiondecomp.pipeline import read_study_table, run_script, write_csv
from actiondecomp.plotting import save_figure


def main(smk):
    pops = smk.params.populations
    sweeps = [read_study_table(p, pops) for p in smk.input.sweeps]
    study = read_study_table(smk.input.table, pops)
    summary = figures.r2_vs_n_table(sweeps, smk.params.chosen_n, study)
    write_csv(summary, smk.output.table)
    note = figures.sweep_search_note(smk.params.sweep_fit, smk.params.fit)
    save_figure(figures.plot_r2_vs_n(summary, note), smk.output.png, smk.output.svg, style="paper")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
