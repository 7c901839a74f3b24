# Ingest: the trial bundle, from the simulator or from a manifest of captures.
# Only one of the two rules exists for a given config, so the bundle has one producer.


if STUDY.source == "simulate":

    rule simulate:
        output:
            directory(BUNDLE),
        log:
            f"{LOGS}/simulate.log",
        benchmark:
            f"{BENCH}/simulate.tsv"
        conda:
            ENV
        params:
            # all SimulationConfig fields, defaults filled in: a change to any of
            # them (and nothing else) reruns the simulation
            simulation=STUDY.simulation,
        script:
            "../scripts/simulate.py"

else:

    rule import_trials:
        input:
            manifest_inputs,
        output:
            directory(BUNDLE),
        log:
            f"{LOGS}/import_trials.log",
        benchmark:
            f"{BENCH}/import_trials.tsv"
        conda:
            ENV
        params:
            manifest=STUDY.manifest,
            # read_trial options (and any population_class of the user's) for every
            # trial; the study's classes are given at analysis (populations.classes)
            options=STUDY.import_options,
            inputs_sha256=capture_hashes,
        script:
            "../scripts/import_trials.py"
