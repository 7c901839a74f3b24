"""Writing and reading the workflow's files: atomically, and byte for byte reproducibly
(figures: `actiondecomp.plotting.save_figure`).

`atomic_path` yields a temporary name in the output's own directory (same
suffix, so writers that look at the extension still work; a fixed tag no user
file carries, `actiondecomp.tempnames`) and renames it into
place only when the block finishes, so an interrupted job never leaves a file
that looks finished.  Every writer here goes through it.  A job killed inside
the block (SIGKILL, power loss) leaves its temporary sibling behind;
`remove_stale_temporaries` deletes those of one output, and runs whenever
`atomic_path` next writes that output (and for every output when a workflow
job starts, `actiondecomp.pipeline.run_script`).
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
from pathlib import Path

import numpy as np
import pandas as pd

from ..bundle import BUNDLE_FILES
from ..tempnames import atomic_file, output_path, remove_temporary, stale_temporaries

__all__ = ["atomic_path", "remove_stale_temporaries", "FLOAT_FORMAT", "write_csv", "read_table", "write_text",
           "write_json"]

def remove_stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Delete the temporary siblings an interrupted write of ``path`` left behind.

    Only what `atomic_path` and `write_bundle` create for this one output is
    touched: names carrying the ``actiondecomp-tmp`` / ``actiondecomp-old`` tag
    (`actiondecomp.tempnames`), and of those only regular files, or folders
    holding nothing but bundle files, owned by the current user.  Another
    output's temporaries and the user's own files (``.out.csv.20241201``, a
    folder ``.out.csv.archive1``) never match.  Call it only while nothing else
    is writing ``path``.  Returns what was removed.
    """
    path = output_path(path)
    if not path.parent.is_dir():
        return []
    removed = stale_temporaries(path, BUNDLE_FILES)
    for sib in removed:
        remove_temporary(sib)
    return removed


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary sibling of ``path``; on success rename it to ``path``.

    The temporary is ``.NAME.actiondecomp-tmp-XXXXXXXXSUFFIX`` (the output's
    suffix, so writers that look at the extension still work), mode 0666 without
    the umask's bits.  On an exception the temporary is deleted and ``path``
    left as it was.  Temporaries of ``path`` left by an earlier, killed write
    are deleted first.
    """
    path = output_path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    with atomic_file(path) as tmp:
        yield tmp


# %.10g keeps every digit that matters for R^2 and the ST parameters while making
# the CSVs independent of the last bits of the floating-point arithmetic.
FLOAT_FORMAT = "%.10g"


def write_csv(df: pd.DataFrame, path, float_format: str = FLOAT_FORMAT) -> None:
    """``df`` as CSV (no index, ``\\n`` line ends, floats as ``float_format``), atomically."""
    if not isinstance(df, pd.DataFrame):
        raise ValueError(f"write_csv needs a pandas DataFrame, got {type(df).__name__}")
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False, float_format=float_format, lineterminator="\n")


NAME_COLUMNS = ("trial_id", "participant", "population", "dev_class", "class", "sex", "jump_type", "source",
                "notes", "note", "parameter", "subset", "test", "contrast", "comparison", "model", "joint")
"""Columns of the workflow's tables that hold names: read as text, always."""


def read_table(path) -> pd.DataFrame:
    """A CSV written by the workflow, names kept as written: in `NAME_COLUMNS` every
    cell is text ('007' is not 7, a population 'NA' or 'None' is a name, an empty cell
    is ''); elsewhere only an empty cell is missing (NaN), never 'NA' or 'null'."""
    with open(path, newline="") as fh:
        header = next(csv.reader(fh), [])
    names = [c for c in header if c in NAME_COLUMNS]
    return pd.read_csv(path, dtype={c: str for c in names}, keep_default_na=False,
                       na_values={c: [""] for c in header if c not in NAME_COLUMNS})


def write_text(text: str, path) -> None:
    """``text`` to ``path``, atomically."""
    if not isinstance(text, str):
        raise ValueError(f"write_text needs a str, got {type(text).__name__}")
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def write_json(obj, path) -> None:
    """``obj`` as indented JSON with sorted keys (numpy scalars and arrays as numbers and lists).

    NaN and infinity, which JSON cannot hold, raise ValueError naming ``path``."""
    try:
        text = json.dumps(obj, indent=1, sort_keys=True, default=_json_default, allow_nan=False)
    except ValueError as e:
        raise ValueError(f"{path}: {e} (NaN or infinity in the record)") from None
    write_text(text + "\n", path)


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, (np.ndarray, tuple, set)):
        return list(o)
    return str(o)
