"""The manifest: a CSV listing the capture files of a study, one trial a row.

Columns:

    trial_id, participant, population, path   required (path relative to the manifest's folder);
                                              population is any name: the study config assigns
                                              its developmental class (populations.classes)
    sex, age                                  optional metadata (sex defaults from the population)
    any read_trial option                     per-trial options, e.g. format, frame_rate, units,
                                              jump_type, segment, side, start_frame, end_frame,
                                              mirror_missing_side (`actiondecomp.importer.options`);
                                              an empty cell keeps the default (or the options
                                              given for every trial)
    meta_*                                    your own metadata, copied into the bundle's trials.csv
                                              (or any column named in ``metadata_columns``)

Any other column is refused by name (a misspelt option would otherwise be
ignored).  `read_manifest` is the one reader of the file (the importer and the
workflow's parse-time trial counts both use it); `import_manifest` checks every
row, then reads every capture, and reports every problem found at once before
anything is written.  Checked per row: required cells, control characters
(newlines, tabs) in any cell, markup characters (< > & quotes, backquote) in
trial_id / participant / population (they reach HTML reports and file names),
captures that are missing, not regular files (FIFOs, devices) or too large,
options;
across rows: duplicate trial ids, the same capture listed twice with the same
cut (paths compared after resolving ``..`` and links), a participant in two
populations.
"""

from __future__ import annotations

import csv
import difflib
import hashlib
import io
import math
import os
from pathlib import Path

import pandas as pd

from ..bundle import (TRIAL_COLUMNS, Bundle, BundleError, check_bundle_target, control_characters, target_state,
                      write_bundle)
from ..conventions import POPULATION_CLASS, POPULATION_SEX
from .options import OPTION_NAMES, ImportOptions
from .readers import TrialImportError, decode_text, open_regular, read_bytes, regular_file_problem, utf16_encoding
from .trial import read_trial

__all__ = ["file_sha256", "MANIFEST_REQUIRED", "MANIFEST_OPTIONAL", "MANIFEST_METADATA", "METADATA_PREFIX", "NAME_COLUMNS", "read_manifest",
           "manifest_files", "manifest_populations", "resolve_path", "import_manifest"]

MANIFEST_REQUIRED = ("trial_id", "participant", "population", "path")
MANIFEST_METADATA = ("sex", "age")
# every optional column: the metadata, then every read_trial option
MANIFEST_OPTIONAL = MANIFEST_METADATA + OPTION_NAMES
METADATA_PREFIX = "meta_"
# oldest age accepted in the manifest (years): a larger number is a typing error
MAX_AGE = 120.0
_SEX = {"f": "F", "female": "F", "w": "F", "m": "M", "male": "M"}
# names that reach reports (HTML), figures and file names: refused if they hold markup
NAME_COLUMNS = ("trial_id", "participant", "population")
MARKUP_CHARACTERS = ("<", ">", "&", '"', "'", "`")


def markup_characters(text: str) -> list[str]:
    """The characters of MARKUP_CHARACTERS in ``text``, in that order."""
    return [c for c in MARKUP_CHARACTERS if c in str(text)]


# options that say which frames of a file are the trial: the same file listed
# twice with the same values is the same trial twice
_CUT_OPTIONS = ("start_frame", "end_frame", "jump_index", "segment", "jump_type", "side")


def _encoding(data: bytes) -> str:
    return utf16_encoding(data[:4096]) or "utf-8-sig"


def _blank(row: list[str]) -> bool:
    """A line pandas skips: empty, or spaces only (``skip_blank_lines``)."""
    return not row or (len(row) == 1 and not row[0].strip())


def read_manifest(path: str | os.PathLike, *, with_lines: bool = False):
    """The manifest's rows as text, one row per trial, in file order.

    Column names are lower-cased and every cell is stripped; ids stay text
    ('007' is not 7) and empty cells are ''.  UTF-8 (with or without BOM) and
    UTF-16 files are read, with any line ends.  The rows themselves are
    validated by `import_manifest`.  Raises TrialImportError when the file is
    missing, not a readable CSV, has a row with more fields than the header (an
    unquoted comma: the message names the field), lacks a column of
    `MANIFEST_REQUIRED` or lists no trials.  Blank lines (also before the header)
    are skipped.  with_lines: return (table, the file's line number of each row).
    The file must be a regular file (a FIFO or device is refused unopened).
    """
    manifest = Path(path)
    if not manifest.exists():
        raise TrialImportError("manifest does not exist", path=manifest)
    problem = regular_file_problem(manifest)
    if problem:
        raise TrialImportError(f"manifest {problem}", path=manifest)
    data = read_bytes(manifest)
    encoding = _encoding(data)
    try:
        lines = _check_fields(manifest, data, encoding)
        table = pd.read_csv(manifest, dtype=str, keep_default_na=False, na_values=[], encoding=encoding,
                            skipinitialspace=True, index_col=False)
    except pd.errors.EmptyDataError:
        raise TrialImportError("manifest is empty", path=manifest) from None
    except (pd.errors.ParserError, UnicodeError, OSError) as e:
        what = "UTF-16 text that does not decode" if encoding.startswith("utf-16") else "not a readable CSV"
        raise TrialImportError(f"manifest is {what} ({e})", path=manifest) from None
    table.columns = [str(c).strip().lower() for c in table.columns]
    missing = [c for c in MANIFEST_REQUIRED if c not in table.columns]
    if missing:
        raise TrialImportError(f"manifest lacks column(s) {missing} (has {list(table.columns)})",
                               path=manifest)
    if table.empty:
        raise TrialImportError("manifest lists no trials", path=manifest)
    if len(lines) != len(table):  # the two parsers disagree (never seen): number rows from the header
        lines = [i + 2 for i in range(len(table))]
    # a short row leaves its last cells missing: empty, like an empty cell
    table = table.fillna("").apply(lambda col: col.str.strip())
    return (table, lines) if with_lines else table


def _check_fields(manifest: Path, data: bytes, encoding: str) -> list[int]:
    """Refuse a row with more fields than the header, naming the column the extra
    value follows (pandas would shift every column of such a file, or fail
    without saying which value is wrong).  Returns the line number of every row
    pandas reads (blank lines, also before the header, are skipped by both)."""
    if encoding.startswith("utf-16"):
        text = decode_text(data, manifest, "manifest")
    else:
        try:
            text = data.decode(encoding).replace("\r\n", "\n").replace("\r", "\n")
        except UnicodeDecodeError:
            return []  # pandas reports the encoding problem
    rows = csv.reader(io.StringIO(text), skipinitialspace=True)
    try:
        header = next(rows)
        while _blank(header):
            header = next(rows)
    except (StopIteration, csv.Error):
        return []
    lines = []
    names = [h.strip().lower() for h in header]
    while names and names[-1] == "":
        names.pop()
    seen: dict = {}
    for h, n in zip(header, names):
        if n and n in seen:
            raise TrialImportError(f"manifest header names column '{n}' twice ({seen[n]!r} and {h.strip()!r}; "
                                   f"column names are compared ignoring case): keep one", path=manifest)
        seen.setdefault(n, h.strip())
    for row in rows:
        if _blank(row):
            continue
        lines.append(rows.line_num)
        extra = row[len(names):]
        if any(c.strip() for c in extra):
            line = rows.line_num
            last = names[-1] if names else "?"
            raise TrialImportError(
                f"line {line} has {len(row)} fields but the header has {len(names)}: the value(s) "
                f"{[c.strip() for c in extra]} follow the last column '{last}' (a value containing a comma, "
                f"e.g. in {_comma_suspect(names, row)}, must be quoted)", path=manifest)
    return lines


def _comma_suspect(names: list[str], row: list[str]) -> str:
    """The column whose value most likely held the unquoted comma: path, else the last."""
    for c in ("path", "notes"):
        if c in names:
            return f"'{c}' (here {row[names.index(c)].strip()!r})"
    return f"'{names[-1]}'" if names else "a column"


def resolve_path(manifest: str | os.PathLike, listed: str) -> Path:
    """A path as the manifest lists it (``~`` expanded; relative to the manifest's folder)."""
    p = Path(os.path.expanduser(listed))
    return p if p.is_absolute() else Path(manifest).parent / p


def manifest_files(path: str | os.PathLike) -> list[str]:
    """The capture files a manifest lists, in row order (rows without a path skipped)."""
    return [str(resolve_path(path, p)) for p in read_manifest(path)["path"] if p]


def manifest_populations(path: str | os.PathLike) -> list[str]:
    """The populations a manifest lists, in order of first appearance (empty cells skipped)."""
    return list(dict.fromkeys(p for p in read_manifest(path)["population"] if p))


def _check_columns(columns, metadata_columns, manifest) -> list[TrialImportError]:
    known = set(MANIFEST_REQUIRED) | set(MANIFEST_OPTIONAL)
    declared = {str(c).strip().lower() for c in metadata_columns}
    errors = []
    for c in columns:
        if c in known or c in declared or c.startswith(METADATA_PREFIX):
            continue
        close = difflib.get_close_matches(c, sorted(known), n=1, cutoff=0.75)
        hint = f"did you mean '{close[0]}'? " if close else ""
        errors.append(TrialImportError(
            f"unknown manifest column '{c}': {hint}a column is a read_trial option "
            f"({', '.join(OPTION_NAMES)}), {', '.join(MANIFEST_REQUIRED + MANIFEST_METADATA)}, or metadata "
            f"named '{METADATA_PREFIX}...' (or listed in metadata_columns)", path=manifest))
    return errors


def _manifest_rows(table: pd.DataFrame, lines: list[int], manifest: Path, classes: dict, base: ImportOptions,
                   metadata: list[str]) -> tuple[list[dict], list[TrialImportError]]:
    """Check every row (before any capture file is read) -> (per-trial import jobs, problems)."""
    rows, errors, seen = [], [], {}
    option_cols = [c for c in table.columns if c in OPTION_NAMES]
    for line, r in zip(lines, table.to_dict("records")):
        tid = r["trial_id"]
        row_errors = []

        def fail(problem, tid=tid, line=line, row_errors=row_errors):
            row_errors.append(TrialImportError(f"{problem} (manifest line {line})", path=manifest,
                                               trial_id=tid or None))

        for c in MANIFEST_REQUIRED:
            if not r[c]:
                fail(f"empty {c}")
        for c, v in r.items():
            bad = control_characters(v)
            if bad:
                fail(f"control character(s) {bad} in {c} {v!r} (they would split a row of the bundle's CSVs)")
        for c in NAME_COLUMNS:
            bad = markup_characters(r[c])
            if bad:
                fail(f"{c} {r[c]!r} contains {' '.join(bad)}: names are shown in HTML reports and file names, so "
                     f"{c} may not hold any of {' '.join(MARKUP_CHARACTERS)}; rename it")
        if tid and tid in seen:
            fail(f"duplicate trial_id {tid!r} (also on line {seen[tid]})")
        seen.setdefault(tid, line)
        pop = r["population"]
        full = resolve_path(manifest, r["path"]) if r["path"] else None
        if full is not None and not full.exists():
            row_errors.append(TrialImportError(f"file listed in the manifest (line {line}) does not exist",
                                               path=full, trial_id=tid or None))
        elif full is not None and full.is_dir():
            row_errors.append(TrialImportError(f"path listed in the manifest (line {line}) is a folder, not a "
                                               f"capture file", path=full, trial_id=tid or None))
        elif full is not None and regular_file_problem(full):
            row_errors.append(TrialImportError(f"path listed in the manifest (line {line}) "
                                               f"{regular_file_problem(full)}", path=full, trial_id=tid or None))
        age = r.get("age", "")
        age_v = float("nan")
        try:
            age_v = float(age) if age else float("nan")
        except ValueError:
            fail(f"age {age!r} is not a number")
        else:
            if age and not (math.isfinite(age_v) and 0 <= age_v <= MAX_AGE):
                fail(f"age {age!r} is not an age in years (0-{MAX_AGE:g})")
                age_v = float("nan")
        sex_cell = r.get("sex", "")
        implied = POPULATION_SEX.get(pop, "")
        if sex_cell and implied and _SEX.get(sex_cell.lower(), sex_cell) != implied:
            fail(f"sex {sex_cell!r} contradicts population {pop!r} (its participants are {implied}); "
                 f"correct the sex or the population")
        overrides = {k: r[k] for k in option_cols if r[k]}
        opts = None
        try:
            opts = base.replace(**overrides)
        except TrialImportError as e:
            fail(e.problem)
        if row_errors:
            errors += row_errors
            continue
        sex = r.get("sex", "")
        sex = _SEX.get(sex.lower(), sex) if sex else POPULATION_SEX.get(pop, "")
        rows.append({"trial_id": tid, "participant": r["participant"], "population": pop,
                     "dev_class": classes.get(pop, ""), "sex": sex, "age": age_v, "source": r["path"],
                     "full_path": full, "options": opts, "line": line,
                     "metadata": {c: r[c] for c in metadata}})
    return rows, errors + _cross_row_problems(rows, manifest)


def _cross_row_problems(rows: list[dict], manifest: Path) -> list[TrialImportError]:
    errors = []
    captures: dict = {}
    for r in rows:
        cut = tuple(getattr(r["options"], k) for k in _CUT_OPTIONS)
        real = os.path.realpath(r["full_path"])
        try:  # hard links: one file under two names, whatever the paths say
            st = os.stat(real)
            ident = ("inode", st.st_dev, st.st_ino)
        except OSError:
            ident = ("path", real)
        key = (ident, cut)
        if key in captures:
            first = captures[key]
            how = "one file" if os.path.realpath(first["full_path"]) == real else "hard links to one file"
            errors.append(TrialImportError(
                f"the same capture as trial {first['trial_id']} (line {first['line']}): {r['source']} and "
                f"{first['source']} are {how} ({real}) with the same cut; list a file twice only with "
                f"different start_frame/end_frame (manifest line {r['line']})", path=manifest,
                trial_id=r["trial_id"]))
        else:
            captures[key] = r
    by_participant: dict = {}
    for r in rows:
        by_participant.setdefault(r["participant"], []).append(r)
    for participant, rs in by_participant.items():
        pops = list(dict.fromkeys(r["population"] for r in rs))
        if len(pops) > 1:
            detail = "; ".join(f"{p}: trials {', '.join(r['trial_id'] for r in rs if r['population'] == p)}"
                               for p in pops)
            errors.append(TrialImportError(
                f"participant {participant!r} is in {len(pops)} populations ({detail}); a participant "
                f"belongs to one population (the tests group participants)", path=manifest))
    return errors


def _shown(v) -> str:
    text = repr(v)
    return f"{type(v).__name__} {text if len(text) <= 60 else text[:57] + '...'}"


def file_sha256(path: str | os.PathLike) -> str:
    """SHA-256 hex digest of a regular file's bytes (TrialImportError for a FIFO, a
    device or a file above readers.MAX_FILE_BYTES: they are never read)."""
    with open_regular(path) as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()


def _inside(path: Path, folder: str) -> bool:
    real = os.path.realpath(path)
    return real == folder or real.startswith(folder.rstrip(os.sep) + os.sep)


def _inside_output(manifest: Path, rows: list[dict], out) -> list[TrialImportError]:
    """The manifest and captures that lie in the output folder: writing the bundle
    (or a workflow clearing its output folder) would delete them."""
    folder = os.path.realpath(out)
    errors = []
    if _inside(manifest, folder):
        errors.append(TrialImportError(f"the manifest lies inside the output folder {out}, which the import "
                                       f"replaces; write the bundle elsewhere", path=manifest))
    for r in rows:
        if _inside(r["full_path"], folder):
            errors.append(TrialImportError(
                f"capture listed on manifest line {r['line']} lies inside the output folder {out}, which the "
                f"import replaces (it would be deleted); move the capture or write the bundle elsewhere",
                path=r["full_path"], trial_id=r["trial_id"]))
    return errors


def import_manifest(manifest: str | os.PathLike, out: str | os.PathLike | None = None, *,
                    population_class: dict | None = None, options: dict | None = None,
                    metadata_columns=(), **kwargs) -> Bundle:
    """Import every trial a manifest lists; write the bundle to ``out`` if given.

    manifest: CSV with columns trial_id, participant, population, path
        (relative to the manifest's folder) and optionally sex, age, any
        read_trial option (per-trial; an empty cell keeps the default) and
        metadata columns (module docstring).
    population_class: optional population -> dev_class entries on top of
        conventions.POPULATION_CLASS, recorded in trials.csv's ``dev_class``;
        a population with none is imported with an empty ``dev_class`` (the
        study config's ``populations.classes`` assigns classes at analysis time,
        `actiondecomp.populations`).
    options / kwargs: read_trial options applied to every trial (``options`` may
        also hold ``population_class`` and ``metadata_columns``, as the CLI's
        JSON and the workflow's ingest.options do).
    metadata_columns: extra manifest columns copied into trials.csv (besides
        those named ``meta_*``).
    Returns the Bundle (trials table in manifest order, (T_i, 6) angles).
    Every row is checked and every file read before anything is written; all
    problems are raised together as one TrialImportError (``.errors`` holds each).
    ``out`` must be absent, empty, or a bundle written before (which is then
    replaced): anything else is refused before any file is read.
    """
    if isinstance(manifest, bool) or not isinstance(manifest, (str, os.PathLike)) or not str(manifest).strip():
        raise TypeError(f"manifest must be the path of a manifest CSV, got {_shown(manifest)}")
    if out is not None and (not isinstance(out, (str, os.PathLike)) or not str(out).strip()):
        raise TypeError(f"out must be the path of the bundle folder to write (or None), got {_shown(out)}")
    if options is not None and not isinstance(options, dict):
        raise TypeError(f"options must be a mapping of read_trial options (or None), got {_shown(options)}")
    if isinstance(metadata_columns, str) or not all(isinstance(c, str) for c in (metadata_columns or ())):
        raise TypeError(f"metadata_columns must be a list of column names, got {_shown(metadata_columns)}")
    manifest = Path(manifest)
    options = dict(options) if isinstance(options, dict) else options
    metadata_columns = list(metadata_columns or ())
    if isinstance(options, dict):
        # a JSON config may carry these next to the trial options (as the CLI's does)
        if "population_class" in options:
            extra = options.pop("population_class")
            if not isinstance(extra, dict):
                raise TrialImportError("population_class must map population names to class names",
                                       path=manifest)
            population_class = {**extra, **(population_class or {})}
        if "metadata_columns" in options:
            extra = options.pop("metadata_columns")
            if isinstance(extra, str) or not all(isinstance(c, str) for c in extra):
                raise TrialImportError("metadata_columns must be a list of column names", path=manifest)
            metadata_columns += list(extra)
    state = None
    if out is not None:
        try:
            check_bundle_target(out)
        except BundleError as e:
            raise TrialImportError(str(e)) from None
        # what is there now: if another import writes there before this one does, this one refuses
        state = target_state(out)
    base = ImportOptions.from_any(options, kwargs, path=manifest)
    classes = dict(POPULATION_CLASS)
    if population_class:
        if not isinstance(population_class, dict):
            raise TrialImportError(f"population_class must map population names to class names, got "
                                   f"{_shown(population_class)}", path=manifest)
        for k, v in population_class.items():
            if not (isinstance(k, str) and k.strip() and isinstance(v, str) and v.strip()):
                raise TrialImportError(f"population_class: population {k!r} -> {v!r}: both must be non-empty "
                                       f"names", path=manifest)
            bad = sorted(set(markup_characters(k) + markup_characters(v) + control_characters(k + v)))
            if bad:
                raise TrialImportError(f"population_class: population {k!r} -> {v!r} contains {' '.join(bad)}: "
                                       f"names may not hold {' '.join(MARKUP_CHARACTERS)} or control "
                                       f"characters; rename it", path=manifest)
        classes.update(population_class)
    table, lines = read_manifest(manifest, with_lines=True)
    errors = _check_columns(table.columns, metadata_columns, manifest)
    metadata = [c for c in table.columns if c not in MANIFEST_REQUIRED and c not in MANIFEST_OPTIONAL
                and (c.startswith(METADATA_PREFIX) or c in {m.strip().lower() for m in metadata_columns})]
    rows, row_errors = _manifest_rows(table, lines, manifest, classes, base, metadata)
    errors += row_errors
    if out is not None:
        errors += _inside_output(manifest, rows, out)
    if errors:
        raise TrialImportError.combine(errors, path=manifest)

    trials, angles, per_trial = [], [], {}
    hashes = {str(manifest): file_sha256(manifest)}
    base_json = base.as_json()
    for r in rows:
        try:
            hashes.setdefault(str(r["full_path"]), file_sha256(r["full_path"]))
            t = read_trial(r["full_path"], r["options"], trial_id=r["trial_id"])
        except TrialImportError as e:
            errors.append(e)
            continue
        except OSError as e:
            errors.append(TrialImportError(f"cannot read file ({e.strerror or e})", path=r["full_path"],
                                           trial_id=r["trial_id"]))
            continue
        angles.append(t.angles)
        trials.append({"trial_id": r["trial_id"], "participant": r["participant"],
                       "population": r["population"], "dev_class": r["dev_class"], "sex": r["sex"],
                       "age": r["age"], "frame_rate": t.frame_rate, "n_frames": t.n_frames,
                       "source": r["source"], "notes": "; ".join(t.notes), "jump_type": t.jump_type,
                       **r["metadata"]})
        per_trial[r["trial_id"]] = {
            "source": r["source"], "format": t.format, "source_rate": t.source_rate,
            "segment": list(t.segment), "jump_type": t.jump_type, "cut": t.cut, "labels": t.labels,
            "units": t.units, "mirrored": t.mirrored, "notes": t.notes,
            "options": {k: v for k, v in r["options"].as_json().items() if v != base_json[k]},
        }
    if errors:
        raise TrialImportError.combine(errors, path=manifest)
    meta = {
        "producer": "actiondecomp.importer",
        "manifest": str(manifest),
        "settings": base.as_json(),
        "populations": list(dict.fromkeys(r["population"] for r in rows)),
        "population_class": {p: classes[p] for p in dict.fromkeys(r["population"] for r in rows) if p in classes},
        "metadata_columns": metadata,
        "mirrored_trials": [tid for tid, d in per_trial.items() if d["mirrored"]],
        "edge_cut_trials": [tid for tid, d in per_trial.items()
                            if d["cut"].get("start_edge") or d["cut"].get("end_edge")],
        "jump_type_warnings": {tid: d["cut"]["suggested_jump_type"] for tid, d in per_trial.items()
                               if d["cut"].get("suggested_jump_type") not in (None, d["jump_type"])},
        "trials": per_trial,
        # what the bundle was built from: the manifest and every capture, as
        # resolve_path names them (a rerun or a provenance record compares these)
        "inputs_sha256": dict(sorted(hashes.items())),
    }
    bundle = Bundle(pd.DataFrame(trials, columns=[*TRIAL_COLUMNS, "jump_type", *metadata]), angles, None, meta)
    if out is not None:
        try:
            write_bundle(bundle, out, expect=state)
        except BundleError as e:
            raise TrialImportError(str(e)) from None
    return bundle
