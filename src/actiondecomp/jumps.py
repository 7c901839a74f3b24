"""Jump types of a study's trials, and the words for what 0 % and 100 % of a trial are.

A trial runs from the first to the last event of its jump type's cut
(`actiondecomp.importer.segment.JUMP_EVENTS`): countermovement jump
countermovement peak -> landing peak, squat jump end of the held squat ->
landing peak, drop jump drop-landing peak -> rebound-landing peak.  The
bundle's trials table carries each trial's ``jump_type`` (the importer writes
it); a table without the column (the simulator's cohort, bundles from older
versions) holds countermovement jumps, the importer's default and the paper's
study.  Reports, figures and notes take their wording from here, so a drop-jump
study is never described as countermovement jumps.
"""

from __future__ import annotations

import pandas as pd

from .importer.segment import JUMP_EVENTS, JUMP_TYPES

__all__ = [ "JUMP_NAMES", "trial_jump_types", "jump_types", "window_text", "axis_text"]

DEFAULT_JUMP_TYPE = "countermovement"
JUMP_NAMES = {"countermovement": "countermovement jump", "squat": "squat jump", "drop": "drop jump"}


def trial_jump_types(trials: pd.DataFrame) -> pd.Series:
    """(N,) jump type of each trial of a trials table (``jump_type``; empty or absent: countermovement).

    Raises ValueError naming an unknown jump type."""
    if "jump_type" not in trials.columns:
        return pd.Series(DEFAULT_JUMP_TYPE, index=trials.index, name="jump_type")
    types = trials["jump_type"].fillna("").astype(str).str.strip().replace("", DEFAULT_JUMP_TYPE)
    bad = sorted(set(types) - set(JUMP_TYPES))
    if bad:
        raise ValueError(f"trials table: unknown jump_type {bad} (expected one of {', '.join(JUMP_TYPES)})")
    return types.rename("jump_type")


def jump_types(trials: pd.DataFrame) -> list[str]:
    """The jump types of a trials table, in order of first appearance."""
    return list(dict.fromkeys(trial_jump_types(trials)))


def _check(types) -> list[str]:
    types = list(dict.fromkeys(types)) or [DEFAULT_JUMP_TYPE]
    bad = [t for t in types if t not in JUMP_EVENTS]
    if bad:
        raise ValueError(f"jump types {bad} are not among {', '.join(JUMP_TYPES)}")
    return types


def window_text(types) -> str:
    """'0 % = first frame, the ...; 100 % = last frame, the ...' for the jump types of a study."""
    types = _check(types)
    if len(types) == 1:
        first, last, _ = JUMP_EVENTS[types[0]]
        return (f"0 % = first frame, the {first}; 100 % = last frame, the {last} "
                f"({JUMP_NAMES[types[0]]}s)")
    firsts = "; ".join(f"{JUMP_NAMES[t]}s: the {JUMP_EVENTS[t][0]}" for t in types)
    lasts = "; ".join(f"{JUMP_NAMES[t]}s: the {JUMP_EVENTS[t][1]}" for t in types)
    return (f"0 % = first frame ({firsts}); 100 % = last frame ({lasts}); the jump types are pooled, so "
            f"the same % is a different event in different trials")


def axis_text(types) -> str:
    """An axis label for % of the trial: '% of jump (0 = drop-landing peak, 100 = rebound-landing peak)'."""
    types = _check(types)
    if len(types) == 1:
        first, last, _ = JUMP_EVENTS[types[0]]
        return f"% of jump (0 = {first}, 100 = {last})"
    return "% of jump (mixed jump types: " + ", ".join(JUMP_NAMES[t] for t in types) + ")"
