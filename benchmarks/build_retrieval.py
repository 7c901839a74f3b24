"""Build the retrieval table shipped with the library (src/actiondecomp/gaussians/retrieval_jumps.npz).

Training series: z_1..z_3 of every trial of `ad.simulate_cohort(seed=s)` for s in
--seeds (default 101..104, the atlas's training seeds: benchmarks/build_atlas.py;
never the reference bank's seed 7 or the study's 20240611; no real recording, every
one the repository holds being in the reference bank). Each seed's series are fitted
as one call with groups = component index by the library's default search (the
retrieval screen off). Per series the table keeps its shape
(`actiondecomp.gaussians._retrieval.series_shapes`, stored as float16: it only ranks
neighbours) and its rows: the best means and the recorded minima (float32: they are
starts). Writes the table and benchmarks/results/retrieval.md, headed by the commit
and the command.

    nice -n 10 python benchmarks/build_retrieval.py [--seeds 101 102 103 104]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import actiondecomp as ad
from actiondecomp.gaussians._retrieval import series_shapes

sys.path.insert(0, str(Path(__file__).parent))
from _provenance import results_header  # noqa: E402
from _series import training_series  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "src" / "actiondecomp" / "gaussians" / "retrieval_jumps.npz"
REPORT = REPO / "benchmarks" / "results" / "retrieval.md"
N = 6


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="+", default=[101, 102, 103, 104])
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    t0 = time.perf_counter()
    shapes, rows, counts = [], [], []
    for s in args.seeds:
        zs, comp = training_series(s)
        fits = ad.fit_gaussians(zs, N, groups=comp, retrieval="none")
        shapes.append(series_shapes(zs))
        for f in fits:
            r = np.vstack([f.tau[None], f.minima_tau]).astype(np.float32)
            _, first = np.unique(r, axis=0, return_index=True)
            rows.append(r[np.sort(first)])
            counts.append(len(first))
        print(f"seed {s}: {len(zs)} series", flush=True)
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    np.savez_compressed(args.out, shape_n6=np.concatenate(shapes).astype(np.float16),
                        rows_n6=np.concatenate(rows), offsets_n6=offsets, seeds=np.array(args.seeds))
    size = Path(args.out).stat().st_size
    text = (f"Retrieval table {Path(args.out).name}: {len(counts)} training series (z_1..z_3 of "
            f"`simulate_cohort(seed=s)`, s in {args.seeds}; the library's default search, one call per seed with "
            f"groups = component, retrieval off), {offsets[-1]} rows (N = 6; {np.mean(counts):.1f} a series: the best "
            f"means and the recorded minima); {size / 1e6:.2f} MB; {time.perf_counter() - t0:.0f} s wall.\n")
    REPORT.write_text(results_header() + text)
    print(text)


if __name__ == "__main__":
    main()
