"""Alternative temporal models on the study's spatial basis: tables, discrimination, figure."""

import time

from actiondecomp import models as M
from actiondecomp.pipeline import run_script, write_csv
from actiondecomp.plotting import save_figure


def main(smk):
    p = smk.params
    bundle, trials = M.comparison_cohort(smk.input.bundle, p.populations)
    pieces = {}
    for path in smk.input.fits:
        pieces.update(M.load_model_fits(path))
    # in the table's order: models as registered, orders as configured
    fits = {(m, int(o)): pieces[(m, int(o))] for m in M.MODELS for o in dict(p.orders).get(m, ())}
    table = M.comparison_table(trials, fits)
    write_csv(table, smk.output.table)
    write_csv(M.summarise_comparison(table), smk.output.summary)
    write_csv(M.residual_by_phase(bundle.angles, fits, p.phase_bins), smk.output.phases)
    t0 = time.perf_counter()
    pops = p.populations
    disc = M.compare_discrimination(trials, fits, p.target, seed=p.seed, n_permutations=p.n_permutations,
                                    n_boot=p.n_boot, classes=pops["class_order"])
    print(f"discrimination of {disc['feature_set'].nunique()} feature sets in {time.perf_counter() - t0:.1f} s")
    write_csv(disc, smk.output.discrimination)
    save_figure(M.plot_model_comparison(table, disc), smk.output.png, smk.output.svg, style="comparison", dpi=120)


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
