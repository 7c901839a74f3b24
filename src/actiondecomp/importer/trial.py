"""One capture file -> one trial: read -> channels -> units -> segmentation -> resample.

``read_trial`` runs, for one file: read (C3D, OpenSim .mot/.sto, wide CSV) ->
check the frame rate is plausible -> pick the six joint channels (automatic
label matching, or ``mapping``) -> convert to degrees -> configured sign flips
and inverted-knee check -> mirror a missing side (if allowed) -> cut the jump
by ``jump_type`` (`actiondecomp.importer.segment`; or the given frames) ->
check the trial's duration -> fill short gaps -> resample to ``target_rate``.
Everything done to the data is listed in ``Trial.notes``; a cut at the
recording's edge (a trimmed file) is noted and warned about.
Options: `actiondecomp.importer.options`.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..conventions import JOINTS
from .options import ImportOptions, rate_hint
from .readers import RawCapture, TrialImportError, normalise_units, read_raw, select_channels
from .readers.mapping import tokenize
from .segment import (JUMP_EVENTS, KNEE_COLUMNS, JumpSegment, SegmentationError, bridge_nans, fill_gaps,
                      find_jump_segment,
                      find_jumps, flight_problem, jump_type_check, knee_flexion_curve, nan_runs, resample)

__all__ = ["Trial", "TrialImportWarning", "read_trial", "read_jumps", "pelvis_height"]

# Largest |angle| (in file units) still read as radians when a file does not
# declare units: a jump's joint angles in degrees exceed it by far, in radians
# never reach it (3.5 rad = 200 deg).
RADIAN_LIMIT = 3.5


class TrialImportWarning(UserWarning):
    """Suspicious but importable input (e.g. a knee that looks flexion-negative)."""


def _other_side(joint: str) -> str:
    return ("r" if joint[0] == "l" else "l") + joint[1:]



@dataclass
class Trial:
    """One imported trial.

    angles: (T, 6) float, degrees, JOINTS order (L hip, R hip, L knee, R knee,
        L ankle, R ankle), flexion and dorsiflexion positive.
    frame_rate: Hz of ``angles``.
    segment: (first, last) frame of the trial in the source file, 0-based,
        inclusive, in the source's sampling.
    labels: joint -> source label read (mirrored joints are absent).
    notes: what was converted, interpolated, flipped, mirrored or resampled.
    mirrored: [{'joint', 'from', 'frames': [first, last]}] source-frame ranges
        filled from the other side.
    jump_type: the cut's jump type; cut: how the frames were chosen
        ({'how', 'flight', 'start_edge', 'end_edge'}, edges True when the file was
        cut at its first / last frame because the bounding peak lies beyond it).
    """

    angles: np.ndarray
    frame_rate: float
    segment: tuple[int, int]
    labels: dict[str, str]
    notes: list[str]
    source: str = ""
    format: str = ""
    source_rate: float = float("nan")
    units: str = "deg"
    mirrored: list[dict] = field(default_factory=list)
    trial_id: str | None = None
    jump_type: str = "countermovement"
    cut: dict = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        return len(self.angles)


def read_trial(path: str | os.PathLike, options: dict | ImportOptions | None = None, *,
               trial_id: str | None = None, **kwargs) -> Trial:
    """Read one capture file into a segmented, gap-filled, resampled Trial.

    path: .c3d, .mot, .sto or .csv file (or any name with ``format=``).
    options / kwargs: see the module docstring; kwargs override ``options``.
    trial_id: named in error messages and warnings.
    Raises TrialImportError (one-line message) for any bad input.
    """
    opts = ImportOptions.from_any(options, kwargs, path=path, trial_id=trial_id)
    try:
        trial = _read_trial(str(path), opts, trial_id)
    except TrialImportError as e:
        raise e.with_context(path=path, trial_id=trial_id) from None
    trial.trial_id = trial_id
    return trial


def read_jumps(path: str | os.PathLike, options: dict | ImportOptions | None = None, **kwargs) -> list[dict]:
    """Every jump a recording holds (a continuous capture of several jumps), in time order.

    path, options / kwargs: as for `read_trial` (the cut options, start_frame,
    end_frame, jump_index, segment, target_rate and max_trial_seconds, are ignored:
    the whole file is read at its own rate).  Returns `segment.find_jumps`'s list,
    one dict per jump: 'jump' (1-based: the manifest's ``jump_index``), 'start',
    'end', 'flight' (source frames, 0-based), 'knee_at_flight' (deg), 'jump_type'
    (suggested, or None), 'cut_as' (the type whose cut 'start'-'end' is),
    'evidence'; plus 'frame_rate' (Hz).  A candidate whose flight lacks both knees extending (or the
    pelvis rising, where the file has pelvis_ty) is not a jump and is left out.
    Raises TrialImportError (one line) for unreadable input.
    """
    opts = ImportOptions.from_any(options, kwargs, path=path)
    whole = opts.replace(segment=False, start_frame=None, end_frame=None, jump_index=None, target_rate=None,
                         max_trial_seconds=float("1e9"))
    trial = read_trial(path, whole)
    raw_pelvis = None
    try:
        raw_pelvis = pelvis_height(read_raw(str(path), opts.format, time_column=opts.time_column,
                                            frame_rate=opts.frame_rate, resample_nonuniform=opts.resample_nonuniform,
                                            grid_rate=opts.target_rate))
    except TrialImportError:
        pass
    A = trial.angles
    try:
        jumps = find_jumps(knee_flexion_curve(A), trial.frame_rate, knees=A[:, list(KNEE_COLUMNS)],
                           pelvis=raw_pelvis, prominence=opts.peak_prominence, max_duration=opts.max_jump_duration)
    except SegmentationError as e:
        raise TrialImportError(f"no jumps found: {e}", path=path) from None
    return [{**j, "frame_rate": trial.frame_rate} for j in jumps]


def _where(path, trial_id) -> str:
    return f"{path}" + (f" (trial {trial_id})" if trial_id not in (None, "") else "")


def _label_units(label: str) -> str | None:
    """'deg'/'rad' when a column name carries its unit ('l_knee_deg', 'Knee R (rad)')."""
    found = {normalise_units(t) for t in tokenize(label)} - {None}
    return found.pop() if len(found) == 1 else None


def _resolve_units(raw: RawCapture, Y: np.ndarray, labels: dict, opts: ImportOptions, path, trial_id,
                   notes: list[str]) -> str:
    unknown = raw.info.get("unknown_units")
    if opts.units:
        if (raw.units and raw.units != opts.units) or unknown:
            notes.append(f"units {opts.units} (option; file declares {raw.units or unknown})")
        return opts.units
    if unknown:
        raise TrialImportError(f"the file states its angles' unit as {unknown}, neither degrees nor radians; "
                               f"convert the angles to degrees, or pass units='deg' or units='rad' if the "
                               f"statement is wrong")
    if raw.units:
        return raw.units
    from_labels = {u for u in (_label_units(lab) for lab in labels.values()) if u}
    if len(from_labels) == 1:
        return from_labels.pop()
    peak = float(np.nanmax(np.abs(Y))) if np.isfinite(Y).any() else 0.0
    units = "rad" if peak < RADIAN_LIMIT else "deg"
    msg = (f"units not declared in the file; inferred {units} from the largest |angle| "
           f"{peak:.3g} (pass units= to state them)")
    notes.append(msg)
    warnings.warn(f"{_where(path, trial_id)}: {msg}", TrialImportWarning, stacklevel=4)
    return units


# sagittal hip/knee/ankle angles live within about -60..160 deg; a stated unit that
# puts the data far outside (or entirely inside a radian-sized range) is suspect
PLAUSIBLE_DEG = 250.0


# a joint whose largest |angle| is below RADIAN_LIMIT deg beside another of the
# file above this (deg) is in other units than its neighbours: a jump moves
# every hip, knee and ankle by tens of degrees
MIXED_UNITS_DEG = 20.0


def _check_units_per_column(Y, labels, units, path, trial_id):
    """Refuse a file whose joints are in different units: a column of radians
    (all within +-RADIAN_LIMIT after reading it as degrees) beside columns of
    tens of degrees, or a column beyond PLAUSIBLE_DEG beside plausible ones."""
    peaks = {j: float(np.nanmax(np.abs(Y[:, JOINTS.index(j)]))) for j in labels
             if np.isfinite(Y[:, JOINTS.index(j)]).any()}
    if len(peaks) < 2:
        return
    big = max(peaks, key=peaks.get)
    for j, p in sorted(peaks.items(), key=lambda kv: JOINTS.index(kv[0])):
        if 0 < p < RADIAN_LIMIT and peaks[big] > MIXED_UNITS_DEG:
            raise TrialImportError(
                f"{j} ({labels[j]}) stays within {p:.3g} deg while {big} ({labels[big]}) reaches "
                f"{peaks[big]:.4g} deg, read as {units}: the columns are in different units (radians labelled "
                f"as degrees?); convert {j} in the file")
    ok = [j for j, p in peaks.items() if p <= PLAUSIBLE_DEG]
    for j, p in sorted(peaks.items(), key=lambda kv: JOINTS.index(kv[0])):
        if p > PLAUSIBLE_DEG and ok:
            raise TrialImportError(
                f"{j} ({labels[j]}) reaches {p:.4g} deg while {ok[0]} ({labels[ok[0]]}) stays within "
                f"{peaks[ok[0]]:.4g} deg, read as {units}: the columns are in different units (degrees "
                f"labelled as radians?); convert {j} in the file")


def _check_plausible_range(Y, units, path, trial_id, notes):
    """Warn when the data look like the other unit: stated radians giving angles of
    thousands of degrees, or stated degrees all within +-RADIAN_LIMIT."""
    peak = float(np.nanmax(np.abs(Y))) if np.isfinite(Y).any() else 0.0
    msg = None
    if peak > PLAUSIBLE_DEG:
        msg = (f"implausible joint angles: largest |angle| {peak:.4g} deg after reading the data as {units}"
               f" (degrees where radians are expected?); pass units= to correct")
    elif units == "deg" and 0 < peak < RADIAN_LIMIT:
        msg = (f"implausible joint angles: largest |angle| {peak:.3g} deg (radians where degrees are "
               f"expected?); pass units='rad' to correct")
    if msg:
        notes.append(msg)
        warnings.warn(f"{_where(path, trial_id)}: {msg}", TrialImportWarning, stacklevel=4)


# deg: a joint channel moving less than this over a whole capture is dead (a
# disconnected or unlabelled channel written as a constant); in a jump every
# hip, knee and ankle moves by tens of degrees
DEAD_CHANNEL_DEG = 0.5


def _check_dead_channels(Y, labels, path, trial_id, notes):
    """Warn (once, naming each) about joint channels that barely move in the whole
    capture while others do.  When none moves, segmentation says so ('knee flexion
    varies by only ...')."""
    dead = []
    for j in sorted(labels, key=JOINTS.index):
        col = Y[:, JOINTS.index(j)]
        col = col[np.isfinite(col)]
        if len(col) >= 2 and float(col.max() - col.min()) < DEAD_CHANNEL_DEG:
            dead.append(f"{j} ({labels[j]}) stays at {float(np.median(col)):.3g} deg")
    if dead and len(dead) < len(labels):
        msg = (f"dead channel(s): {'; '.join(dead)} in every frame (range < {DEAD_CHANNEL_DEG:g} deg), while the "
               f"other joints move: a disconnected or constant channel, not a joint in a jump; map another "
               f"channel (mapping=), or leave it out and set mirror_missing_side=True")
        notes.append(msg)
        warnings.warn(f"{_where(path, trial_id)}: {msg}", TrialImportWarning, stacklevel=4)


def _check_knees(Y, present, opts, path, trial_id, notes):
    """Warn about (or flip) knees that are mostly negative with their largest excursion negative."""
    for j in ("l_knee", "r_knee"):
        if j not in present:
            continue
        k = Y[:, JOINTS.index(j)]
        k = k[np.isfinite(k)]
        if len(k) == 0:
            continue
        med, lo, hi = float(np.median(k)), float(k.min()), float(k.max())
        if not (med < 0 and abs(lo) > abs(hi)):
            continue
        desc = f"{j} looks flexion-negative (median {med:.1f} deg, range {lo:.1f} to {hi:.1f})"
        if opts.auto_flip_knee:
            Y[:, JOINTS.index(j)] *= -1
            notes.append(f"flipped sign of {j}: {desc} (auto_flip_knee)")
        else:
            notes.append(f"{desc}; not flipped")
            warnings.warn(f"{_where(path, trial_id)}: {desc}, as e.g. OpenSim gait2392's knee_angle; "
                          f"pass flip=['{j}'] or auto_flip_knee=True", TrialImportWarning, stacklevel=4)


def _read_trial(path: str, opts: ImportOptions, trial_id) -> Trial:
    _refuse_bundle_file(path)
    raw = read_raw(path, opts.format, component=opts.c3d_component, time_column=opts.time_column,
                   frame_rate=opts.frame_rate, resample_nonuniform=opts.resample_nonuniform,
                   grid_rate=opts.target_rate)
    if raw.frame_rate is None or not raw.frame_rate > 0:
        raise TrialImportError("file gives no frame rate; pass frame_rate (Hz)")
    _check_rate(raw, opts)
    rate_note = _check_rate_against_time(raw, opts)
    if raw.n_frames < opts.min_frames:
        raise TrialImportError(f"only {raw.n_frames} frame(s) in the file (min_frames={opts.min_frames})")
    T, fs = raw.n_frames, float(raw.frame_rate)
    notes: list[str] = []
    if rate_note:
        notes.append(rate_note)
        warnings.warn(f"{_where(path, trial_id)}: {rate_note}", TrialImportWarning, stacklevel=3)
    if raw.info.get("dropped_repeated_times"):
        notes.append(f"dropped {raw.info['dropped_repeated_times']} row(s) repeating the previous time")
    if raw.info.get("trailing_lines"):
        tl = raw.info["trailing_lines"]
        shown = " | ".join(tl["lines"]) + (" | ..." if tl["n_lines"] > len(tl["lines"]) else "")
        notes.append(f"read the {tl['after_rows']} data rows the header declares (nRows); ignored "
                     f"{tl['n_lines']} line(s) after them from line {tl['first_line']}: {shown!r}")
    if raw.info.get("regridded"):
        g = raw.info["regridded"]
        notes.append(f"uneven time column (steps {g['min_step']:.3g}-{g['max_step']:.3g} s, {g['rows']} rows) "
                     f"interpolated onto a uniform {g['rate']:g} Hz grid (PCHIP, resample_nonuniform): "
                     f"{g['frames']} frames")

    selected = select_channels(raw.channels, mapping=opts.mapping, side=opts.side, path=path)
    if not selected:
        labels = ", ".join([c.label for c in raw.channels if c.auto][:25])
        raise TrialImportError(f"no hip/knee/ankle angle channels recognised (labels: {labels}); "
                               f"pass mapping={{joint: label}}")
    Y = np.full((T, len(JOINTS)), np.nan)
    labels = {}
    for j, (ch, label) in selected.items():
        Y[:, JOINTS.index(j)] = ch.values
        labels[j] = label
    for j in labels:
        if not np.isfinite(Y[:, JOINTS.index(j)]).any():
            raise TrialImportError(f"{j} ({labels[j]}) has no values in any frame")

    units = _resolve_units(raw, Y, labels, opts, path, trial_id, notes)
    if units == "rad":
        Y = np.degrees(Y)
        notes.append("converted radians to degrees")
    _check_dead_channels(Y, labels, path, trial_id, notes)
    _check_units_per_column(Y, labels, units, path, trial_id)
    _check_plausible_range(Y, units, path, trial_id, notes)
    for j in opts.flip:
        if j in labels:
            Y[:, JOINTS.index(j)] *= -1
            notes.append(f"flipped sign of {j} (configured)")
    _check_knees(Y, labels, opts, path, trial_id, notes)

    mirrored: list[dict] = []
    missing = [j for j in JOINTS if j not in labels]
    for j in missing:
        o = _other_side(j)
        if o not in labels:
            raise TrialImportError(f"no channel for {j} nor {o} (labels: "
                                   f"{', '.join([c.label for c in raw.channels if c.auto][:25])}); "
                                   f"pass mapping={{'{j}': LABEL}}")
        if not opts.mirror_missing_side:
            side = "left" if j[0] == "l" else "right"
            whole = all(f"{j[0]}_{w}" in missing for w in ("hip", "knee", "ankle"))
            what = f"{side} side missing entirely" if whole else f"no channel for {j}"
            raise TrialImportError(f"{what}; set mirror_missing_side=True to copy the other side, "
                                   f"or pass mapping={{'{j}': LABEL}}")
        Y[:, JOINTS.index(j)] = Y[:, JOINTS.index(o)]
    if missing and opts.mirror_missing_side:
        notes.append(f"mirrored {', '.join(missing)} from the other side (missing in the file)")

    start, end, how, cut = _segment(Y, fs, opts, path, trial_id, notes, pelvis_height(raw))
    notes.append(f"trial = source frames {start}-{end} of 0-{T - 1} ({how})")
    duration = (end - start) / fs
    if duration > opts.max_trial_seconds:
        raise TrialImportError(f"trial lasts {duration:.2f} s (source frames {start}-{end} at {fs:g} Hz), more "
                               f"than max_trial_seconds={opts.max_trial_seconds:g}: a jump lasts 1-2 s; cut it "
                               f"with start_frame/end_frame or segment=true (or check the frame rate)")
    if missing and opts.mirror_missing_side:
        mirrored += [{"joint": j, "from": _other_side(j), "frames": [start, end]} for j in missing]

    Y = _fill_gaps(Y, start, end, missing, opts, notes, mirrored)
    seg = Y[start: end + 1]
    rate = fs
    if opts.target_rate is not None and np.isclose(fs, opts.target_rate, rtol=1e-9, atol=0):
        rate = float(opts.target_rate)  # a rate estimated from a float time column (100.00000000000001)
    elif opts.target_rate is not None:
        n0 = len(seg)
        seg = resample(seg, fs, opts.target_rate)
        rate = float(opts.target_rate)
        notes.append(f"resampled {fs:g} Hz -> {rate:g} Hz (PCHIP): {n0} -> {len(seg)} frames")
    if len(seg) < opts.min_frames:
        raise TrialImportError(f"trial has only {len(seg)} frames at {rate:g} Hz "
                               f"(source frames {start}-{end}; min_frames={opts.min_frames})")
    if not np.all(np.isfinite(seg)):  # guarded above; a last check before data leaves
        raise TrialImportError("trial still has missing values after gap filling")
    return Trial(np.ascontiguousarray(seg), rate, (start, end), labels, notes, str(path), raw.format,
                 fs, units, mirrored, jump_type=opts.jump_type, cut=cut)


def _refuse_bundle_file(path: str) -> None:
    """A file of a trial bundle (angles.csv holds every trial of the bundle, one after
    another) is not a capture: importing it would make one trial of many."""
    from ..bundle import BUNDLE_FILES, is_bundle_dir

    p = os.path.abspath(path)
    if os.path.basename(p) in BUNDLE_FILES and is_bundle_dir(os.path.dirname(p)):
        raise TrialImportError("this is a file of a trial bundle made by actiondecomp, not a capture; list "
                               "the captures the bundle was made from, or read the bundle itself "
                               "(actiondecomp.read_bundle)")


def _check_rate(raw: RawCapture, opts: ImportOptions) -> None:
    """The source rate against min_frame_rate..max_frame_rate, before anything else
    (a time column in milliseconds gives 0.1 Hz, which segmentation would only
    report as 'no knee peaks')."""
    rate, lo, hi = float(raw.frame_rate), opts.min_frame_rate, opts.max_frame_rate
    if lo <= rate <= hi:
        return
    given = opts.frame_rate is not None
    where = ("frame_rate option" if given else "the file's header" if raw.format == "c3d"
             else "the time column")
    raise TrialImportError(f"frame rate {rate:g} Hz (from {where}) is outside the plausible {lo:g}-{hi:g} Hz "
                           f"(min_frame_rate, max_frame_rate)"
                           f"{rate_hint(rate, lo, hi, from_time=not given and raw.format != 'c3d')}")


# relative difference between the frame_rate option and the file's time column
# above which they contradict each other (times printed with few decimals stay within)
RATE_TOLERANCE = 0.01


def _check_rate_against_time(raw: RawCapture, opts: ImportOptions) -> str | None:
    """A frame_rate option against the file's own time column: refused when the time
    column gives another plausible rate (the file is then read at the wrong speed);
    noted when the time column's rate is implausible (milliseconds, frame numbers:
    the option corrects it).  Returns the note, or None."""
    told = raw.info.get("time_column_rate")
    if opts.frame_rate is None or told is None:
        return None
    given = float(opts.frame_rate)
    if abs(given - told) <= RATE_TOLERANCE * told:
        return None
    if opts.min_frame_rate <= told <= opts.max_frame_rate:
        raise TrialImportError(f"frame_rate {given:g} Hz contradicts the file's time column ({told:g} Hz over "
                               f"{raw.n_frames} rows); leave frame_rate out to use the time column")
    return (f"frame_rate {given:g} Hz used instead of the time column's {told:g} Hz (outside "
            f"{opts.min_frame_rate:g}-{opts.max_frame_rate:g} Hz: not in seconds?)")


def pelvis_height(raw: RawCapture) -> np.ndarray | None:
    """(T,) pelvis height in metres where the file has it (OpenSim's ``pelvis_ty``: the
    coordinate files state S.I. units), else None."""
    if raw.format not in ("mot", "sto"):
        return None
    for ch in raw.channels:
        if ch.label.lower() == "pelvis_ty" and ch.error is None and np.isfinite(ch.values).sum() >= 3:
            return np.asarray(ch.values, dtype=float)
    return None


def _segment(Y: np.ndarray, fs: float, opts: ImportOptions, path, trial_id,
             notes: list[str], pelvis: np.ndarray | None = None) -> tuple[int, int, str, dict]:
    """(start, end, how, cut) of the trial in source frames."""
    T = len(Y)
    start, end = opts.start_frame, opts.end_frame
    for name, f in (("start_frame", start), ("end_frame", end)):
        if f is not None and f > T - 1:
            raise TrialImportError(f"{name} {f} is beyond the file's last frame {T - 1}")
    if opts.jump_index is not None and (start is not None or end is not None or not opts.segment):
        raise TrialImportError("jump_index picks a jump's frames itself: leave start_frame, end_frame empty and "
                               "segment true with it")
    how = "start/end frames given"
    cut = {"how": "given", "start_edge": False, "end_edge": False}
    knees = Y[:, list(KNEE_COLUMNS)]
    if (start is None or end is None) and opts.segment:
        try:
            seg = find_jump_segment(knee_flexion_curve(Y), fs, jump_type=opts.jump_type,
                                    prominence=opts.peak_prominence, max_duration=opts.max_jump_duration,
                                    start=start, end=end, knees=knees, pelvis=pelvis, jump_index=opts.jump_index)
        except SegmentationError as e:
            raise TrialImportError(f"cannot segment: {e}; give start_frame/end_frame, the right jump_type, "
                                   f"or segment=false") from None
        given = ("" if start is None and end is None else
                 "start_frame given, " if start is not None else "end_frame given, ")
        how = f"{given}automatic: {seg.describe()}"
        cut = {"how": "automatic", "flight": seg.flight, "start_edge": seg.start_edge and start is None,
               "end_edge": seg.end_edge and end is None}
        if opts.jump_index is not None:
            cut["jump_index"] = opts.jump_index
        first, last, _ = JUMP_EVENTS[opts.jump_type]
        knee = knee_flexion_curve(Y)
        if cut["start_edge"]:
            _edge_warning(f"{first} lies at or before the recording's first frame (knee {knee[0]:.1f} deg "
                          f"there and {'extending' if opts.jump_type == 'squat' else 'still flexing'} toward it): "
                          f"cut at frame 0; the trial may lack the start of the jump", path, trial_id, notes)
        if cut["end_edge"]:
            _edge_warning(f"{last} lies at or beyond the recording's last frame (knee {knee[T - 1]:.1f} deg "
                          f"and still flexing at frame {T - 1}): cut at the last frame; the trial may end "
                          f"before the deepest landing flexion", path, trial_id, notes)
        check = jump_type_check(knee, fs, seg)
        cut["suggested_jump_type"] = check["suggested"]
        if start is None and check["suggested"] not in (None, opts.jump_type):
            _edge_warning(f"jump type: the knee curve fits a {check['suggested']} jump better than the "
                          f"{opts.jump_type} jump it was cut as (jump_type {opts.jump_type!r}, given or the "
                          f"default): {check['evidence']}; the cut's frames are named for a {opts.jump_type} "
                          f"jump; pass jump_type={check['suggested']!r} if that is what was recorded",
                          path, trial_id, notes)
        start = seg.start if start is None else start
        end = seg.end if end is None else end
    elif opts.segment and start < end:
        # both frames given: the user's choice, but a cut without a flight is said
        curve = bridge_nans(knee_flexion_curve(Y))
        v = start + int(np.argmin(curve[start: end + 1]))
        if start < v < end:
            problem = flight_problem(JumpSegment(start, end, v, opts.jump_type), fs, knees, pelvis)
        else:
            problem = (f"the knee is least flexed at frame {v}, an end of the cut, not in a flight between a "
                       f"flexion and a landing")
        if problem:
            _edge_warning(f"frames {start}-{end} (start_frame, end_frame) hold no jump: {problem}", path,
                          trial_id, notes)
    elif start is None or end is None:
        how = "whole file" if start is None and end is None else "partly given, rest whole file"
        cut["how"] = "whole file" if start is None and end is None else "partly given"
        start = 0 if start is None else start
        end = T - 1 if end is None else end
    if not 0 <= start < end <= T - 1:
        raise TrialImportError(f"start_frame/end_frame {start}-{end} outside the file's frames 0-{T - 1} "
                               f"or not increasing")
    return start, end, how, cut


def _edge_warning(msg: str, path, trial_id, notes: list[str]) -> None:
    notes.append(msg)
    warnings.warn(f"{_where(path, trial_id)}: {msg}", TrialImportWarning, stacklevel=5)


def _fill_gaps(Y, start, end, mirrored_joints, opts, notes, mirrored) -> np.ndarray:
    """Fill missing frames inside [start, end]: short interior gaps by PCHIP, long ones by mirroring."""
    Y = Y.copy()
    T = len(Y)
    own = [j for j in JOINTS if j not in mirrored_joints]
    long_gaps = []
    for j in own:
        c = JOINTS.index(j)
        runs = [(a, b) for a, b in nan_runs(Y[:, c]) if a <= end and b > start]
        short = [(a, b) for a, b in runs if a > 0 and b < T and b - a <= opts.max_gap]
        if short:
            Y[:, c] = fill_gaps(Y[:, c], short)
            for a, b in short:
                notes.append(f"interpolated {j} frames {a}-{b - 1} ({b - a} missing, PCHIP)")
        long_gaps += [(j, a, b) for a, b in runs if (a, b) not in short]
    for j, a, b in long_gaps:
        o = _other_side(j)
        where = ("at the start of the file" if a == 0 else "at the end of the file" if b == T
                 else f"(> max_gap={opts.max_gap})")
        lo, hi = max(a, start), min(b, end + 1)
        src = Y[lo:hi, JOINTS.index(o)]
        if not opts.mirror_missing_side or o in mirrored_joints or not np.all(np.isfinite(src)):
            hint = ("; set mirror_missing_side=True to fill it from " + o
                    if not opts.mirror_missing_side and o not in mirrored_joints else
                    f"; {o} is missing there too")
            raise TrialImportError(f"{j}: {b - a} missing frames {a}-{b - 1} {where} inside the trial "
                                   f"(frames {start}-{end}){hint}")
        Y[lo:hi, JOINTS.index(j)] = src
        notes.append(f"mirrored {j} frames {lo}-{hi - 1} from {o} ({b - a} missing frames {where})")
        mirrored.append({"joint": j, "from": o, "frames": [lo, hi - 1]})
    for j in mirrored_joints:
        # Mirrored columns were copied before their sources' gaps were filled.
        Y[:, JOINTS.index(j)] = Y[:, JOINTS.index(_other_side(j))]
    return Y
