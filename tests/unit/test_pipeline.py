"""The workflow's plumbing (actiondecomp.pipeline): chunk and seed
arithmetic, atomic writes (and what a killed write leaves), parse-time trial
counts, provenance, one-line failures (bad arguments, a full disk, SIGTERM)."""

from __future__ import annotations

import errno
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from actiondecomp import pipeline as ws
from actiondecomp import tempnames
from actiondecomp.importer.manifest import manifest_files
from actiondecomp.pipeline import io as pipeline_io
from actiondecomp.pipeline import runner as pipeline_runner


def test_chunk_ranges_cover_every_trial_once():
    for n in (0, 1, 30, 343, 1000):
        for size in (1, 7, 12, 400):
            ranges = ws.chunk_ranges(n, size)
            covered = [i for a, b in ranges for i in range(a, b)]
            assert covered == list(range(n))
            assert all(0 < b - a <= size for a, b in ranges)
            if ranges:
                sizes = [b - a for a, b in ranges]
                assert max(sizes) - min(sizes) <= 1
    assert ws.chunk_ranges(343, 400) == [(0, 343)]


def test_atomic_path_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.csv"
    with pytest.raises(RuntimeError):
        with ws.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert list(tmp_path.iterdir()) == []
    ws.write_csv(pd.DataFrame({"a": [1.0]}), target)
    assert target.read_text() == "a\n1\n" and list(tmp_path.iterdir()) == [target]


def test_trial_counts_known_at_parse_time(tmp_path):
    assert ws.study_trials({"source": "simulate"}, {}).n_trials == 343
    assert ws.study_trials({"source": "simulate"}, {"design": {"dcd_child": [2, 5]}}).n_trials == 5
    m = tmp_path / "m.csv"
    m.write_text("trial_id,participant,population,path\nt1,P1,adult_male,a.csv\nt2,P1,adult_male,b.csv\n")
    assert ws.study_trials({"source": "manifest", "manifest": str(m)}, {}).n_trials == 2
    assert manifest_files(m) == [str(tmp_path / "a.csv"), str(tmp_path / "b.csv")]
    with pytest.raises(ValueError, match="manifest does not exist"):
        ws.study_trials({"source": "manifest", "manifest": str(tmp_path / "none.csv")}, {})


@pytest.mark.skipif(shutil.which("git") is None, reason="git not installed")
def test_git_revision_or_unknown(tmp_path, repo_root):
    assert ws.git_revision(tmp_path) == "unknown"
    assert re.fullmatch(r"[0-9a-f]{40}|unknown", ws.git_revision(repo_root))


def test_provenance_records_versions_config_revision_and_hashes(tmp_path, repo_root):
    f = tmp_path / "t.csv"
    f.write_text("a\n1\n")
    rec = ws.provenance({"dataset": "x"}, ws.git_revision(repo_root), ws.git_dirty(repo_root))
    assert rec["config"] == {"dataset": "x"}
    assert "numpy" in json.dumps(rec) and rec.get("git_revision", rec.get("revision")) is not None
    h = ws.file_hashes([f])
    assert h == {str(f): hashlib.sha256(b"a\n1\n").hexdigest()}


# ------------------------------------------------- interrupted writes, failures of the machine

KILLED_WRITE = """
import os, signal, sys
from actiondecomp.pipeline import atomic_path
with atomic_path(sys.argv[1]) as tmp:
    tmp.write_text("half")
    os.kill(os.getpid(), signal.SIGKILL)  # no finally runs: what a hard kill leaves
"""


def killed_write(path) -> list:
    """Write ``path`` in a process killed inside atomic_path; the temporaries it left."""
    proc = subprocess.run([sys.executable, "-c", KILLED_WRITE, str(path)], capture_output=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL
    return [p for p in path.parent.iterdir() if p.name != path.name]


def test_a_killed_write_leaves_a_temporary_that_the_next_write_removes(tmp_path):
    target = tmp_path / "comparison.png"
    left = killed_write(target)
    assert len(left) == 1 and left[0].name.startswith(".comparison.") and not target.exists()
    # another output's temporary and an unrelated dot-file in the same folder are not touched
    other = killed_write(tmp_path / "comparison.svg")
    other = [p for p in other if p.suffix == ".svg"]
    (tmp_path / ".keep").write_text("mine")
    ws.write_text("done", target)
    assert target.read_text() == "done"
    assert sorted(tmp_path.iterdir()) == sorted([target, *other, tmp_path / ".keep"])


def test_job_start_removes_temporaries_of_its_outputs_and_bundle_directories(tmp_path):
    out = tmp_path / "r2.csv"
    killed_write(out)
    stale_dir = tmp_path / ".bundle.actiondecomp-tmp-ab12cd_9"  # what write_bundle leaves when killed
    stale_dir.mkdir()
    (stale_dir / "trials.csv").write_text("trial_id\n")
    (stale_dir / "angles.csv").write_text("trial_id,frame\n")
    (tmp_path / ".bundle.not-a-temp").mkdir()
    users = tmp_path / ".bundle.ab12cd_9"  # the user's own folder, named like tempfile's random part
    (users / "sub").mkdir(parents=True)
    smk = FakeJob(tmp_path, outputs=[out, tmp_path / "bundle"])
    pipeline_runner.run_script(smk, lambda s: None)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".bundle.ab12cd_9", ".bundle.not-a-temp", "logs"]


class FakeJob:
    """What run_script reads of Snakemake's ``snakemake`` object."""

    def __init__(self, folder, outputs=(), log=None, rule="sweep"):
        self.output = [str(p) for p in outputs]
        self.log = [str(log if log is not None else folder / "logs" / "job.log")]
        self.rule = rule


class SnakemakeJob(FakeJob):
    """A stand-in that is, to run_script, Snakemake's own job object."""


SnakemakeJob.__module__ = "snakemake.iocontainers"  # where snakemake.script.Snakemake is defined


def test_only_a_snakemake_job_freezes_the_collector_and_its_outputs_are_written(tmp_path):
    import gc

    def collected(obj) -> bool:  # frozen objects are outside every generation
        return any(o is obj for o in gc.get_objects())

    def main(smk):
        before.append(collected(earlier))
        made.append([smk.rule])  # an object made by the job that outlives it
        ws.write_csv(pd.DataFrame({"a": [1.0]}), smk.output[0])

    out = tmp_path / "r2.csv"
    before, made = [], []
    earlier = [None]  # made before the job starts
    # a caller that goes on (here, this test) keeps its collector as it was
    pipeline_runner.run_script(FakeJob(tmp_path, outputs=[out]), main)
    assert before == [True] and collected(made[-1])
    out.unlink()
    # in a job's own process, what was there before main and what main made are frozen
    earlier = [None]
    pipeline_runner.run_script(SnakemakeJob(tmp_path, outputs=[out]), main)
    assert before[-1] is False and not collected(made[-1])
    assert pd.read_csv(out)["a"].tolist() == [1.0]


def no_space(*args, **kwargs):
    raise OSError(errno.ENOSPC, "No space left on device", str(args[-1]) if args else None)


def test_disk_full_is_one_line_exit_1_and_leaves_no_output(tmp_path, monkeypatch, capsys):
    out = tmp_path / "sweep" / "r2.csv"
    monkeypatch.setattr(pipeline_io.os, "replace", no_space)  # the rename of a finished write fails
    smk = FakeJob(tmp_path, outputs=[out])
    with pytest.raises(SystemExit) as exit_:
        pipeline_runner.run_script(smk, lambda s: ws.write_csv(pd.DataFrame({"a": [1.0]}), out))
    assert exit_.value.code == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("sweep: no space left on device: "), err
    assert list(out.parent.iterdir()) == []  # neither the table nor its temporary
    assert (tmp_path / "logs/job.log").read_text().strip() == err[0]


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_disk_full_under_the_log_too_is_still_one_line(tmp_path, monkeypatch, capsys):
    # /dev/full fails every write with ENOSPC: the job's log is on the full disk, and so is its output
    out = tmp_path / "r2.csv"
    monkeypatch.setattr(pipeline_io.os, "replace", no_space)

    def main(smk):
        print("fitting")  # goes to the log, which cannot take it
        ws.write_csv(pd.DataFrame({"a": [1.0]}), out)

    with pytest.raises(SystemExit) as exit_:
        pipeline_runner.run_script(FakeJob(tmp_path, outputs=[out], log="/dev/full"), main)
    assert exit_.value.code == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("sweep: no space left on device: "), err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_a_log_that_cannot_be_written_fails_the_job_in_one_line(tmp_path, capsys):
    # the job's work succeeded but its log did not fit: the job must not pass as complete
    with pytest.raises(SystemExit) as exit_:
        pipeline_runner.run_script(FakeJob(tmp_path, log="/dev/full"), lambda smk: print("fitted"))
    assert exit_.value.code == 1
    assert capsys.readouterr().err.strip() == "sweep: no space left on device (/dev/full)"


def test_a_bug_keeps_its_traceback_in_the_log(tmp_path, capsys):
    def main(smk):
        raise RuntimeError("a bug")

    with pytest.raises(SystemExit) as exit_:
        pipeline_runner.run_script(FakeJob(tmp_path), main)
    assert exit_.value.code == 1
    assert capsys.readouterr().err.strip() == f"sweep: unexpected error, traceback in {tmp_path / 'logs/job.log'}"
    log = (tmp_path / "logs/job.log").read_text()
    assert "Traceback" in log and "RuntimeError: a bug" in log


TERMINATED_JOB = """
import sys, time
from actiondecomp.pipeline import atomic_path, run_script

class Job:
    output = [sys.argv[1]]
    log = [sys.argv[2]]
    rule = "compare_models"

def main(smk):
    with atomic_path(smk.output[0]) as tmp:
        tmp.write_text("half")
        print("writing", flush=True)
        time.sleep(60)

run_script(Job(), main)
"""


def test_sigterm_during_a_write_deletes_the_temporary(tmp_path):
    # Snakemake sends SIGTERM to its jobs when it is interrupted (Ctrl-C)
    out, log = tmp_path / "comparison.png", tmp_path / "job.log"
    proc = subprocess.Popen([sys.executable, "-c", TERMINATED_JOB, str(out), str(log)])
    deadline = time.time() + 120
    while time.time() < deadline and not [p for p in tmp_path.iterdir() if p.name.startswith(".comparison")]:
        time.sleep(0.05)
    assert proc.poll() is None, "the job ended before it could be interrupted"
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 128 + signal.SIGTERM
    assert sorted(p.name for p in tmp_path.iterdir()) == ["job.log"]


@pytest.fixture
def sigterm_unwinds():
    """The job runner's SIGTERM handler (unwind like an exception) in place for one test."""
    assert threading.current_thread() is threading.main_thread(), "signal handlers need the main thread"
    previous = signal.signal(signal.SIGTERM, pipeline_runner._terminate)
    yield
    signal.signal(signal.SIGTERM, previous)


def _sigterm_first(real, under=None):
    """``real`` preceded by a SIGTERM to this process, which Python handles at once: for
    calls of the test's own thread whose first argument is a path under ``under`` (any
    path if None: fchmod's is a descriptor), so that the patch of the whole ``os`` module
    cannot hit another caller."""
    def call(*args, **kwargs):
        mine = threading.current_thread() is threading.main_thread()
        if mine and (under is None or Path(args[0]).is_relative_to(under)):
            os.kill(os.getpid(), signal.SIGTERM)
        return real(*args, **kwargs)
    return call


def test_a_sigterm_while_the_temporary_is_created_still_deletes_it(tmp_path, monkeypatch, sigterm_unwinds):
    # the window the subprocess test above can only hit by chance: the temporary exists
    # but atomic_path's cleanup has not taken charge of it yet
    monkeypatch.setattr(tempnames.os, "fchmod", _sigterm_first(tempnames.os.fchmod))
    with pytest.raises(SystemExit) as exit_:
        with ws.atomic_path(tmp_path / "comparison.png") as tmp:
            tmp.write_text("half")
    assert exit_.value.code == 128 + signal.SIGTERM
    assert list(tmp_path.iterdir()) == []


def test_a_sigterm_while_a_bundle_replaces_another_leaves_one_in_place(tmp_path, monkeypatch, sigterm_unwinds):
    # between the two renames the target holds no bundle: a signal there must wait
    import numpy as np

    from actiondecomp import bundle as bundle_module

    def bundle(n):
        trials = pd.DataFrame({"trial_id": [f"t{i}" for i in range(n)], "participant": "p0",
                               "population": "adult_male", "dev_class": "adult", "sex": "M", "age": 21.0,
                               "frame_rate": 100.0, "n_frames": 4, "source": "test", "notes": ""})
        return bundle_module.Bundle(trials, [np.zeros((4, 6))] * n, None, {"producer": "test"})

    target = tmp_path / "trials"
    bundle_module.write_bundle(bundle(3), target)
    monkeypatch.setattr(bundle_module.os, "replace", _sigterm_first(bundle_module.os.replace, under=tmp_path))
    with pytest.raises(SystemExit):
        bundle_module.write_bundle(bundle(5), target)
    assert len(bundle_module.read_bundle(target).trials) == 5


def test_deferred_signals_hands_a_signal_to_the_handler_after_the_block():
    assert threading.current_thread() is threading.main_thread()
    seen = []
    previous = signal.signal(signal.SIGTERM, lambda signum, frame: seen.append(("handled", signum)))
    try:
        with tempnames.deferred_signals():
            os.kill(os.getpid(), signal.SIGTERM)
            os.kill(os.getpid(), signal.SIGTERM)
            seen.append("block ended")
        assert seen == ["block ended", ("handled", signal.SIGTERM)]
        os.kill(os.getpid(), signal.SIGTERM)  # the handler is back in place
        assert seen[-1] == ("handled", signal.SIGTERM) and len(seen) == 3
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_a_ctrl_c_held_back_still_interrupts_after_the_block():
    assert threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    reached = []
    try:
        with pytest.raises(KeyboardInterrupt):
            with tempnames.deferred_signals():
                os.kill(os.getpid(), signal.SIGINT)
                reached.append("end of the block")
        assert reached == ["end of the block"]
    finally:
        signal.signal(signal.SIGINT, previous)


# ------------------------------------------------------------- argument checks, one line each

@pytest.mark.parametrize("call, message", [
    (lambda: ws.chunk_ranges(30, 0), "batch_size must be >= 1, got 0"),
    (lambda: ws.chunk_ranges(30.0, 12), "n_items must be an integer, got 30.0"),
    (lambda: ws.chunk_ranges(-1, 12), "n_items must be >= 0, got -1"),
    (lambda: ws.chunk_label(10, 4), "stop must be >= 10, got 4"),
    (lambda: ws.set_threads(0), "threads must be a positive integer, got 0"),
    (lambda: ws.set_threads("two"), "threads must be a positive integer, got 'two'"),
    (lambda: ws.write_csv({"a": [1]}, "x.csv"), "write_csv needs a pandas DataFrame, got dict"),
    (lambda: ws.write_text(b"bytes", "x.txt"), "write_text needs a str, got bytes"),
    (lambda: ws.atomic_path("").__enter__(), "path must be a non-empty file name, got ''"),
    (lambda: ws.write_json({"r2": float("nan")}, "p.json"), "p.json: Out of range float values"),
    (lambda: ws.file_hashes(["nowhere.csv"]), "nowhere.csv: no such file to hash"),
    (lambda: ws.provenance(["dataset"], "abc"), "config must be a mapping, got list"),
    (lambda: ws.study_trials({"source": "ftp"}, {}), "config ingest.source: must be 'simulate' or 'manifest'"),
], ids=["batch 0", "float count", "negative count", "stop < start", "threads 0", "threads text",
        "csv of a dict", "text of bytes", "empty path", "NaN in JSON", "missing file", "config list",
        "unknown source"])
def test_pipeline_entry_points_refuse_bad_arguments_in_one_line(tmp_path, monkeypatch, call, message):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError) as err:
        call()
    assert str(err.value).startswith(message) and "\n" not in str(err.value), str(err.value)
    assert list(tmp_path.iterdir()) == []  # nothing written, not even a temporary


def test_file_hashes_list_directory_files_without_snakemake_s_marker(tmp_path):
    d = tmp_path / "bundle"
    (d / "sub").mkdir(parents=True)
    (d / "trials.csv").write_bytes(b"t\n")
    (d / "sub" / "angles.csv").write_bytes(b"a\n")
    (d / ".snakemake_timestamp").write_bytes(b"")
    h = ws.file_hashes([d])
    assert h == {str(d / "sub" / "angles.csv"): hashlib.sha256(b"a\n").hexdigest(),
                 str(d / "trials.csv"): hashlib.sha256(b"t\n").hexdigest()}
