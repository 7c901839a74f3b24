"""The quality-control page: one panel per trial (cut, reconstruction, ST-1 fit), opening full size on a click."""

from actiondecomp.bundle import read_bundle
from actiondecomp.gaussians.state import CohortState
from actiondecomp.pipeline import read_table, run_script, write_csv, write_text
from actiondecomp.populations import apply_populations
from actiondecomp.preprocessing import Preprocessing
from actiondecomp.qc import alternative_fits, least_squares_fits, qc_page, source_knees


def main(smk):
    p, pops = smk.params, smk.params.populations
    bundle = read_bundle(smk.input.bundle, truth=False)
    table = apply_populations(read_table(smk.input.table), pops["order"], pops["classes"], where=smk.input.table)
    prep = Preprocessing.from_dict(p.preprocessing)
    state = CohortState.concat(CohortState.load(path) for path in smk.input.states)
    alternatives = alternative_fits(bundle.trials, state, table, ambiguity_threshold=p.ambiguity_threshold)
    # a cohort-estimator table (no ambiguity column): each trial's own least-squares fit beside it
    least_squares = {} if "ambiguity_1" in table.columns else least_squares_fits(
        bundle.trials, bundle.angles, table, preprocessing=prep, c_bounds=p.c_bounds)
    page, index = qc_page(bundle.trials, bundle.angles, table, preprocessing=prep, order=pops["order"],
                          sources=source_knees(bundle.meta, set(table["trial_id"].astype(str))),
                          alternatives=alternatives, least_squares=least_squares, ambiguity_threshold=p.ambiguity_threshold,
                          title=f"Quality control: {smk.wildcards.dataset}, {p.setting}", processes=smk.threads)
    print(f"{len(index)} panels, {int(index['ambiguous'].sum())} ambiguous ST-1 fits "
          f"({len(alternatives)} alternatives, {len(least_squares)} least-squares fits drawn)")
    write_csv(index, smk.output.index)
    write_text(page, smk.output.html)


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
