"""Plumbing of the Snakemake workflow (Snakefile, workflow/rules, workflow/scripts).

Nothing here is science: it turns the validated config into keyword arguments
of the library, splits trials into jobs, writes outputs atomically and
reproducibly, records provenance and turns bad input into one-line errors.  The
workflow's scripts are ``run_script(snakemake, main)`` around a few library
calls.  Science modules never import this package.

    io          atomic_path, remove_stale_temporaries, write_csv / write_text / write_json,
                read_table (figures are saved by `actiondecomp.plotting.save_figure`)
    runner      run_script, set_threads, error_line, system_error_line
    chunks      chunk_ranges, chunk_label
    study       load_study, StudyConfig: the config loaded once (every check and default, in
                one order), as the typed records the rules read
    config      the steps load_study runs: coerce_cli_strings, check_schema, study_trials,
                check_config (check_fit_section, check_names), readable_validation_error
    configfile  read_config_file, read_config_files, ignored_empty_mappings: config files read
                strictly (duplicate keys, YAML bombs, folders, binary files) before their values
    provenance  file_hashes, bundle_inputs, git_revision, git_dirty, package_versions, provenance
    trials      check_trials, read_chunk, study_rows, read_study_table (a table's trials with
                the study's classes)

Seeds of calibration batches: `actiondecomp.seeds`.
Population filtering: `actiondecomp.populations`.
"""


from .._lazy import keep_functions, lazy_names

_LAZY = {
    "chunk_label": "chunks",
    "chunk_ranges": "chunks",
    "FIT_SECTIONS": "config",
    "check_config": "config",
    "check_fit_section": "config",
    "check_schema": "config",
    "coerce_cli_strings": "config",
    "readable_validation_error": "config",
    "strict_validator": "config",
    "StudyTrials": "config",
    "study_trials": "config",
    "FLOAT_FORMAT": "io",
    "atomic_path": "io",
    "read_table": "io",
    "remove_stale_temporaries": "io",
    "write_csv": "io",
    "write_json": "io",
    "write_text": "io",
    "PACKAGES": "provenance",
    "bundle_inputs": "provenance",
    "file_hashes": "provenance",
    "git_dirty": "provenance",
    "git_revision": "provenance",
    "package_versions": "provenance",
    "provenance": "provenance",
    "BAD_INPUT": "runner",
    "SYSTEM_ERRORS": "runner",
    "error_line": "runner",
    "run_script": "runner",
    "set_threads": "runner",
    "system_error_line": "runner",
    "check_trials": "trials",
    "read_chunk": "trials",
    "read_study_table": "trials",
    "study_rows": "trials",
}

__all__ = [
    "atomic_path", "remove_stale_temporaries", "FLOAT_FORMAT", "write_csv", "read_table", "write_text", "write_json",
    "BAD_INPUT", "SYSTEM_ERRORS", "error_line", "system_error_line", "run_script", "set_threads",
    "chunk_ranges", "chunk_label",
    "FIT_SECTIONS", "check_fit_section", "check_schema", "check_config", "coerce_cli_strings",
    "readable_validation_error", "strict_validator", "StudyTrials", "study_trials",
    "PACKAGES", "bundle_inputs", "file_hashes", "git_revision", "git_dirty", "package_versions", "provenance",
    "check_trials", "read_chunk", "read_study_table", "study_rows",
]

__getattr__, __dir__ = lazy_names(__name__, _LAZY)
keep_functions(__name__, ('provenance',))
