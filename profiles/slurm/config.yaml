# Slurm profile: snakemake --executor slurm --profile profiles/slurm [-j N]
# Needs the `cluster` extra (pip install -e '.[cluster]':
# snakemake-executor-plugin-slurm 2.8.0). Run Snakemake itself on the login
# node (in tmux/screen): it submits one sbatch job per rule instance and polls.
# Tested by tests/cluster/run_cluster_test.sh on a one-node Slurm 22.05 cluster
# (make test-cluster); see tests/cluster/README.md.
#
# Site settings this file cannot know: put them on the command line or in a
# copy of this profile, e.g.
#   --default-resources slurm_account=myproj slurm_partition=cpu   (replaces the
#     whole default-resources below: repeat mem_mb and runtime then)
#   --slurm-status-command squeue   (clusters without slurmdbd/sacct)
executor: slurm
# at most this many jobs queued or running at once
jobs: 50
# shared file systems (NFS, Lustre) can show a finished job's outputs late
latency-wait: 60
rerun-incomplete: true
# one retry for transient node trouble; runtime and mem_mb stay the same
retries: 1

# Every rule: one CPU (rules that declare threads get that many CPUs: the
# plugin asks for --cpus-per-task=threads), 1 GB and 30 min. Measured on the
# full study (1,000 trials): the largest job peaks at ~270 MB RSS and the
# slowest ordinary one takes seconds, so this is ample headroom, not a fit.
default-resources:
  mem_mb: 1000
  runtime: 30

# The heavy rules: the chunked decomposition, the per-N sweep (one job per N,
# threads: 1), the calibration batches (each a cohort simulation +
# decomposition + tests, n_cohorts / batches times) and the model comparison.
# cpus_per_task equals each rule's threads (numba kernels);
# tests/cluster/test_slurm_profile.py fails when the two drift apart.
set-resources:
  # two CPUs for the least-squares search's kernels; the cohort estimator (the default)
  # runs on one (the rule then declares threads: 1)
  decompose_chunk:
    cpus_per_task: 2
    mem_mb: 2000
    runtime: 60
  # the earlier passes of the same chunks (decompose_chunk is the last one; pass 0,
  # the cohort estimator's prior, reads every trial)
  decompose_pass:
    cpus_per_task: 2
    mem_mb: 2000
    runtime: 60
  sweep:
    cpus_per_task: 1
    mem_mb: 2000
    runtime: 60
  calibration_batch:
    cpus_per_task: 1
    mem_mb: 2000
    runtime: 240
  # the model comparison's Gaussian fits (two jobs, one thread each); compare_models assembles them
  compare_gaussians:
    cpus_per_task: 1
    mem_mb: 2000
    runtime: 60
  # the quality-control page (one thumbnail per trial)
  qc_page:
    cpus_per_task: 2
    mem_mb: 2000
    runtime: 60
  compare_models:
    cpus_per_task: 1
    mem_mb: 2000
    runtime: 60
