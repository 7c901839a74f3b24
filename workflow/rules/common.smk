# Helpers and input functions of every rule file. The config is loaded once (every
# check and default: actiondecomp.pipeline.study.load_study), and the rules read
# only the typed StudyConfig it returns (STUDY), never the config itself.
import os
from types import SimpleNamespace

from snakemake.exceptions import WorkflowError

from actiondecomp.pipeline.study import BUNDLE, load_study

try:
    STUDY = load_study(
        config,
        os.path.join(workflow.basedir, "workflow", "schemas", "config.schema.yaml"),
        given={**CONFIG_FILES, "--config": workflow.config_settings.config},
    )
except ValueError as e:
    raise WorkflowError(str(e)) from None


wildcard_constraints:
    dataset=r"[A-Za-z0-9][A-Za-z0-9_.-]*",
    k=r"\d+",
    n=r"\d+",
    start=r"\d+",
    stop=r"\d+",
    batch=r"\d+",
    p=r"\d+",


DATASET = STUDY.dataset
K, N = STUDY.k, STUDY.n
CHUNKS = [f"rows{a}-{b}" for a, b in STUDY.chunks]
# The grouping of every figure and test, passed whole to their scripts: order
# (populations in plot order), classes (population -> developmental class) and
# class_order (classes in order of their first population). The scripts give the
# trials their class from it (actiondecomp.pipeline.read_study_table); the import
# records none of it.
POPULATIONS = STUDY.populations
# The pinned environment of the whole project (pyproject.toml carries the same
# pins); every rule runs the same package, so one environment documents them all.
ENV = "../../environment.yml"

RESULTS = "results/{dataset}"
LOGS = "results/{dataset}/logs"
BENCH = "results/{dataset}/benchmarks"
DECOMPOSITION = "results/{dataset}/decomposition/k{k}_N{n}"
PASSES = f"{DECOMPOSITION}/passes"
SWEEP = "results/{dataset}/sweep/N{n}/r2.csv"
# What is made from the decomposition table (figures, tests, QC page, run summary,
# calibration) depends on k and N, and sits in a folder named by them, as the
# decomposition does: a second setting (say N = 8) is written beside the first.
SETTING = f"k{K}_N{N}"


def keyed(folder):
    """``folder/k{K}_N{N}``: where the outputs of the configured setting go."""
    return f"{folder}/{SETTING}"


FIGURES = keyed("results/{dataset}/figures")
STATS = keyed("results/{dataset}/stats")
QC = keyed("results/{dataset}/qc")
SUMMARY = f"{RESULTS}/summary_{SETTING}.md"
# The SPM curves (joint angles and z_1, the SB-1 projection of each trial alone)
# depend on neither k nor N: one SPM per dataset.
SPM_FIGURES = "results/{dataset}/figures"
SPM_STATS = "results/{dataset}/stats"
# The HTML report's landing page: the run summary, then workflow/report/workflow.rst.
LANDING = f"{RESULTS}/summary_{SETTING}.rst"


def report_landing():
    """The report's front page: the run summary of the configured setting once a run
    wrote it (`snakemake --report` after the run), else the workflow's description."""
    landing = os.path.abspath(LANDING.format(dataset=DATASET))
    if os.path.isfile(landing):
        return landing
    return os.path.join(workflow.basedir, "workflow", "report", "workflow.rst")


COMPARE_DIR = "results/{dataset}/compare"
# Calibration's outputs carry the dataset literally (no wildcard) so that
# `snakemake calibration` names a rule.
CALIBRATION = keyed(f"results/{DATASET}/calibration")

# The rules whose outputs are the study (the default target with the model
# comparison and provenance.json); their files are read off the rules.
STUDY_RULES = (
    "reconstruction_quality",
    "sweep_summary",
    "spatial_basis",
    "st1_densities",
    "class_tests",
    "discrimination",
    "spm",
    "spm_figure",
)
COMPARE_RULES = ("compare_models",)
# The run's summary and its quality-control page, also in the default target.
CHECK_RULES = ("run_summary", "qc_page")


def rule_outputs(names, dataset):
    """Every output file the named rules declare, for one dataset."""
    return [
        str(path)
        for name in names
        for path in expand(list(getattr(rules, name).output), dataset=dataset)
    ]


def all_targets():
    """The default target: provenance.json and every file it hashes (the study's outputs,
    the model comparison and the files they are made from). Snakemake regenerates a
    deleted file only when a job that needs it runs, or when the target lists it: listed
    here, a deleted sweep table or chunk is made again, and provenance.json with it."""
    return [
        f"results/{DATASET}/provenance.json",
        *provenance_results(SimpleNamespace(dataset=DATASET)),
        *provenance_captures(SimpleNamespace(dataset=DATASET)),
    ]


def chosen_decomposition(wildcards):
    """The decomposition table of the configured k and N."""
    return f"{DECOMPOSITION}/params.csv".format(dataset=wildcards.dataset, k=K, n=N)


def sweep_tables(wildcards):
    return [SWEEP.format(dataset=wildcards.dataset, n=n) for n in STUDY.sweep_n]


def chunk_rows(wildcards):
    return [int(wildcards.start), int(wildcards.stop)]


def decomposition_chunks(wildcards):
    return expand(
        f"{DECOMPOSITION}/chunks/{{chunk}}.csv",
        dataset=wildcards.dataset,
        k=wildcards.k,
        n=wildcards.n,
        chunk=CHUNKS,
    )


# The decomposition's passes (actiondecomp.chunked.run_pass), each a job per chunk
# writing the chunk's state: the cohort estimator's pass 0 (its prior, of every trial)
# and pass 1; least squares' pass 1 and its cohort passes. The last pass writes
# chunks/ (the chunk's table and state); the only chunk of a cohort runs every pass
# in that one job.
FIRST_PASS = 0 if STUDY.estimator == "cohort" else 1
LAST_PASS = 1 + STUDY.cohort_passes
WHOLE_COHORT = len(CHUNKS) == 1


def chunk_index(wildcards):
    """The chunk's position in the cohort (None for pass 0: every trial)."""
    chunk = f"rows{wildcards.start}-{wildcards.stop}"
    return CHUNKS.index(chunk) if chunk in CHUNKS else None


def pass_chunks(p):
    return [f"rows0-{STUDY.n_trials}"] if p == 0 else CHUNKS


def pass_states(wildcards, p=None):
    """The states pass p of a chunk reads (default the job's pass, decompose_chunk's the
    last): pass p - 1's, of every chunk (least squares' pool) or of the prior."""
    p = int(getattr(wildcards, "p", LAST_PASS) if p is None else p)
    if WHOLE_COHORT or p == FIRST_PASS:
        return []
    return expand(
        f"{PASSES}/pass{p - 1}/{{chunk}}.npz",
        dataset=wildcards.dataset,
        k=wildcards.k,
        n=wildcards.n,
        chunk=pass_chunks(p - 1),
    )


def cohort_pass_files(dataset):
    """Every state file of the passes before the last."""
    where = SimpleNamespace(dataset=dataset, k=K, n=N)
    return [
        f for p in range(FIRST_PASS + 1, LAST_PASS + 1) for f in pass_states(where, p)
    ]


def manifest_inputs(wildcards):
    """The manifest and every file it lists (as load_study read them), so editing one
    reruns the import."""
    return [STUDY.manifest, *STUDY.captures]


def capture_hashes(wildcards):
    """SHA-256 of the manifest and of every file it lists.  A params value: Snakemake
    reruns the import when a capture's content changes, also when its timestamp
    did not (a copy made with cp -p or rsync -a)."""
    from actiondecomp.importer.manifest import file_sha256

    return {p: file_sha256(p) for p in manifest_inputs(wildcards) if os.path.isfile(p)}


def print_summary(path):
    """The run summary on the console when a run ends (its warnings would otherwise
    stay in per-job logs)."""
    if os.path.exists(path):
        with open(path) as fh:
            print(f"\n{fh.read()}", flush=True)


def calibration_batches(wildcards):
    return [
        f"{CALIBRATION}/batches/batch{b}.csv"
        for b in range(len(STUDY.calibration_jobs))
    ]


# The model comparison's fit files (workflow/rules/compare.smk): the Gaussian models'
# orders in COMPARE_JOBS jobs of about equal cost, one job for the linear models.
COMPARE_JOBS = 2
COMPARE_FITS = f"{COMPARE_DIR}/fits"
COMPARE_GAUSSIANS = f"{COMPARE_FITS}/gaussians{{job}}.npz"
COMPARE_LINEAR = f"{COMPARE_FITS}/linear.npz"


# The comparison's fixed-width N whose fits are the decomposition's (same k and N).
SHARED_N = N if STUDY.compare.n_components == K else None


def compare_gaussian_jobs():
    """The Gaussian models' orders of each compare_gaussians job: [{model: [orders]}]
    (N shared by both models in one job). Cost per N: N^3 for the fixed widths (none
    for the study's own N with the study's k: the decomposition's fits are reused),
    twice N^3 for the free ones (about what the study's fits take); the largest first,
    each to the cheapest job so far."""
    orders = STUDY.compare.orders
    fixed, free = set(orders["gaussian_fixed"]), set(orders["gaussian_free"])

    def cost(n):
        return n**3 * ((n in fixed and n != SHARED_N) + 2 * (n in free))

    units = sorted(fixed | free, key=lambda n: (-cost(n), n))
    jobs = [{"cost": 0, "n": []} for _ in range(COMPARE_JOBS)]
    for n in units:
        job = min(jobs, key=lambda j: j["cost"])
        job["cost"] += cost(n)
        job["n"].append(n)
    return [
        {
            "gaussian_fixed": sorted(fixed & set(j["n"])),
            "gaussian_free": sorted(free & set(j["n"])),
        }
        for j in jobs
    ]


def shared_fixed_fits(wildcards):
    """The decomposition's chunk states when this compare_gaussians job fits the study's
    own model (fixed widths, the study's k and N): compare_gaussians.py reads their fits
    instead of fitting those series again (and fits them itself if the comparison's
    cohort is not the decomposition's)."""
    if STUDY.estimator != "lsq":
        # the comparison's models are least-squares fits: the cohort fits are not theirs
        return []
    job = compare_gaussian_jobs()[int(wildcards.job)]
    return chunk_states(wildcards) if SHARED_N in job["gaussian_fixed"] else []


def chunk_states(wildcards):
    """The study decomposition's chunk states after its last pass (decompose_chunk's ``state``)."""
    return expand(
        f"{DECOMPOSITION}/chunks/{{chunk}}.npz",
        dataset=wildcards.dataset,
        k=K,
        n=N,
        chunk=CHUNKS,
    )


def compare_fit_files(wildcards):
    """Every fit file the comparison assembles."""
    jobs = range(len(compare_gaussian_jobs()))
    return [
        *(COMPARE_GAUSSIANS.format(dataset=wildcards.dataset, job=j) for j in jobs),
        COMPARE_LINEAR.format(dataset=wildcards.dataset),
    ]


def provenance_results(wildcards):
    """Every result file of the run: the default target's files and the files
    they are made from (bundle, decomposition, its chunks' tables and states and its
    passes' states, sweep tables,
    the model comparison's fit files: compare_fit_files of compare.smk)."""
    d = wildcards.dataset
    files = [
        BUNDLE.format(dataset=d),
        *decomposition_chunks(SimpleNamespace(dataset=d, k=K, n=N)),
        *chunk_states(wildcards),
        *cohort_pass_files(d),
        chosen_decomposition(wildcards),
        *sweep_tables(wildcards),
        *compare_fit_files(wildcards),
        *rule_outputs(STUDY_RULES + COMPARE_RULES + CHECK_RULES, d),
    ]
    return list(dict.fromkeys(files))


def provenance_captures(wildcards):
    """The input capture files: a manifest run's manifest and every file it
    lists (a simulated run has none: its settings are the config)."""
    return manifest_inputs(wildcards) if STUDY.source == "manifest" else []


# What the report calls a figure's table and images.
FIGURE_FILES = {"table": "csv", "png": "png", "svg": "svg"}
FILE_LABELS = {"table": "table (CSV)", "png": "figure (PNG)", "svg": "figure (SVG)"}


def figure(name, ext, folder=FIGURES):
    return f"{folder}/{name}.{ext}"


def report_outputs(
    paths, caption, category, subcategory=None, label_key="file", **labels
):
    """Named outputs shown in the HTML report, for ``output: **report_outputs(...)``.

    paths: {output name: (path, label)}, the label shown as ``label_key``;
    caption, category, subcategory: as in snakemake's report(); labels: the
    labels every file shares (e.g. figure="Fig. 4").
    """
    return {
        name: report(
            path,
            caption=caption,
            category=category,
            subcategory=subcategory,
            labels={**labels, label_key: label},
        )
        for name, (path, label) in paths.items()
    }


def figure_outputs(stem):
    """{table, png, svg: (path, label)} of one figure and its tidy table."""
    return {
        name: (figure(stem, ext), FILE_LABELS[name])
        for name, ext in FIGURE_FILES.items()
    }
