"""The atlas setting against the earlier default at N without an atlas.

The atlas setting (`{atlas: jumps, n_random_starts: 100, n_perturb: 30}`,
benchmarks/results/start_strategy.md) trades random starts for the shipped atlas's
rows, but the atlas holds rows for N = 6 only: at another N it is the default with
fewer starts and perturbations. The bank has best-known optima for N = 6 only, so
the two searches are compared with each other, series by series: the share of
series where one ends more than 1% above the other, and CPU ms per series (one
thread, the bank as one call with its groups, as bench_start_strategy.py).
Writes benchmarks/results/atlas_other_n.md.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_atlas_other_n.py [--n 4 6 8]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import actiondecomp as ad  # noqa: E402
from _provenance import results_header  # noqa: E402
from _series import EARLIER_DEFAULT  # noqa: E402
from bank import Bank  # noqa: E402

OUT = Path(__file__).parent / "results" / "atlas_other_n.md"
ATLAS_SETTING = {"atlas": "jumps", "n_random_starts": 100, "n_perturb": 30}
# the library default before the atlas screen; today's default is the atlas setting at
# N = 6 and this one at every other N (FitOptions.for_n)
EARLIER = EARLIER_DEFAULT


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=[4, 6, 8])
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    numba.set_num_threads(1)
    bank = Bank()
    zs, groups = bank.series, bank.group_ids()
    ad.fit_gaussians(zs[:2], 2)  # load the kernels outside the timings
    load = os.getloadavg()[0]
    rows = []
    for N in args.n:
        res, ms = {}, {}
        for name, opts in (("default", EARLIER), ("atlas", ATLAS_SETTING)):
            t = time.process_time()
            fits = ad.fit_gaussians(zs, N, groups=groups, **opts)
            ms[name] = (time.process_time() - t) / len(zs) * 1e3
            res[name] = np.array([f.residual_norm for f in fits])
        d, a = res["default"], res["atlas"]
        rows.append(f"| {N} | {'yes' if N == 6 else 'no'} | {np.mean(a > 1.01 * d):.1%} | {np.mean(d > 1.01 * a):.1%} | "
                    f"{ms['default']:.1f} | {ms['atlas']:.1f} |")
        print(rows[-1], flush=True)
    text = (f"Bank: {len(zs)} series (benchmarks/results/bank.md), c in [-1, 1]; one thread, CPU time; load average "
            f"at start {load:.1f} on {os.cpu_count()} cores. Atlas setting = {ATLAS_SETTING}; default = the library's default before the atlas screen, {EARLIER}.\n\n"
            "| N | atlas rows for N | atlas setting > 1% above the default | default > 1% above the atlas setting | "
            "ms per series, default | ms per series, atlas setting |\n|---|---|---|---|---|---|\n"
            + "\n".join(rows) + "\n")
    Path(args.out).write_text(results_header() + text)
    print(text)


if __name__ == "__main__":
    main()
