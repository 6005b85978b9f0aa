# Snakemake workflow profile for a SLURM cluster (snakemake-executor-plugin-slurm).
#   snakemake --workflow-profile profiles/slurm            # submit every job to SLURM
#   snakemake --workflow-profile profiles/slurm -n         # check what would be submitted
# Each rule already declares threads, mem_mb and runtime (minutes); the values below only
# raise them where a cluster run of the paper-fidelity config needs more. Set your account and
# partition with --default-resources slurm_account=... slurm_partition=... or edit below.
executor: slurm
jobs: 100
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
default-resources:
  mem_mb: 2000
  runtime: 60
  slurm_partition: ""
  slurm_account: ""
set-resources:
  simulate:
    mem_mb: 4000
    runtime: 2880
  benchmark_integrator:
    mem_mb: 8000
    runtime: 240
