"""The decomposition table does not depend on how the trials are cut into jobs.

The cohort estimator's prior is estimated from the whole cohort once (pass 0 of rule
decompose_pass) and every chunk of decomposition.batch_size trials is fitted toward
it, so the miniature workflow gives the same params.csv, byte for byte, in 3 chunks
(batch_size 12) as in one (batch_size 400), and the same as one decompose_many call over
the whole bundle.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from actiondecomp.bundle import read_bundle
from actiondecomp.decompose import decompose_many

TABLE = "results/mini/decomposition/k3_N6/params.csv"


def test_params_csv_is_byte_identical_for_any_batch_size(snakemake, tmp_path, mini_run, mini_config, mini_study):
    # batch_size 12 is the mini config's own: the session's miniature run is that run
    assert "batch_size: 12" in mini_config.read_text()
    workdirs = {12: mini_run, 400: tmp_path / "batch400"}
    tables = {}
    for batch, workdir in workdirs.items():
        if batch != 12:
            workdir.mkdir()
            snakemake(workdir, "-j2", TABLE, "--config", f"decomposition={{batch_size: {batch}}}")
        tables[batch] = (workdir / TABLE).read_bytes()
        passes = workdir / "results/mini/decomposition/k3_N6/passes"
        n_chunks = -(-30 // batch)
        if n_chunks > 1:
            # one prior of the whole cohort (pass 0, every trial), no least-squares pass states
            assert sorted(str(p.relative_to(passes)) for p in passes.rglob("*.npz")) == ["pass0/rows0-30.npz"]
        else:
            # one chunk: its one job estimated the prior and fitted, nothing went through files
            assert not passes.exists() or not any(passes.rglob("*.npz"))
    assert tables[12] == tables[400]
    # and it is the library's own cohort fit of the whole bundle
    bundle = read_bundle(mini_run / "results/mini/ingest/bundle")
    decs = decompose_many(bundle.angles)
    tab = pd.read_csv(mini_run / TABLE)
    c = np.array([d.c.ravel() for d in decs])
    cols = [f"c_{i}_{j}" for i in range(1, 4) for j in range(1, 7)]
    np.testing.assert_allclose(tab[cols].to_numpy(), c, rtol=1e-9, atol=1e-10)
    assert "ambiguity_1" not in tab.columns  # the least-squares search's flag
