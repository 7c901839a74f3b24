"""Fixtures shared by the whole suite: the repository's paths, the miniature
workflow config, a runner of the Snakemake command line, and one finished run
of the miniature workflow that the tests of tests/workflow/ read."""

from __future__ import annotations

import contextlib
import gc
import hashlib
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
# a miniature run takes well under a minute; the limit only stops a hung job
TIMEOUT = 900


# Under pytest-xdist (make test: -n 2 --dist loadfile) each file's tests run on one
# worker, so no module fixture is built twice, but each worker builds its own session
# fixtures. The miniature run is the exception: the controlling process starts it once,
# in the background, before the workers start (`pytest_sessionstart`), and each worker
# that needs it waits for it and works on its own copy (`mini_run`). The workflow
# files, the longest, are handed out first so that the two workers finish together.
SHARED_MINI_RUN = "ACTIONDECOMP_TEST_SHARED_MINI_RUN"  # the background run's folder, for the workers


def _snakemake_command(workdir, *args, configfiles=(None,)):
    configfiles = [REPO / "tests" / "mini" / "config.yaml" if c is None else c for c in configfiles]
    # --configfile last: it and --config take several values and would swallow targets
    return [SNAKEMAKE, "--snakefile", str(REPO / "Snakefile"), "--directory", str(workdir), *args,
            "--configfile", *map(str, configfiles)]


def _selects_workflow_tests(config) -> bool:
    """Whether the paths pytest was given (or testpaths) include tests/workflow."""
    workflow = REPO / "tests" / "workflow"
    for arg in config.args:
        path = (Path(config.invocation_params.dir) / arg.split("::")[0]).resolve()
        if path == workflow or workflow in path.parents or path in workflow.parents:
            return True
    return False


def pytest_sessionstart(session):
    config = session.config
    if (hasattr(config, "workerinput") or not config.pluginmanager.hasplugin("xdist")
            or not getattr(config.option, "numprocesses", None) or not _selects_workflow_tests(config)):
        return
    root = Path(tempfile.mkdtemp(prefix="actiondecomp-mini-run-"))
    (root / "work").mkdir()
    # the shell writes the exit status once snakemake has ended, so a worker never reads a half-built run
    script = '"$@" > "$0/log" 2>&1; echo $? > "$0/status.part" && mv "$0/status.part" "$0/status"'
    proc = subprocess.Popen(["sh", "-c", script, str(root), *_snakemake_command(root / "work", "-j2")],
                            start_new_session=True)
    config.stash["shared_mini_run"] = (proc, root)
    os.environ[SHARED_MINI_RUN] = str(root)


def pytest_sessionfinish(session):
    proc, root = session.config.stash.get("shared_mini_run", (None, None))
    if proc is None:
        return
    if proc.poll() is None:  # interrupted before it finished: stop snakemake and its jobs
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=60)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:  # snakemake and its jobs end after the shell
            try:
                os.killpg(proc.pid, 0)
            except ProcessLookupError:
                break
            time.sleep(0.2)
    shutil.rmtree(root, ignore_errors=True)


def _shared_mini_run(root: Path, workdir: Path) -> None:
    """Wait for the background miniature run in ``root`` and copy it into ``workdir``
    (file times kept, so Snakemake sees the copy as up to date)."""
    deadline = time.monotonic() + TIMEOUT
    status = root / "status"
    while not status.exists():
        if time.monotonic() > deadline:
            raise AssertionError(f"the shared miniature run in {root} did not finish within {TIMEOUT} s")
        time.sleep(0.5)
    if status.read_text().strip() != "0":
        raise AssertionError(f"the shared miniature run failed ({status.read_text().strip()}):\n"
                             f"{(root / 'log').read_text()[-4000:]}")
    shutil.copytree(root / "work", workdir, symlinks=True, dirs_exist_ok=True)


def pytest_collection_modifyitems(config, items):
    if not config.pluginmanager.hasplugin("xdist"):
        return
    files = {}
    for item in items:
        files.setdefault(item.nodeid.split("::")[0], []).append(item)
    # a stable reorder: every file's tests stay in the order they were written; the
    # workflow files that do not read the shared miniature run go first, while it is built
    def reads_mini_run(f):
        return any({"mini_run", "mini_run_files"} & set(item.fixturenames) for item in files[f])

    slow = sorted((f for f in files if f.startswith("tests/workflow/")), key=reads_mini_run)
    items[:] = [item for f in slow for item in files[f]] + [
        item for f, its in files.items() if f not in slow for item in its]


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository's top folder (Snakefile, pyproject.toml, src/, tests/)."""
    return REPO


@pytest.fixture(scope="session")
def varpro_ref() -> Path:
    """Reference fits of the generic variable-projection solver (tests/data/varpro)."""
    return DATA / "varpro"


@pytest.fixture(scope="session")
def mini_config() -> Path:
    """The miniature dataset's config (30 simulated trials, small resampling counts)."""
    return REPO / "tests" / "mini" / "config.yaml"


def _run_snakemake(workdir, *args, configfile=None, check=True, timeout=TIMEOUT):
    """snakemake on the repository's Snakefile in ``workdir`` (so results/ stays
    untouched) with the mini config unless ``configfile`` says otherwise."""
    configfiles = configfile if isinstance(configfile, (list, tuple)) else [configfile]
    cmd = _snakemake_command(workdir, *args, configfiles=configfiles)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout[-4000:]}\n"
                             f"{proc.stderr[-4000:]}")
    return proc


@pytest.fixture(scope="session")
def mini_study(mini_config):
    """(config, StudyConfig) of the miniature workflow: config.yaml with the mini config
    merged over it, as ``--configfile`` merges them, and what the workflow's loader makes of it."""
    import yaml
    from snakemake.utils import update_config

    from actiondecomp.pipeline.study import load_study

    config = yaml.safe_load((REPO / "config.yaml").read_text())
    update_config(config, yaml.safe_load(mini_config.read_text()))
    return config, load_study(config, str(REPO / "workflow" / "schemas" / "config.schema.yaml"))


@pytest.fixture(scope="session")
def snakemake():
    """``snakemake(workdir, *args, configfile=None, check=True, timeout=900)`` -> CompletedProcess:
    the workflow's command line in ``workdir`` with the mini config (or the given config files)."""
    return _run_snakemake


def run_in_process(main, argv, cwd=None) -> subprocess.CompletedProcess:
    """``main(argv)`` of a command-line module, run in this process and returned as
    ``subprocess.run([...], capture_output=True, text=True)`` returns the program's run:
    the exit status (an argparse usage error's SystemExit included), stdout, and stderr,
    to which any warning not handled by the command is written under Python's default
    filters, as a fresh interpreter would. An exception the command lets escape (the
    program's traceback) is raised. Seconds faster than a subprocess, which each command
    keeps one test of (its module run as a program)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.ExitStack() as stack:
        if cwd is not None:
            stack.enter_context(contextlib.chdir(cwd))
        caught = stack.enter_context(warnings.catch_warnings(record=True))
        warnings.simplefilter("default")  # then the interpreter's own ignores, which take precedence
        for category in (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning):
            warnings.filterwarnings("ignore", category=category)
        stack.enter_context(contextlib.redirect_stdout(out))
        stack.enter_context(contextlib.redirect_stderr(err))
        try:
            code = main([str(a) for a in argv])
        except SystemExit as e:
            if isinstance(e.code, str):  # sys.exit("message"): printed, status 1
                print(e.code, file=sys.stderr)
            code = e.code if isinstance(e.code, int) else int(e.code is not None)
    for w in caught:
        err.write(warnings.formatwarning(w.message, w.category, w.filename, w.lineno, w.line))
    return subprocess.CompletedProcess(list(argv), code or 0, out.getvalue(), err.getvalue())


def result_files(workdir, dataset: str = "mini") -> dict[str, str]:
    """sha256 of every file under results/<dataset>/, logs and benchmark timings excluded
    (they differ by nature), keyed by the path relative to that folder."""
    root = Path(workdir) / "results" / dataset
    out = {}
    for f in sorted(root.rglob("*")):
        rel = f.relative_to(root)
        if f.is_file() and rel.parts[0] not in ("logs", "benchmarks"):
            out[str(rel)] = hashlib.sha256(f.read_bytes()).hexdigest()
    return out


_MINI_RUN_FILES: dict[str, str] = {}


@pytest.fixture(scope="session")
def mini_run(tmp_path_factory) -> Path:
    """Working directory of one finished run of the miniature workflow (default target).

    Tests may dry-run it, build its report or run further targets in it, but must not
    change the results it holds. Every workflow test that only needs a clean default
    run reads this one (`mini_run_files`: its results as they were when it finished).
    Under pytest-xdist it is a copy of the one run that the controlling process
    started (`pytest_sessionstart`).
    """
    workdir = tmp_path_factory.mktemp("mini_workflow")
    shared = os.environ.get(SHARED_MINI_RUN)
    if shared:
        _shared_mini_run(Path(shared), workdir)
    else:
        _run_snakemake(workdir, "-j2")
    _MINI_RUN_FILES.update(result_files(workdir))
    return workdir


@pytest.fixture(scope="session")
def mini_run_files(mini_run) -> dict[str, str]:
    """`result_files` of the `mini_run` as it finished, before any test ran further targets in it."""
    return dict(_MINI_RUN_FILES)


@pytest.fixture(scope="session")
def jumps():
    """Angles of six simulated jumps, [(T_i, 6)] in degrees (two adult men, one DCD child)."""
    import actiondecomp as ad

    return ad.simulate_cohort(seed=5, design={"adult_male": (2, 2), "dcd_child": (1, 2)}).angles


def pytest_collection_finish(session):
    # every test module and what it imports lives for the session: frozen, the garbage
    # collector's full collections leave it out
    gc.freeze()
