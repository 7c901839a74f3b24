"""Options of the importer: one validated, frozen record per trial.

Keyword arguments of ``read_trial`` / ``import_manifest``, a dict (the CLI's
``--options-json`` / ``--option k=v``) or a manifest row's cells all pass
through :meth:`ImportOptions.from_any`, the one place they are checked.
Strings are accepted wherever a number or flag is expected (a manifest cell, a
command line): ``mapping`` as a JSON object, ``flip`` as joints separated by
commas, semicolons or spaces, ``target_rate`` 'none' for the source rate.
Every option is also a manifest column.  Defaults in brackets:

    format [None]           'c3d', 'mot', 'sto', 'csv'; None: from the extension
    mapping [None]          {joint: label} (or {label: joint}) overriding label matching;
                            'LABEL[i]' picks component i of a C3D point
    flip [()]               joints whose sign is reversed ('knee', 'hip', 'ankle' = both sides)
    auto_flip_knee [False]  flip a knee that looks flexion-negative (else only warn)
    units [None]            'deg' / 'rad', overriding the file; None: the file's
                            (POINT:ANGLE_UNITS, POINT:UNITS, inDegrees), else the column
                            names' ('l_knee_deg'), else inferred from the magnitude
                            (|angle| < 3.5 everywhere -> radians, with a warning)
    frame_rate [None]       Hz of the source file, overriding it (needed for a CSV without time)
    target_rate [100.0]     Hz of the output; None keeps the source rate
    segment [True]          cut automatically at the knee-flexion peaks; False: whole file
    jump_type ['countermovement']  which cut (actiondecomp.importer.segment):
                            'countermovement': deepest countermovement flexion -> landing peak;
                            'squat': end of the held squat -> landing peak;
                            'drop': drop-landing peak -> rebound-landing peak
    start_frame, end_frame [None]  first/last frame (0-based, inclusive, source frames);
                            one alone fixes that end and the other is found
    jump_index [None]       1-based: the jump_index-th jump of a recording of several
                            (in time order, as ``actiondecomp jumps FILE`` numbers them),
                            cut by jump_type; None: the one jump the cut finds best
    max_gap [10]            longest run of missing frames (source frames) that is interpolated
    mirror_missing_side [False]  fill a missing side or a long gap from the other side
    side [None]             'left' / 'right': read that side only; None/'both': both
    min_frames [20]         fewest frames accepted, in the file and in the output trial
    c3d_component [0]       C3D point component holding flexion (0 = X for Plug-in Gait)
    peak_prominence [0.3]   knee peaks must stand out by this fraction of the knee range
    max_jump_duration [2.5] s; longest countermovement-to-landing peak interval
    time_column [None]      name of the time column (CSV / OpenSim); None: 'time' etc.
    resample_nonuniform [False]  a time column with uneven steps (OpenSim forward-simulation
                            output) is interpolated (PCHIP) onto a uniform grid at
                            target_rate (or its median step's rate) instead of refused;
                            frames then count on that grid
    min_frame_rate, max_frame_rate [10, 10000]  Hz; a source or target rate outside is
                            refused (a time column in milliseconds reads as 0.1 Hz)
    max_trial_seconds [5.0] s; longest trial after the cut (a jump lasts 1-2 s)
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from dataclasses import dataclass

import numpy as np

from ..conventions import JOINTS
from .readers import TrialImportError, normalise_units
from .readers.mapping import normalise_mapping
from .segment import JUMP_TYPES

__all__ = ["ImportOptions"]


@dataclass(frozen=True)
class ImportOptions:
    """Validated options of :func:`read_trial` (see the module docstring)."""

    format: str | None = None
    mapping: dict | None = None
    flip: tuple[str, ...] = ()
    auto_flip_knee: bool = False
    units: str | None = None
    frame_rate: float | None = None
    target_rate: float | None = 100.0
    segment: bool = True
    jump_type: str = "countermovement"
    start_frame: int | None = None
    end_frame: int | None = None
    jump_index: int | None = None
    max_gap: int = 10
    mirror_missing_side: bool = False
    side: str | None = None
    min_frames: int = 20
    c3d_component: int = 0
    peak_prominence: float = 0.3
    max_jump_duration: float = 2.5
    time_column: str | None = None
    resample_nonuniform: bool = False
    min_frame_rate: float = 10.0
    max_frame_rate: float = 10000.0
    max_trial_seconds: float = 5.0

    @classmethod
    def from_any(cls, options=None, overrides=None, *, path=None, trial_id=None) -> "ImportOptions":
        """Options from an ImportOptions or dict plus keyword overrides, validated."""
        if isinstance(options, ImportOptions):
            base = dataclasses.asdict(options)
        elif options is None:
            base = {}
        elif isinstance(options, dict):
            base = dict(options)
        else:
            raise TrialImportError(f"options must be a dict, got {type(options).__name__}",
                                   path=path, trial_id=trial_id)
        base.update(overrides or {})
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(base) - names)
        if unknown:
            raise TrialImportError(f"unknown option(s) {unknown} (known: {', '.join(sorted(names))})",
                                   path=path, trial_id=trial_id)
        try:
            opts = cls(**{k: _CHECK[k](v) for k, v in base.items()})
            opts._check_rates()
        except (TypeError, ValueError) as e:
            if isinstance(e, TrialImportError):
                raise e.with_context(path=path, trial_id=trial_id) from None
            raise TrialImportError(f"bad option: {e}", path=path, trial_id=trial_id) from None
        return opts

    def _check_rates(self) -> None:
        """The rates against their limits, before any file is read (a target_rate of 1e9
        would otherwise allocate a trial of billions of frames)."""
        lo, hi = self.min_frame_rate, self.max_frame_rate
        if not lo < hi:
            raise ValueError(f"min_frame_rate ({lo:g}) must be below max_frame_rate ({hi:g})")
        for name in ("frame_rate", "target_rate"):
            rate = getattr(self, name)
            if rate is not None and not lo <= rate <= hi:
                raise ValueError(f"{name} {rate:g} Hz is outside {lo:g}-{hi:g} Hz (min_frame_rate, "
                                 f"max_frame_rate){rate_hint(rate, lo, hi, from_time=False)}")

    def replace(self, **changes) -> "ImportOptions":
        return ImportOptions.from_any(self, changes)

    def as_json(self) -> dict:
        d = dataclasses.asdict(self)
        d["flip"] = list(self.flip)
        return d


def rate_hint(rate: float, lo: float, hi: float, from_time: bool = True) -> str:
    """The likely unit mistake behind an implausible rate, as ': ...' (or '').

    from_time: the rate came from a time column (else from an option in Hz).
    """
    if rate < lo and lo <= rate * 1000 <= hi:
        if from_time:
            return (f": is the time column in milliseconds, read as seconds? ({rate:g} Hz would be "
                    f"{rate * 1000:g} Hz; pass frame_rate={rate * 1000:g} or convert the column)")
        return f": given in kHz? ({rate:g} kHz = {rate * 1000:g} Hz)"
    if rate < lo and from_time and rate <= 1.5:
        return ": is the time column frame numbers, read as seconds? (pass frame_rate in Hz)"
    if rate > hi and lo <= rate / 1000 <= hi:
        if from_time:
            return (f": is the time column in kiloseconds or the steps in microseconds? "
                    f"({rate:g} Hz / 1000 = {rate / 1000:g} Hz)")
        return f": given in mHz? ({rate:g} mHz = {rate / 1000:g} Hz)"
    return ""


def _opt_int(name, lo=None, hi=None, none=True):
    def check(v):
        if v is None or (isinstance(v, str) and not v.strip()):
            if none:
                return None
            raise ValueError(f"{name} is required")
        if isinstance(v, bool):
            raise ValueError(f"{name} must be an integer, got {v!r}")
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be an integer, got {v!r}") from None
        if not math.isfinite(f) or f != int(f):
            raise ValueError(f"{name} must be an integer, got {v!r}")
        i = int(f)
        if (lo is not None and i < lo) or (hi is not None and i > hi):
            raise ValueError(f"{name} must be in [{lo}, {'inf' if hi is None else hi}], got {i}")
        return i
    return check


def _opt_float(name, positive=True, upper=None, none=True, none_words=()):
    def check(v):
        if isinstance(v, str) and v.strip().lower() in none_words:
            v = None
        if v is None:
            if none:
                return None
            raise ValueError(f"{name} is required")
        if isinstance(v, bool):
            raise ValueError(f"{name} must be a number, got {v!r}")
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a number, got {v!r}") from None
        if not math.isfinite(f) or (positive and f <= 0) or (upper is not None and f >= upper):
            raise ValueError(f"{name} must be a positive number{'' if upper is None else f' below {upper}'}, "
                             f"got {v!r}")
        return f
    return check


def _opt_bool(name):
    def check(v):
        if isinstance(v, (bool, np.bool_)) or v in (0, 1):
            return bool(v)
        if isinstance(v, str) and v.strip().lower() in ("true", "false", "yes", "no", "1", "0"):
            return v.strip().lower() in ("true", "yes", "1")
        raise ValueError(f"{name} must be true or false, got {v!r}")
    return check


def _opt_str(name):
    def check(v):
        if v is None or (isinstance(v, str) and not v.strip()):
            return None
        if not isinstance(v, str):
            raise ValueError(f"{name} must be a string, got {v!r}")
        return v.strip()
    return check


def _opt_flip(v):
    if v is None:
        return ()
    if not isinstance(v, (str, list, tuple)):
        raise ValueError(f"flip must be joint names (a list, or text separated by commas), got {v!r}")
    items = [t for t in re.split(r"[,;\s]+", v) if t] if isinstance(v, str) else list(v)
    out: list[str] = []
    for j in items:
        j = str(j).strip().lower()
        expanded = [f"l_{j}", f"r_{j}"] if j in ("hip", "knee", "ankle") else [j]
        for e in expanded:
            if e not in JOINTS:
                raise ValueError(f"flip: {j!r} is not a joint (use {', '.join(JOINTS)}, hip, knee or ankle)")
            if e not in out:
                out.append(e)
    return tuple(out)


def _opt_units(v):
    if v is None or (isinstance(v, str) and not v.strip()):
        return None
    u = normalise_units(v)
    if u is None:
        raise ValueError(f"units must be 'deg' or 'rad', got {v!r}")
    return u


def _opt_side(v):
    if v is None or (isinstance(v, str) and not v.strip()):
        return None
    s = {"l": "left", "left": "left", "r": "right", "right": "right", "both": "both",
         "lr": "both", "bilateral": "both"}.get(str(v).strip().lower())
    if s is None:
        raise ValueError(f"side must be 'left', 'right' or 'both', got {v!r}")
    return None if s == "both" else s


def _opt_jump_type(v):
    t = str(v).strip().lower().replace("-", "_").replace(" ", "_")
    t = {"cmj": "countermovement", "countermovement_jump": "countermovement", "sj": "squat",
         "squat_jump": "squat", "dj": "drop", "drop_jump": "drop"}.get(t, t)
    if t not in JUMP_TYPES:
        raise ValueError(f"jump_type must be one of {', '.join(JUMP_TYPES)}, got {v!r}")
    return t


def _opt_mapping(v):
    if v is None or (isinstance(v, str) and not v.strip()):
        return None
    if isinstance(v, str):
        try:
            v = json.loads(v)
        except json.JSONDecodeError:
            raise ValueError(f"mapping must be a JSON object of joint -> label, got {v!r}") from None
    if not isinstance(v, dict):
        raise ValueError(f"mapping must be a dict of joint -> label, got {type(v).__name__}")
    return normalise_mapping(v) or None


_CHECK = {
    "format": _opt_str("format"),
    "mapping": _opt_mapping,
    "flip": _opt_flip,
    "auto_flip_knee": _opt_bool("auto_flip_knee"),
    "units": _opt_units,
    "frame_rate": _opt_float("frame_rate"),
    "target_rate": _opt_float("target_rate", none_words=("none", "null", "source")),
    "segment": _opt_bool("segment"),
    "jump_type": _opt_jump_type,
    "start_frame": _opt_int("start_frame", lo=0),
    "end_frame": _opt_int("end_frame", lo=0),
    "jump_index": _opt_int("jump_index", lo=1),
    "max_gap": _opt_int("max_gap", lo=0, none=False),
    "mirror_missing_side": _opt_bool("mirror_missing_side"),
    "side": _opt_side,
    "min_frames": _opt_int("min_frames", lo=2, none=False),
    "c3d_component": _opt_int("c3d_component", lo=0, hi=2, none=False),
    "peak_prominence": _opt_float("peak_prominence", upper=1.0, none=False),
    "max_jump_duration": _opt_float("max_jump_duration", none=False),
    "time_column": _opt_str("time_column"),
    "resample_nonuniform": _opt_bool("resample_nonuniform"),
    "min_frame_rate": _opt_float("min_frame_rate", none=False),
    "max_frame_rate": _opt_float("max_frame_rate", none=False),
    "max_trial_seconds": _opt_float("max_trial_seconds", none=False),
}
OPTION_NAMES = tuple(f.name for f in dataclasses.fields(ImportOptions))

