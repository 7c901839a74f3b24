"""The ``actiondecomp import MANIFEST OUT_BUNDLE [--option K=V ...] [--options-json JSON]`` command.

Its arguments and what it runs; the command line itself is `actiondecomp.cli`
(``python -m actiondecomp.importer`` is the same command).  Bad input
prints one line ``FILE: trial ID: PROBLEM`` per problem to stderr (every bad
row of the manifest and every unreadable capture at once) and exits with
status 1, having written nothing; so does an output that cannot be written
(permissions, a file in the way, a full disk, the file-size limit).  OUT_BUNDLE must be a new or empty folder, or
a bundle written before (replaced); any other folder is refused untouched.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings

from ..oserror import os_error_line
from .manifest import import_manifest
from .readers import TrialImportError, decode_text, read_bytes
from .trial import TrialImportWarning

__all__ = ["EPILOG", "add_arguments", "run"]


def _parse_options_json(text: str) -> dict:
    src = "--options-json"
    if os.path.exists(text):
        src = text
        text = decode_text(read_bytes(text), text, "options file")
    try:
        opts = json.loads(text)
    except json.JSONDecodeError as e:
        raise TrialImportError(f"invalid JSON ({e})", path=src) from None
    if not isinstance(opts, dict):
        raise TrialImportError("options must be a JSON object", path=src)
    return opts


def _option(text: str) -> tuple[str, object]:
    """``K=V`` of ``--option``: V as JSON when it parses (numbers, true/false, null,
    lists, objects), else as text (``format=csv``); the options validate it."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        return key.strip(), json.loads(value)
    except json.JSONDecodeError:
        return key.strip(), value


def add_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """The importer's arguments (MANIFEST, OUT_BUNDLE, --options-json, --option) on ``parser``."""
    parser.add_argument("manifest", help="manifest CSV: one trial a row, columns trial_id, participant, "
                                         "population (any name), path (relative to the manifest's folder); "
                                         "optional sex, age, meta_* and any option below, per trial")
    parser.add_argument("out_bundle", help="folder of the trial bundle to write (new, empty, or a bundle "
                                           "written before, which is replaced)")
    parser.add_argument("--option", action="append", type=_option, default=[], metavar="KEY=VALUE",
                        help="an import option for every trial (repeatable; a manifest cell overrides it "
                             "for its trial), e.g. --option jump_type=drop --option units=rad")
    parser.add_argument("--options-json", default=None, metavar="JSON",
                        help="the same options as one JSON object, or a path to a JSON file "
                             "(--option overrides it)")
    parser.add_argument("--population-class", action="append", type=_option, default=[],
                        metavar="POPULATION=CLASS",
                        help="optional: record a developmental class in the bundle's dev_class column "
                             "(repeatable). Not needed to import: the study config's populations.classes "
                             "assigns classes when the workflow analyses the bundle")
    return parser


EPILOG = """\
options (--option KEY=VALUE, or a manifest column of the same name):
  jump_type        countermovement (default), squat or drop: which knee-flexion peaks
                   bound the trial (a warning says when another type fits better)
  units            deg or rad, when the file does not say (OpenSim: inDegrees)
  frame_rate       Hz, for a CSV without a time column
  side             left or right, to read one side only (with mirror_missing_side=true
                   to copy it to the other)
  start_frame, end_frame   0-based source frames of the trial (else cut automatically)
  jump_index       1-based: which jump of a recording of several (list them with
                   `actiondecomp jumps FILE`), cut by jump_type
  segment          false: keep the whole file
  flip             joints whose sign is reversed, e.g. flip=knee
  mapping          JSON {joint: column label} when labels are not recognised
  target_rate      Hz of the output (default 100)
  every option and its default: python -m pydoc actiondecomp.importer.options

examples:
  actiondecomp import data/trials.csv data/bundle
  actiondecomp import data/trials.csv data/bundle --option jump_type=drop
  actiondecomp import data/trials.csv data/bundle --option frame_rate=200 --option side=right \\
      --option mirror_missing_side=true
  (python -m actiondecomp.importer ... is the same command)
"""


def run(args: argparse.Namespace) -> int:
    """Import ``args.manifest`` into ``args.out_bundle``; bad input -> one line on stderr, 1."""
    error = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TrialImportWarning)
        try:
            opts = _parse_options_json(args.options_json) if args.options_json else {}
            opts.update(dict(args.option))
            classes = {str(k): str(v) for k, v in getattr(args, "population_class", [])}
            bundle = import_manifest(args.manifest, args.out_bundle, options=opts,
                                     population_class=classes or None)
        except TrialImportError as e:
            error = e
        except (OSError, MemoryError) as e:  # the output cannot be written: one line, no traceback
            error = TrialImportError(os_error_line(e))
    for w in caught:
        print(f"warning: {' '.join(str(w.message).split())}", file=sys.stderr)
    if error is not None:
        for line in error.lines:  # one line per problem: every bad row of a manifest at once
            print(line, file=sys.stderr)
        return 1
    print(f"wrote {len(bundle)} trial(s) to {args.out_bundle}")
    return 0
