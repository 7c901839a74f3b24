"""The workflow's config, loaded once: every check, every default, then the typed,
frozen records the rules read (`StudyConfig`).

    study = load_study(config, "workflow/schemas/config.schema.yaml", given=...)

`load_study` is the one entry; its steps, in order, all before any job runs:

1. an empty mapping a config file or ``--config`` gives where the merge keeps other
   keys (`configfile.ignored_empty_mappings`);
2. ``--config`` strings restored to the types the schema means (`config.coerce_cli_strings`);
3. the schema, strictly, filling its defaults (`config.check_schema`: integers are
   ints, numbers finite, patterns match the whole string);
4. the trials the ingest step will give, the manifest read once (`config.study_trials`),
   and the captures it lists checked;
5. the defaults that are not the schema's: the library's (``tests.ambiguity_threshold``,
   ``spm.min_participants``, ``compare.orders``), the trials' (``populations.order``)
   and other sections' (the rest of ``compare``);
6. what a schema cannot express (`config.check_config`: the fit sections by
   `FitOptions`, the preprocessing by `Preprocessing`, ``ingest.options`` by
   `ImportOptions`, the populations against the trials, ...);
7. the records.

Every failure is a one-line ValueError ``config KEY: PROBLEM``. The config is filled
in place (provenance.json records it as run). The library parts are imported inside
the functions that need them, so parsing the workflow loads no plotting package.

The records' fields are plain values (str, int, float, bool, list, dict): the rules
pass them to their scripts as params, and Snakemake reruns a job when a param changes
only for such values (it does not compare other objects).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field, fields

__all__ = ["StudyConfig", "TestSettings", "KdeSettings", "DiscriminationSettings", "CalibrationSettings",
           "SpmSettings", "CompareSettings", "load_study", "BUNDLE"]

BUNDLE = "results/{dataset}/ingest/bundle"
"""The import's output folder, relative to the workflow's working directory."""


class _Section:
    """A config section as a frozen record: one field per schema key, defaults filled."""

    @classmethod
    def from_config(cls, section: dict):
        return cls(**{f.name: copy.deepcopy(section[f.name]) for f in fields(cls)})


@dataclass(frozen=True)
class TestSettings(_Section):
    """``tests``: the class tests (actiondecomp.stats.class_tests.compare_classes).

    parameters: decomposition-table columns compared; n_boot, seed: participant
    bootstrap; lrt, lrt_permutations: the likelihood-ratio test; unambiguous: also
    the unambiguous fits; ambiguity_threshold: the library's when the config says null."""

    __test__ = False  # not a pytest class
    parameters: list
    n_boot: int
    seed: int
    lrt: bool
    lrt_permutations: int
    unambiguous: bool
    ambiguity_threshold: float


@dataclass(frozen=True)
class KdeSettings(_Section):
    """``kde``: Fig. 7's densities (bandwidth rule or value, grid_points, boundary)."""

    bandwidth: str | float
    grid_points: int
    boundary: str


@dataclass(frozen=True)
class DiscriminationSettings(_Section):
    """``discrimination``: label permutations, bootstrap resamples and their seed."""

    n_permutations: int
    n_boot: int
    seed: int


@dataclass(frozen=True)
class CalibrationSettings(_Section):
    """``calibration``: cohorts (power; null cohorts, n_cohorts when null), batches,
    search ("study" or "light"), first_seed, alpha."""

    n_cohorts: int
    n_null_cohorts: int | None
    batches: int
    search: str
    first_seed: int
    alpha: float


@dataclass(frozen=True)
class SpmSettings(_Section):
    """``spm``: alpha, n_points, correction, variables, min_participants (the
    library's when the config says null)."""

    alpha: float
    n_points: int
    correction: str
    variables: list
    min_participants: int


@dataclass(frozen=True)
class CompareSettings(_Section):
    """``compare``, every default filled (the library's orders, other sections' counts):
    orders {model: [orders]} in the models' table order; n_components; width_bounds;
    free_width (fit_free_width_gaussians options); fourier_closed; spline_degree;
    target; phase_bins; n_permutations, n_boot, seed of the discrimination."""

    orders: dict
    n_components: int
    width_bounds: list
    free_width: dict
    fourier_closed: bool
    spline_degree: int
    target: int
    phase_bins: int
    n_permutations: int
    n_boot: int
    seed: int


@dataclass(frozen=True)
class StudyConfig:
    """What the rules read from a loaded config (`load_study`); nothing else of the
    config reaches a rule.

    dataset: the results folder's name; source: "simulate" or "manifest"; manifest:
    its path (or None); captures: the files the manifest lists, as the import reads
    them (() for a simulated study); import_options: ``ingest.options``, checked;
    n_trials: trials the ingest step will produce; chunks: (start, stop) trial ranges
    of the decomposition jobs; k, n: components and Gaussians; c_bounds: [lo, hi];
    preprocessing: the `Preprocessing` fields (`Preprocessing.to_dict`); fit,
    sweep_fit: the fit sections, complete (`FitOptions.to_dict`); calibration_fit: the
    calibration cohorts' fit options (``fit`` with the ``calibration.search`` overrides
    of `actiondecomp.gaussians.options.SEARCHES`); cohort_passes: cohort passes after
    pass 1 (least squares; 0 for the cohort estimator, whose chunks share one prior);
    estimator: "cohort" or "lsq"; sweep_n: the sweep's N, sorted; populations: {order,
    classes, class_order}, the grouping of every figure and test (class_order: classes
    in order of their first population); test_subsets: "all" and, unless
    tests.unambiguous is false or the estimator has no ambiguity flag, "unambiguous";
    simulation: every simulator field (`SimulationConfig.to_dict`); tests, kde,
    discrimination, calibration, spm, compare: those sections' records;
    calibration_jobs: the seeds of each calibration batch; config: the whole config
    as loaded, every default filled (provenance.json records it).
    """

    dataset: str
    source: str
    manifest: str | None
    n_trials: int
    chunks: tuple
    k: int
    n: int
    c_bounds: list
    preprocessing: dict
    fit: dict
    sweep_fit: dict
    cohort_passes: int
    sweep_n: list
    populations: dict
    test_subsets: list
    simulation: dict
    compare: CompareSettings
    tests: TestSettings
    kde: KdeSettings
    discrimination: DiscriminationSettings
    calibration: CalibrationSettings
    spm: SpmSettings
    captures: tuple = ()
    import_options: dict = field(default_factory=dict)
    calibration_jobs: list = field(default_factory=list)
    calibration_fit: dict = field(default_factory=dict)
    estimator: str = "cohort"
    config: dict = field(default_factory=dict)


def load_study(config: dict, schema_path, given: dict | None = None) -> StudyConfig:
    """Check ``config`` and fill its defaults (in place); return the `StudyConfig`.

    schema_path: workflow/schemas/config.schema.yaml; given: {where: mapping} of what
    Snakemake merged into ``config`` (each config file as `configfile.read_config_files`
    read it, and ``"--config"``: the command line's values), for the check only the
    separate pieces allow (step 1 of the module docstring). Raises ValueError (one
    line, naming the key) for anything wrong in any section.
    """
    import yaml
    from snakemake.utils import update_config

    from .config import check_config, check_schema, coerce_cli_strings, readable_validation_error, study_trials
    from .configfile import ignored_empty_mappings

    with open(schema_path) as fh:
        schema = yaml.safe_load(fh)
    try:
        # 1. a {} is ignored only where an EARLIER piece holds keys (a later file's keys
        # replace an earlier {} as they should): each piece against the merge of those before it
        before: dict = {}
        for where, piece in (given or {}).items():
            ignored_empty_mappings(piece or {}, before, where)
            update_config(before, copy.deepcopy(piece or {}))  # Snakemake's own merge
        coerce_cli_strings(config, schema)  # 2
        check_schema(config, schema)  # 3
        trials = study_trials(config["ingest"], config["simulation"])  # 4
        if trials.source == "manifest":
            _check_captures(trials.manifest, trials.captures, config["dataset"])
        _fill_defaults(config, trials)  # 5
        check_config(config, trials)  # 6
    except Exception as e:  # jsonschema's errors dump the schema: one line is enough
        if not isinstance(e, ValueError) and type(e).__name__ != "ValidationError":
            raise
        raise ValueError(readable_validation_error(e)) from None
    return _records(config, trials)  # 7


def _fill_defaults(config: dict, trials) -> None:
    """Fill the keys whose default is not the schema's: the library's (null or absent
    in the schema), the trials' and other sections' values."""
    from ..gaussians.fit import AMBIGUOUS
    from ..models.registry import DEFAULT_ORDERS, MODELS
    from ..stats.subsets import MIN_PARTICIPANTS

    if config["tests"].get("ambiguity_threshold") is None:
        config["tests"]["ambiguity_threshold"] = AMBIGUOUS
    if config["spm"].get("min_participants") is None:
        config["spm"]["min_participants"] = MIN_PARTICIPANTS
    pops = config["populations"]
    if pops.get("order") is None:
        pops["order"] = list(trials.populations)
    dec = config["decomposition"]
    compare = config["compare"]
    orders = compare["orders"]
    for model, default in DEFAULT_ORDERS.items():
        orders.setdefault(model, list(default))
    compare.setdefault("n_components", dec["n_components"])
    compare.setdefault("target", 2 * dec["n_gaussians"])
    for key in ("n_permutations", "n_boot", "seed"):
        compare.setdefault(key, config["discrimination"][key])
    orders.setdefault("pca", list(range(1, compare["n_components"] + 1)))
    # in the table order of the models (actiondecomp.models.MODELS)
    compare["orders"] = {model: orders[model] for model in MODELS}


def _check_captures(manifest, captures, dataset: str) -> None:
    """A capture the manifest lists that does not exist, and captures kept inside the
    bundle folder (they would be deleted when Snakemake clears that folder before the
    import): refused before any job runs."""
    import os

    bundle = os.path.realpath(BUNDLE.format(dataset=dataset))
    for path in [manifest, *captures]:
        if not os.path.exists(path):
            # the import reads every capture, and provenance.json hashes them: a capture deleted
            # after an import would otherwise leave a bundle and a record of a file that is gone
            raise ValueError(f"config ingest.manifest: {path}, listed in {manifest}, does not exist; restore it, "
                             f"or delete its row from the manifest (the import then runs again without it)")
        real = os.path.realpath(path)
        if real == bundle or real.startswith(bundle + os.sep):
            raise ValueError(f"config ingest.manifest: {path} lies inside the import's output folder "
                             f"{BUNDLE.format(dataset=dataset)}, which the import replaces (it would be deleted); "
                             f"move it out of results/")


def _records(config: dict, trials) -> StudyConfig:
    """The StudyConfig of a checked, filled config."""
    from ..gaussians.options import SEARCHES, FitOptions
    from ..populations import class_order
    from ..preprocessing import PREPROCESSING_KEYS, Preprocessing
    from ..seeds import calibration_jobs
    from .chunks import chunk_ranges

    ingest, dec, pops = config["ingest"], config["decomposition"], config["populations"]
    k, n = dec["n_components"], dec["n_gaussians"]
    fit = FitOptions.from_dict(dec["fit"])
    cal = config["calibration"]
    return StudyConfig(
        dataset=config["dataset"], source=ingest["source"], manifest=ingest.get("manifest"),
        captures=trials.captures, import_options=copy.deepcopy(ingest["options"]), n_trials=trials.n_trials,
        chunks=tuple(chunk_ranges(trials.n_trials, dec["batch_size"])), k=k, n=n,
        c_bounds=[float(v) for v in dec["c_bounds"]],
        preprocessing=Preprocessing.from_dict({key: dec[key] for key in PREPROCESSING_KEYS}).to_dict(),
        fit=fit.to_dict(), sweep_fit=FitOptions.from_dict(config["sweep"]["fit"]).to_dict(),
        cohort_passes=fit.n_cohort_passes if dec["estimator"] == "lsq" else 0, estimator=dec["estimator"],
        sweep_n=sorted(config["sweep"]["n_gaussians"]),
        populations={"order": list(pops["order"]), "classes": dict(pops["classes"]),
                     "class_order": class_order(pops["classes"], pops["order"])},
        # the ambiguity flag is the least-squares search's (the cohort fit searches no minima)
        test_subsets=["all", "unambiguous"] if config["tests"]["unambiguous"] and dec["estimator"] == "lsq"
        else ["all"],
        simulation=trials.simulation, compare=CompareSettings.from_config(config["compare"]),
        tests=TestSettings.from_config(config["tests"]), kde=KdeSettings.from_config(config["kde"]),
        discrimination=DiscriminationSettings.from_config(config["discrimination"]),
        calibration=CalibrationSettings.from_config(cal), spm=SpmSettings.from_config(config["spm"]),
        calibration_jobs=calibration_jobs(cal["n_null_cohorts"] or cal["n_cohorts"], cal["n_cohorts"],
                                          cal["batches"], cal["first_seed"]),
        calibration_fit=fit.replace(**SEARCHES[cal["search"]]).to_dict(),
        config=config,
    )
