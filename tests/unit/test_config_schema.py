"""The config schema (workflow/schemas/config.schema.yaml) against the library it
configures, and the strict pass (actiondecomp.pipeline.check_schema) without
running Snakemake: every free-form section is listed key by key, integers are
integers, numbers finite, names whole-string matches, and every default obeys
its own rule."""

from __future__ import annotations

import dataclasses
import inspect
import math

import jsonschema
import pytest
import yaml

from actiondecomp import pipeline
from actiondecomp.gaussians import FIT_OPTION_NAMES, FitOptions, fit_gaussians
from actiondecomp.models.gaussian_free import fit_free_width_gaussians
from actiondecomp.simulate import SimulationConfig


@pytest.fixture(scope="module")
def schema(repo_root):
    return yaml.safe_load((repo_root / "workflow/schemas/config.schema.yaml").read_text())


def keyword_only(fn) -> set[str]:
    return {n for n, p in inspect.signature(fn).parameters.items() if p.kind is p.KEYWORD_ONLY}


def test_fit_sections_are_checked_by_fit_options_not_copied_into_the_schema(schema):
    """The fit sections name no keys of their own (FitOptions is their one list), and the
    config check refuses an unknown key and a bad value by FitOptions' own checks."""
    block = schema["$defs"]["fit_options"]
    assert block["type"] == "object" and "properties" not in block
    for section in pipeline.FIT_SECTIONS:
        assert schema["properties"][section]["properties"]["fit"]["$ref"] == "#/$defs/fit_options"
    # every field of FitOptions is a keyword fit_gaussians accepts, and nothing else is
    assert set(FIT_OPTION_NAMES) == {f.name for f in dataclasses.fields(FitOptions)}
    fit_gaussians([0.1, 0.5, 0.2, 0.0], 1, **{"n_random_starts": 1, "n_perturb": 0, "cohort_rounds": 0})
    with pytest.raises(ValueError, match="unknown key 'n_polsh'.*did you mean 'n_polish'"):
        fit_gaussians([0.1, 0.5, 0.2, 0.0], 1, n_polsh=2)
    with pytest.raises(ValueError, match="unknown key 'n_polsh'"):
        pipeline.check_fit_section({"n_polsh": 2}, "decomposition.fit")
    with pytest.raises(ValueError, match=r"decomposition.fit.n_polish: 2.0 is not an integer \(write 2\)"):
        pipeline.check_fit_section({"n_polish": 2.0}, "decomposition.fit")
    with pytest.raises(ValueError, match="sweep.fit: swap_pairs must be one of"):
        pipeline.check_fit_section({"swap_pairs": "some"}, "sweep.fit")
    with pytest.raises(ValueError, match=r"sweep.fit: starts must be means in normalised time \[0, 1\]"):
        pipeline.check_fit_section({"starts": [[0.1, 1.5]]}, "sweep.fit")


def test_simulation_section_lists_every_simulation_config_field(schema):
    sim = schema["properties"]["simulation"]
    assert sim["additionalProperties"] is False
    assert set(sim["properties"]) == {f.name for f in dataclasses.fields(SimulationConfig)}


def test_free_width_options_are_keywords_of_the_free_width_fit(schema):
    fw = schema["properties"]["compare"]["properties"]["free_width"]
    assert fw["additionalProperties"] is False
    # its starts are the fixed-width fits the comparison passes itself
    assert set(fw["properties"]) <= keyword_only(fit_free_width_gaussians) - {"starts", "width_bounds"}


def _objects(node, path=""):
    """(path, schema) of every object schema with properties, $defs included."""
    if isinstance(node, dict):
        if node.get("type") == "object" and "properties" in node:
            yield path, node
        for key, sub in node.items():
            yield from _objects(sub, f"{path}/{key}")
    elif isinstance(node, list):
        for i, sub in enumerate(node):
            yield from _objects(sub, f"{path}/{i}")


def test_every_object_is_closed_except_the_importer_options(schema):
    open_ = [path for path, node in _objects(schema) if node.get("additionalProperties") is not False
             and not node.get("x-keep-strings")]
    # ingest.options is checked by ImportOptions at parse time (one list of options, the importer's)
    assert open_ == [], open_


def _defaults(node, path=""):
    if isinstance(node, dict):
        if "default" in node:
            yield path, node
        for key, sub in node.items():
            if key != "default":
                yield from _defaults(sub, f"{path}/{key}")


def test_every_default_obeys_its_own_rule_strictly(schema):
    found = 0
    for path, node in _defaults(schema):
        sub = {**node, "$defs": schema["$defs"]}
        validator = pipeline.strict_validator(sub)
        errors = [e.message for e in validator.iter_errors(node["default"])]
        assert not errors, (path, errors)
        found += 1
    assert found > 40


@pytest.mark.parametrize("config_file", ["config.yaml", "tests/mini/config.yaml"])
def test_shipped_configs_pass_the_strict_pass(schema, repo_root, config_file):
    config = yaml.safe_load((repo_root / config_file).read_text())
    pipeline.check_schema(config, schema)


STRICT_CASES = {
    "float N": ({"decomposition": {"n_gaussians": 6.0}},
                "config decomposition.n_gaussians: 6.0 is not an integer (write 6)"),
    "bool N": ({"decomposition": {"n_gaussians": True}}, "config decomposition.n_gaussians: True is not of type"),
    "float seed": ({"tests": {"seed": 1.0}}, "config tests.seed: 1.0 is not an integer (write 1)"),
    "NaN bound": ({"decomposition": {"c_bounds": [math.nan, 1]}},
                  "config decomposition.c_bounds.0: nan is not a finite number"),
    "inf alpha": ({"calibration": {"alpha": math.inf}}, "config calibration.alpha: inf is not a finite number"),
    "newline in the name": ({"dataset": "jump\n"}, "config dataset: 'jump\\n' does not match"),
    "n_boot between 1 and 99": ({"discrimination": {"n_boot": 99}},
                                "config discrimination.n_boot: 99 is not allowed (participant-bootstrap"),
}


@pytest.mark.parametrize("case", list(STRICT_CASES))
def test_strict_pass_names_the_key_in_one_line(schema, case):
    config, message = STRICT_CASES[case]
    with pytest.raises(ValueError) as err:
        pipeline.check_schema(config, schema)
    text = str(err.value)
    assert text.startswith(message), text
    assert "\n" not in text


def test_draft_semantics_alone_let_the_float_and_the_newline_through(schema):
    # why the strict pass exists: JSON Schema's integer accepts 6.0, Python's $ a final newline
    plain = jsonschema.Draft202012Validator(schema)
    assert plain.is_valid({"decomposition": {"n_gaussians": 6.0}, "dataset": "jump\n"})


def test_fit_keys_that_belong_under_decomposition_are_named_where_they_belong():
    # FitOptions alone would call them unknown keys
    with pytest.raises(ValueError, match=r"^config sweep.fit: fit options \['c_bounds', 'units'\] belong under"):
        pipeline.check_fit_section({"units": "degrees", "c_bounds": [-2, 2]}, "sweep.fit")


def test_cli_strings_follow_the_fit_block_through_its_reference(schema):
    config = {"sweep": {"fit": {"n_random_starts": "4", "strategy": "single", "starts": [["0.2", "0.7"]]}},
              "decomposition": {"n_gaussians": "6.0"}}
    pipeline.coerce_cli_strings(config, schema)
    assert config["sweep"]["fit"] == {"n_random_starts": 4, "strategy": "single", "starts": [[0.2, 0.7]]}
    assert config["decomposition"]["n_gaussians"] == 6.0  # left for the strict pass to refuse by name


def test_compare_orders_name_the_library_models_and_take_its_default_orders(schema, mini_study):
    from actiondecomp.models import DEFAULT_ORDERS, MODELS

    orders = schema["properties"]["compare"]["properties"]["orders"]["properties"]
    assert tuple(orders) == MODELS
    # the default orders have one home, the library's
    assert not any("default" in sub for sub in orders.values())
    _, study = mini_study
    assert list(study.compare.orders) == list(MODELS)
    assert study.compare.orders == {**{m: list(o) for m, o in DEFAULT_ORDERS.items()},
                                    "pca": list(range(1, study.compare.n_components + 1))}


def test_load_study_reads_the_manifest_once_and_records_its_captures(tmp_path, monkeypatch, repo_root):
    import actiondecomp.importer.manifest as manifest
    from actiondecomp.pipeline.study import load_study

    monkeypatch.chdir(tmp_path)
    (tmp_path / "t0.csv").write_text("time,l_knee\n0,1\n")
    (tmp_path / "m.csv").write_text("trial_id,participant,population,path\nt0,p0,sprinters,t0.csv\n")
    reads = []
    real = manifest.read_manifest
    monkeypatch.setattr(manifest, "read_manifest", lambda *a, **k: reads.append(a) or real(*a, **k))
    config = {"ingest": {"source": "manifest", "manifest": "m.csv", "options": {"population_class": {"x": "y"}}},
              "populations": {"classes": {"sprinters": "adult"}}}
    study = load_study(config, str(repo_root / "workflow" / "schemas" / "config.schema.yaml"))
    assert len(reads) == 1
    assert study.n_trials == 1 and study.captures == ("t0.csv",) and study.populations["order"] == ["sprinters"]
    # the import is given the user's options as written, not the study's classes
    assert study.import_options == {"population_class": {"x": "y"}}
    assert config["ingest"]["options"] == study.import_options and study.config is config


def test_each_section_record_holds_every_key_of_its_section(schema, mini_study):
    from actiondecomp.pipeline import study as records

    sections = {"tests": records.TestSettings, "kde": records.KdeSettings,
                "discrimination": records.DiscriminationSettings, "calibration": records.CalibrationSettings,
                "spm": records.SpmSettings, "compare": records.CompareSettings}
    config, study = mini_study
    for name, cls in sections.items():
        assert [f.name for f in dataclasses.fields(cls)] == list(schema["properties"][name]["properties"]), name
        # the record is the loaded section, every default filled
        assert dataclasses.asdict(getattr(study, name)) == config[name], name
    with pytest.raises(dataclasses.FrozenInstanceError):
        study.tests.seed = 1
