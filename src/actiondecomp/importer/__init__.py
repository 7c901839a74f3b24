"""Import users' motion capture into trials and trial bundles.

    import actiondecomp as ad
    trial = ad.read_trial("S03_cmj.c3d", mirror_missing_side=True)
    trial.angles            # (T, 6) degrees, JOINTS order, flexion/dorsiflexion +
    bundle = ad.import_manifest("trials.csv", "data/imported")   # same bundle as the simulator's

    actiondecomp import MANIFEST OUT_BUNDLE [--options-json JSON] [--option K=V ...]
    (python -m actiondecomp.importer ... is the same command)

Modules, in the order a file goes through them:

    readers/     file -> RawCapture (C3D, OpenSim .mot/.sto, wide CSV), channel matching
    options      ImportOptions: the options of read_trial, validated in one place
    segment      the jump's cut by jump_type (countermovement, squat, drop), gap filling, resampling
    trial        read_trial: one file -> Trial (read -> channels -> units -> segment -> resample)
    manifest     read_manifest (the one manifest reader), import_manifest -> Bundle
    cli          the arguments of ``actiondecomp import`` (the command line: actiondecomp.cli)

(A package with ``__main__.py`` rather than a module so that ``python -m`` does
not re-execute a module the package ``__init__`` has already imported.)

Every problem with the input raises :class:`TrialImportError` (a ValueError)
whose message is one line ``FILE: trial ID: PROBLEM``; a manifest's problems
are found all at once and raised together (``err.errors``, one per problem;
``str(err)`` joins them on one line).
"""


from .._lazy import lazy_names

_LAZY = {
    "MANIFEST_METADATA": "manifest",
    "MANIFEST_OPTIONAL": "manifest",
    "MANIFEST_REQUIRED": "manifest",
    "METADATA_PREFIX": "manifest",
    "import_manifest": "manifest",
    "manifest_files": "manifest",
    "manifest_populations": "manifest",
    "read_manifest": "manifest",
    "ImportOptions": "options",
    "TrialImportError": "readers",
    "Trial": "trial",
    "TrialImportWarning": "trial",
    "read_trial": "trial",
    "read_jumps": "trial",
}

__all__ = ["Trial", "ImportOptions", "read_trial", "read_jumps", "import_manifest", "read_manifest", "manifest_files",
           "manifest_populations", "MANIFEST_REQUIRED", "MANIFEST_OPTIONAL", "MANIFEST_METADATA",
           "METADATA_PREFIX", "TrialImportError", "TrialImportWarning"]

__getattr__, __dir__ = lazy_names(__name__, _LAZY)
