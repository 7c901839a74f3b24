"""The checks of the workflow's config, the steps `actiondecomp.pipeline.study.load_study`
runs in its order (that module's docstring): ``--config`` strings restored to the
schema's types (`coerce_cli_strings`), the schema strictly with its defaults filled
(`check_schema`), the trials the ingest step will give, the manifest read once
(`study_trials`), then what a schema cannot express (`check_config`).  Every failure
is a ValueError or a jsonschema error that `readable_validation_error` turns into one
line ``config KEY: PROBLEM``.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass

from ..gaussians.options import INTEGER_OPTIONS, FitOptions
from ..preprocessing import PREPROCESSING_KEYS, Preprocessing
from ..simulate.config import SimulationConfig

# The importer (scipy.signal, pandas) is imported only where a manifest or import
# options are checked: parsing a simulated study's config must stay light.

__all__ = ["check_config", "check_names", "check_fit_section", "check_schema", "strict_validator", "coerce_cli_strings",
           "readable_validation_error", "StudyTrials", "study_trials", "FIT_SECTIONS"]

FIT_SECTIONS = ("decomposition", "sweep")
"""Config sections whose ``fit`` mapping holds `fit_gaussians` options."""


@dataclass(frozen=True)
class StudyTrials:
    """The trials the ingest step will give, known when the workflow is parsed.

    source: "simulate" or "manifest"; n_trials; populations: those with trials, in
    the order the manifest first lists them (simulate: the design's, in the order of
    `actiondecomp.conventions.POPULATIONS`); manifest: its path (or None); captures:
    the files it lists, in row order, as the import resolves them (() for simulate);
    simulation: every simulator field (`SimulationConfig.to_dict`; the calibration
    simulates cohorts whatever the source).
    """

    source: str
    n_trials: int
    populations: tuple
    simulation: dict
    manifest: str | None = None
    captures: tuple = ()


def study_trials(ingest: dict, simulation: dict | None) -> StudyTrials:
    """The `StudyTrials` of the ``ingest`` and ``simulation`` sections: the simulator's
    design, or the manifest, read once (`actiondecomp.importer.read_manifest`).
    ValueError naming the config key (a manifest's problem ends "(config ingest.manifest)")."""
    from ..conventions import POPULATIONS

    source = ingest.get("source")
    if source not in ("simulate", "manifest"):
        raise ValueError(f"config ingest.source: must be 'simulate' or 'manifest', not {source!r}")
    try:
        sim = SimulationConfig.from_dict(simulation)
    except ValueError as e:
        raise ValueError(f"config simulation: {' '.join(str(e).split())}") from None
    settings = sim.to_dict()
    if source == "simulate":
        design = sim.design
        return StudyTrials(source, int(sum(n_t for _, n_t in design.values())),
                           tuple(p for p in POPULATIONS if design.get(p, (0, 0))[1] > 0), settings)
    manifest = ingest.get("manifest")
    if not manifest:
        raise ValueError("config ingest.manifest: a manifest path is required when ingest.source is 'manifest'")
    from ..importer.manifest import read_manifest, resolve_path

    try:
        table = read_manifest(manifest)
    except ValueError as e:
        raise ValueError(f"{e} (config ingest.manifest)") from None
    return StudyTrials(source, len(table), tuple(dict.fromkeys(p for p in table["population"] if p)), settings,
                       manifest=manifest, captures=tuple(str(resolve_path(manifest, p)) for p in table["path"] if p))


_PARAM = re.compile(r"^(tau|c)_(\d+)_(\d+)$")


def _check_starts(fit: dict, where: str, n_values, what: str) -> None:
    starts = fit.get("starts")
    if starts is None:
        return
    lengths = sorted({len(row) for row in starts})
    wrong = sorted(set(n_values) - set(lengths)) if len(lengths) == 1 else sorted(set(n_values))
    if len(lengths) != 1 or wrong:
        raise ValueError(f"config {where}.starts: rows of {lengths[0] if len(lengths) == 1 else lengths} means, "
                         f"but {what} fits N = {wrong}; give rows of N values for a single N, or leave starts out")


def check_fit_section(fit, where: str) -> None:
    """A fit section, checked by `FitOptions` (the one validation of the fit's options),
    after refusing what a config should not write: c_bounds or a preprocessing key (they
    would reach `decompose_many` twice: named where they belong), 6.0 for an integer, a
    bool for a number."""
    if not isinstance(fit, dict):
        raise ValueError(f"config {where}: must be a mapping of fit options, got {fit!r}")
    overlap = set(fit) & {*PREPROCESSING_KEYS, "c_bounds"}
    if overlap:
        raise ValueError(f"config {where}: fit options {sorted(overlap)} belong under decomposition, not fit")
    for key, value in fit.items():
        if key in INTEGER_OPTIONS and isinstance(value, float) and value.is_integer():
            raise ValueError(f"config {where}.{key}: {value!r} is not an integer (write {int(value)})")
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"config {where}.{key}: {value!r} is not a finite number")
    try:
        FitOptions.from_dict(dict(fit))
    except (TypeError, ValueError) as e:
        raise ValueError(f"config {where}: {' '.join(str(e).split())}") from None


_UNSAFE_NAME = re.compile(r"[<>&\x00-\x1f\x7f]")


def check_names(populations: dict, ingest: dict) -> None:
    """Refuse population and class names holding <, > or & or a control character.

    The names reach the rules' params, which Snakemake's report embeds as raw text in a
    <script> block (a population '<script>...' would run in report.html), and every
    figure, table and page; such a name cannot be shown safely, so it is refused
    before any job.  populations: the config's section (order filled in)."""
    names = [("populations.order", p) for p in populations.get("order") or []]
    names += [("populations.classes", p) for p in populations.get("classes", {})]
    names += [("populations.classes", c) for c in populations.get("classes", {}).values()]
    for key, name in names:
        if isinstance(name, str) and _UNSAFE_NAME.search(name):
            source = (f" (a population of the manifest {ingest.get('manifest')})"
                      if key == "populations.order" and ingest.get("source") == "manifest" else "")
            raise ValueError(f"config {key}: the name {name!r}{source} holds <, > or & or a control character, "
                             f"which the HTML report and the figures cannot show as written; rename it "
                             f"(letters, digits, spaces and _ . - ( ) are safe)")


def check_config(config: dict, trials: StudyTrials) -> None:
    """Checks the JSON schema cannot express; raises ValueError naming the key.

    ``config`` is the config with every default filled; ``trials``: what the ingest
    step will give (`study_trials`)."""
    from ..populations import check_populations

    ing = config["ingest"]
    # population_class is import_manifest's own key beside the read_trial options (the
    # schema checks it); every other key is a read_trial option
    options = {k: v for k, v in ing["options"].items() if k != "population_class"}
    try:
        if options:
            from ..importer.options import ImportOptions

            ImportOptions.from_any(options)
    except ValueError as e:
        raise ValueError(f"config ingest.options: {' '.join(str(e).split())}") from None
    dec = config["decomposition"]
    for section in FIT_SECTIONS:
        check_fit_section(config[section]["fit"], f"{section}.fit")
    try:
        Preprocessing.from_dict({key: dec[key] for key in PREPROCESSING_KEYS})
    except ValueError as e:
        raise ValueError(f"config decomposition: {' '.join(str(e).split())}") from None
    lo, hi = dec["c_bounds"]
    if not lo < hi:
        raise ValueError(f"config decomposition.c_bounds: need lo < hi, got {dec['c_bounds']}")
    pops = config["populations"]
    check_names(pops, config["ingest"])
    missing = [p for p in pops["order"] if p not in pops["classes"]]
    if missing:
        raise ValueError(f"config populations.classes: no developmental class for {missing}")
    if len(set(pops["order"])) != len(pops["order"]):
        raise ValueError("config populations.order: duplicate population")
    check_populations(pops["order"], set(trials.populations),
                      "the simulation design" if trials.source == "simulate" else f"the manifest {trials.manifest}")
    for p in config["tests"]["parameters"]:
        m = _PARAM.match(p)
        if not m:
            raise ValueError(f"config tests.parameters: {p!r} is not a column like c_1_2 or tau_1_6")
        i, j = int(m.group(2)), int(m.group(3))
        if not (1 <= i <= dec["n_components"] and 1 <= j <= dec["n_gaussians"]):
            raise ValueError(f"config tests.parameters: {p!r} needs component {i} <= "
                             f"decomposition.n_components={dec['n_components']} and Gaussian {j} <= "
                             f"decomposition.n_gaussians={dec['n_gaussians']}")
    # the same fit options reach every N of their section: explicit starts fix N
    compare_orders = config["compare"]["orders"]
    gaussian_orders = [*compare_orders.get("gaussian_fixed", []), *compare_orders.get("gaussian_free", [])]
    _check_starts(dec["fit"], "decomposition.fit", [dec["n_gaussians"], *gaussian_orders],
                  "the decomposition (decomposition.n_gaussians) with the fixed- and free-width models of compare")
    _check_starts(config["sweep"]["fit"], "sweep.fit", config["sweep"]["n_gaussians"], "sweep.n_gaussians")


def strict_validator(schema: dict, fill_defaults: bool = False):
    """A Draft 2020-12 validator of ``schema`` whose ``integer`` refuses 6.0, whose
    ``number`` refuses NaN and inf, and whose ``pattern`` ending in ``$`` does not
    accept a trailing newline (ECMA-262 semantics, which the schema's regexes are
    written in; Python's ``$`` also matches before a final newline).  fill_defaults:
    a property the instance lacks is set to (a copy of) its schema ``default`` before
    the properties are checked, as Snakemake's ``validate`` fills a config."""
    from jsonschema import Draft202012Validator, ValidationError, validators

    def is_integer(checker, instance):
        return isinstance(instance, int) and not isinstance(instance, bool)

    def is_number(checker, instance):
        return (isinstance(instance, (int, float)) and not isinstance(instance, bool)
                and math.isfinite(instance))

    def pattern(validator, regex, instance, schema):
        if not validator.is_type(instance, "string"):
            return
        if not re.search(regex, instance) or (regex.endswith("$") and instance.endswith("\n")):
            yield ValidationError(f"{instance!r} does not match {regex!r}")

    check_properties = Draft202012Validator.VALIDATORS["properties"]

    def properties(validator, props, instance, schema):
        if fill_defaults and validator.is_type(instance, "object"):
            for name, sub in props.items():
                if "default" in sub and name not in instance:
                    instance[name] = copy.deepcopy(sub["default"])
        yield from check_properties(validator, props, instance, schema)

    checker = Draft202012Validator.TYPE_CHECKER.redefine_many({"integer": is_integer, "number": is_number})
    strict = validators.extend(Draft202012Validator, validators={"pattern": pattern, "properties": properties},
                               type_checker=checker)
    return strict(schema)


def check_schema(config: dict, schema: dict) -> None:
    """Validate ``config`` against ``schema`` strictly (see `strict_validator`), filling
    every schema default into it (in place); raises ValueError with the most relevant
    violation as one line (`readable_validation_error`).  The one schema pass: besides
    what JSON Schema checks, it refuses what its own semantics let through:
    ``n_gaussians: 6.0`` (a float equal to an integer), ``.nan`` or ``.inf`` where a
    number is meant, a dataset name ending in a newline."""
    import jsonschema  # Snakemake's dependency; only the Snakefile validates the config

    # best_match walks every error, so every default is filled also when one is found
    err = jsonschema.exceptions.best_match(strict_validator(schema, fill_defaults=True).iter_errors(config))
    if err is not None:
        raise ValueError(readable_validation_error(err))


_SCALAR_TYPES = {"integer": int, "number": (int, float), "boolean": bool, "null": type(None)}


def _allowed_types(schema: dict) -> set[str]:
    types = set()
    for sub in [schema, *schema.get("oneOf", []), *schema.get("anyOf", [])]:
        t = sub.get("type")
        types.update([t] if isinstance(t, str) else (t or []))
    return types


def _yaml_scalar(text: str):
    import yaml  # Snakemake's dependency; only the Snakefile parses --config strings

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def _resolve(schema: dict, root: dict) -> dict:
    """``schema`` with a local ``$ref`` ("#/$defs/...") replaced by its target (siblings kept)."""
    ref = schema.get("$ref") if isinstance(schema, dict) else None
    if not (isinstance(ref, str) and ref.startswith("#/")):
        return schema
    target = root
    for part in ref[2:].split("/"):
        target = target[part]
    return {**_resolve(target, root), **{k: v for k, v in schema.items() if k != "$ref"}}


def coerce_cli_strings(value, schema: dict, _root: dict | None = None):
    """Undo ``snakemake --config``'s strings in nested values, guided by the schema.

    ``--config 'decomposition={n_gaussians: 5}'`` arrives as {"n_gaussians": "5"}
    (Snakemake parses nested values with YAML's BaseLoader).  A string where the
    schema allows no string (or only an enum it is not in) is parsed as a YAML
    scalar and kept if that gives an allowed type; in free-form objects (fit
    options, SimulationConfig fields) numbers and booleans are restored unless
    the schema marks the object ``x-keep-strings`` (importer options, which parse
    strings themselves).  Returns the (in place) updated value.
    """
    root = schema if _root is None else _root
    schema = _resolve(schema, root)
    if isinstance(value, dict):
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        extra = extra if isinstance(extra, dict) else None
        for key, v in list(value.items()):
            sub = props.get(key, extra)
            if sub is not None:
                value[key] = coerce_cli_strings(v, sub, root)
            elif not schema.get("x-keep-strings"):
                value[key] = _coerce_free(v)
        return value
    if isinstance(value, list):
        items = schema.get("items")
        if isinstance(items, dict):
            return [coerce_cli_strings(v, items, root) for v in value]
        return value
    if isinstance(value, str):
        types = _allowed_types(schema)
        enums = [e for sub in [schema, *schema.get("oneOf", []), *schema.get("anyOf", [])]
                 for e in sub.get("enum", [])]
        if "string" in types and (value in enums or not any(
                "enum" in sub for sub in [schema, *schema.get("oneOf", [])] if sub.get("type") == "string")):
            return value
        parsed = _yaml_scalar(value)
        ok = [_SCALAR_TYPES[t] for t in types if t in _SCALAR_TYPES]
        if ok and isinstance(parsed, tuple(ok)) and not (isinstance(parsed, bool) and "boolean" not in types):
            return parsed
        if "integer" in types and isinstance(parsed, float):
            return parsed  # "6.0": refused by check_schema as "6.0 is not an integer"
        return value
    return value


def _coerce_free(v):
    if isinstance(v, dict):
        return {k: _coerce_free(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_coerce_free(x) for x in v]
    if isinstance(v, str):
        parsed = _yaml_scalar(v)
        if isinstance(parsed, (bool, int, float)) or parsed is None:
            return parsed
    return v


def readable_validation_error(exc: BaseException) -> str:
    """One line from a schema validation failure: where in the config, and what."""
    import jsonschema  # Snakemake's dependency; only the Snakefile validates the config

    # a jsonschema error, raised itself or wrapped (its args, its cause or context)
    candidates = [exc, *getattr(exc, "args", ()), exc.__cause__, exc.__context__]
    err = next((a for a in candidates if isinstance(a, jsonschema.ValidationError)), None)
    if err is None:
        return " ".join(str(exc).split())
    err = jsonschema.exceptions.best_match([err]) or err
    # an alternative of anyOf/oneOf failed: the alternatives' parent says what is allowed
    while err.parent is not None and err.parent.validator in ("anyOf", "oneOf"):
        err = err.parent
    where = ".".join(str(p) for p in err.absolute_path) or "(top level)"
    schema = err.schema if isinstance(err.schema, dict) else {}
    hint = schema.get("description", "")
    inst = err.instance
    message = err.message
    if err.validator == "type" and isinstance(inst, float) and not isinstance(inst, bool):
        if not math.isfinite(inst):
            message = f"{inst!r} is not a finite number"
        elif inst.is_integer() and "integer" in _allowed_types(schema):
            message = f"{inst!r} is not an integer (write {int(inst)})"
    elif err.validator in ("anyOf", "oneOf"):
        message = f"{inst!r} is not allowed"
    elif err.validator == "additionalProperties" and schema.get("properties") and isinstance(inst, dict):
        unknown = [k for k in inst if k not in schema["properties"]]
        message = f"unknown key{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))}"
        hint = "known keys: " + ", ".join(schema["properties"])
    msg = f"config {where}: {message}"
    if hint:
        msg += f" ({hint})"
    return " ".join(msg.split())
