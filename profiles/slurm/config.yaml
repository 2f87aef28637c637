__use_yte__: true
# Run every job of the workflow as a SLURM job through Snakemake's own
# executor plugin (snakemake-executor-plugin-slurm, pinned in
# requirements-slurm.lock).  Start Snakemake on a login node:
#
#   export BONDCONTACT_SLURM_PARTITION=<partition>   # else: the cluster's default
#   export BONDCONTACT_SLURM_ACCOUNT=<account>       # else: none / the plugin guesses
#   snakemake --profile profiles/slurm --configfile config/config.yaml
#
# Options given on the command line override those here; a rule's own
# threads/resources override default-resources.  See README, "Running on a
# cluster".
__definitions__:
  - import os

executor: slurm
# At most this many SLURM jobs queued or running at once.
jobs: 50
default-resources:
  mem_mb: 1000
  runtime: 30            # minutes, becomes sbatch --time
  ?if os.environ.get("BONDCONTACT_SLURM_PARTITION"):
    slurm_partition: ?os.environ["BONDCONTACT_SLURM_PARTITION"]
  ?if os.environ.get("BONDCONTACT_SLURM_ACCOUNT"):
    slurm_account: ?os.environ["BONDCONTACT_SLURM_ACCOUNT"]

# Ask squeue, not sacct, for job states: works on clusters without
# accounting (slurmdbd) too; needs MinJobAge (scontrol show config) >= 3x
# the first check delay below, otherwise the plugin falls back to sacct.
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 20

# Output files may appear late on a shared file system.
latency-wait: 60
# One more attempt for jobs lost to node failures or preemption.
retries: 1
rerun-incomplete: true
printshellcmds: true
# Let the other cases finish when one fails; a rerun resumes from them.
keep-going: true
