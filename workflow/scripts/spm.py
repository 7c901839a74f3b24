"""Statistical parametric mapping of the curves between developmental classes
(clusters and tests CSVs, markdown summary, the figure's tidy tables)."""

from actiondecomp.bundle import read_bundle
from actiondecomp.jumps import jump_types
from actiondecomp.pipeline import run_script, study_rows, write_csv, write_text
from actiondecomp.preprocessing import Preprocessing
from actiondecomp.stats.spm import spm_analysis
from actiondecomp.stats.spm_report import spm_markdown


def main(smk):
    p, pops = smk.params, smk.params.populations
    bundle = read_bundle(smk.input.bundle, truth=False)
    rows = bundle.trials.assign(bundle_row=range(len(bundle)))
    trials = study_rows(rows, pops, smk.input.bundle)
    result = spm_analysis(trials, [bundle.angles[i] for i in trials["bundle_row"]], pops["class_order"],
                          n_points=p.n_points, alpha=p.alpha, correction=p.correction, variables=p.variables,
                          preprocessing=Preprocessing.from_dict(p.preprocessing),
                          min_participants=p.min_participants)
    for line in result.warnings:
        print(line)
    if not result.ran:
        print(f"SPM {result.status}")
    write_csv(result.clusters, smk.output.clusters)
    write_csv(result.tests, smk.output.tests)
    write_csv(result.curves, smk.output.curves)
    write_csv(result.statistic, smk.output.statistic)
    write_text(spm_markdown(result, jump_types(trials)), smk.output.markdown)


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
