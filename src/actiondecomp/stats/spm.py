"""Statistical parametric mapping (SPM) of joint-angle curves between developmental classes.

The paper compares classes on two weights of the ST-1 representation; a
biomechanist compares the whole time-normalised curves and asks *where* in the
jump they differ.  SPM tests every point of the curve at once and controls the
family-wise error over the curve with random field theory (RFT): the critical
threshold u* is the height a smooth random field of the measured smoothness
exceeds anywhere with probability alpha, and each suprathreshold cluster gets
the RFT probability of a cluster that long above u* (Friston et al. 1994,
NeuroImage 1:210-220; for 1D fields Pataky 2012, Comput Methods Biomech Biomed
Engin 15:295-301, the spm1d package, and Pataky et al. 2015, J Biomech
48:1277-1285).  The computation is `spm1d` 0.4.55 (`spm1d.stats.anova1`,
`spm1d.stats.ttest2` and their ``inference``; equal variances, two-tailed t,
clusters interpolated to the threshold crossings).

What is compared
    The variables ``SPM_VARIABLES``: the six joint angles (degrees) and z_1, the
    trial's SB-1 projection ``spatial_basis(Y).scores[:, 0]`` under the
    decomposition's preprocessing (with the default ``sb1_peak`` scaling
    unit-peak and dimensionless).  Every trial is time-normalised to
    ``n_points`` equally spaced points from its first frame (0 %, the first
    event of its jump type's cut, e.g. the countermovement peak or the
    drop-landing peak: `actiondecomp.jumps`) to its last (100 %, the landing or
    rebound-landing peak) by linear
    interpolation.  Trials are nested in participants, so the unit of analysis
    is the participant: **one curve per participant, the mean of their trials**
    (a participant with 20 trials weighs as much as one with 2).

The tests, per variable
    ``omnibus``: one-way ANOVA SPM{F} over the developmental classes at alpha.
    ``a vs b``: two-sample SPM{t} (a - b, two-tailed) for every pair of classes,
    at the pairwise level of `posthoc_alpha`: Sidak 1 - (1 - alpha)^(1/m) over
    the m pairs (default) or Bonferroni alpha / m, so the pairs together keep
    the family-wise error at alpha.  The pairs are reported whatever the
    omnibus says.  Variables are tested separately: the error is controlled
    over each curve, not over the seven curves together (a reader who wants one
    decision over all of them applies Sidak to ``p_max`` of `SPM_TEST_COLUMNS`).

Design checks (`check_spm_design`)
    A class with fewer than ``min_participants`` (3) participants is named in a
    line starting "Warning"; one with fewer than 2 cannot enter (its curves
    give no variance, spm1d refuses it) and is left out with a warning; fewer
    than two classes left means the SPM is not run, and ``SPMResult.status``
    says why (the tables are then empty but still well formed).

Points without variance
    A point where all participants of a class share one value carries no test
    (z_1 under ``sb1_peak`` scaling is exactly 1 at the first frame of a trial
    whose SB-1 peaks there).  Such points at the ends of the curve are left out
    of the field (the test's ``note`` gives the stretch tested); inside it they
    stop that test.

Calibration (simulated cohorts of the paper's design; docs/benchmarks.md, "SPM
power"): per-curve false-positive rate of the omnibus SPM{F} at
alpha = 0.05 over 1,000 null cohorts 0.022-0.054 (0.026 for "any of the seven
curves" with Sidak over the curves), power over 400 cohorts with the planted
effects hip 0.36, knee 0.79-0.81, ankle 0.42-0.46, z_1 0.90.

Reading `SPMResult`
    ``tests`` (`SPM_TEST_COLUMNS`): one row per (variable, contrast) with the
    threshold, smoothness and the RFT p-value of the field's maximum;
    ``clusters`` (`CLUSTER_COLUMNS`): one row per suprathreshold cluster, start
    and end in % of the jump; ``statistic`` (`STATISTIC_COLUMNS`): the SPM
    curves; ``curves`` (`CURVE_COLUMNS`): class mean and SD of the participant
    curves.  `actiondecomp.stats.spm_plot.plot_spm` draws them,
    `actiondecomp.stats.spm_report.spm_markdown` summarises them.
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..conventions import JOINTS
from ..preprocessing import Preprocessing, time_normalise
from ..spatial import spatial_basis
from .subsets import MIN_PARTICIPANTS

__all__ = [
    "CLUSTER_COLUMNS",
    "CURVE_COLUMNS",
    "MIN_PARTICIPANTS",
    "SPM_TEST_COLUMNS",
    "SPM_VARIABLES",
    "STATISTIC_COLUMNS",
    "ParticipantCurves",
    "SPMResult",
    "participant_curves",
    "posthoc_alpha",
    "spm_analysis",
    "spm_class_tests",
    "time_normalise",
    "trial_curves",
]

Z1 = "z_1"
"""Name of the SB-1 projection among the variables."""

SPM_VARIABLES: tuple[str, ...] = (*JOINTS, Z1)
"""The curves SPM compares: the six joint angles (degrees) and z_1."""

CORRECTIONS = ("sidak", "bonferroni")
"""Corrections of the pairwise level over the class pairs."""

SPM_TEST_COLUMNS = (
    "joint", "contrast", "statistic", "df1", "df2", "fwhm", "resels", "threshold", "alpha",
    "reject", "n_clusters", "p_max", "n_participants", "note",
)
"""One row per test.  joint: a variable of SPM_VARIABLES; contrast "omnibus" or
"a vs b"; statistic "F" or "t"; df1, df2 its degrees of freedom; fwhm the
estimated smoothness (% of the jump); resels (n_points - 1) / fwhm in nodes;
threshold the critical F* or t* (two-tailed: +-t*); alpha the level it was set
at; reject whether the field crosses it; p_max the RFT p-value of the field's
maximum (two-tailed for t), the family-wise p over the curve; note why a test
did not run (empty otherwise)."""

CLUSTER_COLUMNS = (
    "joint", "contrast", "statistic", "cluster", "start", "end", "peak_at", "peak", "threshold",
    "p", "p_family", "alpha", "direction",
)
"""One row per suprathreshold cluster.  start, end, peak_at: % of the jump (0 =
first frame, 100 = last frame; the events they are depend on the jump type,
`actiondecomp.jumps.window_text`),
interpolated to the threshold crossings; peak: the statistic's extreme in the
cluster (t signed); threshold: the critical value; p: RFT cluster p-value at
that threshold; p_family: p corrected over the class pairs (Sidak 1 - (1 - p)^m
or Bonferroni min(1, m p); the omnibus: p), to compare with the family alpha;
alpha: the level of the test's threshold; direction: "a > b" or "a < b" for t,
"" for F."""

STATISTIC_COLUMNS = ("joint", "contrast", "statistic", "percent", "value", "threshold", "alpha")
"""The SPM curves: one row per (test, point); percent of the jump."""

CURVE_COLUMNS = ("joint", "dev_class", "percent", "mean", "sd", "n_participants", "n_trials")
"""Class mean and sample SD (ddof = 1; NaN for one participant) of the
participant curves, per point; joints in degrees, z_1 as preprocessed."""


# ------------------------------------------------------------------ curves

def _check_variables(variables) -> tuple[str, ...]:
    variables = tuple(variables)
    unknown = [v for v in variables if v not in SPM_VARIABLES]
    if not variables or unknown or len(set(variables)) != len(variables):
        raise ValueError(f"variables must be distinct names from {list(SPM_VARIABLES)}, got {list(variables)}")
    return variables


def trial_curves(angles: Sequence[np.ndarray], n_points: int = 101, variables: Sequence[str] = SPM_VARIABLES,
                 preprocessing: Preprocessing | None = None) -> np.ndarray:
    """Time-normalised curves of every trial.

    Parameters
    ----------
    angles : list of arrays (T_i, 6)
        Trials in degrees, columns in `actiondecomp.conventions.JOINTS` order.
    n_points : int
        Points per curve (`time_normalise`).
    variables : sequence of str
        Names from `SPM_VARIABLES`; z_1 is computed on the trial's own frames
        (``spatial_basis(Y, 1, preprocessing).scores[:, 0]``) and then normalised.
    preprocessing : Preprocessing, optional
        Of z_1 (default: the decomposition's defaults).

    Returns
    -------
    ndarray (n_trials, n_points, len(variables))
    """
    variables = _check_variables(variables)
    out = np.empty((len(angles), int(n_points), len(variables)))
    for i, Y in enumerate(angles):
        Y = np.asarray(Y, dtype=float)
        if Y.ndim != 2 or Y.shape[1] != len(JOINTS) or not np.all(np.isfinite(Y)):
            raise ValueError(f"angles[{i}]: expected a finite (T, {len(JOINTS)}) trial, got shape {Y.shape}")
        series = []
        for v in variables:
            if v == Z1:
                series.append(spatial_basis(Y, 1, preprocessing).scores[:, 0])
            else:
                series.append(Y[:, JOINTS.index(v)])
        out[i] = time_normalise(np.column_stack(series), n_points)
    return out


@dataclass(frozen=True)
class ParticipantCurves:
    """One time-normalised curve per participant and variable.

    Attributes
    ----------
    curves : ndarray (R, n_points, V)
        Mean over each participant's trials of their normalised curves.
    participants : ndarray (R,) of str
        Sorted participant ids.
    classes : ndarray (R,) of str
        Developmental class of each participant.
    n_trials : ndarray (R,) of int
        Trials averaged per participant.
    variables : tuple of str
        The V variables, names from `SPM_VARIABLES`.
    """

    curves: np.ndarray
    participants: np.ndarray
    classes: np.ndarray
    n_trials: np.ndarray
    variables: tuple[str, ...]

    @property
    def n_points(self) -> int:
        return int(self.curves.shape[1])

    @property
    def percent(self) -> np.ndarray:
        """(n_points,) the points' positions, % of the jump."""
        return np.linspace(0.0, 100.0, self.n_points)

    def of_class(self, cls: str, variable: str) -> np.ndarray:
        """(R_cls, n_points) the participant curves of one class and variable."""
        return self.curves[self.classes == cls, :, self.variables.index(variable)]


def participant_curves(trials: pd.DataFrame, angles: Sequence[np.ndarray], n_points: int = 101,
                       variables: Sequence[str] = SPM_VARIABLES,
                       preprocessing: Preprocessing | None = None,
                       class_column: str = "dev_class") -> ParticipantCurves:
    """Average the normalised curves of each participant's trials.

    Parameters
    ----------
    trials : DataFrame
        One row per trial, in ``angles`` order, with ``participant`` and
        ``class_column``.
    angles : list of arrays (T_i, 6), degrees
    n_points, variables, preprocessing : as in `trial_curves`.
    class_column : str
        The column holding the class (default ``dev_class``).

    Returns
    -------
    ParticipantCurves
        Participants sorted by id.  ValueError if a participant's trials are in
        two classes, if the rows and trials disagree, or if there is no trial.
    """
    for col in ("participant", class_column):
        if col not in trials.columns:
            raise ValueError(f"trials: no {col!r} column")
    if len(trials) != len(angles):
        raise ValueError(f"trials has {len(trials)} rows but angles holds {len(angles)} trials")
    if len(trials) == 0:
        raise ValueError("trials: no trial to compare")
    curves = trial_curves(angles, n_points, variables, preprocessing)
    participants = trials["participant"].astype(str).to_numpy()
    classes = trials[class_column].astype(str).to_numpy()
    ids, inverse = np.unique(participants, return_inverse=True)
    R = len(ids)
    n_trials = np.bincount(inverse, minlength=R)
    sums = np.zeros((R, *curves.shape[1:]))
    np.add.at(sums, inverse, curves)
    part_class = np.empty(R, dtype=object)
    for r in range(R):
        cls = np.unique(classes[inverse == r])
        if len(cls) > 1:
            raise ValueError(f"participant {ids[r]!r} has trials in more than one class: {list(cls)}")
        part_class[r] = cls[0]
    return ParticipantCurves(sums / n_trials[:, None, None], ids.astype(str), part_class.astype(str),
                             n_trials, _check_variables(variables))


def class_curves_table(pc: ParticipantCurves, class_order: Sequence[str]) -> pd.DataFrame:
    """`CURVE_COLUMNS`: mean and SD over the participant curves of every class in
    ``class_order`` that has participants, per variable and point."""
    frames = []
    pct = pc.percent
    for v in pc.variables:
        for cls in class_order:
            sel = pc.classes == cls
            if not sel.any():
                continue
            y = pc.of_class(cls, v)
            sd = y.std(axis=0, ddof=1) if len(y) > 1 else np.full(pc.n_points, np.nan)
            frames.append(pd.DataFrame({
                "joint": v, "dev_class": cls, "percent": pct, "mean": y.mean(axis=0), "sd": sd,
                "n_participants": int(sel.sum()), "n_trials": int(pc.n_trials[sel].sum()),
            }))
    if not frames:
        return pd.DataFrame(columns=list(CURVE_COLUMNS))
    return pd.concat(frames, ignore_index=True)[list(CURVE_COLUMNS)]


# ------------------------------------------------------------------ design

def posthoc_alpha(alpha: float, n_pairs: int, correction: str = "sidak") -> float:
    """Level of each of ``n_pairs`` pairwise tests that keeps their family-wise
    error at ``alpha``: Sidak 1 - (1 - alpha)^(1/m), Bonferroni alpha / m."""
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must be in (0, 1), got {alpha!r}")
    if correction not in CORRECTIONS:
        raise ValueError(f"correction must be one of {CORRECTIONS}, got {correction!r}")
    m = max(int(n_pairs), 1)
    return 1.0 - (1.0 - alpha) ** (1.0 / m) if correction == "sidak" else alpha / m


def _family_p(p: float, n_pairs: int, correction: str) -> float:
    m = max(int(n_pairs), 1)
    if correction == "sidak":
        return float(1.0 - (1.0 - p) ** m)
    return float(min(1.0, m * p))


def check_spm_design(classes: np.ndarray, class_order: Sequence[str],
                     min_participants: int = MIN_PARTICIPANTS) -> tuple[list[str], list[str], str]:
    """Which classes enter the SPM, the warnings, and why it cannot run.

    classes: (R,) class of each participant; class_order: the classes compared.
    Returns (used, warnings, status): used the classes of ``class_order`` with
    at least 2 participants, in that order; warnings lines starting "Warning"
    (a class with fewer than ``min_participants`` participants, a class left
    out); status "" when the SPM can run, else the reason it is not run.
    """
    counts = {c: int(np.sum(np.asarray(classes) == c)) for c in class_order}
    lines, used = [], []
    for cls, n in counts.items():
        if n == 0:
            lines.append(f"Warning: class {cls} has no participants; it is not compared.")
            continue
        if n < min_participants:
            lines.append(f"Warning: class {cls} has {n} participant{'s' if n != 1 else ''} "
                            f"(fewer than {min_participants}): its mean curve and SD rest on very few "
                            "people, and contrasts with it have little power.")
        if n < 2:
            lines.append(f"Warning: class {cls} is left out of the SPM: one participant gives no "
                            "between-participant variance.")
            continue
        used.append(cls)
    status = ""
    if len(used) < 2:
        have = ", ".join(f"{c} ({n})" for c, n in counts.items()) or "none"
        status = ("not run: SPM compares developmental classes and needs at least two with 2 or more "
                  f"participants; participants per class: {have}")
    return used, lines, status


# ------------------------------------------------------------------ tests

@dataclass
class SPMResult:
    """The SPM of one study (module doc).

    tests, clusters, statistic, curves: tidy tables (`SPM_TEST_COLUMNS`,
    `CLUSTER_COLUMNS`, `STATISTIC_COLUMNS`, `CURVE_COLUMNS`); classes: the
    classes compared, in order; counts: participants and trials per class of
    ``class_order``; warnings: lines starting "Warning"; status: "" if the SPM
    ran, else why not; alpha, alpha_posthoc, correction, n_pairs, n_points:
    the settings.
    """

    tests: pd.DataFrame
    clusters: pd.DataFrame
    statistic: pd.DataFrame
    curves: pd.DataFrame
    classes: list[str]
    counts: pd.DataFrame
    warnings: list[str] = field(default_factory=list)
    status: str = ""
    alpha: float = 0.05
    alpha_posthoc: float = 0.05
    correction: str = "sidak"
    n_pairs: int = 0
    n_points: int = 101

    @property
    def ran(self) -> bool:
        return not self.status


def _rft_p_max(spm, two_tailed: bool) -> float:
    """RFT probability that the field's maximum (|t| for two-tailed t) is exceeded."""
    from spm1d import rft1d

    z = np.asarray(spm.z, float)
    Q = int(z.size)
    if spm.STAT == "F":
        p = rft1d.f.sf_resels(float(z.max()), spm.df, spm.resels, withBonf=True, nNodes=Q)
    else:
        u = float(np.abs(z).max()) if two_tailed else float(z.max())
        p = rft1d.t.sf_resels(u, spm.df[1], spm.resels, withBonf=True, nNodes=Q)
        p = 2.0 * p if two_tailed else p
    return float(min(1.0, max(0.0, np.asarray(p, float).item())))


def _support(groups: list[np.ndarray]) -> tuple[int, int] | None:
    """First and last point (inclusive) of the stretch where every class has
    between-participant variance, or None if a point inside it has none (or
    none has any).

    A point where all participants of a class take the same value carries no
    test (spm1d refuses it): z_1 under ``sb1_peak`` scaling is 1 at the first
    frame of every trial whose SB-1 peaks at the countermovement bottom, so
    such points at the ends of the curve are left out of the field; inside it
    they stop the test.
    """
    sd = np.stack([g.std(axis=0) for g in groups])
    live = (sd > 1e-8 * max(float(sd.max()), 1e-300)).all(axis=0)
    if not live.any():
        return None
    first, last = int(np.argmax(live)), int(len(live) - 1 - np.argmax(live[::-1]))
    if last - first < 2 or not live[first:last + 1].all():
        return None
    return first, last


def _one_test(variable, contrast, groups, alpha, two_tailed, pair_info, pct):
    """(test row, cluster rows, statistic frame) of one SPM; groups (n_g, Q) each."""
    import spm1d

    n = int(sum(len(g) for g in groups))
    stat = "t" if two_tailed else "F"
    row = dict.fromkeys(SPM_TEST_COLUMNS, np.nan)
    row.update(joint=variable, contrast=contrast, statistic=stat, alpha=alpha, reject=False,
               n_clusters=0, n_participants=n, note="")
    support = _support(groups)
    if support is None:
        row["note"] = "not run: a class without between-participant variance at some point inside the curve"
        return row, [], None
    first, last = support
    if (first, last) != (0, len(pct) - 1):
        row["note"] = (f"field {pct[first]:.0f}-{pct[last]:.0f} % of the jump: a class has no "
                       "between-participant variance at the points outside")
    groups = [g[:, first:last + 1] for g in groups]
    try:
        if two_tailed:
            spm = spm1d.stats.ttest2(groups[0], groups[1], equal_var=True)
            spmi = spm.inference(alpha, two_tailed=True, interp=True)
        else:
            Y = np.concatenate(groups)
            A = np.concatenate([np.full(len(g), k) for k, g in enumerate(groups)])
            with warnings.catch_warnings():
                # with two classes spm1d notes that F = t^2: the omnibus is then the pair's test
                warnings.filterwarnings("ignore", message="(?s).*ANOVA with two levels", category=UserWarning)
                spm = spm1d.stats.anova1(Y, A, equal_var=True)
            spmi = spm.inference(alpha)
    except Exception as exc:
        # spm1d's refusal of the data (SPM1DError) is a result for this test, not a failure of the study
        if type(exc).__name__ != "SPM1DError":
            raise
        row["note"] = "not run: spm1d: " + " ".join(str(exc).split())[:200]
        return row, [], None
    zf = np.asarray(spmi.z, float)
    Q = zf.size
    step = pct[1] - pct[0]
    threshold = float(spmi.zstar)
    row.update(df1=float(spm.df[0]), df2=float(spm.df[1]), fwhm=float(spm.fwhm) * step,
               resels=float(np.asarray(spm.resels, float)[-1]), threshold=threshold,
               reject=bool(spmi.h0reject), n_clusters=len(spmi.clusters), p_max=_rft_p_max(spm, two_tailed))
    clusters = []
    nodes = np.arange(Q)
    for k, c in enumerate(spmi.clusters, start=1):
        a, b = (float(e) for e in c.endpoints)
        inside = np.flatnonzero((nodes >= a - 1e-9) & (nodes <= b + 1e-9))
        if inside.size == 0:  # a cluster between two nodes: take the nearer node
            inside = np.array([min(int(round(0.5 * (a + b))), Q - 1)])
        j = inside[int(np.argmax(zf[inside] * (c.csign if two_tailed else 1)))]
        p = float(c.P)
        if two_tailed:
            a_cls, b_cls = pair_info["pair"]
            direction = f"{a_cls} > {b_cls}" if c.csign > 0 else f"{a_cls} < {b_cls}"
            p_family = _family_p(p, pair_info["n_pairs"], pair_info["correction"])
        else:
            direction, p_family = "", p
        clusters.append({
            "joint": variable, "contrast": contrast, "statistic": stat, "cluster": k,
            "start": (a + first) * step, "end": (b + first) * step, "peak_at": float(pct[j + first]),
            "peak": float(zf[j]), "threshold": threshold, "p": p, "p_family": p_family, "alpha": alpha,
            "direction": direction,
        })
    z = np.full(len(pct), np.nan)
    z[first:last + 1] = zf
    curve = pd.DataFrame({"joint": variable, "contrast": contrast, "statistic": stat, "percent": pct,
                          "value": z, "threshold": threshold, "alpha": alpha})
    return row, clusters, curve


def spm_class_tests(pc: ParticipantCurves, class_order: Sequence[str], alpha: float = 0.05,
                    correction: str = "sidak", min_participants: int = MIN_PARTICIPANTS,
                    posthoc: bool = True) -> SPMResult:
    """SPM{F} over the classes and SPM{t} for every pair, per variable (module doc).

    Parameters
    ----------
    pc : ParticipantCurves
    class_order : sequence of str
        The classes compared, in report order; contrasts are "a vs b" in this order.
    alpha : float
        Family-wise level of each variable's omnibus test, and of the pairs together.
    correction : "sidak" or "bonferroni"
        Of the pairwise level (`posthoc_alpha`).
    min_participants : int
        Classes with fewer participants get a warning (`check_spm_design`).
    posthoc : bool
        Also test every pair (default); False runs the omnibus SPM{F} alone
        (the pairwise level is still computed for the pairs there would be).

    Returns
    -------
    SPMResult
    """
    class_order = list(dict.fromkeys(class_order))
    if len(class_order) < 1:
        raise ValueError("class_order must name at least one class")
    if correction not in CORRECTIONS:
        raise ValueError(f"correction must be one of {CORRECTIONS}, got {correction!r}")
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must be in (0, 1), got {alpha!r}")
    used, warnings, status = check_spm_design(pc.classes, class_order, min_participants)
    pairs = list(itertools.combinations(used, 2))
    a_pair = posthoc_alpha(alpha, len(pairs), correction)
    counts = pd.DataFrame({
        "dev_class": class_order,
        "n_participants": [int(np.sum(pc.classes == c)) for c in class_order],
        "n_trials": [int(pc.n_trials[pc.classes == c].sum()) for c in class_order],
    })
    curves = class_curves_table(pc, class_order)
    tests, clusters, stat_frames = [], [], []
    pct = pc.percent
    for v in pc.variables:
        if status:
            row = dict.fromkeys(SPM_TEST_COLUMNS, np.nan)
            row.update(joint=v, contrast="omnibus", statistic="F", alpha=alpha, reject=False, n_clusters=0,
                       n_participants=int(len(pc.classes)), note=status)
            tests.append(row)
            continue
        row, cl, curve = _one_test(v, "omnibus", [pc.of_class(c, v) for c in used], alpha, False, None, pct)
        tests.append(row)
        clusters += cl
        stat_frames.append(curve)
        for a, b in pairs if posthoc else []:
            info = {"pair": (a, b), "n_pairs": len(pairs), "correction": correction}
            row, cl, curve = _one_test(v, f"{a} vs {b}", [pc.of_class(a, v), pc.of_class(b, v)], a_pair,
                                       True, info, pct)
            tests.append(row)
            clusters += cl
            stat_frames.append(curve)
    tests_df = pd.DataFrame(tests, columns=list(SPM_TEST_COLUMNS))
    tests_df["reject"] = tests_df["reject"].astype(bool)
    tests_df["n_clusters"] = tests_df["n_clusters"].astype(int)
    clusters_df = pd.DataFrame(clusters, columns=list(CLUSTER_COLUMNS))
    stat_frames = [f for f in stat_frames if f is not None]
    statistic = (pd.concat(stat_frames, ignore_index=True)[list(STATISTIC_COLUMNS)] if stat_frames
                 else pd.DataFrame(columns=list(STATISTIC_COLUMNS)))
    return SPMResult(tests_df, clusters_df, statistic, curves, used, counts, warnings, status, float(alpha),
                     float(a_pair), correction, len(pairs), pc.n_points)


def spm_analysis(trials: pd.DataFrame, angles: Sequence[np.ndarray], class_order: Sequence[str],
                 n_points: int = 101, alpha: float = 0.05, correction: str = "sidak",
                 variables: Sequence[str] = SPM_VARIABLES, preprocessing: Preprocessing | None = None,
                 min_participants: int = MIN_PARTICIPANTS, posthoc: bool = True) -> SPMResult:
    """SPM of a study's trials: participant curves, then `spm_class_tests`.

    trials: one row per trial (``participant``, ``dev_class``), in ``angles``
    order, e.g. ``apply_populations(bundle.trials, ...)`` with the bundle's
    angles; angles: list of (T_i, 6) in degrees; the rest as in
    `participant_curves` and `spm_class_tests`.  Trials of classes outside
    ``class_order`` are left out.
    """
    keep = trials["dev_class"].isin(list(class_order)).to_numpy() if "dev_class" in trials else None
    if keep is None:
        raise ValueError("trials: no 'dev_class' column")
    idx = np.flatnonzero(keep)
    if idx.size == 0:
        raise ValueError(f"trials: no trial of the classes {list(class_order)}")
    pc = participant_curves(trials.iloc[idx].reset_index(drop=True), [angles[i] for i in idx], n_points,
                            variables, preprocessing)
    return spm_class_tests(pc, class_order, alpha, correction, min_participants, posthoc)
