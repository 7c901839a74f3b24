# Reproduce the paper's Figs 4-7 from the simulated cohort (or imported trials).
#   snakemake -j2                                   the study, results/<dataset>/
#   snakemake --report results/<dataset>/report.html  the HTML report afterwards
#   snakemake -j2 calibration                       false-positive rate and power of the tests
# The default target adds the alternative temporal models (results/<dataset>/compare/).
# Every script in workflow/scripts/ is named after the rule that runs it: a few lines over src/actiondecomp.
from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

from actiondecomp.pipeline.configfile import read_config_files

min_version("9.0")

# config.yaml and every --configfile read strictly before their values are used
# (actiondecomp.pipeline.configfile: a key given twice, a YAML bomb, a folder or a
# binary file are one line each); load_study checks them against the merged config.
try:
    CONFIG_FILES = read_config_files("config.yaml", workflow.overwrite_configfiles)
except ValueError as e:
    raise WorkflowError(str(e)) from None


configfile: "config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/ingest.smk"
include: "workflow/rules/decompose.smk"
include: "workflow/rules/sweep.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/provenance.smk"
include: "workflow/rules/compare.smk"
include: "workflow/rules/spm.smk"
include: "workflow/rules/summary.smk"
include: "workflow/rules/qc.smk"


# the report opens with the run summary (report_landing in common.smk)
report: report_landing()


rule all:
    default_target: True
    input:
        all_targets(),


# Snakemake's process lives as long as the run, and what parsing the workflow made
# (rules, config, the modules they import) lives with it: frozen, the garbage
# collector's full collections leave it out (a dry run of the miniature workflow
# 1.75 s instead of 2.5, measured)
import gc

gc.freeze()
