# Miniature dataset for CI and tests/workflow/: the same workflow as the
# study, on 30 simulated trials, a three-point sweep and small resampling counts.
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
