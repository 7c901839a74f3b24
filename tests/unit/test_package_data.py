"""Every data file the library reads ships with it: pyproject's package-data globs cover
each non-Python file under src/actiondecomp (a pip install that is not editable holds
only what those globs name)."""

import tomllib
from fnmatch import fnmatch
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src" / "actiondecomp"


def _package_data() -> dict:
    with open(ROOT / "pyproject.toml", "rb") as fh:
        return tomllib.load(fh)["tool"]["setuptools"]["package-data"]


def _uncovered(package_data: dict) -> list[str]:
    missing = []
    for path in sorted(SRC.rglob("*")):
        if not path.is_file() or path.suffix in (".py", ".pyc") or "__pycache__" in path.parts:
            continue
        rel = path.relative_to(SRC.parent)
        package = ".".join(rel.parent.parts)
        if not any(fnmatch(path.name, g) for g in package_data.get(package, [])):
            missing.append(str(rel))
    return missing


def test_every_data_file_is_package_data():
    assert _uncovered(_package_data()) == []


def test_a_data_file_left_out_is_found():
    data = {k: [g for g in v if not g.startswith("cohort")] for k, v in _package_data().items()}
    assert "actiondecomp/gaussians/cohort_jumps.npz" in _uncovered(data)
