"""Which trials a study's figures and tests use, and how they are grouped.

A study names its populations in plot order and maps each to a developmental
class (the workflow's config ``populations.order`` / ``populations.classes``;
the defaults are `actiondecomp.conventions.POPULATION_CLASS`).  A bundle
records populations by any name; the class is the study's choice, made here at
analysis time (`check_population_classes`; `label_classes`, the one function that
gives a trial its class, which `apply_populations` uses), never by the importer.  These functions apply that choice to a table with one row per trial.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["class_order", "apply_populations", "label_classes", "check_populations", "check_population_classes"]

log = logging.getLogger(__name__)


def check_population_classes(order, classes: dict) -> None:
    """ValueError (one line naming ``populations.classes``) unless every population
    of ``order`` has a developmental class in ``classes``.

    order: the study's populations (config ``populations.order``); classes:
    population -> class name (config ``populations.classes``).
    """
    if not isinstance(classes, dict):
        raise ValueError(f"config populations.classes must map population -> class, got {classes!r}")
    missing = [p for p in dict.fromkeys(order) if not isinstance(classes.get(p), str) or not classes.get(p)]
    if missing:
        example = ", ".join(f"{p}: CLASS" for p in missing[:3])
        raise ValueError(f"config populations.classes: no developmental class for population(s) {missing} "
                         f"(the study's populations: {list(dict.fromkeys(order))}); add each with its "
                         f"class, e.g. populations: {{classes: {{{example}}}}}")


def class_order(classes: dict, order) -> list[str]:
    """Developmental classes in order of their first population in ``order``
    (ValueError naming ``populations.classes`` for a population without one)."""
    check_population_classes(order, classes)
    return list(dict.fromkeys(classes[p] for p in order))


def apply_populations(table: pd.DataFrame, order, classes: dict, where: str = "table") -> pd.DataFrame:
    """Trials of the configured populations, in no particular order, with
    ``dev_class`` taken from the config's mapping (the grouping of the figures
    and tests is the config's, whatever the bundle says).

    table: one row per trial with a ``population`` column.
    order: the populations to keep; classes: population -> developmental class.
    where: names the table in messages.  Trials of other populations are left
    out with a logged warning; ValueError when none is left.
    """
    if "population" not in table.columns:
        raise ValueError(f"{where}: no 'population' column")
    order = list(order)
    check_population_classes(order, classes)
    keep = table["population"].astype(str).isin(order)
    dropped = sorted(set(table.loc[~keep, "population"].astype(str)))
    if dropped:
        log.warning("%s: %d trial(s) of populations %s not in config populations.order are left out",
                    where, int((~keep).sum()), dropped)
    out = table.loc[keep].reset_index(drop=True)
    if out.empty:
        raise ValueError(f"{where}: no trial belongs to the populations {order} of config populations.order")
    return label_classes(out, classes)


def label_classes(table: pd.DataFrame, classes: dict) -> pd.DataFrame:
    """Every row of a per-trial table, with ``dev_class`` the study's class of its
    population (``classes``: population -> class, config ``populations.classes``);
    a population without one keeps the class the table records.  Unlike
    `apply_populations` no row is left out: the decomposition table lists every
    trial of the bundle.  table: one row per trial with a ``population`` column."""
    if "population" not in table.columns:
        raise ValueError("table: no 'population' column")
    out = table.copy()
    given = out["population"].astype(str).map(classes)
    recorded = out["dev_class"] if "dev_class" in out.columns else given
    out["dev_class"] = given.where(given.notna(), recorded)
    return out


def check_populations(order, present: set[str], where: str) -> None:
    """Every population named for the figures and tests must have trials: an empty
    group would silently vanish from a figure or break a test's contrast."""
    empty = [p for p in order if p not in present]
    if empty:
        raise ValueError(f"config populations.order: {empty} have no trials in {where} "
                         f"(populations with trials: {sorted(present)})")
