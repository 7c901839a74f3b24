"""The ``actiondecomp`` command line: help, decompose a bundle, import a manifest, errors."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from actiondecomp.bundle import read_bundle, write_bundle
from actiondecomp.cli import main
from actiondecomp.decompose import decompose_many, decomposition_table
from actiondecomp.pipeline import read_table
from actiondecomp.simulate import simulate_cohort

SRC = Path(__file__).resolve().parents[2] / "src"


@pytest.fixture(scope="module")
def small_bundle(tmp_path_factory):
    path = tmp_path_factory.mktemp("bundle") / "b"
    write_bundle(simulate_cohort(seed=3, design={"adult_male": [1, 2], "dcd_child": [1, 2]}), path)
    return path


def test_help_exits_0(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--help"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    assert "import" in out and "decompose" in out


def test_module_runs_as_a_program():
    proc = subprocess.run([sys.executable, "-m", "actiondecomp.cli", "decompose", "--help"], capture_output=True,
                          text=True, timeout=120, env={**os.environ, "PYTHONPATH": str(SRC)})
    assert proc.returncode == 0, proc.stderr
    assert "-k" in proc.stdout and "-N" in proc.stdout


def test_decompose_writes_the_decomposition_table(small_bundle, tmp_path):
    out = tmp_path / "dec.csv"
    assert main(["decompose", str(small_bundle), str(out), "-k", "2", "-N", "4"]) == 0
    got = read_table(out)
    bundle = read_bundle(small_bundle)
    want = decomposition_table(bundle.trials, decompose_many(bundle.angles, 2, 4))
    assert list(got.columns) == list(want.columns)
    assert list(got["trial_id"]) == list(bundle.trials["trial_id"])
    assert "tau_2_4" in got.columns and "tau_3_1" not in got.columns
    np.testing.assert_allclose(got["r2_trial"].to_numpy(float), want["r2_trial"].to_numpy(float), rtol=1e-9)


def test_bad_input_is_one_line_and_exit_1(small_bundle, tmp_path, capsys):
    assert main(["decompose", str(tmp_path / "missing"), str(tmp_path / "o.csv")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing" in err[0]
    # N too large for the trials' length: refused before any fitting, naming the trial
    assert main(["decompose", str(small_bundle), str(tmp_path / "o.csv"), "-N", "1000"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "trial" in err[0]
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("argv", [[], ["frobnicate"], ["decompose", "b"], ["decompose", "b", "o.csv", "-k", "0"],
                                  ["import", "m.csv", "out", "--option", "no-equals-sign"]])
def test_usage_errors_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2


def test_import_subcommand_with_options(small_bundle, tmp_path, capsys):
    bundle = read_bundle(small_bundle)
    rows = []
    for tid, pop, part, Y in zip(bundle.trials["trial_id"], bundle.trials["population"],
                                 bundle.trials["participant"], bundle.angles):
        df = pd.DataFrame(Y, columns=["l_hip", "r_hip", "l_knee", "r_knee", "l_ankle", "r_ankle"])
        df.insert(0, "time", np.arange(len(Y)) / 100.0)
        df.to_csv(tmp_path / f"{tid}.csv", index=False)
        rows.append({"trial_id": tid, "participant": part, "population": pop, "path": f"{tid}.csv"})
    pd.DataFrame(rows).to_csv(tmp_path / "manifest.csv", index=False)
    out = tmp_path / "imported"
    code = main(["import", str(tmp_path / "manifest.csv"), str(out), "--option", "segment=false",
                 "--option", "units=deg"])
    assert code == 0, capsys.readouterr().err
    imported = read_bundle(out)
    assert list(imported.trials["trial_id"]) == list(bundle.trials["trial_id"])
    assert imported.meta["settings"]["segment"] is False
    np.testing.assert_allclose(imported.angles[0], bundle.angles[0], atol=1e-6)
    # an unknown option is bad input (exit 1, one line), not a usage error
    assert main(["import", str(tmp_path / "manifest.csv"), str(tmp_path / "x"), "--option", "colour=red"]) == 1
    assert "unknown option(s) ['colour']" in capsys.readouterr().err


@pytest.mark.parametrize("module, command", [("actiondecomp.importer", "import"),
                                             ("actiondecomp.stats", "calibration"), ("actiondecomp", None)])
def test_every_program_is_the_one_command_line(module, command, capsys, monkeypatch):
    """``python -m actiondecomp.importer`` is ``actiondecomp import``, ``python -m actiondecomp.stats``
    is ``actiondecomp calibration``, ``python -m actiondecomp`` is ``actiondecomp``: one parser each."""
    monkeypatch.setenv("COLUMNS", "100")  # argparse wraps the help at the terminal's width
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    proc = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True, text=True, env=env,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    with pytest.raises(SystemExit) as stop:
        main([command, "--help"] if command else ["--help"])
    assert stop.value.code == 0
    assert proc.stdout == capsys.readouterr().out
