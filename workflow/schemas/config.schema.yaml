$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the actiondecomp workflow (config.yaml). Every key has a
  default here, so an empty config runs the paper's study on the simulated cohort.
  Checked when the workflow is parsed, before any job runs, by
  actiondecomp.pipeline.study.load_study (workflow/rules/common.smk): this schema
  strictly (an integer key refuses 6.0, numbers must be finite, a pattern must match
  the whole string), its defaults filled in, then the library's own checks.
type: object
additionalProperties: false
properties:
  dataset:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
    maxLength: 100
    default: jump_study
    description: "names the results folder results/<dataset>/: 1-100 letters, digits, '_', '.' or '-', starting with a letter or digit"

  ingest:
    type: object
    default: {}
    additionalProperties: false
    properties:
      source:
        type: string
        enum: [simulate, manifest]
        default: simulate
        description: "'simulate' (the cohort simulator) or 'manifest' (import the files a manifest CSV lists)"
      manifest:
        type: ["string", "null"]
        default: null
        description: path of the manifest CSV (trial_id, participant, population, path, ...), needed when source is 'manifest'
      options:
        type: object
        default: {}
        x-keep-strings: true
        description: >-
          options of actiondecomp.importer.read_trial for every trial (may hold population_class);
          checked by actiondecomp.importer.ImportOptions when the workflow is parsed
        properties:
          population_class:
            type: object
            additionalProperties: {type: string, minLength: 1}
            description: >-
              population -> developmental class entries the importer records in the bundle's dev_class
              column (besides actiondecomp.conventions.POPULATION_CLASS); the figures and tests group by
              populations.classes, whatever the bundle records

  simulation:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      fields of actiondecomp.simulate.SimulationConfig (units, sources and defaults in its
      docstring); a field left out keeps the simulator's default, and SimulationConfig
      checks the combinations (e.g. n_participants <= n_trials, duration 0.7-0.9 s)
    properties:
      seed:
        type: integer
        minimum: 0
        description: root seed of the simulated cohort
      effects:
        type: string
        enum: [default, none]
        description: "'default' population effects or 'none' (null mode)"
      design:
        type: object
        minProperties: 1
        description: "population -> [n_participants, n_trials] (default, when design is left out: the paper's 37 participants / 343 jumps)"
        propertyNames:
          enum: [adult_female, adult_male, td_child_female, td_child_male, dcd_child]
        additionalProperties:
          type: array
          items: {type: integer, minimum: 1}
          minItems: 2
          maxItems: 2
      trials_per_participant_cv: {type: number, minimum: 0, description: relative spread of trials per participant}
      child_age_range:
        type: array
        items: {type: number, minimum: 0}
        minItems: 2
        maxItems: 2
        description: "[min, max] uniform age range of children (years)"
      adult_age_range:
        type: array
        items: {type: number, minimum: 0}
        minItems: 2
        maxItems: 2
        description: "[min, max] uniform age range of adults (years)"
      dcd_p_male: {type: number, minimum: 0, maximum: 1, description: probability that a DCD participant is male}
      duration_s: {type: number, exclusiveMinimum: 0, description: mean segment duration (s)}
      seq_lag: {type: number, description: proximal-to-distal lag of the propulsion keyframes (fraction of the segment)}
      seq_lag_sd: {type: number, minimum: 0, description: trial SD of that lag}
      propulsion_sd: {type: number, minimum: 0, description: trial SD of the propulsion timing shift (fraction of the segment)}
      noise_sd_deg: {type: number, minimum: 0, description: measurement noise SD after low-pass filtering (deg)}
      noise_smooth_frames: {type: number, minimum: 0, description: SD (frames) of the noise's Gaussian low-pass filter}
      participant_tempo_sd_s: {type: number, minimum: 0, description: SD of a participant's mean duration (s)}
      participant_offset_sd_deg:
        type: array
        items: {type: number, minimum: 0}
        minItems: 3
        maxItems: 3
        description: "[hip, knee, ankle] SD of a participant's constant offset (deg)"
      participant_asym_sd_deg: {type: number, minimum: 0, description: SD of a persistent left-minus-right offset (deg)}
      participant_amplitude_logsd:
        type: array
        items: {type: number, minimum: 0}
        minItems: 3
        maxItems: 3
        description: "[hip, knee, ankle] log-SD of a participant's gain on each joint's angles"
      trial_amplitude_logsd:
        type: array
        items: {type: number, minimum: 0}
        minItems: 3
        maxItems: 3
        description: "[hip, knee, ankle] log-SD of a trial's gain on each joint's angles"
      amplitude_hip_ankle_corr: {type: number, minimum: -1, maximum: 1, description: correlation of the hip's and the ankle's log gains}
      participant_joint_lag_sd:
        type: array
        items: {type: number, minimum: 0}
        minItems: 2
        maxItems: 2
        description: "[hip, ankle] SD of a participant's shift of the whole trajectory relative to the knee's (fraction of the segment)"
      trial_joint_lag_sd:
        type: array
        items: {type: number, minimum: 0}
        minItems: 2
        maxItems: 2
        description: "[hip, ankle] SD of a trial's shift of the whole trajectory relative to the knee's (fraction of the segment)"
      participant_keyframe_sd_deg: {type: number, minimum: 0, description: SD of the personal deviation of each keyframe angle (deg)}
      participant_timing_logsd: {type: number, minimum: 0, description: log-SD of the personal stretch of each keyframe interval}
      trial_duration_sd_s: {type: number, minimum: 0, description: trial SD of the duration (s)}
      trial_keyframe_sd_deg: {type: number, minimum: 0, description: trial SD of each keyframe angle, both legs (deg)}
      trial_limb_sd_deg: {type: number, minimum: 0, description: trial SD of each keyframe angle, per leg (deg)}
      trial_timing_logsd: {type: number, minimum: 0, description: log-SD of the trial stretch of each keyframe interval}
      interlimb_lag_frames:
        type: array
        items: {type: number, minimum: 0, maximum: 3}
        minItems: 2
        maxItems: 2
        description: "[min, max] of the uniform lag of the trailing leg (frames)"
      child_trial_sd_scale: {type: number, exclusiveMinimum: 0, description: trial-to-trial variability of children relative to adults}
      adult_landing_hip_deg: {type: number, description: extra hip flexion of adults at landing (deg)}
      adult_landing_knee_deg: {type: number, description: extra knee flexion of adults at landing (deg)}
      dcd_propulsion_shift: {type: number, description: shift of the DCD children's fast extension (fraction of the segment)}
      dcd_propulsion_sd: {type: number, minimum: 0, description: trial SD of that shift}
      dcd_seq_lag_scale: {type: number, minimum: 0, description: proximal-to-distal lag of DCD children relative to the others'}

  decomposition:
    type: object
    default: {}
    additionalProperties: false
    properties:
      n_components:
        type: integer
        minimum: 1
        maximum: 6
        default: 3
        description: k, spatial basis vectors per trial (at most the 6 joints)
      n_gaussians:
        type: integer
        minimum: 1
        maximum: 20
        default: 6
        description: "N, Gaussians per spatio-temporal representation (at most 20, actiondecomp.gaussians.MAX_GAUSSIANS: the paper's largest; each trial needs at least 2N frames)"
      c_bounds:
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
        default: [-1, 1]
        description: "[lo, hi] bounds of every linear weight c"
      units:
        type: string
        enum: [radians, degrees]
        default: radians
      center:
        type: boolean
        default: true
      scaling:
        oneOf:
          - {type: string, enum: [sb1_peak, none]}
          - {type: number, exclusiveMinimum: 0}
        default: sb1_peak
        description: "'sb1_peak', 'none' or a positive number"
      sign_convention:
        type: string
        enum: [sum_positive, max_abs_positive]
        default: sum_positive
      estimator:
        type: string
        enum: [cohort, lsq]
        default: cohort
        description: "cohort: every trial fitted toward a template and prior estimated from the whole cohort (actiondecomp.gaussians.cohort; the study's default); lsq: the paper's per-trial least squares (the search of decomposition.fit, with its ambiguity flag)"
      fit:
        $ref: "#/$defs/fit_options"
        default: {}
        description: "options of the least-squares search, actiondecomp.gaussians.fit_gaussians ({} = library defaults; cohort_rounds sets the number of pool passes over all chunks; used by estimator lsq); c_bounds and the preprocessing keys belong under decomposition"
      batch_size:
        type: integer
        minimum: 1
        default: 400
        description: trials per decomposition job

  sweep:
    type: object
    default: {}
    additionalProperties: false
    properties:
      n_gaussians:
        type: array
        items: {type: integer, minimum: 1, maximum: 20}
        minItems: 1
        uniqueItems: true
        default: [2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
        description: values of N for the R^2-vs-N sweep (Fig. 5)
      fit:
        $ref: "#/$defs/fit_options"
        default: {n_random_starts: 2, screen_iter: 8, n_polish: 1, swap_rounds: 0, n_perturb: 0, cohort_rounds: 0, atlas: none}
        description: fit_gaussians options of the sweep (R^2 only, so a cheaper start strategy)

  kde:
    type: object
    default: {}
    additionalProperties: false
    properties:
      bandwidth:
        oneOf:
          - {type: string, enum: [normal_reference, silverman, scott]}
          - {type: number, exclusiveMinimum: 0}
        default: normal_reference
        description: "a rule ('normal_reference' = MATLAB ksdensity's, 'silverman', 'scott') or a positive number"
      grid_points:
        type: integer
        minimum: 2
        default: 100
        description: points of the density grids over [0, 1] (tau) and [-1, 1] (c)
      boundary:
        type: string
        enum: [reflect, none]
        default: reflect
        description: "'reflect': kernels reflected at the bounds of tau [0, 1] and c [-1, 1], so each density integrates to 1 on its support and does not pile at or dip before a bound (actiondecomp.stats.kde); 'none': unbounded kernels, as MATLAB ksdensity's default"

  populations:
    type: object
    default: {}
    additionalProperties: false
    properties:
      order:
        type: ["array", "null"]
        items: {type: string}
        minItems: 1
        default: null
        description: "population ids in plot order; null (the default): every population with trials, in the order the manifest first lists them (simulate: the design's populations in the order of actiondecomp.conventions.POPULATIONS). When given, every population named must have trials; trials of other populations are left out of figures and tests (with a warning)"
      classes:
        type: object
        additionalProperties: {type: string, minLength: 1}
        default:
          adult_female: adult
          adult_male: adult
          td_child_female: td_child
          td_child_male: td_child
          dcd_child: dcd_child
        description: population -> developmental class (the factor of the tests and of Fig. 7)

  tests:
    type: object
    default: {}
    additionalProperties: false
    properties:
      parameters:
        type: array
        items: {type: string}
        minItems: 1
        default: [c_1_2, c_1_6]
        description: decomposition-table columns compared between classes
      n_boot:
        type: integer
        anyOf: [{const: 0}, {minimum: 100}]
        default: 2000
        description: >-
          participant-bootstrap resamples: 0 skips the bootstrap rows, otherwise at least 100
          (with fewer, a 95% percentile CI can miss its own estimate)
      seed:
        type: integer
        minimum: 0
        default: 0
      lrt:
        type: boolean
        default: true
        description: also run the ML likelihood-ratio test (permutation p, and the naive chi-square p beside it)
      lrt_permutations:
        type: integer
        minimum: 0
        default: 999
        description: >-
          relabellings of the participants' classes for the likelihood-ratio test's permutation p
          (p = (1 + #{LR_perm >= LR}) / (1 + lrt_permutations); 0 gives no p)
      unambiguous:
        type: boolean
        default: true
        description: >-
          also run every class test, and draw Fig. 7's densities, on the trials whose ST-1 fit is unambiguous
          (decomposition column ambiguity_1 >= ambiguity_threshold; subset 'unambiguous' in tests.csv)
      ambiguity_threshold:
        type: ["number", "null"]
        minimum: 1
        default: null
        description: >-
          a fit is unambiguous when its ambiguity (lowest residual among minima whose c differs by > 0.3,
          over its own residual) is at least this; null: the library's (actiondecomp.gaussians.AMBIGUOUS,
          1.01 = no such minimum within 1 % of its residual)

  discrimination:
    type: object
    default: {}
    additionalProperties: false
    properties:
      n_permutations:
        type: integer
        anyOf: [{const: 0}, {minimum: 19}]
        default: 500
        description: >-
          label permutations of the permutation p: 0 skips it, otherwise at least 19
          (p = (1 + #null >= observed) / (1 + n) cannot reach 0.05 with fewer)
      n_boot:
        type: integer
        anyOf: [{const: 0}, {minimum: 100}]
        default: 2000
        description: >-
          participant-bootstrap resamples of the balanced-accuracy CIs: 0 skips them, otherwise
          at least 100 (with fewer, a 95% percentile CI can miss its own estimate)
      seed:
        type: integer
        minimum: 0
        default: 0
        description: seed of the permutations and the bootstrap

  calibration:
    type: object
    default: {}
    additionalProperties: false
    properties:
      n_cohorts:
        type: integer
        minimum: 1
        default: 200
        description: simulated cohorts with the planted effects (power), and null cohorts unless n_null_cohorts is set
      n_null_cohorts:
        type: [integer, "null"]
        minimum: 1
        default: null
        description: >-
          simulated null cohorts (false-positive rate), if different from n_cohorts; 1000 gives the rate a
          Monte-Carlo SE of 0.007
      batches:
        type: integer
        minimum: 1
        default: 4
        description: jobs the cohorts are split into
      search:
        type: string
        enum: [study, light]
        default: study
        description: >-
          with decomposition.estimator lsq, the ST search of the calibration cohorts (the cohort
          estimator has none: its calibration cohorts are fitted as the study is): "study" (decomposition.fit itself) or "light"
          (actiondecomp.gaussians.options.SEARCHES: the atlas screen and one cohort pass over
          decomposition.fit, ~4.5x cheaper). On the same cohorts "light" gives similar false-positive
          rates but a higher power than the study's search (benchmarks/results/calibration_default.md):
          a quick check of the false-positive rates, not the calibration of the study's fit
      first_seed:
        type: integer
        minimum: 0
        default: 0
      alpha:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.05

  compare:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      the alternative temporal models on the study's spatial basis (workflow/rules/compare.smk).
      Keys whose default is another section's value, or the library's, are filled in by
      actiondecomp.pipeline.study.load_study.
    properties:
      orders:
        type: object
        default: {}
        additionalProperties: false
        description: >-
          model -> the orders (basis functions per component) it is fitted with, the models in
          the comparison's table order (actiondecomp.models.MODELS); a model left out is fitted
          with the library's orders (actiondecomp.models.DEFAULT_ORDERS; pca: 1 .. compare.n_components)
        properties:
          gaussian_fixed:
            type: array
            items: {type: integer, minimum: 1, maximum: 20}
            uniqueItems: true
            description: "Gaussians per component, the study's fixed widths"
          gaussian_free:
            type: array
            items: {type: integer, minimum: 1, maximum: 20}
            uniqueItems: true
            description: "Gaussians per component with fitted widths (multistart fits, the slow model)"
          fourier:
            type: array
            items: {type: integer, minimum: 1}
            uniqueItems: true
            description: "harmonics per component"
          bspline:
            type: array
            items: {type: integer, minimum: 1}
            uniqueItems: true
            description: "B-spline basis functions per component"
          pca:
            type: array
            items: {type: integer, minimum: 1, maximum: 6}
            uniqueItems: true
            description: "principal components of the trial (default: 1 .. compare.n_components)"
      n_components:
        type: integer
        minimum: 1
        maximum: 6
        description: "spatial basis vectors of every model (default: decomposition.n_components)"
      width_bounds:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
        default: [0.02, 1.0]
        description: "[lo, hi] bounds of the free Gaussian widths (fraction of the trial)"
      free_width:
        type: object
        default: {}
        additionalProperties: false
        description: "options of actiondecomp.models.fit_free_width_gaussians ({} = its defaults; its starts are the fixed-width fits)"
        properties:
          engine:
            type: string
            enum: [batched, varpro]
            description: "'batched' projected LM with random starts, or the generic varpro from the fixed-width start alone"
          n_random_starts: {type: integer, minimum: 0, description: random starts screened besides the fixed-width start}
          screen_iter: {type: integer, minimum: 1, description: LM iterations of each random start's screening}
          max_iter: {type: integer, minimum: 1, description: LM iteration cap of the final fits}
          seed: {type: integer, minimum: 0, description: seed of the random starts}
      fourier_closed:
        type: boolean
        default: false
        description: "time u = i/(T-1), so the last frame closes the period (false: u = i/T)"
      spline_degree:
        type: integer
        minimum: 1
        default: 3
        description: degree of the B-splines (3 = cubic)
      target:
        type: integer
        minimum: 1
        description: "temporal parameters per component at which the models' ST-1 sets are discriminated (default: 2 * decomposition.n_gaussians)"
      phase_bins:
        type: integer
        minimum: 1
        default: 10
        description: equal bins of normalised time for the residual by phase
      n_permutations:
        type: integer
        anyOf: [{const: 0}, {minimum: 19}]
        description: "label permutations of the discrimination (default: discrimination.n_permutations): 0 or at least 19"
      n_boot:
        type: integer
        anyOf: [{const: 0}, {minimum: 100}]
        description: "participant-bootstrap resamples of the discrimination (default: discrimination.n_boot): 0 or at least 100"
      seed:
        type: integer
        minimum: 0
        description: "seed of the discrimination (default: discrimination.seed)"

  spm:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      statistical parametric mapping of the time-normalised curves between developmental
      classes (workflow/rules/spm.smk, actiondecomp.stats.spm): one curve per participant,
      one-way SPM{F} and pairwise two-sample SPM{t}, random-field-theory thresholds (spm1d)
    properties:
      alpha:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.05
        description: family-wise level of each curve's omnibus SPM{F}, and of its class pairs together
      n_points:
        type: integer
        minimum: 11
        maximum: 1001
        default: 101
        description: points every trial is time-normalised to (0 % = first frame, 100 % = last)
      correction:
        type: string
        enum: [sidak, bonferroni]
        default: sidak
        description: "level of each pairwise SPM{t}: sidak 1 - (1 - alpha)^(1/m), bonferroni alpha / m, m pairs"
      variables:
        type: array
        items:
          type: string
          enum: [l_hip, r_hip, l_knee, r_knee, l_ankle, r_ankle, z_1]
        minItems: 1
        uniqueItems: true
        default: [l_hip, r_hip, l_knee, r_knee, l_ankle, r_ankle, z_1]
        description: curves compared, the six joint angles (degrees) and z_1 (SB-1 projection under the decomposition's preprocessing)
      min_participants:
        type: ["integer", "null"]
        minimum: 2
        default: null
        description: "a class with fewer participants gets a warning in stats/spm.md and the log; null: the library's (actiondecomp.stats.subsets.MIN_PARTICIPANTS, 3)"

# The options of actiondecomp.gaussians.fit_gaussians, shared by decomposition.fit
# and sweep.fit (and, through decomposition.fit, the fixed-width models of
# compare). Their names, defaults and limits are those of
# actiondecomp.gaussians.FitOptions, which checks every key when the workflow is
# parsed (an unknown key is refused by name), as ImportOptions checks
# ingest.options.
$defs:
  fit_options:
    type: object
    description: options of actiondecomp.gaussians.fit_gaussians, the fields of actiondecomp.gaussians.FitOptions (checked by it)
