"""Hostile input at the config, table, statistics and summary layers, in this process.

Config files as a user can break them (a key given twice, a YAML bomb, a folder or a
binary file given as --configfile, an empty mapping that Snakemake's merge would
ignore); names that pandas or a browser would read as something else ('NA', '007',
'<script>'); statistics at their edges (few distinct labellings, data with no
variance, more Gaussians than a series can hold); classes pooling jump types; and a
capture deleted after its import."""

from __future__ import annotations

import copy
import json
import os

import numpy as np
import pandas as pd
import pytest
import yaml
from snakemake.utils import update_config

import actiondecomp as ad
from actiondecomp.pipeline.config import check_names
from actiondecomp.pipeline.configfile import MAX_BYTES, ignored_empty_mappings, read_config_file
from actiondecomp.pipeline.io import read_table, write_csv
from actiondecomp.pipeline.study import load_study
from actiondecomp.stats import class_tests
from actiondecomp.stats.design import class_design
from actiondecomp.stats.mixed_model_tests import all_labellings, lrt_rows, n_labellings
from actiondecomp.stats.mixedlm import class_means_ml_loglik
from actiondecomp.stats.synthetic import synthetic_table

BOMB = "\n".join(
    [f'a: &a [{", ".join(["lol"] * 9)}]']
    + [f"{b}: &{b} [{', '.join(['*' + a] * 9)}]" for a, b in zip("abcdefgh", "bcdefghi")]) + "\n"


# ----------------------------------------------------------------- config files, read strictly
def _bad_file(tmp_path, case):
    p = tmp_path / "bad.yaml"
    if case == "missing":
        return p
    if case == "folder":
        p.mkdir()
    elif case == "fifo":
        os.mkfifo(p)
    elif case == "binary":
        p.write_bytes(b"\x00\x01\xff\xfe\x89PNG binary")
    elif case == "too large":
        p.write_text("a: " + "x" * (MAX_BYTES + 10) + "\n")
    elif case == "5000 deep flow":
        p.write_text("a: " + "[" * 5000 + "]" * 5000 + "\n")
    elif case == "40 deep block":
        p.write_text("".join("  " * i + f"k{i}:\n" for i in range(40)) + "  " * 40 + "v: 1\n")
    elif case == "billion laughs":
        p.write_text(BOMB)
    elif case == "duplicate top-level key":
        p.write_text("dataset: a\ndataset: b\n")
    elif case == "duplicate nested key":
        p.write_text("decomposition:\n  n_gaussians: 6\n  n_gaussians: 8\n")
    elif case == "duplicate flow key":
        p.write_text("sweep: {n_gaussians: [2], n_gaussians: [4]}\n")
    elif case == "top-level list":
        p.write_text("- dataset\n- mini\n")
    elif case == "tab indentation":
        p.write_text("decomposition:\n\tn_gaussians: 6\n")
    elif case == "alias inside its anchor":
        p.write_text("sweep:\n  n_gaussians: &n [2, *n]\n")
    elif case == "python tag":
        p.write_text("dataset: !!python/object/apply:os.getcwd []\n")
    return p


BAD_FILES = {
    "missing": "does not exist",
    "folder": "is a folder",
    "fifo": "not a regular file",
    "binary": "is not UTF-8 text",
    "too large": "more than the",
    "5000 deep flow": "nested more than 32 levels",
    "40 deep block": "nested more than 32 levels",
    "billion laughs": "more than 100000 values once its YAML aliases",
    "duplicate top-level key": "key 'dataset' is given twice in one mapping (lines 1 and 2)",
    "duplicate nested key": "key 'n_gaussians' is given twice in one mapping (lines 2 and 3)",
    "duplicate flow key": "key 'n_gaussians' is given twice",
    "top-level list": "must be a mapping",
    "tab indentation": "is not valid YAML (line 2",
    "python tag": "is not plain YAML",
    "alias inside its anchor": "a YAML alias refers to a value that contains it (line 2)",
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_a_bad_config_file_is_one_line_naming_the_file(tmp_path, case):
    path = _bad_file(tmp_path, case)
    with pytest.raises(ValueError) as err:
        read_config_file(path)
    msg = str(err.value)
    assert msg.startswith(f"config file {path}: ") and BAD_FILES[case] in msg, msg
    assert "\n" not in msg


def test_good_config_files_read_as_yaml_reads_them(tmp_path, repo_root, mini_config):
    for path in (repo_root / "config.yaml", mini_config):
        assert read_config_file(path) == yaml.safe_load(path.read_text())
    # JSON (Snakemake tries it first), anchors used modestly, merge keys, an empty file
    js = tmp_path / "c.json"
    js.write_text(json.dumps({"decomposition": {"n_gaussians": 5}, "sweep": {"n_gaussians": [2, 4]}}))
    assert read_config_file(js) == {"decomposition": {"n_gaussians": 5}, "sweep": {"n_gaussians": [2, 4]}}
    anchors = tmp_path / "a.yaml"
    anchors.write_text("base: &b {seed: 3}\ndecomposition:\n  fit:\n    <<: *b\n    max_iter: 50\n")
    assert read_config_file(anchors)["decomposition"]["fit"] == {"seed": 3, "max_iter": 50}
    keys = tmp_path / "k.yaml"
    keys.write_text("a: {1: x, '1': y}\n")  # the int 1 and the string '1': two keys
    assert read_config_file(keys) == {"a": {1: "x", "1": "y"}}
    empty = tmp_path / "e.yaml"
    empty.write_text("# nothing\n")
    assert read_config_file(empty) == {}


# ------------------------------------------------------ empty mappings Snakemake's merge ignores
def _merged(repo_root, mini_config, *pieces):
    config = yaml.safe_load((repo_root / "config.yaml").read_text())
    for piece in (yaml.safe_load(mini_config.read_text()), *pieces):
        update_config(config, copy.deepcopy(piece))
    return config


@pytest.mark.parametrize("piece, key", [
    ({"simulation": {"design": {}}}, "config simulation.design: {} in"),
    ({"populations": {"classes": {}}}, "config populations.classes: {} in"),
    ({"decomposition": {"fit": {}}, "simulation": {"seed": 1}}, "config decomposition.fit: {} in"),
])
@pytest.mark.parametrize("where", ["my.yaml", "--config"])
def test_an_empty_mapping_the_merge_would_ignore_is_refused(repo_root, mini_config, piece, key, where):
    config = _merged(repo_root, mini_config, piece)
    schema = str(repo_root / "workflow" / "schemas" / "config.schema.yaml")
    with pytest.raises(ValueError) as err:
        load_study(config, schema, given={**_earlier(repo_root, mini_config), where: piece})
    msg = str(err.value)
    assert msg.startswith(key) and where in msg and "\n" not in msg, msg


def _earlier(repo_root, mini_config):
    """The pieces Snakemake merged first, in its order: config.yaml, then the mini config."""
    return {"config.yaml": yaml.safe_load((repo_root / "config.yaml").read_text()),
            str(mini_config): yaml.safe_load(mini_config.read_text())}


def test_an_empty_mapping_a_later_file_fills_is_kept(repo_root, mini_config):
    # config.yaml's decomposition.fit: {} with a later --configfile's fit keys (the mini
    # config's): the later keys apply, nothing is ignored
    assert yaml.safe_load((repo_root / "config.yaml").read_text())["decomposition"]["fit"] == {}
    assert yaml.safe_load(mini_config.read_text())["decomposition"]["fit"]
    config = _merged(repo_root, mini_config)
    schema = str(repo_root / "workflow" / "schemas" / "config.schema.yaml")
    assert load_study(config, schema, given=_earlier(repo_root, mini_config)).dataset == "mini"


def test_an_empty_mapping_where_nothing_else_gives_keys_is_kept(repo_root, mini_config):
    given = {"ingest": {"options": {}}}
    config = _merged(repo_root, mini_config, given)
    ignored_empty_mappings(given, config, "my.yaml")  # nothing to ignore: no error
    schema = str(repo_root / "workflow" / "schemas" / "config.schema.yaml")
    assert load_study(config, schema, given={"my.yaml": given}).dataset == "mini"


def test_an_empty_design_alone_is_refused(repo_root):
    config = yaml.safe_load((repo_root / "config.yaml").read_text())
    config["simulation"]["design"] = {}
    with pytest.raises(ValueError, match=r"^config simulation.design: \{\} "):
        load_study(config, str(repo_root / "workflow" / "schemas" / "config.schema.yaml"))


# --------------------------------------------------------------------------- names are names
NAMES = ["NA", "None", "NULL", "nan", "n/a", "#N/A", "007", "1", "True", ""]


@pytest.mark.parametrize("name", NAMES)
def test_tables_read_back_keep_names_as_written(tmp_path, name):
    # every cell of a column the same name: pandas would infer numbers, booleans or missing values
    df = pd.DataFrame({"trial_id": [name, name], "participant": [name, name], "population": [name, name],
                       "dev_class": [name, name], "jump_type": [name, name], "c_1_2": [0.5, np.nan]})
    write_csv(df, tmp_path / "t.csv")
    back = read_table(tmp_path / "t.csv")
    for col in ("trial_id", "participant", "population", "dev_class", "jump_type"):
        assert back[col].tolist() == df[col].tolist(), (col, back[col].tolist())
    assert back["c_1_2"].iloc[0] == 0.5 and np.isnan(back["c_1_2"].iloc[1])


@pytest.fixture(scope="module")
def small_cohort():
    bundle = ad.simulate_cohort(seed=5, effects="none", design={"adult_female": [2, 3], "td_child_female": [2, 3]})
    decs = ad.decompose_many(bundle.angles, 3, 6, strategy="single", seed=0)
    return bundle, ad.decomposition_table(bundle.trials, decs)


def _results(tmp_path, small_cohort, rename=None, jump_types=None):
    from actiondecomp.bundle import write_bundle

    bundle, table = copy.deepcopy(small_cohort)
    rename = rename or {}
    bundle.trials["population"] = bundle.trials["population"].replace(rename)
    table["population"] = table["population"].replace(rename)
    if jump_types is not None:
        bundle.trials["jump_type"] = jump_types
    res = tmp_path / "results" / "study"
    write_bundle(bundle, res / "ingest" / "bundle")
    params = res / "params.csv"
    write_csv(table, params)
    return res, params, table


@pytest.mark.parametrize("name", ["NA", "None", "NULL", "nan"])
def test_the_run_summary_reads_a_population_named_like_a_missing_value(tmp_path, small_cohort, name):
    from actiondecomp.pipeline.summary import run_summary, summary_markdown

    res, params, table = _results(tmp_path, small_cohort, rename={"adult_female": name})
    pops = {"order": [name, "td_child_female"], "classes": {name: "adult", "td_child_female": "td_child"}}
    md = summary_markdown(run_summary(res, pops, table=params))
    # every trial analysed: none of the population's trials read as missing and left out
    assert "- no trial left out" in md and "ST-1 fits ambiguous" in md, md
    assert f"of {len(table)} ST-1 fits" in md, md


@pytest.mark.parametrize("populations", [
    {"order": ["<script>alert(1)</script>"], "classes": {"<script>alert(1)</script>": "adult"}},
    {"order": ["a"], "classes": {"a": "<b>bold</b>"}},
    {"order": ["Smith & Co"], "classes": {"Smith & Co": "adult"}},
    {"order": ["two\nlines"], "classes": {"two\nlines": "adult"}},
], ids=["script", "markup class", "ampersand", "newline"])
def test_names_the_report_cannot_show_are_refused_at_config_check(repo_root, mini_config, populations):
    config = _merged(repo_root, mini_config, {"populations": populations})
    config["populations"] = populations  # replaced, not merged
    with pytest.raises(ValueError) as err:
        load_study(config, str(repo_root / "workflow" / "schemas" / "config.schema.yaml"))
    msg = str(err.value)
    assert msg.startswith("config populations.") and "<, > or &" in msg and msg.count("\n") == 0, msg


def test_plain_names_pass_the_name_check():
    check_names({"order": ["DCD child (6-14 y)", "adult_female"],
                 "classes": {"DCD child (6-14 y)": "dcd", "adult_female": "adult"}}, {"source": "simulate"})


# ------------------------------------------------------------ the LRT's labellings, exactly
def _one_child_design():
    t = synthetic_table(3, "none", participants={"adult_female": 9, "td_child_female": 1},
                        trials_per_participant=(3, 5), clip=False)
    return class_design(t, "c_1_6", ["adult", "td_child"])


def test_one_child_among_ten_participants_has_ten_labellings_enumerated_exactly():
    d = _one_child_design()
    assert d.n_participants == 10 and n_labellings(d.participant_codes, d.n_classes) == 10
    row, _ = lrt_rows(d, n_permutations=999, seed=0)
    assert row["note"].startswith("exact permutation p, all 10 distinct labellings"), row["note"]
    # the p of the ten labellings, computed here one by one
    null = class_means_ml_loglik(d.y, d.participants, np.zeros((1, 10), int), 1)[0]
    labels = np.eye(10, dtype=int)
    lr = 2 * (class_means_ml_loglik(d.y, d.participants, labels, 2) - null)
    observed = row["statistic"]
    assert row["p"] == pytest.approx(np.mean(lr >= observed - 1e-8 * max(1, observed)))
    assert round(row["p"] * 10, 9) == round(row["p"] * 10)
    # the same p whatever the seed: nothing is drawn
    assert lrt_rows(d, 999, seed=1)[0]["p"] == row["p"]


def test_more_labellings_than_permutations_are_drawn_at_random():
    d = _one_child_design()
    row, _ = lrt_rows(d, n_permutations=9, seed=0)
    assert "9 relabellings of participants drawn at random (of 10 distinct)" in row["note"]
    assert round(row["p"] * 10, 9) == round(row["p"] * 10)  # (1 + k) / (1 + 9)


@pytest.mark.parametrize("codes, count", [([0] * 9 + [1], 10), ([0, 0, 1, 1, 2, 2], 90), ([0, 1, 1, 1], 4),
                                          ([0] * 5 + [1] * 5, 252)])
def test_all_labellings_are_the_distinct_relabellings(codes, count):
    codes = np.array(codes)
    k = int(codes.max()) + 1
    rows = all_labellings(codes, k)
    assert n_labellings(codes, k) == count == len(rows) == len({tuple(r) for r in rows})
    assert any((r == codes).all() for r in rows)
    assert all(np.array_equal(np.bincount(r, minlength=k), np.bincount(codes, minlength=k)) for r in rows)


# ------------------------------------------------- R^2 where the data have no variance; N vs T
@pytest.mark.parametrize("z", [np.ones(100), np.zeros(100), np.full(100, 0.1), np.full(37, -3.7)],
                         ids=["ones", "zeros", "0.1 (mean rounds)", "-3.7"])
def test_a_constant_series_has_no_r2(z):
    assert np.isnan(ad.fit_gaussians(z).r2)


def test_constant_and_all_zero_trials_have_no_r2():
    d = ad.decompose(np.zeros((80, 6)))
    assert np.all(np.isnan(d.r2)) and np.all(np.isnan(d.st_r2))
    rng = np.random.default_rng(0)
    Y = np.cumsum(rng.standard_normal((80, 6)), axis=0)
    Y[:, 1] = 7.0
    d = ad.decompose(Y, strategy="single")
    assert np.isnan(d.r2[1]) and np.all(np.isfinite(np.delete(d.r2, 1)))
    table = ad.decomposition_table(pd.DataFrame({"trial_id": ["t"], "participant": ["p"]}), [d])
    assert table["r2_trial"].iloc[0] == pytest.approx(np.delete(d.r2, 1).mean())


@pytest.mark.parametrize("T, N", [(3, 6), (11, 6), (39, 20), (5, 3)])
def test_fewer_than_2n_samples_are_refused(T, N):
    with pytest.raises(ValueError, match=f"{T} samples are too few for {N} Gaussians"):
        ad.fit_gaussians(np.sin(np.linspace(0, 3, T)), N)


def test_a_trial_of_fewer_than_2n_frames_is_refused_by_decompose():
    with pytest.raises(ValueError, match="11 frames are too few for 6 Gaussians"):
        ad.decompose(np.random.default_rng(1).standard_normal((11, 6)))


@pytest.mark.parametrize("call", ["fit_gaussians", "decompose"])
def test_more_gaussians_than_the_maximum_are_refused_before_any_work(call):
    from actiondecomp.gaussians import MAX_GAUSSIANS

    Y = np.cumsum(np.random.default_rng(2).standard_normal((120, 6)), axis=0)
    with pytest.raises(ValueError, match=f"n_gaussians must be at most {MAX_GAUSSIANS}"):
        if call == "fit_gaussians":
            ad.fit_gaussians(Y[:, 0], MAX_GAUSSIANS + 1)
        else:
            ad.decompose(Y, n_gaussians=40)


def test_the_schema_allows_the_library_maximum_and_no_more(repo_root):
    from actiondecomp.gaussians import MAX_GAUSSIANS

    schema = yaml.safe_load((repo_root / "workflow" / "schemas" / "config.schema.yaml").read_text())
    props = schema["properties"]
    orders = props["compare"]["properties"]["orders"]["properties"]
    assert props["decomposition"]["properties"]["n_gaussians"]["maximum"] == MAX_GAUSSIANS
    assert props["sweep"]["properties"]["n_gaussians"]["items"]["maximum"] == MAX_GAUSSIANS
    for model in ("gaussian_fixed", "gaussian_free"):
        assert orders[model]["items"]["maximum"] == MAX_GAUSSIANS


# ------------------------------------------------------------- classes pooling jump types
def test_a_class_pooling_jump_types_is_warned_once_per_class():
    t = pd.DataFrame({"dev_class": ["adult"] * 3 + ["td_child"] * 2,
                      "jump_type": ["drop", "countermovement", "", "squat", "squat"]})
    lines = class_tests.jump_type_warnings(t, ["adult", "td_child"])
    assert len(lines) == 1 and lines[0].startswith("Warning: class adult pools trials cut as different jump types")
    assert "1 drop trial" in lines[0] and "2 countermovement trials" in lines[0]
    assert class_tests.jump_type_warnings(t.drop(columns="jump_type"), ["adult", "td_child"]) == []
    assert class_tests.jump_type_warnings(t.assign(jump_type="drop"), ["adult", "td_child"]) == []


def test_tests_md_warns_of_pooled_jump_types():
    t = synthetic_table(4, "none", participants={"adult_female": 3, "td_child_female": 3, "dcd_child": 3},
                        trials_per_participant=(3, 4))
    types = np.where(t["dev_class"] == "dcd_child", np.where(np.arange(len(t)) % 2, "drop", "squat"),
                     "countermovement")
    result = class_tests.compare_classes(t.assign(jump_type=types), ["c_1_6"], n_boot=0, lrt=False)
    md = class_tests.tests_markdown(result)
    assert "Warning: class dcd_child pools trials cut as different jump types" in md
    assert "class adult pools" not in md


def test_the_run_summary_warns_of_pooled_jump_types_once(tmp_path, small_cohort):
    from actiondecomp.pipeline.summary import run_summary, summary_markdown

    n = len(small_cohort[0].trials)
    types = ["drop" if i % 2 else "countermovement" for i in range(n)]
    res, params, _ = _results(tmp_path, small_cohort, jump_types=types)
    line = "Warning: class adult pools trials cut as different jump types"
    # tests.md says it too (compare_classes on the same trials): said once in the summary
    trials = small_cohort[0].trials.assign(jump_type=types)
    written = class_tests.jump_type_warnings(trials, ["adult", "td_child"])
    (res / "stats").mkdir()
    (res / "stats" / "tests.md").write_text("# x\n\n" + "\n\n".join(written) + "\n")
    pops = {"order": ["adult_female", "td_child_female"],
            "classes": {"adult_female": "adult", "td_child_female": "td_child"}}
    md = summary_markdown(run_summary(res, pops, table=params))
    assert md.count(line) == 1 and md.count("Warning: class td_child pools") == 1


# ------------------------------------------------------------ a capture deleted after import
def test_a_capture_the_manifest_lists_that_is_gone_is_one_line(tmp_path, monkeypatch, repo_root, mini_config):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "t0.csv").write_text("frame,l_hip\n0,1\n")
    (tmp_path / "data" / "manifest.csv").write_text(
        "trial_id,participant,population,path\nt0,p0,adult_male,t0.csv\nt1,p1,adult_male,t1.csv\n")
    config = _merged(repo_root, mini_config, {"ingest": {"source": "manifest", "manifest": "data/manifest.csv"}})
    with pytest.raises(ValueError) as err:
        load_study(config, str(repo_root / "workflow" / "schemas" / "config.schema.yaml"))
    msg = str(err.value)
    assert msg.startswith("config ingest.manifest: data/t1.csv, listed in data/manifest.csv, does not exist"), msg
    assert "\n" not in msg
