# The study of the paper (Figs 4-7) on the simulated cohort.
# Schema, defaults and the meaning of every key: workflow/schemas/config.schema.yaml.
# Results go to results/<dataset>/; the HTML report is built afterwards with
#   snakemake --report results/<dataset>/report.html

dataset: jump_study

ingest:
  # simulate: the cohort simulator (the paper's 343 jumps are not public);
  # manifest: import the capture files listed in ingest.manifest.
  source: simulate
  manifest: null
  # read_trial options for every imported trial (see actiondecomp.importer).
  options: {}

# Fields of actiondecomp.simulate.SimulationConfig; those left out keep the
# simulator's defaults (design = the paper's 37 participants / 343 jumps).
# The design is deliberately not written here: config files given with
# --configfile are merged into this one key by key, so a design listed here
# would leak populations into a smaller design given elsewhere.
simulation:
  seed: 20240611
  effects: default

decomposition:
  n_components: 3       # k = 3 spatial basis vectors (paper 4.2)
  n_gaussians: 6        # N = 6 Gaussians per ST representation (paper 4.2, Fig. 5)
  c_bounds: [-1, 1]     # paper 4.2
  # The paper is silent on these three; the defaults reproduce its reported facts
  # (see actiondecomp.decompose).
  units: radians
  center: true
  scaling: sb1_peak
  sign_convention: sum_positive
  # fit_gaussians options; {} = the library default (at N = 6: the atlas screen, 100
  # random starts, all-pair swaps, iterated local search, two cohort passes: within 1%
  # of the best-known optimum in ~83% of the reference bank's series,
  # benchmarks/results/start_strategy.md); the alternative-models comparison refits
  # every N with these options too.
  fit: {}
  # ~1 s of process start per job, so trials are batched; 343 trials fit one job.
  batch_size: 400

sweep:
  n_gaussians: [2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
  # The sweep only needs R^2, and fits 3 series x 343 trials x 19 N: the full
  # strategy costs ~280 ms per series at N = 20, this one ~8 ms (measured; a single
  # start to convergence is slower at large N, it walks long valleys).
  fit: {n_random_starts: 2, screen_iter: 8, n_polish: 1, swap_rounds: 0, n_perturb: 0, cohort_rounds: 0, atlas: none}

kde:
  # MATLAB ksdensity's rule (the paper's), or silverman / scott, or a number.
  bandwidth: normal_reference
  grid_points: 100

populations:
  # order (plot order): left out = every population with trials (the simulation design's, or
  # the manifest's in the order it first lists them); when given, each must have trials
  classes:
    adult_female: adult
    adult_male: adult
    td_child_female: td_child
    td_child_male: td_child
    dcd_child: dcd_child

tests:
  parameters: [c_1_2, c_1_6]   # the two weights the paper singles out (Fig. 7)
  n_boot: 2000
  seed: 0
  lrt: true

discrimination:
  n_permutations: 500
  n_boot: 2000
  seed: 0

# Statistical parametric mapping of the curves: where in the jump the classes differ.
spm:
  alpha: 0.05             # family-wise over each curve (random field theory)
  n_points: 101           # time normalisation: 0..100 % of the jump
  correction: sidak       # of the pairwise SPM{t} over the class pairs
  variables: [l_hip, r_hip, l_knee, r_knee, l_ankle, r_ankle, z_1]
  min_participants: 3     # fewer in a class: a warning

# Not part of the default target: snakemake -j2 calibration
calibration:
  n_cohorts: 200
  batches: 4
  # the cohorts' ST search: study (decomposition.fit, ~8 CPU-s a cohort) or light (the
  # atlas screen and one cohort pass, its fits a sixth of the CPU: similar false-positive
  # rates, but more power than the study's own fit has; benchmarks/results/calibration_default.md)
  search: study
  first_seed: 0
  alpha: 0.05
