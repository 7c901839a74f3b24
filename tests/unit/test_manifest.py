"""read_manifest is the one reader of a manifest: the importer and the workflow's
parse-time counts see the same rows and the same errors."""

from __future__ import annotations

import inspect

import pandas as pd
import pytest

from actiondecomp import pipeline
from actiondecomp.importer import TrialImportError, import_manifest, manifest_files, read_manifest

HEADER = "trial_id,participant,population,path\n"


def _write(tmp_path, text, name="m.csv", encoding="utf-8"):
    p = tmp_path / name
    p.write_text(text, encoding=encoding)
    return p


def test_rows_are_text_stripped_with_lower_case_columns(tmp_path):
    m = _write(tmp_path, "\ufeffTrial_ID, Participant ,population,PATH\n007, P1 , adult_male ,a.csv\n",
               encoding="utf-8")
    t = read_manifest(m)
    assert list(t.columns) == ["trial_id", "participant", "population", "path"]
    assert t.iloc[0].to_dict() == {"trial_id": "007", "participant": "P1", "population": "adult_male",
                                   "path": "a.csv"}


def test_files_resolved_against_the_manifest_folder(tmp_path):
    (tmp_path / "sub").mkdir()
    m = _write(tmp_path / "sub", HEADER + f"t1,P1,adult_male,a.csv\nt2,P1,adult_male,{tmp_path}/b.csv\n")
    assert manifest_files(m) == [str(tmp_path / "sub" / "a.csv"), str(tmp_path / "b.csv")]
    trials = pipeline.study_trials({"source": "manifest", "manifest": str(m)}, {})
    assert trials.n_trials == 2 and set(trials.populations) == {"adult_male"}
    assert list(trials.captures) == manifest_files(m)


@pytest.mark.parametrize("text, problem", [
    (None, "manifest does not exist"),
    ("", "manifest is empty"),
    (HEADER, "manifest lists no trials"),
    ("trial_id,population,path\nt1,adult_male,a.csv\n", "manifest lacks column(s) ['participant']"),
])
def test_importer_and_pipeline_refuse_the_same_manifests(tmp_path, text, problem):
    m = tmp_path / "m.csv" if text is None else _write(tmp_path, text)
    with pytest.raises(TrialImportError) as err:
        read_manifest(m)
    assert str(err.value).startswith(f"{m}: {problem}")
    with pytest.raises(TrialImportError):
        import_manifest(m)
    with pytest.raises(ValueError) as err:
        pipeline.study_trials({"source": "manifest", "manifest": str(m)}, {})
    assert problem in str(err.value) and str(err.value).endswith("(config ingest.manifest)")


def test_every_manifest_read_goes_through_read_manifest(tmp_path, monkeypatch):
    """pandas.read_csv is called on a manifest only from inside read_manifest."""
    (tmp_path / "a.csv").write_text("time,l_knee\n0,1\n")
    m = _write(tmp_path, HEADER + "t1,P1,adult_male,a.csv\n")
    callers = []
    real = pd.read_csv

    def spy(path, *args, **kwargs):
        if str(path) == str(m):
            callers.append(inspect.stack()[1].function)
        return real(path, *args, **kwargs)

    monkeypatch.setattr(pd, "read_csv", spy)
    ingest = {"source": "manifest", "manifest": str(m)}
    pipeline.study_trials(ingest, {})  # the workflow's one read at parse time
    manifest_files(m)
    with pytest.raises(TrialImportError):  # the capture file itself is not a usable trial
        import_manifest(m)
    assert callers == ["read_manifest"] * 3


def _captures(tmp_path, jumps, n=3):
    from test_import_safety import write_capture

    for k in range(n):
        write_capture(tmp_path / f"t{k}.csv", jumps[k])
    return [{"trial_id": f"t{k}", "participant": f"p{k}", "population": "adult_male", "path": f"t{k}.csv"}
            for k in range(n)]


def test_per_trial_options_are_manifest_columns_and_empty_cells_keep_the_default(tmp_path, jumps):
    rows = _captures(tmp_path, jumps)
    rows[0].update(segment="false", target_rate="", start_frame="", end_frame="")
    rows[1].update(segment="", target_rate="50", start_frame="3", end_frame="60")
    rows[2].update(segment="false", target_rate="", start_frame="5", end_frame="")
    pd.DataFrame(rows).to_csv(tmp_path / "m.csv", index=False)
    b = import_manifest(tmp_path / "m.csv", target_rate=100)
    seg = {tid: d["segment"] for tid, d in b.meta["trials"].items()}
    assert seg["t0"] == [0, len(jumps[0]) - 1] and seg["t1"] == [3, 60] and seg["t2"] == [5, len(jumps[2]) - 1]
    assert list(b.trials["frame_rate"]) == [100.0, 50.0, 100.0]
    assert b.meta["trials"]["t1"]["options"] == {"target_rate": 50.0, "start_frame": 3, "end_frame": 60}


def test_metadata_columns_reach_the_bundle(tmp_path, jumps):
    from actiondecomp.bundle import read_bundle

    rows = _captures(tmp_path, jumps, 2)
    for k, r in enumerate(rows):
        r.update(meta_height_cm=str(170 + k), session=f"S{k}", segment="false")
    pd.DataFrame(rows).to_csv(tmp_path / "m.csv", index=False)
    with pytest.raises(TrialImportError, match="unknown manifest column 'session'"):
        import_manifest(tmp_path / "m.csv")
    import_manifest(tmp_path / "m.csv", tmp_path / "b", options={"metadata_columns": ["session"]})
    back = read_bundle(tmp_path / "b")
    assert list(back.trials["meta_height_cm"]) == [170, 171] and list(back.trials["session"]) == ["S0", "S1"]
    assert back.meta["metadata_columns"] == ["meta_height_cm", "session"]


def test_utf16_manifest_is_read_by_importer_and_workflow(tmp_path, jumps):
    rows = _captures(tmp_path, jumps, 2)
    m = tmp_path / "m.csv"
    m.write_bytes(pd.DataFrame(rows).assign(segment="false").to_csv(index=False).encode("utf-16"))
    assert list(read_manifest(m)["trial_id"]) == ["t0", "t1"]
    assert pipeline.study_trials({"source": "manifest", "manifest": str(m)}, {}).n_trials == 2
    assert len(import_manifest(m)) == 2


def test_short_rows_are_empty_cells(tmp_path):
    m = _write(tmp_path, "trial_id,participant,population,path,side\nt1,P1,adult_male,a.csv\n")
    assert read_manifest(m).iloc[0]["side"] == ""


def test_manifest_populations_in_order_of_first_listing(tmp_path):
    from actiondecomp.importer import manifest_populations

    m = _write(tmp_path, HEADER + "a,P1,sprinters,a.csv\nb,P2,adult_male,b.csv\nc,P3,sprinters,c.csv\n")
    assert manifest_populations(m) == ["sprinters", "adult_male"]
