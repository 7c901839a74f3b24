"""Between-class tests that respect the trials-within-participants structure.

`compare_classes` runs, for each parameter (a column of the decomposition
table) and developmental class as the factor, these tests (column ``test``):

``mixedlm_wald``
    Linear mixed model  y_tr = mu_class(r) + u_r + e_tr  (u_r ~ N(0, s_u^2) a
    random intercept per participant r, e ~ N(0, s_e^2)), statsmodels MixedLM fit
    by REML.  Omnibus: Wald F test of the K-1 class coefficients, referred to
    F(K-1, R-K) with R participants (the between-participant, "containment"
    denominator df, because class varies only between participants: with
    balanced trials this is exactly the one-way ANOVA of participant means).
    Contrasts: Wald t of mu_a - mu_b on t(R-K), Holm-adjusted over the pairs;
    ``effect`` = mu_a - mu_b with its t-based 95% CI.
    Why Wald-F rather than the likelihood-ratio test: the LRT needs ML fits, and
    ML underestimates s_u^2 by roughly a factor (R-K)/R; with R = 37 the chi-square
    LRT rejects ~6.4 % at a nominal 5 % even in the ideal balanced case (it is a
    monotone function of that same F, cut at the chi2(2) quantile), and its error grows as R
    shrinks.  REML + F(K-1, R-K) is exact in the balanced case.
``mixedlm_lrt``
    The likelihood-ratio test of the same model against the intercept-only one,
    both fit by ML (REML likelihoods of models with different fixed effects are not
    comparable), with a permutation p: participants' class labels are permuted
    ``lrt_permutations`` times and LR recomputed (`mixed_model_tests.lrt_rows`),
    so its level is exact under exchangeable participants.
``naive_lrt_chi2``
    The same LR on chi2(K-1), the asymptotic reference: liberal with a few dozen
    participants (FPR 0.075-0.080 at alpha 0.05 over simulated null cohorts of the
    paper's design), reported, labelled naive, to show that drift.
``kruskal_wallis_participants`` / ``mann_whitney_participants``
    Rank tests on participant means (one value per participant).  Omnibus effect:
    epsilon^2 = H / (R - 1); pairwise effect: rank-biserial correlation
    2 U_a / (n_a n_b) - 1 (> 0 when class a tends to be larger).  Holm over pairs.
``bootstrap_participants``
    Effect = difference of class means of participant means (units of the
    parameter), 95 % percentile CI from n_boot resamples of participants with
    replacement within each class (trials are never resampled on their own).
    Seeded by (seed, parameter name), so a parameter's CI does not depend on
    which other parameters are tested.  No p-value.
``naive_anova_trials`` / ``naive_t_trials``
    One-way ANOVA (statsmodels OLS F test) and pairwise t tests on trials, treating
    every trial as an independent observation as the paper implicitly does.
    Effects: eta^2, and differences of trial means with t CIs.  Shown for
    contrast only: with participant effects its error rate is far above alpha.

Every test runs on each subset of trials (column ``subset``, `subsets`):
``all`` and ``unambiguous`` (ST-i fits with ``ambiguity_i >= 1.01``).  A subset
or a whole comparison that cannot run gives one ``not_run`` row per parameter
whose ``note`` says why: a table without the ambiguity column (unambiguous
subset), no usable trial, or fewer than two developmental classes (then no
class test runs at all).  Pairs with a class of fewer than three participants
keep their tests but get no participant-bootstrap CI (`bootstrap`).

Output columns `TEST_COLUMNS`.  ``df`` is text: "q, d" for F, "d" for t, "q" for
chi-square, "" where not applicable.  ``p_adjusted`` is Holm over the pairwise
contrasts of one (subset, parameter, test); for omnibus rows it equals ``p``.
`compare_classes` returns a `results.ClassComparison`: the table and what the
markdown report needs beyond its rows (``mixedlm`` {subset: {parameter: REML
variance components, boundary flag, warnings}}, ``design`` (participants and
trials per class, all and unambiguous, per component), ``warnings`` (lines
starting "Warning"), ``not_run`` {subset: reason} and the ``settings``).

`compare_classes` composes one function per job, each usable on its own:
`design.class_design` (usable trials, participant means, design matrix),
`mixed_model_tests.wald_rows` / ``lrt_rows``, `rank_tests.rank_test_rows`,
`bootstrap.bootstrap_rows`, `naive_tests.naive_trial_rows`; the fit itself is
`mixedlm.fit_random_intercept`, the rows and Holm adjustment are in `results`,
and `report.tests_markdown` renders the table.
"""

from __future__ import annotations

import zlib
from collections.abc import Sequence

import numpy as np
import pandas as pd

from .reliability import LOW_ICC, parameter_icc
from ..gaussians.fit import AMBIGUOUS
from ..conventions import DEV_CLASSES
from .bootstrap import bootstrap_rows
from .design import class_design
from .mixed_model_tests import lrt_rows, wald_rows
from .mixedlm import BOUNDARY_RATIO, RATIO_FLOOR, RandomInterceptFit, fit_random_intercept
from .naive_tests import naive_trial_rows
from .rank_tests import rank_test_rows
from .report import tests_markdown
from .results import TEST_COLUMNS, ClassComparison, holm, result_row
from .subsets import (
    MIN_PARTICIPANTS,
    SUBSETS,
    ambiguity_column,
    check_subset,
    exclusion_counts,
    parameter_component,
    subset_trials,
)

__all__ = [
    "ClassComparison",
    "TEST_COLUMNS",
    "jump_type_warnings",
    "RandomInterceptFit",
    "compare_classes",
    "design_warnings",
    "fit_random_intercept",
    "holm",
    "one_class_message",
    "tests_markdown",
]


def one_class_message(classes: Sequence[str], present: Sequence[str]) -> str:
    """Why no class comparison runs when fewer than two classes have trials."""
    if len(classes) < 2:
        what = f"one developmental class ({', '.join(classes)}) in config populations.classes"
    else:
        what = (f"trials of {'only one' if present else 'no'} developmental class "
                f"({', '.join(present) or 'none'} of {', '.join(classes)})")
    return f"not run: {what}; comparing classes needs at least two"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def design_warnings(counts: pd.DataFrame, component: int = 1, threshold: float = AMBIGUOUS,
                    minimum: int = MIN_PARTICIPANTS) -> list[str]:
    """Lines starting "Warning" for the classes of a `subsets.exclusion_counts` table that are too small.

    A class with fewer than ``minimum`` participants gets no participant-bootstrap
    CI and is left out of the leave-one-participant-out discrimination; with none,
    its contrasts cannot be estimated.  The same for the unambiguous subset when
    the table has its columns.
    """
    lines = []
    records = counts.to_dict("records")
    for r in records:
        n = int(r["n_participants"])
        if n == 0:
            lines.append(f"Warning: {r['class']} has no trials: its contrasts cannot be estimated.")
        elif n < minimum:
            lines.append(f"Warning: {r['class']} has {_plural(n, 'participant')} (fewer than {minimum}): "
                         f"its participant-bootstrap CIs are not computed and it is left out of the "
                         f"leave-one-participant-out discrimination; its class mean rests on "
                         f"{'that one participant' if n == 1 else 'those ' + str(n)} alone.")
    if "n_participants_unambiguous" in counts.columns:
        column = ambiguity_column(component)
        for r in records:
            n, kept = int(r["n_participants"]), int(r["n_participants_unambiguous"])
            if n >= minimum and kept < minimum:
                lines.append(f"Warning: unambiguous ST-{component} fits ({column} >= {threshold:g}): {r['class']} "
                             f"keeps {kept} of {_plural(n, 'participant')} (fewer than {minimum}): "
                             f"in that subset its participant-bootstrap CIs are not computed"
                             + (" and its contrasts cannot be estimated." if kept == 0 else
                                f" and its class mean rests on {_plural(kept, 'participant')}."))
    return lines


def jump_type_warnings(table: pd.DataFrame, classes: Sequence[str]) -> list[str]:
    """Lines starting "Warning" for each class whose trials were cut as different jump
    types (``jump_type``: drop, countermovement, squat): each type is cut on its own
    events (a drop from the landing peak, a countermovement from the start of the dip)
    and then time-normalised, so pooled in a class they mix phases; a difference between
    classes may be a difference of their jump types.  No line without a ``jump_type``
    column (simulated trials are countermovement jumps); an empty cell counts as
    countermovement, the importer's default."""
    if "jump_type" not in table.columns:
        return []
    sub = table[table["dev_class"].isin(list(classes))]
    types = sub["jump_type"].astype(str).replace({"": "countermovement", "nan": "countermovement"})
    out = []
    for c in classes:
        counts = types[sub["dev_class"] == c].value_counts(sort=False)
        if len(counts) > 1:
            mix = ", ".join(f"{_plural(int(n), t + ' trial')}" for t, n in sorted(counts.items()))
            out.append(f"Warning: class {c} pools trials cut as different jump types ({mix}): each type is "
                       f"cut on its own events and then time-normalised, so its curves and ST parameters mix "
                       f"phases; compare classes within one jump type (config populations, or the manifest's "
                       f"jump_type column).")
    return out


def repeat_warnings(table: pd.DataFrame, classes: Sequence[str], minimum: int = MIN_PARTICIPANTS) -> list[str]:
    """Lines starting "Warning" when the trials per participant cannot separate
    participant from residual variance.

    table: one row per trial (``participant``, ``dev_class``); only trials of
    ``classes`` count.  One trial per participant: the split is not estimable
    and the tests rest on class means of participant means.  Fewer than
    ``minimum`` participants with repeated trials: the split rests on them.
    """
    sub = table[table["dev_class"].isin(list(classes))]
    if sub.empty:
        return []
    per = sub.groupby(sub["participant"].astype(str)).size()
    repeated = int((per > 1).sum())
    if repeated == 0:
        return [f"Warning: one trial per participant ({_plural(len(per), 'participant')}, "
                f"{_plural(int(per.sum()), 'trial')}): participant and residual variance are not separable, "
                f"so no variance split is reported; what can be estimated is the class means of the "
                f"participants' values and their differences (the mixed model's Wald F is then the one-way "
                f"ANOVA of participants, and the naive trial rows equal the participant-level tests); the "
                f"trial-to-trial variability within a participant is not estimated."]
    if repeated < minimum:
        return [f"Warning: only {_plural(repeated, 'participant')} of {len(per)} "
                f"{'has' if repeated == 1 else 'have'} more than one trial: the split of participant and "
                f"residual variance rests on {'that participant' if repeated == 1 else 'them'} alone."]
    return []


def _fill_empty_notes(rows: list[dict]) -> None:
    """A row without any number gets a note saying so (no row is left blank without a reason)."""
    for r in rows:
        if r["note"]:
            continue
        if not any(np.isfinite(r[k]) for k in ("statistic", "p", "effect")):
            r["note"] = (f"not computed: {r['test']} gave no value for this design "
                         f"({r['n_participants']} participants, {r['n_trials']} trials)")


def _stream(seed: int, *names: str) -> list[int]:
    return [int(seed), *(zlib.crc32(n.encode()) for n in names)]


def _mark_absent_pairs(rows: list[dict], design) -> None:
    """Note on every row of a pair one of whose classes has no trials in this design."""
    present = {design.classes[int(c)] for c in design.present}
    for r in rows:
        if r["contrast"] != "omnibus" and not r["note"]:
            absent = [c for c in r["contrast"].split(" vs ") if c not in present]
            if absent:
                r["note"] = f"no trials of {', '.join(absent)}"


def _parameter_rows(design, subset, n_boot, seed, lrt, lrt_permutations):
    """Every test's rows for one (subset, parameter) design, and the REML fit summary."""
    rows, info = wald_rows(design)
    if lrt:
        rows.extend(lrt_rows(design, lrt_permutations, _stream(seed, "lrt", subset, design.parameter)))
    rows.extend(rank_test_rows(design))
    if n_boot > 0:
        stream = design.parameter if subset == "all" else f"{design.parameter}|{subset}"
        rows.extend(bootstrap_rows(design, n_boot, seed, stream=stream))
    rows.extend(naive_trial_rows(design))
    _mark_absent_pairs(rows, design)
    _fill_empty_notes(rows)
    for r in rows:
        r["subset"] = subset
    return rows, info


def compare_classes(
    table: pd.DataFrame,
    parameters: Sequence[str] = ("c_1_2", "c_1_6"),
    classes: Sequence[str] = DEV_CLASSES,
    n_boot: int = 2000,
    seed: int = 0,
    lrt: bool = True,
    *,
    subsets: Sequence[str] = SUBSETS,
    ambiguity_threshold: float = AMBIGUOUS,
    lrt_permutations: int = 999,
) -> ClassComparison:
    """All tests of the module doc for each subset and parameter, as one tidy table.

    table: decomposition table (needs ``participant``, ``dev_class`` and the
    parameter columns, and ``ambiguity_i`` for the unambiguous subset of
    component i; trials whose class is not in ``classes`` or whose value is NaN
    are left out).  classes: factor levels, the first is the mixed model's
    reference; one class (or trials of only one) gives ``not_run`` rows.
    n_boot: participant-bootstrap resamples (0 skips the bootstrap rows, which is
    what calibration does).  lrt: also run the likelihood-ratio test, with
    ``lrt_permutations`` relabellings.  subsets: which of `subsets.SUBSETS`;
    ambiguity_threshold: the unambiguous subset's ``ambiguity_i >=`` cut.
    Returns a `ClassComparison` whose table has `TEST_COLUMNS`, in subset then parameter order; per
    (subset, parameter) 1 + 3 mixedlm_wald, 1 mixedlm_lrt, 1 naive_lrt_chi2,
    1 + 3 rank, 3 bootstrap, 1 + 3 naive rows, or one ``not_run`` row.
    Contrasts name pairs "a vs b" in ``classes`` order; effects are a - b.
    """
    classes = list(classes)
    if not classes or len(set(classes)) != len(classes):
        raise ValueError(f"classes must be distinct names, at least one, not {classes}")
    subsets = [check_subset(s) for s in subsets]
    missing = [p for p in parameters if p not in table.columns]
    if missing:
        raise KeyError(f"parameters not in table: {missing}")
    components = list(dict.fromkeys(parameter_component(p) for p in parameters))
    present = [c for c in classes if (table["dev_class"] == c).any()]
    counts = {comp: exclusion_counts(table, classes, comp, ambiguity_threshold) for comp in components}
    rows: list[dict] = []
    reliability: dict = {}
    info: dict[str, dict] = {}
    not_run: dict[str, str] = {}
    warnings: list[str] = []
    if len(present) < 2:
        reason = one_class_message(classes, present)
        not_run = {subset: reason for subset in subsets}
        rows = [result_row(p, "not_run", "", note=reason, subset=subset) for subset in subsets for p in parameters]
    else:
        for comp in components:
            warnings += [w for w in design_warnings(counts[comp], comp, ambiguity_threshold) if w not in warnings]
        warnings += [w for w in repeat_warnings(table, classes) if w not in warnings]
        warnings += [w for w in jump_type_warnings(table, classes) if w not in warnings]
        in_classes = table[table["dev_class"].isin(classes)]
        reliability = parameter_icc(in_classes, parameters).set_index("parameter")["icc"].to_dict() \
            if "participant" in table.columns else {}
        warnings += [f"Warning: {p}: ICC(1) {v:.2f} across participants (< {LOW_ICC:g}): mostly within-participant "
                     f"variation; a class difference in it needs many participants to show"
                     for p, v in reliability.items() if np.isfinite(v) and v < LOW_ICC]
        for subset in subsets:
            info[subset] = {}
            for parameter in parameters:
                comp = parameter_component(parameter)
                sub, reason = subset_trials(table, subset, comp, ambiguity_threshold)
                usable = None if sub is None else (sub["dev_class"].isin(classes)
                                                   & np.isfinite(sub[parameter].to_numpy(float)))
                if sub is None or not usable.any():
                    reason = reason or f"not run: no usable trials of {parameter} in this subset"
                    not_run.setdefault(subset, reason)
                    rows.append(result_row(parameter, "not_run", "", note=reason, subset=subset))
                    continue
                design = class_design(sub, parameter, classes)
                block, info[subset][parameter] = _parameter_rows(design, subset, n_boot, seed, lrt,
                                                                 lrt_permutations)
                rows.extend(block)
    return ClassComparison(
        table=pd.DataFrame(rows, columns=list(TEST_COLUMNS)), classes=classes,
        design={comp: c.to_dict("records") for comp, c in counts.items()}, mixedlm=info, warnings=warnings,
        not_run=not_run, reliability=reliability,
        settings=dict(ambiguity_threshold=float(ambiguity_threshold), lrt=bool(lrt),
                      lrt_permutations=int(lrt_permutations), n_boot=int(n_boot), subsets=subsets,
                      min_participants=MIN_PARTICIPANTS),
    )
