# Snakemake workflow profile for a SLURM cluster (snakemake-executor-plugin-slurm, installed
# with `pip install -e ".[slurm]"`). docs/cluster.md has the commands; in short:
#   export SHEARED_SLURM_PARTITION=... SHEARED_SLURM_ACCOUNT=...   # or leave unset: see below
#   snakemake --workflow-profile profiles/slurm -n    # what would be submitted
#   snakemake --workflow-profile profiles/slurm       # submit every job with sbatch
# Partition and account come from those two environment variables, or from the command line
# (`--default-resources slurm_partition=P slurm_account=A`, which replaces this block). Unset or
# empty, the plugin takes the cluster's default partition and guesses the account (or submits
# without one). No file needs editing.
#
# Each rule declares its threads, mem_mb and runtime (minutes) once, in workflow/rules/*.smk;
# this profile declares none. `simulate` scales its memory and time with Snakemake's `attempt`,
# so with `retries` below a run killed for exceeding its memory or time request is resubmitted
# with twice the request, and resumes from its checkpoint (RUN.nc.checkpoint.npz).
executor: slurm
jobs: 100
retries: 1
latency-wait: 60
rerun-incomplete: true
printshellcmds: true
default-resources:
  slurm_partition: "__import__('os').environ.get('SHEARED_SLURM_PARTITION', '')"
  slurm_account: "__import__('os').environ.get('SHEARED_SLURM_ACCOUNT', '')"
