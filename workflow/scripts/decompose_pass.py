"""One pass of the decomposition over one chunk of trials, to the chunk's state (and, the last pass, its table).

The states of the previous pass (every chunk's, or the cohort estimator's prior) are
the inputs ``before`` (`actiondecomp.chunked.run_pass`).
"""

from actiondecomp.chunked import run_pass
from actiondecomp.decompose import decomposition_table
from actiondecomp.gaussians.state import CohortState
from actiondecomp.pipeline import atomic_path, read_chunk, run_script, set_threads, write_csv
from actiondecomp.preprocessing import Preprocessing


def main(smk):
    set_threads(smk.threads)
    p = smk.params
    k, n = p.n_components, p.n_gaussians
    bundle = read_chunk(smk.input.bundle, p.rows, k, n)
    decs, state = run_pass(bundle.angles, [CohortState.load(path) for path in getattr(smk.input, "before", [])], p.chunk,
                           k, n, tuple(p.c_bounds), p=p.p, preprocessing=Preprocessing.from_dict(p.preprocessing),
                           fit=p.fit, estimator=p.estimator)
    if hasattr(smk.output, "table"):  # the last pass
        write_csv(decomposition_table(bundle.trials, decs), smk.output.table)
    with atomic_path(smk.output.state) as tmp:
        state.save(tmp)
    print(f"pass {'all' if p.p is None else p.p} over trials {p.rows[0]}..{p.rows[1] - 1} with k={k}, N={n} "
          f"-> {smk.output.state}")


run_script(snakemake, main)  # noqa: F821 - injected by Snakemake
