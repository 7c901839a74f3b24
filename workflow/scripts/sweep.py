"""Reconstruction R^2 of every trial for one N of the sweep (Fig. 5): `actiondecomp.sweep`."""

from actiondecomp.bundle import read_bundle
from actiondecomp.preprocessing import Preprocessing
from actiondecomp.pipeline import check_trials, run_script, set_threads, write_csv
from actiondecomp.sweep import sweep_table


def main(smk):
    set_threads(smk.threads)
    bundle = read_bundle(smk.input.bundle)
    p = smk.params
    k, n = p.n_components, p.n_gaussians
    check_trials(bundle, k, n, smk.input.bundle)
    out = sweep_table(bundle, k, n, p.c_bounds, preprocessing=Preprocessing.from_dict(p.preprocessing), fit=p.fit)
    write_csv(out, smk.output[0])
    print(f"N={n}: mean trial R^2 {out['r2_trial'].mean():.4f} over {len(out)} trials")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
