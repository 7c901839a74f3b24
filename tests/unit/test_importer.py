"""read_trial's processing (gaps, mirroring, segment overrides, resampling),
the manifest importer, the CLI, and one test per kind of bad input."""

import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import actiondecomp as ad
from actiondecomp.bundle import TRIAL_COLUMNS, read_bundle
from actiondecomp.conventions import JOINTS
from actiondecomp.cli import main as cli_main
from actiondecomp.importer import ImportOptions, TrialImportError, import_manifest, read_trial
from conftest import run_in_process
from test_readers import G2392, PIG, write_c3d, write_mot
from test_segment import cmj_capture

LK, RK = JOINTS.index("l_knee"), JOINTS.index("r_knee")


def main(argv):
    """``actiondecomp import ARGV`` (= ``python -m actiondecomp.importer ARGV``), in this process."""
    return cli_main(["import", *argv])


def write_csv(path, Y, fs=100.0, names=JOINTS, time=True):
    df = pd.DataFrame(np.asarray(Y), columns=list(names))
    if time:
        df.insert(0, "time", np.arange(len(df)) / fs)
    df.to_csv(path, index=False, float_format="%.6f")
    return path


def capture(fs=100.0, **kw):
    return cmj_capture(fs, **kw)


def test_public_api_exported():
    assert ad.read_trial is read_trial and ad.import_manifest is import_manifest
    assert issubclass(ad.TrialImportError, ValueError) and ad.Trial is not None


def test_trial_fields_and_defaults(tmp_path):
    Y, cm, landing = capture(200.0)
    t = read_trial(write_csv(tmp_path / "a.csv", Y, 200.0), units="deg")
    assert t.angles.shape == ((landing - cm) // 2 + 1, 6) and t.angles.dtype == float
    assert t.frame_rate == 100.0 and t.source_rate == pytest.approx(200.0)
    assert t.segment == (cm, landing)
    assert any(n.startswith("resampled 200 Hz -> 100 Hz (PCHIP)") for n in t.notes)
    assert any("automatic: countermovement jump: countermovement peak" in n for n in t.notes)


def test_options_as_dict_and_kwargs(tmp_path):
    Y, cm, landing = capture()
    f = write_csv(tmp_path / "a.csv", Y)
    t = read_trial(f, {"units": "deg", "target_rate": None, "segment": False}, segment=True)
    assert t.segment == (cm, landing) and t.frame_rate == pytest.approx(100.0)
    o = ImportOptions.from_any({"flip": "knee", "side": "R", "max_gap": "5"})
    assert o.flip == ("l_knee", "r_knee") and o.side == "right" and o.max_gap == 5


def test_keep_source_rate_and_whole_file(tmp_path):
    Y, *_ = capture(250.0)
    t = read_trial(write_csv(tmp_path / "a.csv", Y, 250.0), units="deg", target_rate=None, segment=False)
    assert t.frame_rate == pytest.approx(250.0) and t.segment == (0, len(Y) - 1)
    assert np.allclose(t.angles, Y, atol=1e-6)


def test_start_end_frames_override(tmp_path):
    Y, cm, landing = capture()
    f = write_csv(tmp_path / "a.csv", Y)
    t = read_trial(f, units="deg", start_frame=100, end_frame=260)
    assert t.segment == (100, 260) and np.allclose(t.angles, Y[100:261], atol=1e-6)
    t = read_trial(f, units="deg", end_frame=260)  # only one given: the other is automatic
    assert t.segment == (cm, 260)


def test_short_gaps_are_interpolated_and_noted(tmp_path):
    Y, cm, landing = capture()
    Yg = Y.copy()
    Yg[cm + 20: cm + 30, LK] = np.nan  # 10 frames = max_gap
    Yg[cm + 40: cm + 43, JOINTS.index("r_ankle")] = np.nan
    Yg[5:60, JOINTS.index("l_hip")] = np.nan  # long, but outside the trial: irrelevant
    t = read_trial(write_csv(tmp_path / "g.csv", Yg), units="deg")
    assert t.segment == (cm, landing)
    assert f"interpolated l_knee frames {cm + 20}-{cm + 29} (10 missing, PCHIP)" in t.notes
    assert any(n.startswith("interpolated r_ankle") for n in t.notes)
    assert not any("l_hip" in n for n in t.notes)
    assert np.max(np.abs(t.angles - Y[cm: landing + 1])) < 1.0


def test_long_gap_is_mirrored_when_allowed(tmp_path):
    Y, cm, landing = capture()
    Yg = Y.copy()
    Yg[cm + 20: cm + 45, LK] = np.nan
    t = read_trial(write_csv(tmp_path / "g.csv", Yg), units="deg", mirror_missing_side=True)
    seg = t.angles
    assert np.allclose(seg[20:45, LK], seg[20:45, RK])
    assert t.mirrored == [{"joint": "l_knee", "from": "r_knee", "frames": [cm + 20, cm + 44]}]
    assert any(n.startswith(f"mirrored l_knee frames {cm + 20}-{cm + 44} from r_knee") for n in t.notes)


def test_missing_side_mirrored(tmp_path):
    Y, cm, landing = capture()
    right = [j for j in JOINTS if j[0] == "r"]
    f = write_csv(tmp_path / "right.csv", Y[:, [JOINTS.index(j) for j in right]], names=right)
    t = read_trial(f, units="deg", mirror_missing_side=True)
    for side in ("hip", "knee", "ankle"):
        assert np.array_equal(t.angles[:, JOINTS.index(f"l_{side}")], t.angles[:, JOINTS.index(f"r_{side}")])
    assert set(t.labels) == set(right)
    assert {m["joint"] for m in t.mirrored} == {"l_hip", "l_knee", "l_ankle"}
    assert any("mirrored l_hip, l_knee, l_ankle" in n for n in t.notes)


def test_side_option_reads_one_side(tmp_path):
    Y, *_ = capture()
    f = write_csv(tmp_path / "both.csv", Y)
    t = read_trial(f, units="deg", side="left", mirror_missing_side=True)
    assert set(t.labels) == {"l_hip", "l_knee", "l_ankle"}
    assert np.array_equal(t.angles[:, RK], t.angles[:, LK])


# ------------------------------------------------------------------ bad input, one file

def _garbage(tmp_path):
    p = tmp_path / "garbage.c3d"
    p.write_bytes(b"this is not a c3d file" * 40)
    return p, {}


def _truncated_c3d(tmp_path):
    Y, *_ = capture()
    p = write_c3d(tmp_path / "trunc.c3d", [PIG[j] for j in JOINTS], Y, 100.0, angle_units="deg")
    b = p.read_bytes()
    p.write_bytes(b[: len(b) // 2])
    return p, {}


def _mot_rows(tmp_path, *, declared_extra=0, cut_last=False, endheader=True):
    Y, _, _ = capture()
    t = np.arange(len(Y)) / 100
    header = ["Coordinates", "version=1", f"nRows={len(Y) + declared_extra}", "nColumns=7", "inDegrees=yes"]
    p = write_mot(tmp_path / "trial.mot", ["time"] + [G2392[j] for j in JOINTS],
                  np.column_stack([t, Y]), header=header)
    text = p.read_text()
    if cut_last:
        text = text[: text.rstrip("\n").rfind("\t")] + "\n"
    if not endheader:
        text = text.replace("endheader\n", "")
    p.write_text(text)
    return p, {}


def _csv_text(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def _truncated_csv(tmp_path):
    Y, *_ = capture()
    p = write_csv(tmp_path / "t.csv", Y)
    text = p.read_text().rstrip("\n")
    p.write_text(text[: text.rfind(",")] + "\n")
    return p, {"units": "deg"}


def _non_numeric(tmp_path):
    Y, cm, _ = capture()
    p = write_csv(tmp_path / "n.csv", Y)
    lines = p.read_text().splitlines()
    cells = lines[cm + 5].split(",")
    cells[1 + LK] = "abc"
    lines[cm + 5] = ",".join(cells)
    p.write_text("\n".join(lines) + "\n")
    return p, {"units": "deg"}


def _nan_run(tmp_path):
    Y, cm, _ = capture()
    Y = Y.copy()
    Y[cm + 10: cm + 40, LK] = np.nan
    return write_csv(tmp_path / "nan.csv", Y), {"units": "deg"}


def _nan_at_start(tmp_path):
    Y, *_ = capture()
    Y = Y.copy()
    Y[:3, 0] = np.nan
    return write_csv(tmp_path / "nan0.csv", Y), {"units": "deg", "segment": False}


def _all_nan_channel(tmp_path):
    Y, *_ = capture()
    Y = Y.copy()
    Y[:, 0] = np.nan
    return write_csv(tmp_path / "allnan.csv", Y), {"units": "deg"}


def _no_labels(tmp_path):
    Y, *_ = capture()
    return write_csv(tmp_path / "nolabels.csv", Y, names=[f"ch{i}" for i in range(6)]), {"units": "deg"}


def _wrong_mapping(tmp_path):
    Y, *_ = capture()
    return write_csv(tmp_path / "m.csv", Y), {"units": "deg", "mapping": {"l_knee": "LKneeAngles"}}


def _side_missing(tmp_path):
    Y, *_ = capture()
    right = [j for j in JOINTS if j[0] == "r"]
    return write_csv(tmp_path / "r.csv", Y[:, 1::2], names=right), {"units": "deg"}


def _no_knees(tmp_path):
    Y, *_ = capture()
    names = ["l_hip", "r_hip", "l_ankle", "r_ankle"]
    return write_csv(tmp_path / "nk.csv", Y[:, [0, 1, 4, 5]], names=names), {"units": "deg"}


def _few_frames_file(tmp_path):
    Y, *_ = capture()
    return write_csv(tmp_path / "few.csv", Y[:10]), {"units": "deg"}


def _few_frames_trial(tmp_path):
    Y, *_ = capture()
    return write_csv(tmp_path / "few2.csv", Y), {"units": "deg", "start_frame": 100, "end_frame": 110}


def _no_peaks(tmp_path):
    Y = np.full((300, 6), 10.0) + np.linspace(0, 2, 300)[:, None]
    return write_csv(tmp_path / "stand.csv", Y), {"units": "deg"}


def _bad_frames(tmp_path):
    Y, *_ = capture()
    return write_csv(tmp_path / "bf.csv", Y), {"units": "deg", "start_frame": 300, "end_frame": 9999}


def _missing_file(tmp_path):
    return tmp_path / "nowhere.c3d", {}


def _no_rate(tmp_path):
    Y, *_ = capture()
    return write_csv(tmp_path / "nt.csv", Y, time=False), {"units": "deg"}


def _jittery_time(tmp_path):
    Y, *_ = capture()
    p = write_csv(tmp_path / "jt.csv", Y)
    df = pd.read_csv(p)
    df.loc[150:, "time"] += 0.5  # a hole in the recording
    df.to_csv(p, index=False)
    return p, {"units": "deg"}


def _unknown_option(tmp_path):
    Y, *_ = capture()
    return write_csv(tmp_path / "o.csv", Y), {"mirror_mising_side": True}


def _bad_option(tmp_path):
    Y, *_ = capture()
    return write_csv(tmp_path / "o2.csv", Y), {"max_gap": -1}


BAD_FILES = {
    "unreadable C3D": (_garbage, "not a readable C3D file"),
    "truncated C3D": (_truncated_c3d, "truncated C3D: header declares 400 frames"),
    "truncated .mot (rows)": (lambda p: _mot_rows(p, declared_extra=5), "truncated: header declares 405 rows"),
    "truncated .mot (last row)": (lambda p: _mot_rows(p, cut_last=True), "has 6 fields, expected 7"),
    "no endheader": (lambda p: _mot_rows(p, endheader=False), "no 'endheader' line"),
    "truncated CSV": (_truncated_csv, "fields, header has 7"),
    "empty CSV": (lambda p: (_csv_text(p, "e.csv", "\n\n"), {}), "empty CSV file"),
    "no joint labels": (_no_labels, "no hip/knee/ankle angle channels recognised"),
    "wrong label in mapping": (_wrong_mapping, "label 'LKneeAngles' for l_knee not in file"),
    "non-numeric cell": (_non_numeric, "non-numeric value 'abc' in column 'l_knee' at line"),
    "NaN run": (_nan_run, "l_knee: 30 missing frames"),
    "NaN at file start": (_nan_at_start, "at the start of the file"),
    "channel all NaN": (_all_nan_channel, "l_hip (l_hip) has no values in any frame"),
    "side missing": (_side_missing, "left side missing entirely; set mirror_missing_side=True"),
    "no knees": (_no_knees, "no channel for l_knee nor r_knee"),
    "too few frames (file)": (_few_frames_file, "only 10 frame(s) in the file"),
    "too few frames (trial)": (_few_frames_trial, "trial has only 11 frames"),
    "no knee peaks": (_no_peaks, "cannot segment: knee flexion varies by only"),
    "frames out of range": (_bad_frames, "end_frame 9999 is beyond the file's last frame 399"),
    "missing file": (_missing_file, "file does not exist"),
    "no frame rate": (_no_rate, "no time column; pass frame_rate"),
    "non-uniform time": (_jittery_time, "not uniformly sampled"),
    "unknown option": (_unknown_option, "unknown option(s) ['mirror_mising_side']"),
    "bad option value": (_bad_option, "max_gap must be in [0, inf]"),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_file_raises_one_line_error(tmp_path, case):
    make, expected = BAD_FILES[case]
    path, kwargs = make(tmp_path)
    with pytest.raises(TrialImportError) as err:
        read_trial(path, trial_id="T07", **kwargs)
    msg = str(err.value)
    assert isinstance(err.value, ValueError)
    assert "\n" not in msg and "\r" not in msg
    assert msg.startswith(f"{path}: trial T07: "), msg
    assert expected in msg, msg
    assert err.value.trial_id == "T07" and err.value.path == str(path)


def test_error_without_trial_id_names_file_and_problem(tmp_path):
    path, kw = _no_peaks(tmp_path)
    with pytest.raises(TrialImportError, match=r"stand\.csv: cannot segment"):
        read_trial(path, **kw)


# ------------------------------------------------------------------ manifest

def _cohort(tmp_path):
    """Three captures in three formats under tmp_path/data and a manifest next to them."""
    d = tmp_path / "data"
    d.mkdir()
    Y1, cm1, l1 = capture(100.0)
    write_csv(d / "c1.csv", Y1)
    Y2, cm2, l2 = capture(200.0, noise=0.3, seed=1)
    t2 = np.arange(len(Y2)) / 200
    write_mot(d / "a1.mot", ["time"] + [G2392[j] for j in JOINTS], np.column_stack([t2, Y2]),
              header=["Coordinates", "version=1", f"nRows={len(Y2)}", "nColumns=7", "inDegrees=yes"])
    Y3, cm3, l3 = capture(200.0)
    write_c3d(d / "d1.c3d", [PIG[j] for j in JOINTS if j[0] == "r"], Y3[:, 1::2], 200.0, angle_units="deg")
    man = pd.DataFrame({
        "trial_id": ["c1", "a1", "d1"], "participant": ["P1", "P2", "P3"],
        "population": ["td_child_female", "adult_male", "dcd_child"],
        "sex": ["", "", "f"], "age": ["8", "", "10.5"], "side": ["", "", "right"],
        "start_frame": ["", str(cm2 + 4), ""], "end_frame": ["", "", ""],
        "path": ["data/c1.csv", "data/a1.mot", "data/d1.c3d"], "format": ["", "", ""],
    })
    man.to_csv(tmp_path / "manifest.csv", index=False)
    return tmp_path / "manifest.csv", {"c1": (cm1, l1), "a1": (cm2 + 4, l2), "d1": (cm3, l3)}


def test_import_manifest_end_to_end(tmp_path):
    manifest, segs = _cohort(tmp_path)
    out = tmp_path / "bundle"
    b = import_manifest(manifest, out, units="deg", mirror_missing_side=True)
    assert list(b.trials.columns) == [*TRIAL_COLUMNS, "jump_type"]
    assert list(b.trials["trial_id"]) == ["c1", "a1", "d1"]
    assert list(b.trials["dev_class"]) == ["td_child", "adult", "dcd_child"]
    assert list(b.trials["sex"]) == ["F", "M", "F"]  # defaults from the population, then the manifest
    assert list(b.trials["source"]) == ["data/c1.csv", "data/a1.mot", "data/d1.c3d"]
    assert (b.trials["frame_rate"] == 100.0).all()
    for tid, (s, e) in segs.items():
        assert b.meta["trials"][tid]["segment"] == [s, e]
    assert b.meta["mirrored_trials"] == ["d1"]
    assert b.meta["settings"]["mirror_missing_side"] is True
    assert "mirrored l_hip, l_knee, l_ankle" in b.trials.loc[2, "notes"]
    back = read_bundle(out)
    assert list(back.trials["trial_id"]) == ["c1", "a1", "d1"]
    for a, c in zip(b.angles, back.angles):
        assert np.allclose(a, c, atol=1e-5)
    assert back.trials.loc[0, "age"] == 8 and np.isnan(back.trials.loc[1, "age"])
    assert back.meta["producer"] == "actiondecomp.importer"


def test_population_class_mapping(tmp_path):
    Y, *_ = capture()
    write_csv(tmp_path / "x.csv", Y)
    pd.DataFrame({"trial_id": ["e1"], "participant": ["P9"], "population": ["elite_adult"],
                  "path": ["x.csv"]}).to_csv(tmp_path / "m.csv", index=False)
    # any population name imports: without a class its dev_class is empty
    plain = import_manifest(tmp_path / "m.csv", tmp_path / "plain", units="deg")
    assert plain.trials.loc[0, "population"] == "elite_adult" and plain.trials.loc[0, "dev_class"] == ""
    back = read_bundle(tmp_path / "plain")
    assert back.trials.loc[0, "population"] == "elite_adult" and pd.isna(back.trials.loc[0, "dev_class"])
    assert back.meta["populations"] == ["elite_adult"] and back.meta["population_class"] == {}
    b = import_manifest(tmp_path / "m.csv", units="deg", population_class={"elite_adult": "adult"})
    assert b.trials.loc[0, "dev_class"] == "adult" and b.trials.loc[0, "sex"] == ""


def _manifest(tmp_path, rows, columns=("trial_id", "participant", "population", "path")):
    Y, *_ = capture()
    for name in ("ok1.csv", "ok2.csv"):
        write_csv(tmp_path / name, Y)
    write_csv(tmp_path / "flat.csv", np.full((300, 6), 10.0))
    pd.DataFrame(rows, columns=list(columns)).to_csv(tmp_path / "m.csv", index=False)
    return tmp_path / "m.csv"


BAD_MANIFESTS = {
    "duplicate trial_ids": ([["t1", "P1", "adult_male", "ok1.csv"], ["t1", "P1", "adult_male", "ok2.csv"]],
                            "trial t1: duplicate trial_id 't1' (also on line 2) (manifest line 3)"),
    "path does not exist": ([["t1", "P1", "adult_male", "ok1.csv"], ["t2", "P1", "adult_male", "gone.c3d"]],
                            "gone.c3d: trial t2: file listed in the manifest (line 3) does not exist"),
    "empty cell": ([["t1", "", "adult_male", "ok1.csv"]], "trial t1: empty participant"),
    "bad trial file": ([["t1", "P1", "adult_male", "ok1.csv"], ["t2", "P2", "adult_male", "flat.csv"]],
                       "flat.csv: trial t2: cannot segment"),
}


@pytest.mark.parametrize("case", list(BAD_MANIFESTS))
def test_bad_manifest_raises_and_writes_nothing(tmp_path, case):
    rows, expected = BAD_MANIFESTS[case]
    m = _manifest(tmp_path, rows)
    out = tmp_path / "out" / "bundle"
    with pytest.raises(TrialImportError) as err:
        import_manifest(m, out, units="deg")
    assert expected in str(err.value) and "\n" not in str(err.value)
    assert not out.exists() and not (tmp_path / "out").exists()


def test_bad_manifest_columns_and_cells(tmp_path):
    m = _manifest(tmp_path, [["t1", "P1", "ok1.csv"]], columns=("trial_id", "participant", "path"))
    with pytest.raises(TrialImportError, match=r"m\.csv: manifest lacks column\(s\) \['population'\]"):
        import_manifest(m)
    with pytest.raises(TrialImportError, match="manifest does not exist"):
        import_manifest(tmp_path / "nope.csv")
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(TrialImportError, match="manifest is empty"):
        import_manifest(tmp_path / "empty.csv")
    m = _manifest(tmp_path, [["t1", "P1", "adult_male", "ok1.csv", "old"]],
                  columns=("trial_id", "participant", "population", "path", "age"))
    with pytest.raises(TrialImportError, match="trial t1: age 'old' is not a number"):
        import_manifest(m)
    m = _manifest(tmp_path, [["t1", "P1", "adult_male", "ok1.csv", "x"]],
                  columns=("trial_id", "participant", "population", "path", "start_frame"))
    with pytest.raises(TrialImportError, match="trial t1: bad option: start_frame must be an integer"):
        import_manifest(m)


def test_failed_import_keeps_existing_bundle(tmp_path):
    m = _manifest(tmp_path, [["t1", "P1", "adult_male", "ok1.csv"]])
    out = tmp_path / "bundle"
    import_manifest(m, out, units="deg")
    before = (out / "angles.csv").read_bytes()
    m = _manifest(tmp_path, [["t1", "P1", "adult_male", "ok1.csv"], ["t2", "P1", "adult_male", "flat.csv"]])
    with pytest.raises(TrialImportError):
        import_manifest(m, out, units="deg")
    assert (out / "angles.csv").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".bundle")) == []


# ------------------------------------------------------------------ CLI

def test_cli_in_process(tmp_path, capsys):
    m = _manifest(tmp_path, [["t1", "P1", "adult_male", "ok1.csv"], ["t2", "P2", "adult_female", "ok2.csv"]])
    out = tmp_path / "b"
    assert main([str(m), str(out), "--options-json", json.dumps({"units": "deg", "max_gap": 5})]) == 0
    assert "wrote 2 trial(s)" in capsys.readouterr().out
    assert len(read_bundle(out)) == 2
    opts = tmp_path / "opts.json"
    opts.write_text(json.dumps({"units": "deg", "population_class": {"martian": "adult"}}))
    m2 = _manifest(tmp_path, [["t1", "P1", "martian", "ok1.csv"]])
    assert main([str(m2), str(tmp_path / "b2"), "--options-json", str(opts)]) == 0
    capsys.readouterr()
    assert main([str(m2), str(tmp_path / "b3"), "--options-json", "{not json"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "invalid JSON" in err[0]
    assert not (tmp_path / "b3").exists()


def test_cli_subprocess_bad_input_exits_1_with_one_line(tmp_path):
    m = _manifest(tmp_path, [["t1", "P1", "adult_male", "ok1.csv"], ["t2", "P2", "adult_male", "flat.csv"]])
    out = tmp_path / "bundle"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}  # stderr must be just the line
    r = subprocess.run([sys.executable, "-m", "actiondecomp.importer", str(m), str(out),
                        "--options-json", '{"units": "deg"}'], capture_output=True, text=True, env=env)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"{tmp_path / 'flat.csv'}: trial t2: cannot segment")
    assert not out.exists()
    r = subprocess.run([sys.executable, "-m", "actiondecomp.importer", str(m).replace("m.csv", "x.csv"),
                        str(out)], capture_output=True, text=True, env=env)
    assert r.returncode == 1 and r.stderr.strip().endswith("manifest does not exist")


def test_cli_imports_a_population_without_a_class(tmp_path):
    """`python -m actiondecomp.importer data/trials.csv data/bundle` for a study's own population
    name: no class is needed to import; the bundle records the population, dev_class empty."""
    data = tmp_path / "data"
    data.mkdir()
    _manifest(data, [["t1", "A1", "athletes", "ok1.csv"], ["t2", "A2", "athletes", "ok2.csv"]])
    (data / "m.csv").rename(data / "trials.csv")
    # in-process (the program in its own process: the test above), paths relative to the folder
    r = run_in_process(main, ["data/trials.csv", "data/bundle", "--option", "units=deg"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "wrote 2 trial(s) to data/bundle" in r.stdout
    back = read_bundle(data / "bundle")
    assert list(back.trials["population"]) == ["athletes", "athletes"]
    assert back.trials["dev_class"].isna().all()
    r = run_in_process(main, ["data/trials.csv", "data/bundle", "--option", "units=deg",
                              "--population-class", "athletes=adult"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert list(read_bundle(data / "bundle").trials["dev_class"]) == ["adult", "adult"]


def test_cli_help_names_the_options_a_user_needs(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    assert stop.value.code == 0
    text = capsys.readouterr().out
    for needle in ("--option KEY=VALUE", "--options-json", "--population-class", "jump_type", "units",
                   "frame_rate", "start_frame", "populations.classes", "relative to"):
        assert needle in text, needle
