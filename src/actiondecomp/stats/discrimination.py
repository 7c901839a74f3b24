"""Leave-one-participant-out classification of developmental class (paper sec. 4.3).

The paper claims that ST-1 parameters let populations be "reliably
discriminated" but never measures it.  `discriminate` does, for several feature
sets (default: ST-1 ``tau_1_*`` + ``c_1_*``; SB-1 ``sb_1_*``; both):

Classifier
    Linear discriminant analysis with Ledoit-Wolf shrinkage of the pooled
    within-class covariance (numpy; the analytic shrinkage intensity, towards
    mu I with mu the mean variance), on features standardised with the training
    fold's means and SDs, equal class priors (so that it targets balanced
    accuracy rather than the majority class).  It has no tuning parameter, so no
    nested cross-validation is needed, and it is cheap enough for a permutation null.
Folds
    `lopo_folds`: each participant is one test fold; all their trials are held
    out together, so a participant's trials never sit in both training and test.
Levels
    ``trial``: every held-out trial's predicted class.  ``participant``: the
    participant's trial posterior probabilities averaged, then the argmax.
Balanced accuracy
    Mean over classes of the recall (for trials: trials of that class classified
    correctly / trials of that class).  Chance is 1 / K (1/3).
Confidence interval
    95 % percentile bootstrap over participants, resampled with replacement within
    each class, carrying their fixed held-out predictions (the classifier is not
    refit; the interval reflects which participants happened to be sampled).
    Bootstrap rather than Wilson because balanced accuracy is a mean of per-class
    proportions, not one binomial proportion.
Permutation null
    Class labels are permuted between participants (each participant keeps their
    trials, and all of them get the permuted label), the whole LOPO procedure is
    rerun, and p = (1 + #{null >= observed}) / (1 + n_permutations).  The
    permutation preserves the participant clustering, so it is the right null for
    "class is predictable beyond participant identity".

Small classes
    A class with fewer than `subsets.MIN_PARTICIPANTS` (3) participants is left
    out: held out, its one participant leaves no training example of its class
    (its recall is 0 by construction, which pulls the balanced accuracy below
    the chance level that counting the class implies), and with two the class
    mean the classifier learns is one person.  The remaining classes are discriminated, the
    ``classes`` column lists them and ``note`` names the ones left out.  With
    fewer than two classes left nothing runs: the rows carry NaNs and the reason.

Output columns `DISCRIMINATION_COLUMNS`, two rows (trial, participant) per set.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from ..conventions import DEV_CLASSES, JOINTS
from .subsets import MIN_PARTICIPANTS

DISCRIMINATION_COLUMNS = (
    "feature_set", "level", "balanced_accuracy", "ci_low", "ci_high", "chance",
    "p_permutation", "n_participants", "n_trials", "classes", "note",
)


def default_feature_sets(table: pd.DataFrame) -> dict[str, list[str]]:
    """{"st1": tau_1_* + c_1_*, "sb1": sb_1_{joint}, "both": the union} for the columns present."""
    def by_j(prefix):
        cols = [c for c in table.columns if c.startswith(prefix) and c[len(prefix):].isdigit()]
        return sorted(cols, key=lambda c: int(c[len(prefix):]))
    st1 = by_j("tau_1_") + by_j("c_1_")
    sb1 = [f"sb_1_{j}" for j in JOINTS if f"sb_1_{j}" in table.columns]
    return {"st1": st1, "sb1": sb1, "both": st1 + sb1}


def lopo_folds(participants) -> list[tuple[np.ndarray, np.ndarray]]:
    """Leave-one-participant-out folds.

    participants: (N,) participant id per trial.  Returns one (train_idx, test_idx)
    pair of row positions per participant, in order of first appearance; test_idx
    is exactly that participant's rows and train_idx every other row.
    """
    participants = np.asarray(participants)
    order = list(dict.fromkeys(participants.tolist()))
    folds = []
    for pid in order:
        mask = participants == pid
        folds.append((np.flatnonzero(~mask), np.flatnonzero(mask)))
    return folds


def _ledoit_wolf(Xc: np.ndarray) -> np.ndarray:
    """Ledoit-Wolf shrunk covariance (p, p) of already centred rows Xc (n, p)."""
    n, p = Xc.shape
    S = Xc.T @ Xc / n
    mu = np.trace(S) / p
    X2 = Xc**2
    beta_ = float(np.sum(X2.T @ X2)) / n
    delta_ = float(np.sum(S**2))
    beta = (beta_ - delta_) / (p * n)
    delta = (delta_ - 2.0 * mu * np.trace(S) + p * mu**2) / p
    beta = min(beta, delta)
    shrink = 0.0 if delta <= 0 else beta / delta
    return (1.0 - shrink) * S + shrink * mu * np.eye(p)


def _lda_posteriors(X_train, y_train, X_test, n_classes) -> np.ndarray:
    """Shrinkage-LDA class posteriors (n_test, n_classes) with equal priors."""
    mean = X_train.mean(axis=0)
    sd = X_train.std(axis=0)
    sd[sd <= 0] = 1.0  # a constant feature carries no information; keep it finite
    Z = (X_train - mean) / sd
    Zt = (X_test - mean) / sd
    present = np.unique(y_train)
    means = np.zeros((n_classes, Z.shape[1]))
    for k in present:
        means[k] = Z[y_train == k].mean(axis=0)
    Sigma = _ledoit_wolf(Z - means[y_train])
    Sigma += 1e-10 * np.eye(Sigma.shape[0])
    coef = np.linalg.solve(Sigma, means[present].T)  # (p, K_present)
    scores = np.full((Zt.shape[0], n_classes), -np.inf)
    scores[:, present] = Zt @ coef - 0.5 * np.sum(means[present].T * coef, axis=0)
    scores -= scores.max(axis=1, keepdims=True)
    prob = np.exp(scores)
    return prob / prob.sum(axis=1, keepdims=True)


class _LopoLDA:
    """The leave-one-participant-out LDA of `lopo_predict`, with everything that depends
    on the features and the folds alone computed once (the permutation null refits the
    same folds with other labels hundreds of times).

    Per fold g, the training rows' means and SDs standardise the features; the pooled
    within-class covariance of the standardised training rows is
    S_g = D_g C_g D_g, D_g = diag(1 / sd_g), with C_g the raw one:
    C_g = (sum over training rows of r r' - sum_k n_gk d_gk d_gk') / n_g, r = x - the
    features' mean over all rows, d_gk = the fold's class-k training mean less it. So
    no temporary holds a copy of the data per fold: the largest are folds x trials x
    classes (the Ledoit-Wolf intensity's per-row terms), not folds x trials x p. Every sum that involves the labels is
    weighted by the training indicator, so a held-out participant's labels reach no
    number of its fold, not even by rounding (tested).
    """

    def __init__(self, X, participants, max_block: int = 4_000_000):
        X = np.asarray(X, float)
        N, p = X.shape
        self.tests = [test for _, test in lopo_folds(participants)]
        self.fold_of = np.empty(N, np.int64)
        for g, test in enumerate(self.tests):
            self.fold_of[test] = g
        self.X, self.max_block = X, max_block
        # sums over a fold's training rows = over all rows less its participant's, about
        # the mean over all rows (no labels here, so no rounding of theirs reaches a fold)
        self.xbar = X.mean(axis=0)
        R = self.R = X - self.xbar
        s1, s2, s11 = R.sum(axis=0), (R * R).sum(axis=0), R.T @ R
        G = len(self.tests)
        self.n = np.empty(G)
        dm, var = np.empty((G, p)), np.empty((G, p))
        self.rr = np.empty((G, p, p))  # sum of r r' over the training rows
        for g, test in enumerate(self.tests):
            Rt = R[test]
            n = self.n[g] = N - len(test)
            dm[g] = (s1 - Rt.sum(axis=0)) / n
            var[g] = (s2 - (Rt * Rt).sum(axis=0)) / n - dm[g] * dm[g]
            self.rr[g] = s11 - Rt.T @ Rt
        self.mean = self.xbar + dm  # (G, p)
        sd = np.sqrt(np.clip(var, 0.0, None))
        sd[sd <= 1e-12 * (1.0 + np.abs(self.mean))] = 1.0  # constant feature: no information, stay finite
        self.D = 1.0 / sd  # (G, p)

    def _training(self, g0: int, g1: int) -> np.ndarray:
        """(g1 - g0, N) indicator of the training rows of folds g0..g1-1."""
        W = np.ones((g1 - g0, len(self.X)))
        rows = np.flatnonzero((self.fold_of >= g0) & (self.fold_of < g1))
        W[self.fold_of[rows] - g0, rows] = 0.0
        return W

    def posteriors(self, y, n_classes: int) -> np.ndarray:
        """Held-out class posteriors (N, n_classes) for class codes y (N,)."""
        X, R, n, D = self.X, self.R, self.n, self.D
        y = np.asarray(y, int)
        N, p = X.shape
        K = n_classes
        onehot = np.eye(K)[y]  # (N, K)
        by_class = (onehot[:, :, None] * R[:, None, :]).reshape(N, -1)  # (N, K p)
        prob = np.empty((N, K))
        eye = np.eye(p)
        step = max(1, self.max_block // max(N * max(K, p), 1))
        for g0 in range(0, len(self.tests), step):
            g1 = min(g0 + step, len(self.tests))
            Wb, nb, Db = self._training(g0, g1), n[g0:g1], D[g0:g1]
            n_k = Wb @ onehot  # (G, K) training rows per class
            present = n_k > 0
            d = (Wb @ by_class).reshape(-1, K, p) / np.where(present, n_k, 1.0)[:, :, None]  # (G, K, p)
            C = (self.rr[g0:g1] - np.einsum("gk,gki,gkj->gij", n_k, d, d)) / nb[:, None, None]
            S = C * Db[:, :, None] * Db[:, None, :]
            # Ledoit-Wolf intensity, as in `_ledoit_wolf`; its beta_ needs each training
            # row's ||z_i - M_{y_i}||^2 = sum_j w_j (r_ij - d_{y_i j})^2, w = D^2
            w = Db * Db
            q = (R * R) @ w.T  # (N, G)
            cross = (R @ (w[:, None, :] * d).reshape(-1, p).T).reshape(N, -1, K)  # (N, G, K)
            q -= 2.0 * np.take_along_axis(cross, y[:, None, None], axis=2)[:, :, 0]
            q += np.einsum("gj,gkj->gk", w, d * d)[:, y].T
            beta_ = np.sum(Wb.T * (q * q), axis=0) / nb
            tr = np.trace(S, axis1=1, axis2=2)
            mu = tr / p
            delta_ = np.sum(S * S, axis=(1, 2))
            beta = (beta_ - delta_) / (p * nb)
            delta = (delta_ - 2.0 * mu * tr + p * mu**2) / p
            beta = np.minimum(beta, delta)
            shrink = np.where(delta > 0, beta / np.where(delta > 0, delta, 1.0), 0.0)
            Sigma = (1.0 - shrink)[:, None, None] * S + (shrink * mu)[:, None, None] * eye + 1e-10 * eye
            # the training class means, standardised
            M = (self.xbar + d - self.mean[g0:g1, None, :]) * Db[:, None, :]  # (G, K, p)
            coef = np.linalg.solve(Sigma, np.transpose(M, (0, 2, 1)))  # (G, p, K)
            const = -0.5 * np.sum(M * np.transpose(coef, (0, 2, 1)), axis=2)  # (G, K)
            for b, test in enumerate(self.tests[g0:g1]):
                scores = ((X[test] - self.mean[g0 + b]) * Db[b]) @ coef[b] + const[b]
                scores[:, ~present[b]] = -np.inf
                scores -= scores.max(axis=1, keepdims=True)
                e = np.exp(scores)
                prob[test] = e / e.sum(axis=1, keepdims=True)
        return prob


def lopo_predict(X, y, participants, n_classes: int, *, max_block: int = 4_000_000) -> np.ndarray:
    """Held-out class posteriors (N, n_classes) from leave-one-participant-out LDA.

    X (N, p) features, y (N,) class codes 0..n_classes-1, participants (N,) ids.
    Row i's posterior comes from a model trained without any trial of its
    participant.  The folds of `lopo_folds` are fitted together as arrays
    (`_LopoLDA`); the numbers equal fitting each fold separately with
    `_lda_posteriors` (tested).  max_block bounds the temporaries of a block of
    folds (folds x N x max(classes, p) elements).
    """
    return _LopoLDA(X, participants, max_block).posteriors(y, n_classes)


def balanced_accuracy(y_true, y_pred) -> float:
    """Mean over the classes present in y_true of their recall; y arrays (n,) of codes."""
    y_true = np.asarray(y_true)
    y_pred = np.asarray(y_pred)
    classes = np.unique(y_true)
    if classes.size == 0:
        return float("nan")
    return float(np.mean([np.mean(y_pred[y_true == k] == k) for k in classes]))


def _participant_index(participants):
    ids, first, inverse = np.unique(np.asarray(participants), return_index=True, return_inverse=True)
    return ids, first, inverse


def _both_levels(prob, y, p_inv, n_part):
    """(trial BA, participant BA, per-trial correct (N,), per-participant correct (R,))."""
    trial_pred = prob.argmax(axis=1)
    mean_prob = np.zeros((n_part, prob.shape[1]))
    np.add.at(mean_prob, p_inv, prob)
    part_pred = mean_prob.argmax(axis=1)
    part_y = np.zeros(n_part, int)
    part_y[p_inv] = y
    return (balanced_accuracy(y, trial_pred), balanced_accuracy(part_y, part_pred),
            trial_pred == y, part_pred == part_y, part_y)


def _bootstrap_ci(trial_correct, part_correct, part_y, p_inv, n_boot, rng):
    """Percentile 95 % CIs of (trial BA, participant BA) over participants resampled within class."""
    n_part = part_y.size
    correct_per_part = np.bincount(p_inv, weights=trial_correct.astype(float), minlength=n_part)
    trials_per_part = np.bincount(p_inv, minlength=n_part).astype(float)
    classes = np.unique(part_y)
    trial_rec = np.empty((n_boot, classes.size))
    part_rec = np.empty((n_boot, classes.size))
    for i, k in enumerate(classes):
        members = np.flatnonzero(part_y == k)
        draw = members[rng.integers(0, members.size, size=(n_boot, members.size))]
        trial_rec[:, i] = correct_per_part[draw].sum(axis=1) / trials_per_part[draw].sum(axis=1)
        part_rec[:, i] = part_correct[draw].mean(axis=1)
    return (tuple(np.percentile(trial_rec.mean(axis=1), [2.5, 97.5])),
            tuple(np.percentile(part_rec.mean(axis=1), [2.5, 97.5])))


def _usable_classes(table: pd.DataFrame, keep: np.ndarray, classes: list[str],
                    minimum: int) -> tuple[list[str], str]:
    """The classes with at least ``minimum`` participants among the kept rows, and a note on the others."""
    n_part = table.loc[keep].groupby("dev_class")["participant"].nunique()
    small = [(c, int(n_part.get(c, 0))) for c in classes if 0 < int(n_part.get(c, 0)) < minimum]
    used = [c for c in classes if int(n_part.get(c, 0)) >= minimum]
    note = ""
    if small:
        note = "left out: " + ", ".join(f"{c} ({n} participant{'s' if n != 1 else ''})" for c, n in small) + \
            f", fewer than {minimum}"
    return used, note


def discriminate(
    table: pd.DataFrame,
    feature_sets: Mapping[str, Sequence[str]] | None = None,
    seed: int = 0,
    classes: Sequence[str] = DEV_CLASSES,
    n_permutations: int = 500,
    n_boot: int = 2000,
    min_participants: int = MIN_PARTICIPANTS,
) -> pd.DataFrame:
    """LOPO balanced accuracy of class prediction per feature set (see module doc).

    table: decomposition table (``participant``, ``dev_class`` and the feature
    columns); trials with a NaN feature or a class outside ``classes`` are
    dropped for that set, and so are classes with fewer than
    ``min_participants`` participants (named in ``note``).  feature_sets:
    {name: columns}, default `default_feature_sets`.  Deterministic in seed
    (streams keyed by seed and set name).  Returns `DISCRIMINATION_COLUMNS`;
    balanced accuracy as a fraction; ``classes`` the classes discriminated,
    joined by ";".  Fewer than two usable classes: NaN rows whose note says why.
    """
    feature_sets = default_feature_sets(table) if feature_sets is None else dict(feature_sets)
    classes = list(classes)
    rows = []
    for name, cols in feature_sets.items():
        cols = list(cols)
        missing = [c for c in cols if c not in table.columns]
        if missing or not cols:
            raise KeyError(f"feature set {name!r}: columns missing or empty: {missing}")
        X = table[cols].to_numpy(float)
        keep = table["dev_class"].isin(classes).to_numpy() & np.all(np.isfinite(X), axis=1)
        used, note = _usable_classes(table, keep, classes, min_participants)
        keep &= table["dev_class"].isin(used).to_numpy()
        if len(used) < 2:
            if len(classes) < 2:
                reason = f"not run: one developmental class ({', '.join(classes)}); discrimination needs at least two"
            else:
                reason = (f"not run: {len(used)} developmental class{'es' if len(used) != 1 else ''} with at "
                          f"least {min_participants} participants ({', '.join(used) or 'none'} of "
                          f"{', '.join(classes)}); discrimination needs at least two")
            for level in ("trial", "participant"):
                rows.append({"feature_set": name, "level": level, "balanced_accuracy": np.nan, "ci_low": np.nan,
                             "ci_high": np.nan, "chance": np.nan, "p_permutation": np.nan,
                             "n_participants": int(table.loc[keep, "participant"].nunique()),
                             "n_trials": int(keep.sum()), "classes": ";".join(used),
                             "note": "; ".join(filter(None, [reason, note]))})
            continue
        index = {c: i for i, c in enumerate(used)}
        X = X[keep]
        y = table.loc[keep, "dev_class"].map(index).to_numpy(int)
        parts = table.loc[keep, "participant"].astype(str).to_numpy()
        ids, _, p_inv = _participant_index(parts)
        n_part = ids.size
        if pd.Series(y).groupby(p_inv).nunique().max() > 1:
            raise ValueError("a participant has trials in more than one class")
        K = len(used)
        chance = 1.0 / len(np.unique(y))
        lda = _LopoLDA(X, parts)
        prob = lda.posteriors(y, K)
        ba_t, ba_p, t_ok, p_ok, part_y = _both_levels(prob, y, p_inv, n_part)
        rng = np.random.default_rng([int(seed), zlib.crc32(name.encode())])
        ci_t, ci_p = _bootstrap_ci(t_ok, p_ok, part_y, p_inv, n_boot, rng) if n_boot > 0 else \
            ((np.nan, np.nan), (np.nan, np.nan))
        null_t = np.empty(n_permutations)
        null_p = np.empty(n_permutations)
        for b in range(n_permutations):
            y_perm = rng.permutation(part_y)[p_inv]
            prob_b = lda.posteriors(y_perm, K)
            null_t[b], null_p[b], *_ = _both_levels(prob_b, y_perm, p_inv, n_part)
        for level, ba, ci, null in (("trial", ba_t, ci_t, null_t), ("participant", ba_p, ci_p, null_p)):
            p_perm = (1.0 + np.sum(null >= ba - 1e-12)) / (1.0 + n_permutations) if n_permutations else np.nan
            rows.append({
                "feature_set": name, "level": level, "balanced_accuracy": ba,
                "ci_low": float(ci[0]), "ci_high": float(ci[1]), "chance": chance,
                "p_permutation": float(p_perm), "n_participants": int(n_part), "n_trials": int(y.size),
                "classes": ";".join(used), "note": note,
            })
    return pd.DataFrame(rows, columns=list(DISCRIMINATION_COLUMNS))
