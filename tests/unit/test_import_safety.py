"""The importer's command line on defects found with real recordings: each case
checks the one-line message, the exit status and that nothing was written (or,
for the output folder, that nothing there changed byte for byte).

Data loss first: an existing folder at the output path was replaced with
``rmtree`` whatever it held, so ``python -m actiondecomp.importer trials.csv .``
inside a capture folder deleted the captures and the manifest.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import actiondecomp as ad
from actiondecomp.bundle import MARKER, BundleTargetError, is_bundle_dir, read_bundle, write_bundle
from actiondecomp.conventions import JOINTS
from actiondecomp.cli import main as cli_main
from conftest import run_in_process


def importer_main(argv):
    """``actiondecomp import ARGV``, in this process."""
    return cli_main(["import", *argv])


def write_capture(path: Path, Y: np.ndarray, time=None, rate: float = 100.0, line_end: str = "\n",
                  encoding: str = "utf-8") -> Path:
    df = pd.DataFrame(Y, columns=[f"{j}_deg" for j in JOINTS])
    if time is not False:
        df.insert(0, "time", np.arange(len(Y)) / rate if time is None else time)
    path.write_bytes(df.to_csv(index=False, lineterminator=line_end).encode(encoding))
    return path


def rows_for(folder: Path, jumps, n=3, **extra):
    rows = []
    for k in range(n):
        write_capture(folder / f"t{k}.csv", jumps[k])
        rows.append({"trial_id": f"t{k}", "participant": f"p{k}", "population": "adult_male",
                     "path": f"t{k}.csv", **extra})
    return rows


def write_manifest(folder: Path, rows, name="trials.csv") -> Path:
    pd.DataFrame(rows).to_csv(folder / name, index=False)
    return folder / name


def run(man, out, *args, cwd=None):
    """The importer's command line (``python -m actiondecomp.importer``), run in this process."""
    return run_in_process(importer_main, [man, out, *args], cwd=cwd)


def run_program(man, out, *args):
    """The same, as a program in its own process (a runaway import cannot take the suite with it)."""
    return subprocess.run([sys.executable, "-m", "actiondecomp.importer", str(man), str(out), *args],
                          capture_output=True, text=True, timeout=300)


def snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in sorted(folder.rglob("*"))}


def error_lines(proc) -> list[str]:
    return [ln for ln in proc.stderr.splitlines() if not ln.startswith("warning:")]


def assert_refused(proc, needle, *, n_lines=1):
    assert proc.returncode == 1, (proc.stdout, proc.stderr)
    lines = error_lines(proc)
    assert len(lines) == n_lines, proc.stderr
    assert any(needle in ln for ln in lines), lines
    return lines


# -- output folder: never delete a user's files ------------------------------------------------


def test_capture_folder_as_output_is_refused_and_left_byte_for_byte(tmp_path, jumps):
    captures = tmp_path / "captures"
    captures.mkdir()
    man = write_manifest(captures, rows_for(captures, jumps), "trials.csv")
    (captures / "notes.txt").write_text("session notes\n")
    before = snapshot(captures)
    proc = run("trials.csv", ".", "--option", "segment=false", cwd=captures)
    lines = assert_refused(proc, "not a bundle made by actiondecomp")
    assert "refusing to replace it" in lines[0] and "trials.csv" in lines[0]
    assert snapshot(captures) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["captures"]
    assert man.exists()


def test_a_file_as_output_is_refused(tmp_path, jumps):
    man = write_manifest(tmp_path, rows_for(tmp_path, jumps))
    target = tmp_path / "t0.csv"
    before = target.read_bytes()
    proc = run(man, target, "--option", "segment=false")
    assert_refused(proc, "exists and is not a folder")
    assert target.read_bytes() == before


def test_a_bundle_made_before_is_replaced_and_an_empty_folder_filled(tmp_path, jumps):
    man = write_manifest(tmp_path, rows_for(tmp_path, jumps))
    out = tmp_path / "bundle"
    out.mkdir()
    assert run(man, out, "--option", "segment=false").returncode == 0
    assert is_bundle_dir(out) and "format_version" in json.loads((out / MARKER).read_text())
    first = read_bundle(out)
    rows = rows_for(tmp_path, jumps, 2)
    man2 = write_manifest(tmp_path, rows, "two.csv")
    proc = run(man2, out, "--option", "segment=false")
    assert proc.returncode == 0, proc.stderr
    assert len(read_bundle(out)) == 2 and len(first) == 3
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".bundle")]


def test_a_bundle_holding_a_users_file_is_not_replaced(tmp_path, jumps):
    b = ad.simulate_cohort(seed=1, design={"adult_male": (1, 2)})
    out = write_bundle(b, tmp_path / "b")
    (out / "my_analysis.xlsx").write_bytes(b"not ours")
    before = snapshot(out)
    with pytest.raises(BundleTargetError, match="my_analysis.xlsx"):
        write_bundle(b, out)
    assert snapshot(out) == before
    # a user's files that merely share a bundle file's name are not a bundle either
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "trials.csv").write_text("trial_id,participant,population,path\n")
    (mine / "angles.csv").write_text("a,b\n")
    before = snapshot(mine)
    with pytest.raises(BundleTargetError, match="not a bundle made by actiondecomp"):
        write_bundle(b, mine)
    assert snapshot(mine) == before


# -- plausibility of rates and lengths ---------------------------------------------------------


def test_time_column_in_milliseconds_is_named_as_such_with_segmentation_on(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps, 1)
    write_capture(tmp_path / "t0.csv", jumps[0], time=np.arange(len(jumps[0])) * 10.0)  # ms at 100 Hz
    out = tmp_path / "out"
    proc = run(write_manifest(tmp_path, rows), out)  # segmentation on (the default)
    lines = assert_refused(proc, "frame rate 0.1 Hz (from the time column)")
    assert "milliseconds" in lines[0] and "frame_rate=100" in lines[0] and "knee" not in lines[0]
    assert not out.exists()


def test_a_huge_target_rate_fails_at_once(tmp_path, jumps):
    man = write_manifest(tmp_path, rows_for(tmp_path, jumps))
    out = tmp_path / "out"
    proc = run_program(man, out, "--option", "target_rate=1e9")
    assert_refused(proc, "target_rate 1e+09 Hz is outside 10-10000 Hz")
    assert not out.exists()


def test_a_trial_longer_than_a_few_seconds_is_refused(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps, 1)
    Y = np.concatenate([jumps[0]] * 12)  # ~10 s of back-to-back trials at 100 Hz
    write_capture(tmp_path / "t0.csv", Y)
    out = tmp_path / "out"
    proc = run(write_manifest(tmp_path, rows), out, "--option", "segment=false")
    lines = assert_refused(proc, "more than max_trial_seconds=5")
    assert "t0.csv: trial t0:" in lines[0]
    assert not out.exists()
    assert run(write_manifest(tmp_path, rows, "m2.csv"), out, "--option", "segment=false",
               "--option", "max_trial_seconds=20").returncode == 0


# -- manifest integrity ------------------------------------------------------------------------


def test_the_same_capture_twice_is_refused_after_resolving_the_path(tmp_path, jumps):
    (tmp_path / "sub").mkdir()
    rows = rows_for(tmp_path, jumps)
    rows[2]["path"] = "./sub/../t0.csv"
    out = tmp_path / "out"
    proc = run(write_manifest(tmp_path, rows), out, "--option", "segment=false")
    lines = assert_refused(proc, "the same capture as trial t0")
    assert "trial t2" in lines[0] and "./sub/../t0.csv" in lines[0]
    assert not out.exists()


def test_a_participant_in_two_populations_is_refused(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps)
    rows[1]["participant"] = rows[2]["participant"] = "P7"
    rows[2]["population"] = "dcd_child"
    out = tmp_path / "out"
    proc = run(write_manifest(tmp_path, rows), out, "--option", "segment=false")
    lines = assert_refused(proc, "participant 'P7' is in 2 populations")
    assert "adult_male: trials t1" in lines[0] and "dcd_child: trials t2" in lines[0]
    assert not out.exists()


def test_a_newline_in_an_id_is_refused(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps)
    rows[1]["trial_id"] = "t1\nx"
    out = tmp_path / "out"
    proc = run(write_manifest(tmp_path, rows), out, "--option", "segment=false")
    lines = assert_refused(proc, "control character(s) ['\\\\n'] in trial_id")
    assert "trial t1\\nx" in lines[0]
    assert not out.exists()


def test_a_row_with_an_extra_field_names_the_field(tmp_path, jumps):
    rows_for(tmp_path, jumps)
    man = tmp_path / "trials.csv"
    man.write_text("trial_id,participant,population,path\nt0,p0,adult_male,t0.csv\n"
                   "t1,p1,adult_male,data/t1,b.csv\nt2,p2,adult_male,t2.csv\n")
    out = tmp_path / "out"
    lines = assert_refused(run(man, out, "--option", "segment=false"), "line 3 has 5 fields but the header has 4")
    assert "['b.csv'] follow the last column 'path'" in lines[0] and "'data/t1'" in lines[0]
    assert not out.exists()


def test_a_misspelt_column_is_refused_by_name_with_nothing_written(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps, startframe="10")
    out = tmp_path / "out"
    lines = assert_refused(run(write_manifest(tmp_path, rows), out), "unknown manifest column 'startframe'")
    assert "did you mean 'start_frame'?" in lines[0]
    assert not out.exists() and not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]


def test_three_bad_rows_are_reported_together(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps, 4)
    rows[0]["participant"] = ""
    rows[2]["path"] = "gone.csv"
    for r in rows:
        r["jump_type"] = ""
    rows[3]["jump_type"] = "hop"
    out = tmp_path / "out"
    lines = assert_refused(run(write_manifest(tmp_path, rows), out, "--option", "segment=false"),
                           "empty participant", n_lines=3)
    assert "trial t0" in lines[0] and "empty participant" in lines[0]
    assert "gone.csv" in lines[1] and "trial t2" in lines[1]
    assert "trial t3" in lines[2] and "jump_type must be one of countermovement, squat, drop" in lines[2]
    assert not out.exists()


# -- text encodings and line ends --------------------------------------------------------------


@pytest.mark.parametrize("line_end, encoding", [("\r", "utf-8"), ("\r\n", "utf-16")])
def test_cr_only_and_utf16_captures_and_manifests_import(tmp_path, jumps, line_end, encoding):
    rows = rows_for(tmp_path, jumps, 2)
    for k in range(2):
        write_capture(tmp_path / f"t{k}.csv", jumps[k], line_end=line_end, encoding=encoding)
    man = tmp_path / "trials.csv"
    man.write_bytes(pd.DataFrame(rows).to_csv(index=False, lineterminator=line_end).encode(encoding))
    out = tmp_path / "out"
    proc = run(man, out, "--option", "segment=false")
    assert proc.returncode == 0, proc.stderr
    back = read_bundle(out)
    assert np.allclose(back.angles[1], jumps[1], atol=1e-5)


def test_an_opensim_file_with_cr_only_line_ends_reads_like_the_original(tmp_path):
    src = Path(__file__).resolve().parents[1] / "data" / "real" / "opencap" / "subject8_DJ1_ik.mot"
    cr = tmp_path / "cr.mot"
    cr.write_bytes(src.read_bytes().replace(b"\r\n", b"\n").replace(b"\n", b"\r"))
    a = ad.read_trial(src, jump_type="drop")
    b = ad.read_trial(cr, jump_type="drop")
    assert a.segment == b.segment and np.array_equal(a.angles, b.angles)


def test_utf16_that_does_not_decode_is_named_as_utf16(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_bytes(b"\xff\xfe" + "time,l_knee\n0,1\n".encode("utf-16-le")[:-1])
    with pytest.raises(ValueError, match="looks like UTF-16 text") as err:
        ad.read_trial(f)
    assert "binary" not in str(err.value)


def test_options_json_reaches_every_trial(tmp_path, jumps):
    man = write_manifest(tmp_path, rows_for(tmp_path, jumps, 2))
    proc = run(man, tmp_path / "out", "--options-json", json.dumps({"segment": False, "target_rate": 50}))
    assert proc.returncode == 0, proc.stderr
    assert set(read_bundle(tmp_path / "out").trials["frame_rate"]) == {50.0}
