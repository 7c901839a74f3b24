"""Bad trial files and manifests give one line naming the file, the trial and the
problem, exit status 1 and no partial bundle (the importer's command line);
suspicious but usable input is imported with a warning or a note."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import actiondecomp as ad
from actiondecomp.conventions import JOINTS
from actiondecomp.cli import main as cli_main
from conftest import run_in_process


def importer_main(argv):
    """``actiondecomp import ARGV``, in this process."""
    return cli_main(["import", *argv])


def write_capture(path: Path, Y: np.ndarray, rate: float = 100.0, units_suffix: str = "") -> None:
    df = pd.DataFrame(Y, columns=[f"{j}{units_suffix}" for j in JOINTS])
    df.insert(0, "time", np.arange(len(Y)) / rate)
    df.to_csv(path, index=False)


def manifest(tmp_path, rows, name="manifest.csv", encoding="utf-8"):
    df = pd.DataFrame(rows)
    path = tmp_path / name
    path.write_bytes(df.to_csv(index=False).encode(encoding))
    return path


def run_importer(man, out, *options):
    """The importer's command line (``python -m actiondecomp.importer``), run in this process."""
    return run_in_process(importer_main, [man, out, "--options-json", json.dumps({"segment": False, **dict(options)})])


def good_rows(tmp_path, jumps, n=3):
    rows = []
    for k in range(n):
        write_capture(tmp_path / f"t{k}.csv", jumps[k], units_suffix="_deg")
        rows.append({"trial_id": f"t{k}", "participant": f"p{k // 2}", "population": "adult_male",
                     "path": f"t{k}.csv"})
    return rows


def importer_case(name, tmp_path, jumps):
    rows = good_rows(tmp_path, jumps)
    enc = "utf-8"
    if name == "duplicate trial ids":
        rows[2]["trial_id"] = "t0"
        needle = "t0"
    elif name == "empty population":
        rows[1]["population"] = ""
        needle = "t1"
    elif name == "missing capture file":
        rows[2]["path"] = "gone.csv"
        needle = "gone.csv"
    elif name == "non-UTF-8 manifest":
        rows[0]["participant"] = "Jürgen"
        enc = "latin-1"
        needle = "manifest.csv"
    elif name == "all-NaN joint":
        Y = jumps[1].copy()
        Y[:, 3] = np.nan
        write_capture(tmp_path / "t1.csv", Y, units_suffix="_deg")
        needle = "r_knee"
    elif name == "NaN run inside the trial":
        Y = jumps[1].copy()
        Y[20:45, 0] = np.nan
        write_capture(tmp_path / "t1.csv", Y, units_suffix="_deg")
        needle = "t1"
    elif name == "non-numeric cell":
        text = (tmp_path / "t2.csv").read_text().splitlines()
        cells = text[5].split(",")
        cells[3] = "1.2.3x"
        text[5] = ",".join(cells)
        (tmp_path / "t2.csv").write_text("\n".join(text) + "\n")
        needle = "t2"
    elif name == "too few frames":
        write_capture(tmp_path / "t1.csv", jumps[1][:6], units_suffix="_deg")
        needle = "t1"
    elif name == "truncated file":
        data = (tmp_path / "t0.csv").read_text()
        (tmp_path / "t0.csv").write_text(data[: len(data) // 2].rsplit(",", 1)[0])
        needle = "t0"
    else:
        raise KeyError(name)
    return manifest(tmp_path, rows, encoding=enc), needle


IMPORTER_CASES = ["duplicate trial ids", "empty population", "missing capture file",
                  "non-UTF-8 manifest", "all-NaN joint", "NaN run inside the trial", "non-numeric cell",
                  "too few frames", "truncated file"]


@pytest.mark.parametrize("case", IMPORTER_CASES)
def test_bad_trials_and_manifests(tmp_path, jumps, case):
    man, needle = importer_case(case, tmp_path, jumps)
    out = tmp_path / "bundle"
    proc = run_importer(man, out)
    assert proc.returncode == 1, (proc.stdout, proc.stderr)
    err = [ln for ln in proc.stderr.splitlines() if not ln.startswith("warning:")]
    assert len(err) == 1, proc.stderr
    assert needle in err[0], err[0]
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".bundle")]


def test_degrees_declared_as_radians_warn_with_the_file_named(tmp_path, jumps):
    write_capture(tmp_path / "t0.csv", jumps[0])
    man = manifest(tmp_path, [{"trial_id": "t0", "participant": "p", "population": "adult_male", "path": "t0.csv"}])
    proc = run_importer(man, tmp_path / "b", ("units", "rad"))
    assert proc.returncode == 0, proc.stderr
    assert "implausible" in proc.stderr and "t0.csv" in proc.stderr


def test_mixed_frame_rates_are_resampled_and_noted(tmp_path, jumps):
    rows = good_rows(tmp_path, jumps, 2)
    Y = jumps[1]
    x = np.linspace(0, len(Y) - 1, 2 * len(Y) - 1)
    write_capture(tmp_path / "t1.csv", np.stack([np.interp(x, np.arange(len(Y)), Y[:, j]) for j in range(6)], 1),
                  rate=200.0, units_suffix="_deg")
    b = ad.import_manifest(manifest(tmp_path, rows), tmp_path / "b", segment=False)
    assert set(b.trials["frame_rate"]) == {100.0}
    assert "200 Hz -> 100 Hz" in b.trials.loc[1, "notes"]
    assert abs(b.trials.loc[1, "n_frames"] - len(Y)) <= 1
