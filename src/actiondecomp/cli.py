"""The ``actiondecomp`` command line.

    actiondecomp import MANIFEST OUT_BUNDLE [--options-json JSON] [--option K=V ...]
    actiondecomp jumps FILE [--option K=V ...]
    actiondecomp decompose BUNDLE OUT.csv [-k 3] [-N 6]
    actiondecomp calibration [--n-cohorts 200] [--csv CSV] [--figure PNG] ...

The one command line of the package: ``python -m actiondecomp``,
``python -m actiondecomp.importer`` (= ``import``) and ``python -m actiondecomp.stats``
(= ``calibration``) run it too.

``jumps`` lists the jumps a recording of several holds (`read_jumps`): for each,
its number (the manifest's ``jump_index``), frames, flight frame and the knee
flexion there, and the suggested jump type; a manifest row then picks one with
``jump_index``.

``import`` imports the captures a manifest lists into a trial bundle (its
arguments: `actiondecomp.importer.cli`); ``calibration`` runs a calibration of
the class tests over simulated cohorts (`actiondecomp.stats.calibration_cli`);
``decompose`` reads a trial bundle, decomposes every trial with `decompose_many`
(k spatial vectors, N Gaussians per ST representation, the library's defaults
otherwise) and writes `decomposition_table` as CSV.  It never overwrites an
input (`check_output`): a file inside the bundle, the bundle's manifest or
captures, or an existing file that is not a decomposition table.  Bad input or
an output that cannot be written (permissions, a full disk, the file-size
limit) prints one line to stderr and exits with status 1; a usage error exits
with status 2.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .bundle import read_bundle
from .decompose import decompose_many, decomposition_table
from .importer import cli as importer_cli
from .oserror import os_error_line
from .pipeline import BAD_INPUT, check_trials, error_line, write_csv
from .stats import calibration_cli

__all__ = ["main"]


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def _inputs_of(bundle_path: Path, bundle) -> list[Path]:
    """The files a bundle was made from that still exist: its manifest and captures
    (importer bundles record the manifest; captures are listed relative to it)."""
    manifest = bundle.meta.get("manifest") if isinstance(bundle.meta, dict) else None
    found = []
    if isinstance(manifest, str) and manifest:
        m = Path(manifest)
        found.append(m)
        base = m.parent
        for src in bundle.trials.get("source", []):
            if isinstance(src, str) and src and src != "simulated":
                p = Path(os.path.expanduser(src))
                found.append(p if p.is_absolute() else base / p)
    return found


def check_output(out, bundle_path, bundle) -> Path:
    """Refuse an output that would overwrite an input: a file inside the bundle
    folder, the bundle's manifest or a capture it was imported from, a folder, or
    an existing file that is not a decomposition table (``trial_id`` first and an
    ``r2_trial`` column: what this command writes)."""
    out, bundle_path = Path(out), Path(bundle_path)
    real_out, real_bundle = os.path.realpath(out), os.path.realpath(bundle_path)
    if real_out == real_bundle or real_out.startswith(real_bundle.rstrip(os.sep) + os.sep):
        raise ValueError(f"{out}: the output lies inside the input bundle {bundle_path}; refusing to write "
                         f"there (choose a file outside the bundle)")
    for src in _inputs_of(bundle_path, bundle):
        if _same_file(out, src):
            raise ValueError(f"{out}: the output is {src}, a file the bundle was imported from; refusing to "
                             f"overwrite it (choose a new file name)")
    if out.is_dir():
        raise ValueError(f"{out}: the output is a folder; give the name of a CSV file to write")
    if out.exists() or out.is_symlink():
        try:
            with open(out, encoding="utf-8", errors="replace") as f:
                header = f.readline().strip().split(",")
        except OSError:
            header = []
        if not header or header[0] != "trial_id" or "r2_trial" not in header:
            raise ValueError(f"{out}: exists and is not a decomposition table; refusing to overwrite it "
                             f"(choose a new file name, or delete it first)")
    return out


def _decompose(args: argparse.Namespace) -> int:
    try:
        bundle = read_bundle(args.bundle)
        check_output(args.out, args.bundle, bundle)
        check_trials(bundle, args.n_components, args.n_gaussians, args.bundle)
        decs = decompose_many(bundle.angles, args.n_components, args.n_gaussians)
        write_csv(decomposition_table(bundle.trials, decs), args.out)
    except BAD_INPUT as exc:
        print(error_line(exc), file=sys.stderr)
        return 1
    except (OSError, MemoryError) as exc:
        print(f"actiondecomp decompose: {os_error_line(exc)}", file=sys.stderr)
        return 1
    print(f"decomposed {len(bundle)} trial(s) with k={args.n_components}, N={args.n_gaussians} into {args.out}")
    return 0


def _jumps(args: argparse.Namespace) -> int:
    from .importer.readers import TrialImportError
    from .importer.trial import read_jumps

    try:
        jumps = read_jumps(args.file, dict(args.option))
    except TrialImportError as exc:
        print(str(exc), file=sys.stderr)
        return 1
    except (OSError, MemoryError) as exc:
        print(f"actiondecomp jumps: {os_error_line(exc)}", file=sys.stderr)
        return 1
    if not jumps:
        print(f"{args.file}: no jump with a flight found (both knees extended"
              f"{', the pelvis rising' if args.file.lower().endswith(('.mot', '.sto')) else ''})")
        return 0
    rate = jumps[0]["frame_rate"]
    print(f"{args.file}: {len(jumps)} jump(s), source frames (0-based) at {rate:g} Hz; pick one with the "
          f"manifest column jump_index (and jump_type)")
    print(f"{'jump_index':>10}  {'frames':>11}  {'flight':>6}  {'knee':>5}  type")
    for j in jumps:
        kind = j["jump_type"] or f"undecided (cut as {j['cut_as']})"
        print(f"{j['jump']:>10}  {j['start']:>5}-{j['end']:<5}  {j['flight']:>6}  {j['knee_at_flight']:>4.0f}"
              f"\u00b0  {kind}")
    return 0


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def parser() -> argparse.ArgumentParser:
    """The argument parser of ``actiondecomp`` (subcommands ``import``, ``jumps``, ``decompose`` and
    ``calibration``)."""
    ap = argparse.ArgumentParser(prog="actiondecomp", description="Decompose motion-capture trials: import "
                                 "captures into a trial bundle, decompose a bundle into a table, calibrate "
                                 "the class tests on simulated cohorts.")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    imp = sub.add_parser("import", help="import the captures a manifest lists into a trial bundle",
                         description="Import motion capture listed in a manifest CSV into a trial bundle.",
                         epilog=importer_cli.EPILOG,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    importer_cli.add_arguments(imp).set_defaults(run=importer_cli.run)
    jmp = sub.add_parser("jumps", help="list the jumps a recording of several holds (for jump_index)",
                         description="List each jump of a recording: its jump_index, source frames, flight "
                                     "frame and the knee flexion there, and the jump type its knee curve fits.")
    jmp.add_argument("file", help="capture file (.c3d, .mot, .sto, .csv)")
    jmp.add_argument("--option", action="append", type=importer_cli._option, default=[], metavar="KEY=VALUE",
                     help="an import option, as for import (e.g. --option frame_rate=200 --option units=rad)")
    jmp.set_defaults(run=_jumps)
    dec = sub.add_parser("decompose", help="decompose every trial of a bundle into a CSV table",
                         description="Spatial (SVD) + spatio-temporal (Gaussian) decomposition of every "
                                     "trial of a bundle, one row per trial.")
    dec.add_argument("bundle", help="trial bundle folder (simulator or importer output)")
    dec.add_argument("out", help="CSV file to write (decomposition_table columns)")
    dec.add_argument("-k", "--n-components", type=_positive, default=3, help="spatial vectors k [3]")
    dec.add_argument("-N", "--n-gaussians", type=_positive, default=6, help="Gaussians per ST representation N [6]")
    dec.set_defaults(run=_decompose)
    cal = sub.add_parser("calibration", help="false-positive rate and power of the class tests (simulated cohorts)",
                         description=calibration_cli.DESCRIPTION)
    calibration_cli.add_arguments(cal).set_defaults(run=calibration_cli.run)
    return ap


def main(argv: list[str] | None = None) -> int:
    """Run the command line on ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    args = parser().parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
