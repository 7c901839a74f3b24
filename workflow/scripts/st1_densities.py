"""Fig. 7: ST-1 Gaussians and the class densities of tau_1,j and c_1,j (all trials and unambiguous fits)."""

from actiondecomp import figures
from actiondecomp.bundle import read_trials_table
from actiondecomp.stats.kde import default_st1_parameters, subset_densities
from actiondecomp.pipeline import read_study_table, run_script, write_csv, write_text
from actiondecomp.plotting import save_figure


def main(smk):
    pops = smk.params.populations
    class_order = pops["class_order"]
    table = read_study_table(smk.input.table, pops)
    n_frames = read_trials_table(smk.input.bundle).set_index("trial_id")["n_frames"]
    gaussians = figures.st1_gaussians_table(table, n_frames, class_order)
    threshold = smk.params.ambiguity_threshold
    densities, missing = subset_densities(table, default_st1_parameters(table), bandwidth=smk.params.bandwidth,
                                          grid_points=smk.params.grid_points, classes=class_order,
                                          subsets=smk.params.subsets, ambiguity_threshold=threshold,
                                          boundary=smk.params.boundary)
    notes = figures.fig7_notes(class_order, missing, threshold if "unambiguous" in smk.params.subsets else None,
                               densities=densities)
    for note in notes:
        print(note)
    write_csv(gaussians, smk.output.gaussians)
    write_csv(densities, smk.output.densities)
    bandwidths = figures.bandwidth_table(densities)
    write_csv(bandwidths, smk.output.bandwidths)
    with open(smk.input.caption_template) as fh:
        write_text(figures.bandwidth_caption(fh.read(), bandwidths, notes), smk.output.caption)
    save_figure(figures.plot_st1(gaussians, densities, notes), smk.output.png, smk.output.svg, style="paper")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
