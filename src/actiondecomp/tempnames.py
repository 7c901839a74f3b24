"""Temporary siblings of an output: names no user file has, modes that follow the umask.

Every atomic write of the project (`actiondecomp.pipeline.io.atomic_path`,
`actiondecomp.bundle.write_bundle`, the statistics command line) writes to a
sibling of its output and renames it into place.  A writer killed in between
(SIGKILL, power loss) leaves that sibling behind, and the next write of the same
output deletes it.  So that the deletion can never hit a file of the user's, the
siblings carry a fixed tag:

    .NAME.actiondecomp-tmp-XXXXXXXXSUFFIX   a file being written (SUFFIX: the output's, e.g. .csv)
    .NAME.actiondecomp-tmp-XXXXXXXX         a bundle folder being written
    .NAME.actiondecomp-old-XXXXXXXX         the previous bundle, moved aside while the new one
                                            is renamed into place

(XXXXXXXX: tempfile's 8 random characters).  `stale_temporaries` lists only
names of exactly these forms that are what this code makes: a regular file
(not a link, not a folder) owned by the current user, or a folder (not a link)
owned by the current user holding nothing but the given file names.  Anything
else, e.g. a user's ``.out.csv.20241201`` or ``.out.csv.archive1/``, is never
listed.

`tempfile` creates files 0600 and folders 0700; the temporaries here are
given the modes ``open``/``mkdir`` would give (0666 / 0777 without the umask's
bits), so colleagues sharing a results folder can read the outputs.

`atomic_file` is the one atomic write of a file: it creates the temporary inside
`deferred_signals`, because SIGTERM (what Snakemake sends its jobs when it is
interrupted) or Ctrl-C arriving between the file's creation and the cleanup block
taking charge of it would otherwise unwind past both and leave the temporary behind.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import stat
import tempfile
import threading
from pathlib import Path

__all__ = ["TAG", "deferred_signals", "output_path", "atomic_file", "temporary_file",
           "temporary_dir", "stale_temporaries", "remove_temporary"]

TAG = "actiondecomp-tmp"
OLD_TAG = "actiondecomp-old"
# tempfile's random part of a name: 8 characters of this set
_RANDOM = "[a-z0-9_]{8}"


def current_umask() -> int:
    """The process's umask (read from /proc where it exists: setting it to read it
    would race with other threads creating files)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    old = os.umask(0o022)
    os.umask(old)
    return old


@contextlib.contextmanager
def deferred_signals(signums=(signal.SIGTERM, signal.SIGINT)):
    """Hold SIGTERM and SIGINT back while the block runs, then hand them to the handlers
    that were in place before it, as if they had arrived just after it.

    Python runs signal handlers in the main thread only, so off the main thread
    nothing can interrupt the block and nothing is changed.  A signal whose previous
    disposition was the default is raised again with that default restored (the
    process ends as it would have); an ignored one stays ignored.

    `atomic_file` uses it around ``tmp = temporary_file(...)``, so that ``tmp`` is bound
    before a handler that unwinds the program (`actiondecomp.pipeline.run_script`'s
    SIGTERM, Python's KeyboardInterrupt) can run.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    # a handler installed outside Python (getsignal gives None) cannot be put back: left alone
    previous = {s: signal.signal(s, lambda signum, frame: pending.append(signum))
                for s in signums if signal.getsignal(s) is not None}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        for s in dict.fromkeys(pending):
            handler = previous[s]
            if callable(handler):
                handler(s, None)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(s)


def output_path(path) -> Path:
    """``path`` as a Path, or ValueError (one line) unless it names a file: the check
    of every writer's output name (tables, texts, figures)."""
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise ValueError(f"path must be a non-empty file name, got {path!r}")
    path = Path(path)
    if path.name in ("", ".", ".."):
        raise ValueError(f"path must name a file, got {str(path)!r}")
    return path


@contextlib.contextmanager
def atomic_file(path: str | os.PathLike):
    """Yield a new temporary sibling of ``path`` (`temporary_file`); rename it to ``path``
    when the block succeeds, delete it otherwise (``path`` then stays as it was)."""
    tmp = None
    try:
        with deferred_signals():  # a signal now would leave the new temporary unnamed here
            tmp = temporary_file(path)
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp is not None and tmp.exists():
            tmp.unlink()


def temporary_file(path: str | os.PathLike) -> Path:
    """Create an empty temporary sibling of ``path`` (same suffix), mode 0666 & ~umask."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{TAG}-", suffix=path.suffix, dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~current_umask())
    finally:
        os.close(fd)
    return Path(tmp)


def temporary_dir(path: str | os.PathLike, *, old: bool = False) -> Path:
    """Create an empty temporary sibling folder of ``path``, mode 0777 & ~umask
    (``old``: the folder the previous output is moved into)."""
    path = Path(path)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.{OLD_TAG if old else TAG}-", dir=path.parent))
    os.chmod(tmp, 0o777 & ~current_umask())
    return tmp


def _patterns(path: Path) -> tuple[re.Pattern, re.Pattern, re.Pattern]:
    name = re.escape(path.name)
    return (re.compile(rf"\.{name}\.{TAG}-{_RANDOM}{re.escape(path.suffix)}"),
            re.compile(rf"\.{name}\.{TAG}-{_RANDOM}"),
            re.compile(rf"\.{name}\.{OLD_TAG}-{_RANDOM}"))


def _mine(st: os.stat_result) -> bool:
    return not hasattr(os, "getuid") or st.st_uid == os.getuid()


def _only_files(folder: Path, names: frozenset) -> bool:
    """Whether ``folder`` holds nothing but regular files named in ``names``."""
    try:
        for p in folder.iterdir():
            st = p.lstat()
            if not stat.S_ISREG(st.st_mode) or p.name not in names:
                return False
    except OSError:
        return False
    return True


def stale_temporaries(path: str | os.PathLike, folder_files: frozenset = frozenset()) -> list[Path]:
    """The temporaries an interrupted write of ``path`` left beside it (module docstring).

    folder_files: the file names a temporary folder may hold (a bundle's files);
        a folder holding anything else is not a temporary of this code.
    """
    path = Path(path)
    file_pat, dir_pat, old_pat = _patterns(path)
    found = []
    try:
        siblings = list(path.parent.iterdir())
    except OSError:
        return []
    for sib in siblings:
        try:
            st = sib.lstat()
        except OSError:
            continue
        if not _mine(st):
            continue
        name = sib.name
        if stat.S_ISREG(st.st_mode) and file_pat.fullmatch(name):
            found.append(sib)
        elif stat.S_ISDIR(st.st_mode) and dir_pat.fullmatch(name):
            if _only_files(sib, folder_files):
                found.append(sib)
        elif stat.S_ISDIR(st.st_mode) and old_pat.fullmatch(name):
            inner = list(sib.iterdir())
            if not inner:
                found.append(sib)
            elif len(inner) == 1 and inner[0].name == path.name and not inner[0].is_symlink() \
                    and inner[0].is_dir() and _only_files(inner[0], folder_files):
                found.append(sib)
    return sorted(found)


def remove_temporary(tmp: Path) -> None:
    """Delete one temporary (a file, or a folder with its files)."""
    if tmp.is_dir() and not tmp.is_symlink():
        shutil.rmtree(tmp, ignore_errors=True)
    else:
        tmp.unlink(missing_ok=True)
