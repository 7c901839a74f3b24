"""False-positive rate and power of the omnibus tests, from per-cohort p-values.

`summarise_calibration` counts, per test, parameter and subset of trials, the cohorts whose
omnibus p-value is below alpha, in null cohorts (false-positive rate) and in
cohorts with planted effects (power), with Wilson 95 % intervals for the
Monte-Carlo uncertainty (`wilson_interval`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

OMNIBUS_TESTS: tuple[str, ...] = (
    "mixedlm_wald",
    "mixedlm_lrt",
    "naive_lrt_chi2",
    "kruskal_wallis_participants",
    "naive_anova_trials",
)
"""Tests summarised by the calibration (their omnibus rows), in plotting order."""

SUMMARY_COLUMNS = (
    "test", "parameter", "subset", "alpha", "fpr", "power", "n_cohorts",
    "fpr_ci_low", "fpr_ci_high", "power_ci_low", "power_ci_high", "n_cohorts_effect",
)


def wilson_interval(k: int, n: int) -> tuple[float, float]:
    """Wilson 95 % interval of a rate k / n (NaNs for n = 0)."""
    if n == 0:
        return float("nan"), float("nan")
    from statsmodels.stats.proportion import proportion_confint  # ~1 s to import; not needed to read a table

    lo, hi = proportion_confint(k, n, alpha=0.05, method="wilson")
    return float(lo), float(hi)


def _rejections(df: pd.DataFrame, alpha: float) -> pd.DataFrame:
    if "subset" not in df.columns:
        df = df.assign(subset="all")
    omni = df[(df["contrast"] == "omnibus") & df["test"].isin(OMNIBUS_TESTS) & np.isfinite(df["p"])]
    return (omni.assign(reject=omni["p"] < alpha)
            .groupby(["test", "parameter", "subset"], sort=False)["reject"].agg(["sum", "count"]))


def summarise_calibration(null_df: pd.DataFrame, effect_df: pd.DataFrame, alpha: float = 0.05) -> pd.DataFrame:
    """False-positive rate (null cohorts) and power (effect cohorts) of each omnibus test.

    null_df, effect_df: concatenated `calibration_batch` outputs.  A cohort whose
    test gave no p-value (failed cohort, degenerate fit) is left out of that test's
    counts; n_cohorts / n_cohorts_effect say how many remain.  Returns
    `SUMMARY_COLUMNS`, rates as fractions with Wilson 95 % intervals, ordered by
    `OMNIBUS_TESTS`, subset (all first), then parameter.  Tables without a
    ``subset`` column count as subset "all".
    """
    null = _rejections(null_df, alpha)
    eff = _rejections(effect_df, alpha)
    keys = list(dict.fromkeys(list(null.index) + list(eff.index)))
    params = list(dict.fromkeys(k[1] for k in keys))
    subsets = ["all", *sorted({k[2] for k in keys} - {"all"})]
    keys.sort(key=lambda k: (OMNIBUS_TESTS.index(k[0]), subsets.index(k[2]), params.index(k[1])))
    rows = []
    for key in keys:
        k0, n0 = (int(null.loc[key, "sum"]), int(null.loc[key, "count"])) if key in null.index else (0, 0)
        k1, n1 = (int(eff.loc[key, "sum"]), int(eff.loc[key, "count"])) if key in eff.index else (0, 0)
        f_lo, f_hi = wilson_interval(k0, n0)
        p_lo, p_hi = wilson_interval(k1, n1)
        rows.append({
            "test": key[0], "parameter": key[1], "subset": key[2], "alpha": float(alpha),
            "fpr": k0 / n0 if n0 else np.nan, "power": k1 / n1 if n1 else np.nan, "n_cohorts": n0,
            "fpr_ci_low": f_lo, "fpr_ci_high": f_hi, "power_ci_low": p_lo, "power_ci_high": p_hi,
            "n_cohorts_effect": n1,
        })
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
