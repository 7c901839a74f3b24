"""The Snakemake workflow end to end on the miniature dataset (tests/mini/config.yaml).

The workflow runs in temporary working directories (``--directory``), so the
repository's results/ is never touched.  The partial-rerun tests dry-run the
finished mini workflow (the ``mini_run`` fixture) with a changed config and read
the job list.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from actiondecomp.bundle import read_bundle
from actiondecomp.conventions import JOINTS
from actiondecomp.stats.class_tests import TEST_COLUMNS
from actiondecomp.stats.discrimination import DISCRIMINATION_COLUMNS
from actiondecomp.stats.kde import DENSITY_COLUMNS

FIGURE_STEMS = ("fig4_r2_by_joint", "fig5_r2_vs_n", "fig6_spatial_basis")
FIG7_TABLES = ("fig7_st1_gaussians", "fig7_st1_densities", "fig7_st1_bandwidths")
SCIENCE_RULES = {"simulate", "import_trials", "decompose_pass", "decompose_chunk", "merge_decomposition", "sweep"}


def dry_run_jobs(snakemake, workdir, *config_overrides) -> list[tuple[str, list[str]]]:
    """(rule, outputs) of every job a dry run with the given --config overrides would run."""
    args = ["-n", "-j2", "--rerun-triggers", "mtime", "params", "input", "code"]
    if config_overrides:
        args += ["--config", *config_overrides]
    out = snakemake(workdir, *args).stdout
    jobs = []
    for line in out.splitlines():
        m = re.match(r"^(?:local)?(?:rule|checkpoint) (\w+):$", line.strip())
        if m:
            jobs.append((m.group(1), []))
        elif jobs and line.strip().startswith("output:"):
            jobs[-1][1].extend(p.strip() for p in line.split(":", 1)[1].split(","))
    return jobs


def rules_of(jobs) -> set[str]:
    return {r for r, _ in jobs}


def expected_outputs(dataset: str) -> list[str]:
    res = f"results/{dataset}"
    out = [f"{res}/provenance.json", f"{res}/stats/k3_N6/tests.csv", f"{res}/stats/k3_N6/tests.md",
           f"{res}/stats/k3_N6/discrimination.csv", f"{res}/decomposition/k3_N6/params.csv"]
    for stem in FIGURE_STEMS:
        out += [f"{res}/figures/k3_N6/{stem}.{ext}" for ext in ("csv", "png", "svg")]
    out += [f"{res}/figures/k3_N6/fig7_st1.png", f"{res}/figures/k3_N6/fig7_st1.svg"]
    out += [f"{res}/figures/k3_N6/{t}.csv" for t in FIG7_TABLES] + [f"{res}/figures/k3_N6/fig7_st1_caption.rst"]
    out += [f"{res}/sweep/N{n}/r2.csv" for n in (2, 4, 6)]
    return out


def check_outputs(workdir: Path, dataset: str, n_trials: int) -> None:
    """Every expected output exists and is well formed."""
    for rel in expected_outputs(dataset):
        path = workdir / rel
        assert path.is_file() and path.stat().st_size > 0, rel
        if rel.endswith(".png"):
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", rel
        if rel.endswith(".svg"):
            head = path.read_text()[:400]
            assert "<svg" in path.read_text() and head.startswith("<?xml"), rel
    fig = workdir / f"results/{dataset}/figures/k3_N6"

    t4 = pd.read_csv(fig / "fig4_r2_by_joint.csv")
    assert list(t4.columns) == ["population", "joint", "mean", "sd", "n_trials"]
    assert len(t4) == 5 * len(JOINTS) and not t4.isna().any().any()
    assert t4["mean"].between(0.8, 1.0).all()

    t5 = pd.read_csv(fig / "fig5_r2_vs_n.csv")
    assert list(t5.columns) == ["n_gaussians", "fit", "mean", "sd", "n_trials", "chosen"]
    assert list(t5["n_gaussians"]) == [2, 4, 6, 6] and list(t5["chosen"]) == [False, False, False, True]
    assert list(t5["fit"]) == ["sweep"] * 3 + ["decomposition"]
    assert not t5.isna().any().any() and (t5["n_trials"] == n_trials).all()
    # the chosen N is drawn at the decomposition's own fit: Fig. 4's trials, Fig. 4's R^2
    params = pd.read_csv(workdir / f"results/{dataset}/decomposition/k3_N6/params.csv")
    assert t5["mean"].iloc[-1] == pytest.approx(params["r2_trial"].mean(), rel=1e-9)  # CSVs: 10 digits

    t6 = pd.read_csv(fig / "fig6_spatial_basis.csv", keep_default_na=False, na_values=["NaN", "nan"])
    assert list(t6.columns) == ["population", "vector", "quantity", "joint", "mean", "sd", "n_trials"]
    assert len(t6) == 5 * 3 * (len(JOINTS) + 1)
    assert not t6[["mean", "sd", "n_trials"]].isna().any().any()

    g = pd.read_csv(fig / "fig7_st1_gaussians.csv")
    assert len(g) == 3 * 6 and not g.isna().any().any()
    d = pd.read_csv(fig / "fig7_st1_densities.csv")
    assert list(d.columns) == list(DENSITY_COLUMNS)
    d = d[d["subset"] == "all"]  # the unambiguous-fit subset may leave a class without trials
    # the mini design's dcd_child class has 6 trials: under 10 values it is a strip of its
    # values (no density, no bandwidth), the other two classes are kernel densities
    strip = d[d["bandwidth_rule"] == "strip"]
    assert set(strip["dev_class"]) == {"dcd_child"} and len(strip) == 12 * 6
    assert strip["x"].notna().all() and strip[["density", "bandwidth"]].isna().all().all()
    d = d[d["bandwidth_rule"] != "strip"]
    assert not d.isna().any().any() and set(d["boundary"]) == {"reflect"}
    assert len(d) == 12 * 2 * 100  # (6 tau + 6 c) x 2 classes x 100 grid points
    tau = d[d["parameter"].str.startswith("tau")]["x"]
    c = d[d["parameter"].str.startswith("c_")]["x"]
    assert tau.min() == 0 and tau.max() == 1 and c.min() == -1 and c.max() == 1
    bw = pd.read_csv(fig / "fig7_st1_bandwidths.csv")
    bw = bw[bw["subset"] == "all"]
    kde = bw[bw["bandwidth_rule"] != "strip"]
    assert (kde["bandwidth"] > 0).all() and set(kde["bandwidth_rule"]) == {"normal_reference"}
    assert set(bw.loc[bw["bandwidth_rule"] == "strip", "dev_class"]) == {"dcd_child"}

    res = workdir / f"results/{dataset}"
    tests = pd.read_csv(res / "stats/k3_N6/tests.csv")
    assert list(tests.columns) == list(TEST_COLUMNS)
    tests = tests[tests["subset"] == "all"]
    assert set(tests["parameter"]) == {"c_1_2", "c_1_6"}
    has_p = tests["test"] != "bootstrap_participants"
    assert not tests.loc[has_p, ["statistic", "p", "p_adjusted"]].isna().any().any()
    assert not tests["effect"].dropna().empty
    assert (tests.loc[tests["contrast"] == "omnibus", "n_participants"] == 10).all()
    assert "c_1_6" in (res / "stats/k3_N6/tests.md").read_text()
    disc = pd.read_csv(res / "stats/k3_N6/discrimination.csv")
    assert list(disc.columns) == list(DISCRIMINATION_COLUMNS)
    assert not disc.drop(columns="note").isna().any().any()

    table = pd.read_csv(res / "decomposition/k3_N6/params.csv")
    assert len(table) == n_trials and table["trial_id"].is_unique
    num = table.select_dtypes("number").drop(columns=["age"], errors="ignore")
    assert not num.isna().any().any()
    for n in (2, 4, 6):
        sw = pd.read_csv(res / f"sweep/N{n}/r2.csv")
        assert len(sw) == n_trials and (sw["n_gaussians"] == n).all() and not sw["r2_trial"].isna().any()

    prov = json.loads((res / "provenance.json").read_text())
    assert prov["config"]["dataset"] == dataset
    assert re.fullmatch(r"[0-9a-f]{40}|unknown", prov["git_revision"])
    assert prov["packages"]["actiondecomp"] and prov["packages"]["snakemake"]
    assert f"results/{dataset}/stats/k3_N6/tests.csv" in prov["outputs"]

    # a log and a benchmark per job
    logs = {p.relative_to(res / "logs").with_suffix("") for p in (res / "logs").rglob("*.log")}
    bench = {p.relative_to(res / "benchmarks").with_suffix("") for p in (res / "benchmarks").rglob("*.tsv")}
    assert logs == bench and {Path("provenance"), Path("st1_densities"), Path("sweep/N6")} <= logs
    # nothing half-written left behind
    assert not [p for p in res.rglob("*") if ".tmp" in p.name]


# --------------------------------------------------------------- end to end

@pytest.mark.slow
def test_mini_workflow_outputs(mini_run):
    check_outputs(mini_run, "mini", n_trials=30)
    # three decomposition chunks of the 30 trials (batch_size 12), merged
    chunks = sorted(p.name for p in (mini_run / "results/mini/decomposition/k3_N6/chunks").iterdir())
    # each chunk's table and its fits whole (the model comparison's fits of N = 6)
    assert chunks == ["rows0-10.csv", "rows0-10.npz", "rows10-20.csv", "rows10-20.npz", "rows20-30.csv",
                      "rows20-30.npz"]


@pytest.mark.slow
def test_mini_report_builds(mini_run, snakemake):
    report = mini_run / "results/mini/report.html"
    snakemake(mini_run, "--report", str(report))
    html = report.read_text(errors="replace")
    assert report.stat().st_size > 10_000
    for name in ("fig4_r2_by_joint.png", "fig5_r2_vs_n.png", "fig6_spatial_basis.png", "fig7_st1.png",
                 "tests.csv", "discrimination.csv", "fig7_st1_bandwidths.csv"):
        assert name in html, name
    # Fig. 7's caption carries the bandwidth rule and values
    bw = pd.read_csv(mini_run / "results/mini/figures/k3_N6/fig7_st1_bandwidths.csv")
    assert "Bandwidth rule:" in html and f"{bw['bandwidth'].max():.4f}" in html
    # the landing page opens with the run summary of the setting it shows, then the description
    summary, about = html.find("Run summary: mini, k3_N6"), html.find("Reproduction of the action-decomposition")
    assert 0 <= summary < about
    # the checks come first in the sidebar, named without sort prefixes
    assert '"Checks": {"Run summary": ["results/mini/summary_k3_N6.md"], "Quality control"' in html
    assert not re.search(r'"0 (Quality control|Run summary)"', html)


@pytest.mark.slow
def test_nothing_to_do_after_a_run(mini_run, snakemake):
    assert rules_of(dry_run_jobs(snakemake, mini_run)) == set()
    # touching an input without changing it reruns nothing either (Snakemake
    # compares checksums of small inputs whose mtime changed)
    os.utime(mini_run / "results/mini/decomposition/k3_N6/params.csv", None)
    assert rules_of(dry_run_jobs(snakemake, mini_run)) == set()


@pytest.mark.slow
def test_kde_bandwidth_change_reruns_no_science(mini_run, snakemake):
    jobs = dry_run_jobs(snakemake, mini_run, "kde={bandwidth: 0.05}")
    rules = rules_of(jobs)
    assert "st1_densities" in rules
    assert not rules & SCIENCE_RULES
    # the run summary reads Fig. 7's caption (its notes on small classes)
    assert rules <= {"st1_densities", "run_summary", "provenance", "all"}


@pytest.mark.slow
def test_n_gaussians_change_keeps_ingest_and_sweep(mini_run, snakemake):
    rules = rules_of(dry_run_jobs(snakemake, mini_run, "decomposition={n_gaussians: 7}"))
    assert {"decompose_chunk", "merge_decomposition", "st1_densities", "class_tests"} <= rules
    assert not rules & {"simulate", "import_trials", "sweep"}


# The rules whose outputs depend on the decomposition's k and N (made from its table).
SETTING_RULES = {"reconstruction_quality", "sweep_summary", "spatial_basis", "st1_densities", "class_tests",
                 "discrimination", "qc_page", "run_summary"}


@pytest.mark.slow
def test_a_second_setting_is_written_beside_the_first(mini_run, snakemake):
    jobs = dry_run_jobs(snakemake, mini_run, "decomposition={n_gaussians: 8}")
    assert SETTING_RULES <= rules_of(jobs)
    # the SPM curves depend on neither k nor N: not redone
    assert not rules_of(jobs) & {"spm", "spm_figure", "simulate", "sweep"}
    outputs = [o for rule, outs in jobs if rule in SETTING_RULES for o in outs]
    assert outputs and all("/k3_N8/" in o or o.endswith(("summary_k3_N8.md", "summary_k3_N8.rst"))
                           for o in outputs), outputs
    assert not [o for _, outs in jobs for o in outs if "k3_N6" in o]
    for rel in ("figures/k3_N8/fig4_r2_by_joint.png", "figures/k3_N8/fig5_r2_vs_n.csv",
                "figures/k3_N8/fig7_st1.png", "stats/k3_N8/tests.md", "qc/k3_N8/qc.html", "summary_k3_N8.md"):
        assert f"results/mini/{rel}" in outputs, rel


@pytest.mark.slow
def test_adding_an_n_runs_only_that_n_and_the_summary(mini_run, snakemake):
    jobs = dry_run_jobs(snakemake, mini_run, "sweep={n_gaussians: [2, 4, 6, 8]}")
    sweeps = [outs for rule, outs in jobs if rule == "sweep"]
    assert sweeps == [["results/mini/sweep/N8/r2.csv"]]
    # provenance records the config, so it follows any config change
    assert rules_of(jobs) <= {"sweep", "sweep_summary", "provenance", "all"}
    assert "sweep_summary" in rules_of(jobs)


@pytest.mark.slow
def test_calibration_rule(mini_run, snakemake, mini_study):
    snakemake(mini_run, "-j2", "calibration")
    calib = pd.read_csv(mini_run / "results/mini/calibration/k3_N6/calibration.csv")
    for col in ("test", "parameter", "alpha", "fpr", "power", "n_cohorts"):
        assert col in calib.columns
    assert set(calib["parameter"]) == {"c_1_2", "c_1_6"} and (calib["n_cohorts"] <= 4).all()
    assert (calib["alpha"] == 0.05).all() and calib["fpr"].between(0, 1).all()
    assert len(list((mini_run / "results/mini/calibration/k3_N6/batches").glob("batch*.csv"))) == 2
    assert (mini_run / "results/mini/calibration/k3_N6/calibration.png").stat().st_size > 0
    # the batches ran the search calibration.search names (the mini config: "light"):
    # one cohort recomputed here with those options gives the batch's p-values
    from actiondecomp.preprocessing import Preprocessing
    from actiondecomp.simulate import SimulationConfig
    from actiondecomp.stats.calibration import calibration_batch

    config, study = mini_study
    assert study.calibration_fit != study.fit
    batch = pd.read_csv(mini_run / "results/mini/calibration/k3_N6/batches/batch0.csv", keep_default_na=False,
                        na_values=[""])
    seed = study.calibration_jobs[0]["null"][0]
    tests = config["tests"]

    def p_values(estimator, fit):
        return calibration_batch([seed], "null", n_gaussians=study.n, c_bounds=tuple(study.c_bounds),
                                 preprocessing=Preprocessing.from_dict(study.preprocessing), estimator=estimator,
                                 fit=fit, config=SimulationConfig.from_dict(study.simulation), parameters=tests["parameters"],
                                 classes=study.populations["class_order"], lrt=tests["lrt"],
                                 subsets=study.test_subsets, ambiguity_threshold=tests["ambiguity_threshold"],
                                 lrt_permutations=tests["lrt_permutations"])["p"].to_numpy(float)

    ran = batch[(batch["seed"] == seed) & (batch["mode"] == "null")]["p"].to_numpy(float)
    # the study's estimator (cohort: calibration.search is the least-squares search's)
    assert study.estimator == "cohort"
    np.testing.assert_allclose(ran, p_values("cohort", None), rtol=1e-5, atol=1e-8)
    # the least-squares search gives other p-values, so the check above tells the two apart
    assert not np.allclose(ran, p_values("lsq", study.calibration_fit), rtol=1e-5, atol=1e-8, equal_nan=True)


def _write_capture_files(bundle, folder: Path) -> Path:
    """The bundle's trials as wide CSV captures (time column, degrees) + a manifest."""
    folder.mkdir(parents=True)
    rows = []
    for r, angles in zip(bundle.trials.itertuples(index=False), bundle.angles):
        df = pd.DataFrame(angles, columns=[f"{j}_deg" for j in JOINTS])
        df.insert(0, "time", np.arange(len(angles)) / r.frame_rate)
        name = f"captures/{r.trial_id}.csv"
        (folder / "captures").mkdir(exist_ok=True)
        df.to_csv(folder / name, index=False, float_format="%.6f")
        rows.append({"trial_id": r.trial_id, "participant": r.participant, "population": r.population,
                     "path": name, "sex": r.sex, "age": r.age})
    pd.DataFrame(rows).to_csv(folder / "manifest.csv", index=False)
    return folder / "manifest.csv"


@pytest.mark.slow
def test_manifest_run_produces_the_same_outputs(mini_run, tmp_path, snakemake):
    # the simulated mini cohort, written as capture files in the importer's CSV format
    bundle = read_bundle(mini_run / "results/mini/ingest/bundle")
    manifest = _write_capture_files(bundle, tmp_path / "data")
    workdir = tmp_path / "run"
    workdir.mkdir()
    # every trial in one decomposition chunk: one job instead of twelve (the chunked
    # passes are the session's miniature run's, and params.csv does not depend on batch_size)
    config = ["dataset=mini_manifest", f"decomposition={{batch_size: {len(bundle.trials)}}}",
              f"ingest={{source: manifest, manifest: {manifest}, options: {{segment: false}}}}"]
    snakemake(workdir, "-j2", "--config", *config)
    check_outputs(workdir, "mini_manifest", n_trials=30)
    # provenance: every result file, and every input capture file (the manifest and each file it lists)
    from test_provenance import check_provenance
    record = check_provenance(workdir, "mini_manifest")
    captures = [manifest, *sorted((tmp_path / "data" / "captures").glob("*.csv"))]
    assert record["inputs_sha256"] == {str(f): hashlib.sha256(f.read_bytes()).hexdigest() for f in captures}
    imported = read_bundle(workdir / "results/mini_manifest/ingest/bundle")
    assert list(imported.trials["trial_id"]) == list(bundle.trials["trial_id"])
    # same trials (to the 6 decimals of the CSVs), so the same reconstruction quality
    a = pd.read_csv(mini_run / "results/mini/figures/k3_N6/fig4_r2_by_joint.csv")
    b = pd.read_csv(workdir / "results/mini_manifest/figures/k3_N6/fig4_r2_by_joint.csv")
    assert np.allclose(a["mean"], b["mean"], atol=2e-3)
    # editing one capture file reruns the import and what depends on it
    capture = tmp_path / "data" / "captures" / f"{bundle.trials['trial_id'].iloc[0]}.csv"
    df = pd.read_csv(capture)
    df.loc[5, "l_hip_deg"] += 0.5
    df.to_csv(capture, index=False, float_format="%.6f")
    rules = rules_of(dry_run_jobs(snakemake, workdir, *config))
    assert {"import_trials", "decompose_chunk", "sweep"} <= rules
