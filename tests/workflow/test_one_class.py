"""The default target with one developmental class (adults only) runs to completion.

The miniature config reduced to its two adult populations: the decomposition,
Figs. 4-6 and Fig. 7's densities are made as usual; the class tests and the
discrimination, which need two classes, write their outputs with rows that say
they were not run and why, and Fig. 7's caption says the same.
"""

from __future__ import annotations

import json

import pandas as pd
import pytest
import yaml

from actiondecomp.pipeline import read_table
from actiondecomp.stats.class_tests import TEST_COLUMNS
from actiondecomp.stats.discrimination import DISCRIMINATION_COLUMNS

ADULTS = ["adult_female", "adult_male"]


@pytest.fixture(scope="module")
def one_class_run(tmp_path_factory, mini_config, snakemake):
    workdir = tmp_path_factory.mktemp("one_class")
    config = yaml.safe_load(mini_config.read_text())
    config["dataset"] = "mini_adults"
    config["simulation"]["design"] = {p: config["simulation"]["design"][p] for p in ADULTS}
    config["populations"] = {"order": ADULTS}
    # every trial in one chunk: one decomposition job instead of twelve
    config["decomposition"]["batch_size"] = sum(n for _, n in config["simulation"]["design"].values())
    path = workdir / "one_class.yaml"
    path.write_text(json.dumps(config))
    # the config alone, not merged into the mini config (whose design lists all five populations)
    snakemake(workdir, "-j2", configfile=path)
    return workdir / "results" / "mini_adults"


@pytest.mark.slow
def test_one_class_default_target_completes(one_class_run):
    res = one_class_run
    table = read_table(res / "decomposition/k3_N6/params.csv")
    assert len(table) == 12 and set(table["population"]) == set(ADULTS)
    for stem in ("fig4_r2_by_joint", "fig5_r2_vs_n", "fig6_spatial_basis"):
        for ext in ("csv", "png", "svg"):
            assert (res / f"figures/k3_N6/{stem}.{ext}").stat().st_size > 0, stem
    assert (res / "provenance.json").is_file() and (res / "compare/comparison.csv").is_file()
    # Fig. 7: the one class's densities, and the caption says no comparison ran
    d = read_table(res / "figures/k3_N6/fig7_st1_densities.csv")
    kde = d[d["bandwidth_rule"] != "strip"]  # a subset of under 10 values is a strip, no density
    assert set(d["dev_class"]) == {"adult"} and len(kde) and kde["density"].notna().all()
    caption = (res / "figures/k3_N6/fig7_st1_caption.rst").read_text()
    assert "One developmental class (adult)" in caption and "no class comparison was run" in caption


@pytest.mark.slow
def test_one_class_tests_and_discrimination_say_they_were_not_run(one_class_run):
    res = one_class_run
    tests = read_table(res / "stats/k3_N6/tests.csv")
    assert list(tests.columns) == list(TEST_COLUMNS)
    assert (tests["test"] == "not_run").all() and tests["p"].isna().all()
    assert set(tests["parameter"]) == {"c_1_2", "c_1_6"}
    assert tests["note"].str.startswith("not run: one developmental class (adult)").all()
    md = (res / "stats/k3_N6/tests.md").read_text()
    assert "## Design" in md and "| adult | 4 | 12 |" in md
    assert "Not run: one developmental class (adult)" in md and "needs at least two" in md
    disc = read_table(res / "stats/k3_N6/discrimination.csv")
    assert list(disc.columns) == list(DISCRIMINATION_COLUMNS)
    assert disc["balanced_accuracy"].isna().all()
    assert disc["note"].str.contains("one developmental class (adult)", regex=False).all()
    log = (res / "logs/class_tests.log").read_text()
    assert "not run: one developmental class" in log
    compare = pd.read_csv(res / "compare/discrimination.csv")
    assert compare["balanced_accuracy"].isna().all()
