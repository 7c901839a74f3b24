"""Model fits in files, so that the comparison can be fitted in pieces and assembled.

`save_model_fits(path, fits, fixed=...)` writes {(model, order): [ModelFit per
trial]} (what `fit_models` returns, any subset of it) and optionally the
fixed-width fits (`STFit`, per N) that a free-width fit starts from, as one .npz
(exact: every float is stored as it was computed; the fixed-width fits as the arrays
of their `actiondecomp.gaussians.state.CohortState`); `load_model_fits(path)` reads
the first back and `load_fixed_fits(path)` the second.
"""

from __future__ import annotations

import os

import numpy as np

from ..gaussians.state import CohortState
from .base import ModelFit


def save_model_fits(path: str | os.PathLike, fits: dict, fixed: dict | None = None) -> None:
    """Write `fits` {(model, order): [ModelFit]} and `fixed` {N: [STFit]} to ``path`` (.npz)."""
    arrays: dict[str, np.ndarray] = {}
    keys = list(fits)
    arrays["keys"] = np.array([f"{m}\t{o}" for m, o in keys], dtype=str)
    for q, key in enumerate(keys):
        fl = fits[key]
        pre = f"f{q}_"
        arrays[pre + "n"] = np.array(len(fl), np.int64)
        if not fl:
            continue
        # parameters per trial vary with the trial length for PCA truncation: concatenated along axis 1
        arrays[pre + "n_names"] = np.array([len(f.names) for f in fl], np.int64)
        arrays[pre + "names"] = np.array([n for f in fl for n in f.names], dtype=str)
        arrays[pre + "params"] = np.concatenate([f.params for f in fl], axis=1)
        arrays[pre + "spatial_basis"] = np.stack([f.spatial_basis for f in fl])
        arrays[pre + "lengths"] = np.array([f.reconstruction.shape[0] for f in fl], np.int64)
        arrays[pre + "reconstruction"] = np.concatenate([f.reconstruction for f in fl])
        arrays[pre + "r2"] = np.stack([f.r2 for f in fl])
        arrays[pre + "st_r2"] = np.stack([f.st_r2 for f in fl])
        arrays[pre + "n_params"] = np.array([f.n_params for f in fl], np.int64)
    fixed = fixed or {}
    arrays["fixed_orders"] = np.array(sorted(fixed), np.int64)
    for n in sorted(fixed):
        for name, a in CohortState.from_fits(fixed[n]).to_arrays().items():
            arrays[f"fixed{n}_{name}"] = a
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)


def load_model_fits(path: str | os.PathLike) -> dict[tuple[str, int], list[ModelFit]]:
    """{(model, order): [ModelFit]} as `save_model_fits` wrote them, in the same order."""
    out: dict[tuple[str, int], list[ModelFit]] = {}
    with np.load(path) as a:
        for q, key in enumerate(a["keys"]):
            model, order = str(key).split("\t")
            order = int(order)
            pre = f"f{q}_"
            n = int(a[pre + "n"])
            if n == 0:
                out[(model, order)] = []
                continue
            cut = np.cumsum(a[pre + "n_names"])[:-1]
            names = [tuple(str(s) for s in chunk) for chunk in np.split(a[pre + "names"], cut)]
            params = np.split(a[pre + "params"], cut, axis=1)
            sb, r2, st = a[pre + "spatial_basis"], a[pre + "r2"], a[pre + "st_r2"]
            n_params = a[pre + "n_params"]
            ends = np.cumsum(a[pre + "lengths"])
            rec = np.split(a[pre + "reconstruction"], ends[:-1])
            out[(model, order)] = [ModelFit(model, order, params[t].copy(), names[t], sb[t].copy(), rec[t].copy(),
                                            r2[t].copy(), st[t].copy(), int(n_params[t])) for t in range(n)]
    return out


def load_fixed_fits(path: str | os.PathLike) -> dict:
    """{N: [STFit]} of the fixed-width fits `save_model_fits` wrote beside the model fits."""
    with np.load(path) as a:
        return {int(n): CohortState.from_arrays({name[len(f"fixed{n}_"):]: a[name] for name in a.files
                                                 if name.startswith(f"fixed{n}_")}).fits()
                for n in a["fixed_orders"]}


def shared_fixed_fits(paths, bundle, n_components: int, n_gaussians: int) -> dict:
    """{N: [STFit per series]} from the decomposition's chunk states (`CohortState` files of
    the last pass, in row order) when they are the comparison's fixed-width fits of N, else {}.

    They are when the decomposition and the comparison fitted the same trials with the
    same options and k (the workflow passes the files only then): the decomposition runs
    on every trial of the bundle, so the files hold k fits for each trial of ``bundle``
    (the comparison's cohort) unless the comparison left populations out; then they are
    not used, since a cohort pass pools over the trials it is given.
    """
    fits = [f for path in paths for f in CohortState.load(path)]
    lengths = [len(Y) for Y in bundle.angles for _ in range(int(n_components))]
    if [f.fitted.size for f in fits] != lengths or any(f.tau.size != n_gaussians for f in fits):
        return {}
    return {int(n_gaussians): fits}
