"""Cohort simulator: vertical-jump trials with known ground truth.

The paper's 343 jumps are not public, so the workflow's default data source is
this simulator.  Its job is to let the pipeline be tested end to end: it must
produce realistic sagittal hip/knee/ankle curves, with hierarchical
variability (population, participant, trial, measurement) and population
differences whose size and location are known, or none at all (null mode).

How a trial is made
-------------------
1. A **keyframe template** (``KEYFRAMES``, ``TEMPLATE_DEG``, ``TEMPLATE_U``;
   module ``reference``) gives hip, knee and ankle angles at the phase events
   of a countermovement jump (countermovement bottom, propulsion, take-off,
   flight, touchdown, peak landing force, landing peak flexion), read off the
   real adult CMJ in ``REFERENCE_CURVES``.  It is *not* a sum of Gaussians, so
   the paper's decomposition model does not generate the data it is tested on.
2. Population effects (``population_parameters``, module ``effects``),
   participant random effects (tempo, per-joint offsets, a persistent
   left-right asymmetry, a personal "style" deviation of every keyframe, the
   leading leg, a gain on each joint's angles with the hip's and the ankle's
   anti-correlated, a lag of the whole hip and ankle trajectories against
   the knee's, either way) and trial variation (the same gains and lags jump
   to jump, keyframe value and timing jitter, duration, inter-limb lag of
   0-1.5 frames, propulsion timing, proximal-to-distal lag) move the
   keyframes (module ``keyframes``).
3. Shape constraints keep every keyframe set physiological (take-off
   plantarflexion, flight knee angle, peaks where the segmentation expects
   them), then a monotone cubic (PCHIP, bit-compatible with
   ``scipy.interpolate.PchipInterpolator``; module ``pchip``) interpolates
   each joint column at 100 Hz on a window that starts before the
   countermovement bottom and ends after the landing peak (module ``trial``).
4. Low-passed Gaussian noise (measurement error) is added, and the trial is
   segmented on the noisy data the way the paper's expert did: from the
   initial to the final peak knee flexion, choosing the frames so that both
   knees are at a local maximum at the first and last frame.

Everything is vectorised across trials; randomness comes from
``numpy.random.SeedSequence`` streams keyed by (seed, population, participant,
kind) (module ``draws``), so changing the design of one population does not
reshuffle any other, and adding trials to a participant keeps that
participant's first trials.  Module ``cohort`` puts it together.

Modules: ``config`` (`SimulationConfig`, ``PAPER_DESIGN``), ``reference``
(real curves and keyframe template), ``effects`` (planted effects / null mode),
``draws`` (random streams), ``keyframes``, ``pchip``, ``trial`` (one jump's
curves, noise, segmentation), ``cohort`` (`simulate_cohort`).

Public names: ``SimulationConfig``, ``simulate_cohort``,
``simulate_trial_curves``, ``truth_keyframes``, ``population_parameters``,
``PAPER_DESIGN``, ``REFERENCE_CURVES``, ``REFERENCE_FRACTIONS``,
``KEYFRAMES``, ``EFFECT_FLAGS``, ``FRAME_RATE``.
"""


from .._lazy import lazy_names

_LAZY = {
    "simulate_cohort": "cohort",
    "truth_keyframes": "cohort",
    "PAPER_DESIGN": "config",
    "SimulationConfig": "config",
    "K_F1": "reference",
    "K_TD": "reference",
    "K_TO": "reference",
    "REFERENCE_CURVES": "reference",
    "REFERENCE_FRACTIONS": "reference",
    "TEMPLATE_U": "reference",
    "simulate_trial_curves": "trial",
}

__all__ = [
    "K_F1",
    "K_TD",
    "K_TO",
    "PAPER_DESIGN",
    "REFERENCE_CURVES",
    "REFERENCE_FRACTIONS",
    "TEMPLATE_U",
    "SimulationConfig",
    "simulate_cohort",
    "simulate_trial_curves",
    "truth_keyframes",
]

__getattr__, __dir__ = lazy_names(__name__, _LAZY)
