# A study on real recordings: the public fixtures of tests/data/real/ (three
# OpenCap drop jumps, trimmed to their OpenSim processing window, and a Vicon
# countermovement jump, right side only), listed in config/real_jumps_manifest.csv
# with their per-trial options (jump_type, frame_rate, units, side, ...).
#
#   snakemake -j2 --configfile config/real_jumps.yaml \
#       results/real_jumps/decomposition/k3_N6/params.csv \
#       results/real_jumps/figures/k3_N6/fig4_r2_by_joint.png \
#       results/real_jumps/figures/k3_N6/fig5_r2_vs_n.png \
#       results/real_jumps/figures/k3_N6/fig6_spatial_basis.png
#
# (tests/workflow/test_real_data.py runs exactly this). The four jumps are all
# adults, so the grouping of the figures here is the jump type: two populations,
# each its own class. The class statistics, Fig. 7 and the model comparison of
# the default target need more participants per group than one Vicon jump.

dataset: real_jumps

ingest:
  source: manifest
  # relative to the folder snakemake runs in (the repository)
  manifest: config/real_jumps_manifest.csv
  options: {}

# populations.order is left out: the manifest's populations, in the order it
# first lists them (drop_jump, countermovement_jump)
populations:
  classes:
    drop_jump: drop_jump
    countermovement_jump: countermovement_jump

decomposition:
  batch_size: 10

sweep:
  n_gaussians: [2, 4, 6, 8]
