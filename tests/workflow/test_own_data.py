"""A researcher's own recordings, end to end (one Snakemake run shared by the tests).

Public recordings of tests/data/real/ (OpenCap drop jumps, a Vicon countermovement
jump and row ranges of both, as tests/data/real/README.md describes) listed in a
manifest as a study would list its own: populations with names the project has
no class for (the config's populations.classes gives them), one trial per
participant, an OpenSim IK file with an annotation typed below its nRows data
rows, a drop jump given no jump_type, trials cut at a recording's edge, and a
population left out by populations.order.  The row ranges of one recording
stand for different participants here: the design, not the people, is what is
tested.  The run must complete, and the console, the run summary, the tests, the
SPM text, Fig. 7 and the quality-control page must each say what they found.
"""

from __future__ import annotations

import re
import shutil

import numpy as np
import pandas as pd
import pytest

pytestmark = pytest.mark.slow

DATASET = "own_data"
NOTE = "max height\t0.31 m"


def _rows(src, dst, a, b):
    """A copy of ``src`` keeping data rows a..b (0-based, inclusive) and its header."""
    lines = src.read_text().splitlines(keepends=True)
    if src.suffix == ".mot":
        head = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader") + 2
        text = "".join(lines[:head] + lines[head + a: head + b + 1])
        text = re.sub(r"^nRows=\d+", f"nRows={b - a + 1}", text, flags=re.M)
    else:
        text = "".join(lines[:1] + lines[1 + a: 1 + b + 1])
    dst.write_text(text)


@pytest.fixture(scope="module")
def own_run(tmp_path_factory, repo_root, snakemake):
    work = tmp_path_factory.mktemp("own_data")
    data = work / "data"
    data.mkdir()
    real = repo_root / "tests" / "data" / "real"
    oc, vc = real / "opencap", real / "vicon" / "cmj_right_angles.csv"
    shutil.copy(oc / "subject7_DJ2_ik.mot", data / "s7_DJ2_ik.mot")
    shutil.copy(oc / "subject9_DJ1_ik.mot", data / "s9_DJ1_ik.mot")
    # an OpenSim IK file with a note typed below its nRows data rows
    (data / "Result_IK.mot").write_text((oc / "subject8_DJ1_ik.mot").read_text().rstrip("\n") + "\n" + NOTE + "\n")
    _rows(oc / "subject7_DJ2_ik.mot", data / "s7_from36.mot", 36, 134)
    shutil.copy(vc, data / "cmj.csv")
    _rows(vc, data / "cmj_to1005.csv", 0, 1005)
    _rows(vc, data / "cmj_from810.csv", 810, 1599)
    vicon = {"frame_rate": "200", "units": "rad", "side": "right", "mirror_missing_side": "true"}
    rows = [
        {"trial_id": "dj_s7", "participant": "d1", "population": "athletes_drop", "path": "s7_DJ2_ik.mot"},
        {"trial_id": "dj_s8", "participant": "d2", "population": "athletes_drop", "path": "Result_IK.mot",
         "jump_type": "drop"},
        {"trial_id": "dj_s9", "participant": "d3", "population": "athletes_drop", "path": "s9_DJ1_ik.mot",
         "jump_type": "drop"},
        {"trial_id": "cmj_a", "participant": "c1", "population": "athletes_cmj", "path": "cmj.csv",
         "jump_type": "countermovement", **vicon},
        {"trial_id": "cmj_b", "participant": "c2", "population": "athletes_cmj", "path": "cmj_to1005.csv",
         "jump_type": "countermovement", **vicon},
        {"trial_id": "cmj_c", "participant": "c3", "population": "athletes_cmj", "path": "cmj_from810.csv",
         "jump_type": "countermovement", **vicon},
        {"trial_id": "pilot_s7", "participant": "x1", "population": "lab_other", "path": "s7_from36.mot",
         "jump_type": "drop"},
    ]
    pd.DataFrame(rows).fillna("").to_csv(data / "trials.csv", index=False)
    config = work / "own.yaml"
    config.write_text(f"""dataset: {DATASET}
ingest:
  source: manifest
  manifest: data/trials.csv
  options: {{}}
populations:
  order: [athletes_drop, athletes_cmj]
  classes: {{athletes_drop: drop_jumpers, athletes_cmj: cmj_jumpers}}
sweep:
  n_gaussians: [4, 6]
tests:
  n_boot: 100
  lrt_permutations: 99
discrimination:
  n_permutations: 20
  n_boot: 100
""")
    proc = snakemake(work, "-j2", configfile=[config], timeout=3000)
    return work, proc


def _results(work):
    return work / "results" / DATASET


def test_the_run_completes_and_prints_the_summary(own_run):
    work, proc = own_run
    console = proc.stdout + proc.stderr
    assert f"# Run summary: {DATASET}" in console
    summary = (_results(work) / "summary_k3_N6.md").read_text()
    for line in summary.splitlines():
        if line.startswith("- Warning"):
            assert line[2:] in console, line


def test_the_summary_shows_every_warning(own_run):
    work, _ = own_run
    summary = (_results(work) / "summary_k3_N6.md").read_text()
    assert "7 trials of 7 participants" in summary
    assert "one trial per participant" in summary
    for tid in ("dj_s7", "cmj_b", "cmj_c"):
        assert re.search(rf"Warning: trial {tid} cut at the recording's (start|end)", summary), tid
    assert "Warning: trial dj_s8: read the" in summary and "max height" in summary
    assert "Warning: trial dj_s7: the knee curve fits a drop jump better than the countermovement jump" in summary
    assert "Warning: 1 trial of populations ['lab_other'] are left out" in summary
    # the cohort estimator (toward the shipped prior: 6 trials) searches no minima: no ambiguity line,
    # and one trial per participant leaves the ICC undefined, which is said
    assert "ST-1 fits ambiguous" not in summary
    assert "c_1_2 not estimable (no participant with two trials" in summary
    assert "not separable" in summary and "[tests.md]" in summary
    assert "Fewer than 10 values" in summary and "[Fig. 7]" in summary


def test_the_bundle_keeps_the_populations_and_the_trailing_note(own_run):
    from actiondecomp.bundle import read_bundle

    work, _ = own_run
    b = read_bundle(_results(work) / "ingest" / "bundle")
    assert list(dict.fromkeys(b.trials["population"])) == ["athletes_drop", "athletes_cmj", "lab_other"]
    notes = b.meta["trials"]["dj_s8"]["notes"]
    assert any("nRows" in n and "max height" in n for n in notes)
    assert b.meta["jump_type_warnings"] == {"dj_s7": "drop"}


def test_the_decomposition_table_gives_the_study_classes(own_run):
    # the import records no class for these populations; params.csv lists every trial
    # with the class populations.classes gives it
    work, _ = own_run
    params = pd.read_csv(_results(work) / "decomposition" / "k3_N6" / "params.csv", keep_default_na=False)
    got = dict(zip(params["population"], params["dev_class"]))
    assert got == {"athletes_drop": "drop_jumpers", "athletes_cmj": "cmj_jumpers", "lab_other": ""}


def test_the_tests_say_what_they_cannot_estimate_and_no_row_is_blank(own_run):
    work, _ = own_run
    tests = pd.read_csv(_results(work) / "stats" / "k3_N6" / "tests.csv", keep_default_na=False, na_values=[""])
    numbers = tests[["statistic", "p", "effect"]].apply(pd.to_numeric).notna().any(axis=1)
    blank = tests[~numbers & tests["note"].isna()]
    assert blank.empty, blank
    wald = tests[(tests["test"] == "mixedlm_wald") & (tests["contrast"] == "omnibus")]
    assert wald["note"].str.contains("not separable").all()
    md = (_results(work) / "stats" / "k3_N6" / "tests.md").read_text()
    assert "one trial per participant" in md and "not separable" in md
    assert "Random-intercept variance" not in md and "MixedLM failed" not in md


def test_spm_and_fig7_describe_these_jumps(own_run):
    work, _ = own_run
    spm = (_results(work) / "stats" / "spm.md").read_text()
    assert "drop jumps: the drop-landing peak" in spm and "countermovement jumps: the countermovement peak" in spm
    densities = pd.read_csv(_results(work) / "figures" / "k3_N6" / "fig7_st1_densities.csv")
    assert (densities["bandwidth_rule"] == "strip").all() and densities["density"].isna().all()
    caption = (_results(work) / "figures" / "k3_N6" / "fig7_st1_caption.rst").read_text()
    assert "drawn as a strip of the values" in caption


def test_the_qc_page_draws_every_analysed_trial(own_run):
    work, _ = own_run
    page = (_results(work) / "qc" / "k3_N6" / "qc.html").read_text()
    index = pd.read_csv(_results(work) / "qc" / "k3_N6" / "qc_index.csv", keep_default_na=False)
    assert sorted(index["trial_id"]) == ["cmj_a", "cmj_b", "cmj_c", "dj_s7", "dj_s8", "dj_s9"]
    assert page.count("<figure") == 6 and page.count("data:image/png;base64,") == 6
    # the populations in the study's order (anchors numbered: a name is text, not an id)
    assert page.index('<h2 id="pop1">athletes_drop (') < page.index('<h2 id="pop2">athletes_cmj (')
    for pop, sub in index.groupby("population", sort=False):
        assert np.all(np.diff(sub["r2_trial"].to_numpy(float)) >= 0), pop  # worst fit first
    assert set(index.loc[index["edge_cut"].astype(str) == "True", "trial_id"]) >= {"dj_s7", "cmj_b", "cmj_c"}
