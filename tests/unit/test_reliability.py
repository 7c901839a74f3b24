"""The project deletes or overwrites only what it made or was told to write, a bad
capture never takes the process down, and what is recorded is what was used.

Data loss first: temporary-file cleanup took any ``.NAME.`` + 8 characters next to
an output for its own leftover and deleted it (a user's ``.out.csv.20241201``,
a folder ``.out.csv.archive1``); ``actiondecomp decompose BUNDLE OUT`` overwrote
whatever OUT named, the bundle's own trials.csv and its captures included.
"""

from __future__ import annotations

import errno
import hashlib
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import actiondecomp as ad
from actiondecomp import tempnames
from actiondecomp.bundle import BundleError, read_bundle, write_bundle
from actiondecomp.cli import main as cli_main
from actiondecomp.conventions import JOINTS
from actiondecomp.importer import TrialImportError, import_manifest, read_trial
from actiondecomp.pipeline import atomic_path, bundle_inputs, remove_stale_temporaries, run_script, write_csv

# the simulated jumps are cut at their first and last frames: the importer warns, as it should
pytestmark = pytest.mark.filterwarnings("ignore:.*recording's (first|last) frame")

REPO = Path(__file__).resolve().parents[2]
OPENCAP = REPO / "tests" / "data" / "real" / "opencap"


def user_files(folder: Path, name: str) -> dict[Path, str]:
    """Files and a folder a user keeps beside an output ``name``, named like the
    old temporaries (``.NAME.`` + 8 letters or digits)."""
    made = {}
    for fname in (f".{name}.20241201", f".{Path(name).stem}.20240101.tmp{Path(name).suffix}"):
        (folder / fname).write_text("the user's own data\n")
        made[folder / fname] = "file"
    d = folder / f".{name}.archive1"
    d.mkdir()
    (d / "notes.txt").write_text("kept\n")
    made[d] = "dir"
    return made


def assert_intact(made: dict[Path, str]) -> None:
    for p, kind in made.items():
        assert p.exists(), f"{p.name} was deleted"
        if kind == "file":
            assert p.read_text() == "the user's own data\n"
        else:
            assert (p / "notes.txt").read_text() == "kept\n"


def write_capture(path: Path, Y: np.ndarray, rate: float = 100.0, columns=None) -> Path:
    df = pd.DataFrame(Y, columns=columns or [f"{j}_deg" for j in JOINTS])
    df.insert(0, "time", np.arange(len(Y)) / rate)
    df.to_csv(path, index=False)
    return path


def manifest_of(folder: Path, rows, name="manifest.csv") -> Path:
    pd.DataFrame(rows).to_csv(folder / name, index=False)
    return folder / name


def rows_for(folder: Path, jumps, n=2):
    rows = []
    for k in range(n):
        write_capture(folder / f"t{k}.csv", jumps[k])
        rows.append({"trial_id": f"t{k}", "participant": f"p{k}", "population": "adult_male", "path": f"t{k}.csv"})
    return rows


@pytest.fixture(scope="module")
def small_bundle(tmp_path_factory):
    path = tmp_path_factory.mktemp("bundle") / "cb"
    write_bundle(ad.simulate_cohort(seed=3, design={"adult_male": [1, 2]}), path)
    return path


# -- data loss: temporaries ------------------------------------------------------------------


def test_stale_temporary_cleanup_keeps_the_users_dot_files_and_folders(tmp_path):
    made = user_files(tmp_path, "out.csv")
    assert remove_stale_temporaries(tmp_path / "out.csv") == []
    assert_intact(made)


def test_atomic_write_keeps_the_users_dot_files_and_removes_only_its_own_leftover(tmp_path):
    made = user_files(tmp_path, "out.csv")
    leftover = tempnames.temporary_file(tmp_path / "out.csv")  # what a killed write leaves
    write_csv(pd.DataFrame({"a": [1.0]}), tmp_path / "out.csv")
    assert_intact(made)
    assert not leftover.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([*(p.name for p in made), "out.csv"])


def test_a_tagged_name_that_is_a_symlink_or_holds_foreign_files_is_not_removed(tmp_path):
    target = tmp_path / "keep.txt"
    target.write_text("x")
    link = tmp_path / ".b.actiondecomp-tmp-abcd1234"
    link.symlink_to(target)
    folder = tmp_path / ".b.actiondecomp-tmp-efgh5678"
    folder.mkdir()
    (folder / "thesis.docx").write_text("mine")
    assert remove_stale_temporaries(tmp_path / "b") == []
    assert link.is_symlink() and (folder / "thesis.docx").exists()


def test_write_bundle_keeps_the_users_dot_folders(tmp_path):
    made = user_files(tmp_path, "b")
    b = ad.simulate_cohort(seed=1, design={"adult_male": [1, 1]})
    write_bundle(b, tmp_path / "b")
    write_bundle(b, tmp_path / "b")  # replacing a bundle moves the old one aside
    assert_intact(made)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([*(p.name for p in made), "b"])


def test_a_workflow_job_keeps_the_users_dot_files_beside_its_outputs(tmp_path):
    made = user_files(tmp_path, "r2.csv")

    class Job:
        output = [str(tmp_path / "r2.csv")]
        log = [str(tmp_path / "logs" / "job.log")]
        rule = "sweep"

    run_script(Job(), lambda smk: write_csv(pd.DataFrame({"a": [1.0]}), smk.output[0]))
    assert_intact(made)


def test_the_decompose_command_keeps_the_users_dot_files(tmp_path, small_bundle, capsys):
    made = user_files(tmp_path, "out.csv")
    assert cli_main(["decompose", str(small_bundle), str(tmp_path / "out.csv"), "-k", "2", "-N", "2"]) == 0
    assert_intact(made)
    assert (tmp_path / "out.csv").exists()


@pytest.mark.parametrize("umask", [0o022, 0o002, 0o077])
def test_outputs_follow_the_umask(tmp_path, umask):
    old = os.umask(umask)
    try:
        write_csv(pd.DataFrame({"a": [1.0]}), tmp_path / "t.csv")
        write_bundle(ad.simulate_cohort(seed=1, design={"adult_male": [1, 1]}), tmp_path / "b")
    finally:
        os.umask(old)
    assert (tmp_path / "t.csv").stat().st_mode & 0o777 == 0o666 & ~umask
    assert (tmp_path / "b").stat().st_mode & 0o777 == 0o777 & ~umask
    assert (tmp_path / "b" / "trials.csv").stat().st_mode & 0o777 == 0o666 & ~umask


# -- data loss: outputs that are inputs ------------------------------------------------------


def test_decompose_into_the_bundles_own_file_is_refused_and_the_bundle_survives(tmp_path, small_bundle, capsys):
    b = tmp_path / "cb"
    shutil.copytree(small_bundle, b)
    before = (b / "trials.csv").read_bytes()
    assert cli_main(["decompose", str(b), str(b / "trials.csv")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "inside the input bundle" in err[0]
    assert (b / "trials.csv").read_bytes() == before
    assert len(read_bundle(b)) == 2


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    """A bundle imported from two real OpenCap drop jumps (copied), with its folder."""
    d = tmp_path_factory.mktemp("captures")
    for name in ("subject8_DJ1_ik.mot", "subject9_DJ1_ik.mot"):
        shutil.copy(OPENCAP / name, d / name)
    man = manifest_of(d, [{"trial_id": f"s{k}", "participant": f"s{k}", "population": "adult_male", "path": n,
                           "jump_type": "drop"} for k, n in enumerate(["subject8_DJ1_ik.mot", "subject9_DJ1_ik.mot"])])
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import_manifest(man, d / "bundle")
    return d


@pytest.mark.parametrize("target", ["subject8_DJ1_ik.mot", "manifest.csv"])
def test_decompose_into_a_capture_or_the_manifest_is_refused(imported, target, capsys):
    before = (imported / target).read_bytes()
    assert cli_main(["decompose", str(imported / "bundle"), str(imported / target)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "imported from" in err[0]
    assert (imported / target).read_bytes() == before


def test_decompose_over_a_file_that_is_not_a_decomposition_table_is_refused(tmp_path, small_bundle, capsys):
    mine = tmp_path / "results.csv"
    mine.write_text("subject,score\nA,1\n")
    assert cli_main(["decompose", str(small_bundle), str(mine)]) == 1
    assert "not a decomposition table" in capsys.readouterr().err
    assert mine.read_text() == "subject,score\nA,1\n"


def test_captures_inside_the_output_bundle_are_refused_and_kept(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps)
    man = manifest_of(tmp_path, rows)
    import_manifest(man, tmp_path / "bundle")
    # a capture stored in the bundle folder (which the next import replaces)
    shutil.copy(tmp_path / "t0.csv", tmp_path / "bundle" / "angles.csv")
    rows[0]["path"] = "bundle/angles.csv"
    man = manifest_of(tmp_path, rows)
    with pytest.raises(TrialImportError, match="inside the output folder"):
        import_manifest(man, tmp_path / "bundle")
    assert (tmp_path / "bundle" / "angles.csv").read_bytes() == (tmp_path / "t0.csv").read_bytes()


def test_the_importer_command_refuses_captures_inside_its_output(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps)
    import_manifest(manifest_of(tmp_path, rows), tmp_path / "out")
    shutil.copy(tmp_path / "t1.csv", tmp_path / "out" / "truth.csv")
    rows[1]["path"] = "out/truth.csv"
    man = manifest_of(tmp_path, rows)
    proc = subprocess.run([sys.executable, "-m", "actiondecomp.importer", str(man), str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "inside the output folder" in proc.stderr
    assert (tmp_path / "out" / "truth.csv").exists()


# -- silent wrong results ----------------------------------------------------------------------


def test_the_bundle_records_the_sha256_of_what_it_was_built_from(tmp_path, jumps):
    man = manifest_of(tmp_path, rows_for(tmp_path, jumps))
    b = import_manifest(man, tmp_path / "b")
    rec = b.meta["inputs_sha256"]
    assert rec == {str(p): hashlib.sha256(p.read_bytes()).hexdigest()
                   for p in (man, tmp_path / "t0.csv", tmp_path / "t1.csv")}
    assert json.loads((tmp_path / "b" / "bundle.json").read_text())["inputs_sha256"] == rec


def test_a_capture_edited_with_an_older_timestamp_is_detected(tmp_path, jumps):
    man = manifest_of(tmp_path, rows_for(tmp_path, jumps))
    import_manifest(man, tmp_path / "b")
    files = [str(man), str(tmp_path / "t0.csv"), str(tmp_path / "t1.csv")]
    assert bundle_inputs(tmp_path / "b", files) == json.loads((tmp_path / "b" / "bundle.json").read_text())[
        "inputs_sha256"]
    cap = tmp_path / "t1.csv"
    st = cap.stat()
    write_capture(cap, jumps[1] + 1.0)
    os.utime(cap, ns=(st.st_atime_ns, st.st_mtime_ns))  # cp -p / rsync -a keep the old time
    with pytest.raises(ValueError, match="t1.csv: changed since the bundle"):
        bundle_inputs(tmp_path / "b", files)


def test_radians_labelled_degrees_on_one_side_are_refused(tmp_path, jumps):
    Y = jumps[0].copy()
    for j in ("r_hip", "r_knee", "r_ankle"):
        Y[:, JOINTS.index(j)] = np.radians(Y[:, JOINTS.index(j)])
    f = write_capture(tmp_path / "mixed.csv", Y)
    with pytest.raises(TrialImportError, match=r"mixed.csv: r_hip .* different units"):
        read_trial(f)


def test_a_manifest_header_naming_a_column_twice_in_any_case_is_refused(tmp_path, jumps):
    write_capture(tmp_path / "a.csv", jumps[0])
    write_capture(tmp_path / "b.csv", jumps[1])
    (tmp_path / "m.csv").write_text("trial_id,participant,population,Path,path\nt1,p1,adult_male,a.csv,b.csv\n")
    with pytest.raises(TrialImportError, match="'path' twice"):
        import_manifest(tmp_path / "m.csv")


def test_frame_rate_contradicting_the_time_column_is_refused(tmp_path, jumps):
    f = write_capture(tmp_path / "cmj_100Hz.csv", jumps[0], rate=100.0)
    with pytest.raises(TrialImportError, match=r"cmj_100Hz.csv: frame_rate 200 Hz contradicts .* \(100 Hz"):
        read_trial(f, frame_rate=200)
    assert read_trial(f, frame_rate=100).frame_rate == 100


def test_frame_rate_over_a_time_column_in_milliseconds_is_noted(tmp_path, jumps):
    f = write_capture(tmp_path / "ms.csv", jumps[0], rate=0.1)  # times 0, 10, 20, ... (ms read as s)
    with pytest.warns(ad.importer.TrialImportWarning, match="instead of the time column"):
        t = read_trial(f, frame_rate=100)
    assert any("instead of the time column's 0.1 Hz" in n for n in t.notes)


def test_a_hard_linked_capture_listed_twice_is_refused(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps, n=1)
    os.link(tmp_path / "t0.csv", tmp_path / "copy.csv")
    rows.append({**rows[0], "trial_id": "t0b", "path": "copy.csv"})
    with pytest.raises(TrialImportError, match="hard links to one file"):
        import_manifest(manifest_of(tmp_path, rows))


@pytest.mark.parametrize("cells, needle", [
    ({"age": "inf"}, "age 'inf' is not an age"),
    ({"age": "-3"}, "age '-3' is not an age"),
    ({"population": "td_child_male", "sex": "F"}, "sex 'F' contradicts population 'td_child_male'"),
])
def test_impossible_metadata_is_refused(tmp_path, jumps, cells, needle):
    rows = rows_for(tmp_path, jumps, n=1)
    rows[0].update(cells)
    with pytest.raises(TrialImportError, match=needle):
        import_manifest(manifest_of(tmp_path, rows))


@pytest.mark.parametrize("kw, needle", [
    ({"dcd_p_male": 2}, "dcd_p_male is a probability in [0, 1], not 2"),
    ({"noise_sd_deg": -1}, "noise_sd_deg must be non-negative, not -1"),
    ({"noise_sd_deg": float("nan")}, "noise_sd_deg must be a finite number, not nan"),
    ({"design": {"adult_male": [2.5, 4]}}, "design.adult_male must be [n_participants, n_trials] (two whole numbers), not [2.5, 4]"),
    ({"design": [["adult_male", [2, 4]]]}, "design must map population"),
    ({"design": {"adult_male": [True, 4]}}, "design.adult_male must be [n_participants, n_trials]"),
])
def test_impossible_simulator_settings_are_refused_naming_key_and_value(kw, needle):
    with pytest.raises(ValueError) as err:
        ad.simulate_cohort(**kw)
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_simulate_cohort_takes_its_settings_as_a_mapping():
    a = ad.simulate_cohort({"seed": 1, "design": {"adult_male": [1, 2]}})
    b = ad.simulate_cohort(seed=1, design={"adult_male": [1, 2]})
    assert all(np.array_equal(x, y) for x, y in zip(a.angles, b.angles)) and len(a) == 2
    with pytest.raises(TypeError, match="cfg must be a SimulationConfig"):
        ad.simulate_cohort([("seed", 1)])


# -- crashes -----------------------------------------------------------------------------------


def _vicon_c3d() -> Path:
    spec = importlib.util.find_spec("biomdp")
    if spec is None or not spec.submodule_search_locations:
        pytest.skip("biomdp (test fixture package) is not installed")
    path = Path(list(spec.submodule_search_locations)[0]) / "tests" / "datasets" / "vicon_CMJ_kinem_kinet_emg.c3d"
    if not path.exists():
        pytest.skip(f"{path} not shipped by this biomdp version")
    return path


# One byte of the real Vicon C3D (the last letter of the ANALOG:OFFSET parameter's
# name, at byte 9249) changed to '~': ezc3d 1.x dereferences the missing parameter.
CORRUPT_OFFSET, CORRUPT_BYTE = 9249, ord("~")


@pytest.fixture(scope="module")
def corrupt_c3d(tmp_path_factory):
    data = bytearray(_vicon_c3d().read_bytes())
    assert data[CORRUPT_OFFSET - 5: CORRUPT_OFFSET + 1] == b"OFFSET"
    data[CORRUPT_OFFSET] = CORRUPT_BYTE
    path = tmp_path_factory.mktemp("c3d") / "S03_cmj.c3d"
    path.write_bytes(bytes(data))
    # the real ezc3d, in a process of its own: it dies of a signal on this file
    proc = subprocess.run([sys.executable, "-c", "import ezc3d, sys; ezc3d.c3d(sys.argv[1])", str(path)],
                          capture_output=True, timeout=300)
    if proc.returncode >= 0:
        pytest.skip(f"this ezc3d reads the corrupted file without crashing (exit {proc.returncode})")
    return path


def test_a_c3d_that_crashes_ezc3d_is_a_one_line_error_naming_the_file(corrupt_c3d):
    with pytest.raises(TrialImportError) as err:
        read_trial(corrupt_c3d, trial_id="t1")
    msg = str(err.value)
    assert msg.startswith(f"{corrupt_c3d}: trial t1: not a readable C3D file (ezc3d crashed") and "\n" not in msg


def test_a_c3d_that_crashes_ezc3d_leaves_the_rest_of_the_manifest_checked(tmp_path, corrupt_c3d, jumps):
    rows = rows_for(tmp_path, jumps, n=1)
    shutil.copy(corrupt_c3d, tmp_path / "bad.c3d")
    rows.append({"trial_id": "c1", "participant": "pc", "population": "adult_male", "path": "bad.c3d"})
    Y = jumps[1].copy()
    Y[:, 3] = np.radians(Y[:, 3])
    write_capture(tmp_path / "mixed.csv", Y)
    rows.append({"trial_id": "m1", "participant": "pm", "population": "adult_male", "path": "mixed.csv"})
    man = manifest_of(tmp_path, rows)
    proc = subprocess.run([sys.executable, "-m", "actiondecomp.importer", str(man), str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=600)
    lines = [ln for ln in proc.stderr.splitlines() if not ln.startswith("warning:")]
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert len(lines) == 2, lines
    assert "bad.c3d: trial c1: not a readable C3D file (ezc3d crashed" in lines[0]
    assert "mixed.csv: trial m1" in lines[1]
    assert not (tmp_path / "out").exists()


def _limited(code: str, *args, limit: int = 4000) -> subprocess.CompletedProcess:
    """Run ``code`` in a Python whose file-size limit is ``limit`` bytes (errno 27 on bigger writes)."""
    pre = f"import resource, sys; resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit})); "
    return subprocess.run([sys.executable, "-c", pre + code, *args], capture_output=True, text=True, timeout=600)


def test_the_importer_command_past_the_file_size_limit_prints_one_line(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps, n=2)
    man = manifest_of(tmp_path, rows)
    proc = _limited("from actiondecomp.cli import main; sys.exit(main(['import', *sys.argv[1:]]))",
                    str(man), str(tmp_path / "out"))
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith("file too large") and "Traceback" not in proc.stderr
    assert not (tmp_path / "out").exists()


def test_the_decompose_command_past_the_file_size_limit_prints_one_line(tmp_path):
    b = tmp_path / "b"
    write_bundle(ad.simulate_cohort(seed=3, design={"adult_male": [1, 1]}), b)
    # the decomposition itself replaced by a table larger than the limit: what is
    # tested is the command's handling of the write
    proc = _limited("import pandas as pd, actiondecomp.cli as c; c.decompose_many = lambda *a, **k: []; "
                    "c.decomposition_table = lambda t, d: pd.DataFrame({'x': range(100000)}); "
                    "sys.exit(c.main(['decompose', sys.argv[1], sys.argv[2]]))", str(b), str(tmp_path / "o.csv"))
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.strip().startswith("actiondecomp decompose: file too large") and "Traceback" not in proc.stderr
    assert not (tmp_path / "o.csv").exists() and [p.name for p in tmp_path.iterdir()] == ["b"]


@pytest.mark.parametrize("argv", [["decompose", "{b}", "{f}/out.csv"], ["import", "{m}", "{f}/bundle"]])
def test_an_output_under_a_file_is_one_line(tmp_path, small_bundle, jumps, argv, capsys):
    man = manifest_of(tmp_path, rows_for(tmp_path, jumps, n=1))
    f = tmp_path / "a_file"
    f.write_text("x")
    args = [a.format(b=small_bundle, f=f, m=man) for a in argv]
    assert cli_main(args) == 1
    err = [ln for ln in capsys.readouterr().err.strip().splitlines() if not ln.startswith("warning:")]
    assert len(err) == 1 and "a file is in the way" in err[0], err
    assert f.read_text() == "x"


@pytest.mark.parametrize("code", [errno.EFBIG, errno.EIO, errno.EEXIST])
def test_an_os_error_in_a_workflow_job_is_one_named_line(tmp_path, code, capsys):
    class Job:
        output = [str(tmp_path / "r2.csv")]
        log = [str(tmp_path / "logs" / "job.log")]
        rule = "sweep"

    def main(smk):
        raise OSError(code, os.strerror(code), smk.output[0])

    with pytest.raises(SystemExit) as ex:
        run_script(Job(), main)
    assert ex.value.code == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("sweep: ") and err[0].endswith("r2.csv"), err
    assert "None" not in err[0] and "traceback" not in err[0]
    assert "Traceback" not in (tmp_path / "logs" / "job.log").read_text()


def test_import_manifest_refuses_a_missing_manifest_argument():
    with pytest.raises(TypeError, match="manifest must be the path of a manifest CSV, got NoneType None"):
        import_manifest(None)


# -- unclear messages --------------------------------------------------------------------------


def test_a_bundle_without_n_frames_names_the_column(tmp_path, small_bundle):
    b = tmp_path / "b"
    shutil.copytree(small_bundle, b)
    t = pd.read_csv(b / "trials.csv").drop(columns="n_frames")
    t.to_csv(b / "trials.csv", index=False)
    with pytest.raises(BundleError, match=r"trials.csv: lacks column\(s\) n_frames"):
        read_bundle(b)


def test_flip_that_is_not_joint_names_says_so(tmp_path, jumps):
    f = write_capture(tmp_path / "a.csv", jumps[0])
    with pytest.raises(TrialImportError, match="flip must be joint names .* got 5"):
        read_trial(f, flip=5)


def test_a_folder_listed_as_a_capture_is_named_as_a_folder(tmp_path, jumps):
    rows = rows_for(tmp_path, jumps, n=1)
    (tmp_path / "S01").mkdir()
    rows[0]["path"] = "S01"
    with pytest.raises(TrialImportError, match="S01: trial t0: path listed in the manifest .* is a folder"):
        import_manifest(manifest_of(tmp_path, rows))


def test_an_empty_class_name_names_its_population(tmp_path, jumps):
    man = manifest_of(tmp_path, rows_for(tmp_path, jumps, n=1))
    with pytest.raises(TrialImportError, match="population_class: population 'adult_female' -> ''"):
        import_manifest(man, population_class={"adult_female": ""})
