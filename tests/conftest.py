"""Fixtures shared by the whole suite: the repository's paths, the miniature
workflow config, a runner of the Snakemake command line, and one finished run
of the miniature workflow that the tests of tests/workflow/ read."""

from __future__ import annotations

import hashlib
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
# a miniature run takes well under a minute; the limit only stops a hung job
TIMEOUT = 900


# Under pytest-xdist (make test: -n 2 --dist loadfile) each file's tests run on one
# worker, so no module fixture is built twice; each worker builds its own session
# fixtures (the miniature run once per worker). The workflow files, the longest, are
# handed out first so that the two workers finish together.
def pytest_collection_modifyitems(config, items):
    if not config.pluginmanager.hasplugin("xdist"):
        return
    files = {}
    for item in items:
        files.setdefault(item.nodeid.split("::")[0], []).append(item)
    # a stable reorder: every file's tests stay in the order they were written
    slow = [f for f in files if f.startswith("tests/workflow/")]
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
    configfiles = [REPO / "tests" / "mini" / "config.yaml" if c is None else c for c in configfiles]
    # --configfile last: it and --config take several values and would swallow targets
    cmd = [SNAKEMAKE, "--snakefile", str(REPO / "Snakefile"), "--directory", str(workdir), *args,
           "--configfile", *map(str, configfiles)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout[-4000:]}\n"
                             f"{proc.stderr[-4000:]}")
    return proc


@pytest.fixture(scope="session")
def snakemake():
    """``snakemake(workdir, *args, configfile=None, check=True, timeout=900)`` -> CompletedProcess:
    the workflow's command line in ``workdir`` with the mini config (or the given config files)."""
    return _run_snakemake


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
    """
    workdir = tmp_path_factory.mktemp("mini_workflow")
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


