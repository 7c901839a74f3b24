# Miniature dataset for CI and tests/workflow/: the same workflow as the
# study, on 30 simulated trials, a three-point sweep, small resampling counts
# and a lighter search.
# snakemake -j2 --configfile tests/mini/config.yaml   (well under a minute)

dataset: mini

ingest:
  source: simulate

simulation:
  seed: 7
  effects: default
  # two participants and six trials per population
  design:
    adult_female: [2, 6]
    adult_male: [2, 6]
    td_child_female: [2, 6]
    td_child_male: [2, 6]
    dcd_child: [2, 6]

decomposition:
  n_components: 3
  n_gaussians: 6
  # three chunks, so the merge is exercised
  batch_size: 12
  # A lighter search than the study's (every phase but swaps and perturbations,
  # which tests/unit cover): 75 CPU-s for the whole run instead of 110. The two
  # cohort rounds of the default stay, so the chunked passes are exercised.
  fit: {n_random_starts: 8, n_polish: 2, swap_rounds: 0, n_perturb: 0, atlas: jumps, atlas_rows: 512, atlas_screen: 16, atlas_polish: 4}

sweep:
  n_gaussians: [2, 4, 6]

tests:
  n_boot: 100

discrimination:
  n_permutations: 20
  n_boot: 100

calibration:
  n_cohorts: 4
  batches: 2
  # the lighter search, so that the workflow runs it (the study's is the default)
  search: light
