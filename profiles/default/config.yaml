# Default workflow profile: Snakemake reads it by itself whenever `--workflow-profile` is not
# given (README, "After an interruption"). Options on the command line override it.
#   snakemake --cores 2                               # uses this profile
#   snakemake --workflow-profile none --cores 2       # ignores it
#   snakemake --workflow-profile profiles/slurm ...   # the cluster profile instead
#
# Rerunning the same command after an interruption resumes: jobs that were cut off are rerun
# (their simulations continue from RUN.nc.checkpoint.npz) instead of Snakemake stopping with
# an IncompleteFilesException. After a hard kill (kill -9, a lost terminal, a crash) run
# `snakemake --unlock` once first: the killed run's lock on the working directory remains.
rerun-incomplete: true
# Independent jobs go on when one fails (one failed run does not stop the others); the
# workflow still ends with an error and names the failed job's log.
keep-going: true
# Outputs on a slow (network) filesystem may appear a few seconds late.
latency-wait: 10
# For a quieter console (no per-job blocks, progress lines only), add `--quiet rules` to the
# command or uncomment:
# quiet: [rules]
