"""The SPM figure from its tidy tables."""

from actiondecomp.bundle import read_trials_table
from actiondecomp.jumps import jump_types
from actiondecomp.pipeline import read_table, run_script
from actiondecomp.plotting import save_figure
from actiondecomp.stats.spm_plot import plot_spm


def main(smk):
    tables = {name: read_table(getattr(smk.input, name)) for name in ("curves", "statistic", "clusters", "tests")}
    types = jump_types(read_trials_table(smk.input.bundle))
    save_figure(plot_spm(**tables, jump_types=types), smk.output.png, smk.output.svg, style="paper")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
