"""Running a workflow script: output to the rule's log, bad input as one line.

`run_script` sends the script's stdout, stderr, warnings and logging to the
rule's log file; a `ValueError` (which includes ``TrialImportError`` and
``BundleError``) or a `KeyError`/`FileNotFoundError` is written as a single
line (`error_line`) to the log and to the real stderr and the job exits with
status 1.  So is a failure of the machine rather than of the input or the
code (`system_error_line`: any OSError, e.g. disk full, quota, read-only file
system, permission denied, the file-size limit; out of memory), even when the log itself can no longer be written.
Anything else is a bug: its traceback goes to the log.

In a Snakemake job (``smk`` Snakemake's own object) the process ends with the
script, so the garbage collector's objects are frozen before ``main`` and after
it (`gc.freeze`): the full collections no longer walk every imported module,
and the interpreter's collections at exit, ~0.3 s a job with numba, scipy or
pandas loaded, have nothing to walk.

Before ``main`` runs, temporaries an earlier, killed run of the job left
beside its outputs are deleted (`remove_stale_temporaries`); SIGTERM (what
Snakemake sends its jobs when it is interrupted) unwinds the job like an
exception, so a write in progress deletes its temporary.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import os
import signal
import sys
import threading
import traceback
import warnings
from pathlib import Path

from ..oserror import OS_ERRORS, os_error_line
from .io import remove_stale_temporaries

__all__ = ["BAD_INPUT", "SYSTEM_ERRORS", "error_line", "system_error_line", "run_script", "set_threads"]

# The exceptions that mean "the input is wrong" rather than "the code is wrong".
BAD_INPUT = (ValueError, KeyError, FileNotFoundError)

# OSError numbers that mean "the machine refused", one line each (any other
# OSError is one line too, in the system's words: `actiondecomp.oserror`).
SYSTEM_ERRORS = dict(OS_ERRORS)


def error_line(exc: BaseException) -> str:
    """``exc`` as one line of text (a KeyError's key without its quotes)."""
    text = str(exc)
    if isinstance(exc, KeyError) and exc.args:
        text = str(exc.args[0])
    text = " ".join(text.split())
    return text or type(exc).__name__


def system_error_line(exc: BaseException) -> str | None:
    """One line for a failure of the machine (any OSError: a full disk, a read-only
    folder, the file-size limit, ...; or MemoryError), naming the file when
    known; None for anything else."""
    if isinstance(exc, MemoryError):
        return "out of memory (a smaller decomposition.batch_size lowers the memory per job)"
    return os_error_line(exc)


def _terminate(signum, frame):
    # unwind like an exception: atomic_path's finally deletes the temporary
    raise SystemExit(128 + signum)


def _print(text: str, stream) -> None:
    """Print, ignoring a stream that can no longer be written (a full disk)."""
    with contextlib.suppress(OSError, ValueError):
        print(text, file=stream, flush=True)


def run_script(smk, main) -> None:
    """Run ``main(smk)`` with output to ``smk.log[0]``; bad input -> one line, exit 1."""
    log_path = smk.log[0] if len(smk.log) else os.devnull
    real_stderr = sys.stderr
    rule = getattr(smk, "rule", "job")
    # Snakemake's own job object: this process is the job's and ends with the script (a
    # caller that goes on, e.g. a test with a stand-in object, keeps its collector as it was)
    job_process = type(smk).__module__.partition(".")[0] == "snakemake"
    try:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        for out in getattr(smk, "output", ()):
            remove_stale_temporaries(out)
        log = open(log_path, "w")
    except OSError as exc:
        msg = system_error_line(exc) or error_line(exc)
        _print(f"{rule}: {msg}", real_stderr)
        sys.exit(1)
    main_thread = threading.current_thread() is threading.main_thread()
    previous_term = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    handler = logging.StreamHandler(log)
    handler.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
    root = logging.getLogger()
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    code = 0
    try:
        with contextlib.redirect_stdout(log), contextlib.redirect_stderr(log), warnings.catch_warnings():
            warnings.simplefilter("default")
            logging.captureWarnings(True)
            try:
                if job_process:
                    # what the script imported stays for the life of the job: frozen, the
                    # collector no longer walks it at every full collection
                    gc.freeze()
                main(smk)
            except BAD_INPUT as exc:
                msg = error_line(exc)
                _print(msg, log)
                _print(msg, real_stderr)
                code = 1
            except Exception as exc:  # noqa: BLE001 - a bug, unless the machine refused
                msg = system_error_line(exc)
                if msg is not None:
                    _print(f"{rule}: {msg}", log)
                    _print(f"{rule}: {msg}", real_stderr)
                else:
                    with contextlib.suppress(OSError, ValueError):
                        traceback.print_exc(file=log)
                    _print(f"{rule}: unexpected error, traceback in {log_path}", real_stderr)
                code = 1
            finally:
                logging.captureWarnings(False)
                root.removeHandler(handler)
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous_term)
        try:
            log.close()
        except OSError as exc:  # the last buffered lines of the log did not fit
            if not code:
                _print(f"{rule}: {system_error_line(exc) or error_line(exc)} ({log_path})", real_stderr)
                code = 1
    if job_process:
        # The job ends with this function, every output written and closed: frozen, what
        # it made is no longer walked by the full collections the interpreter runs at exit
        # (~0.3 s a job once numba, scipy or pandas are loaded; measured)
        gc.freeze()
    if code:
        sys.exit(code)


def set_threads(n) -> int:
    """Numba's thread count for this job (Snakemake's ``threads``), capped at what numba allows."""
    try:
        n = int(n)
    except (TypeError, ValueError):
        raise ValueError(f"threads must be a positive integer, got {n!r}") from None
    if n < 1:
        raise ValueError(f"threads must be a positive integer, got {n}")
    import numba  # ~0.2 s to import: only the jobs that fit pay for it

    n = min(n, numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(n)
    return n
