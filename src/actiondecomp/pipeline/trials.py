"""Reading trials for a job: a bundle's, checked before any job spends time fitting
them, and per-trial tables grouped as the study groups them."""

from __future__ import annotations

from ..bundle import read_bundle
from ..spatial import check_trial

__all__ = ["check_trials", "read_chunk", "study_rows", "read_study_table"]


def study_rows(table, populations: dict, where):
    """The rows of a per-trial table (a decomposition or sweep table, a bundle's
    trials) that the study analyses, with their class: the trials of
    ``populations["order"]``, ``dev_class`` from ``populations["classes"]``
    (`actiondecomp.populations.apply_populations`, whose `label_classes` is the one
    place the study's class is given to a trial; the import records none). populations: the workflow's
    `StudyConfig.populations`; where: names the table in messages."""
    from ..populations import apply_populations

    return apply_populations(table, populations["order"], populations["classes"], where=str(where))


def read_study_table(path, populations: dict):
    """`study_rows` of the table at ``path`` (read by `actiondecomp.pipeline.read_table`)."""
    from .io import read_table

    return study_rows(read_table(path), populations, path)


def check_trials(bundle, n_components: int, n_gaussians: int, where) -> None:
    """Raise ValueError 'BUNDLE: trial ID: PROBLEM' for the first trial the
    decomposition cannot take (too short for N, NaN), before any fitting."""
    for tid, Y in zip(bundle.trials["trial_id"], bundle.angles):
        check_trial(Y, n_components, n_gaussians, where=f"{where}: trial {tid}")


def read_chunk(path, rows, n_components: int, n_gaussians: int):
    """Trials [start, stop) of the bundle at ``path`` (rows = (start, stop)), checked for
    a k-component, N-Gaussian decomposition; ValueError if the bundle has fewer."""
    start, stop = rows
    bundle = read_bundle(path, rows=slice(start, stop))
    if len(bundle) != stop - start:
        raise ValueError(f"{path}: rows {start}-{stop} requested but the bundle has "
                         f"{start + len(bundle)} trials (was it changed after the workflow was parsed?)")
    check_trials(bundle, n_components, n_gaussians, path)
    return bundle
