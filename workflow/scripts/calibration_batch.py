"""One batch of calibration cohorts: per-cohort p-values, null and effect mode, every subset of trials."""

import pandas as pd

from actiondecomp.preprocessing import Preprocessing
from actiondecomp.pipeline import run_script, set_threads, write_csv
from actiondecomp.simulate import SimulationConfig
from actiondecomp.stats.calibration import BATCH_COLUMNS, calibration_batch


def main(smk):
    set_threads(smk.threads)
    p = smk.params
    # the study's decomposition (fit options belong to the least-squares search only)
    frames = [calibration_batch(p.seeds[mode], mode, config=SimulationConfig.from_dict(p.simulation),
                                n_gaussians=p.n_gaussians, c_bounds=tuple(p.c_bounds),
                                preprocessing=Preprocessing.from_dict(p.preprocessing), estimator=p.estimator,
                                fit=p.fit if p.estimator == "lsq" else None, parameters=p.parameters,
                                classes=p.class_order, lrt=p.lrt, subsets=p.subsets,
                                ambiguity_threshold=p.ambiguity_threshold, lrt_permutations=p.lrt_permutations)
              for mode in ("null", "effect")]
    out = pd.concat(frames, ignore_index=True)[list(BATCH_COLUMNS)]
    write_csv(out, smk.output[0])
    errors = out[out["test"] == "error"]
    print(f"{len(p.seeds['null'])} null and {len(p.seeds['effect'])} effect cohorts, "
          f"{len(errors)} failed cohort(s)")
    for msg in errors["error"].head(5):
        print("failed cohort:", msg)


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
