# Run length (Fig. 6, "what sets Sr_c"; issue 13): overdamped onset runs that stop a few periods
# after their first attraction-driven contact (`sheared onset-run`, sheared.onset_runs), one job
# per (gamma0, Sr) of the config's run_length section, and the onset-period law fitted to them
# with Sr_c against run length (`sheared run-length`, sheared.analysis.run_length). The N = 500
# runs on the authors' seed (benchmarks/run_length.py, ~35 CPU minutes) are too slow for the
# default workflow: Fig. 6 shows the committed copies run_length.compare (data/simulations/,
# provenance in data/simulations/README.md; the authors' phi = 0.40 and 0.50 seeds and a fresh
# phi = 0.50 packing) beside the workflow's own N = 100 ladder, each file fitted on its own.
import shlex

from sheared.code_dependencies import module_file
from sheared.config import path_list
from sheared.onset_runs import ladder_runs, runtime_minutes

RUN_LENGTH_DIR = f"{RESULTS}/run_length"
RUN_LENGTH_RUNS = ladder_runs(config["run_length"])
# an authors' seed file (run_length.seed_file) is read relative to the workflow folder
RUN_LENGTH_SEED = (
    str(Path(workflow.basedir) / config["run_length"]["seed_file"])
    if config["run_length"]["seed_file"]
    else ""
)
# run_length.compare: one file or a list of files ("" or [] for none), each its own group
RUN_LENGTH_COMPARE = path_list(config["run_length"]["compare"], workflow.basedir)


rule onset_run:
    input:
        seed=[RUN_LENGTH_SEED] if RUN_LENGTH_SEED else [],
        # the driver only: like `simulate`, an onset run does not list the engine it imports
        # (a refactoring of the kernels or of the analysis helpers must not rerun the runs)
        code=str(module_file("sheared.onset_runs")),
    output:
        f"{RUN_LENGTH_DIR}/runs/{{onset}}.json",
    wildcard_constraints:
        onset="|".join(RUN_LENGTH_RUNS),
    params:
        spec=lambda wildcards: RUN_LENGTH_RUNS[wildcards.onset],
        extra=config["run_length"]["extra_periods"],
        seed_file=f"--seed-file {shlex.quote(RUN_LENGTH_SEED)}" if RUN_LENGTH_SEED else "",
        skipping="--period-skipping" if config["run_length"]["period_skipping"] else "",
    log:
        f"{RESULTS}/logs/onset_run/{{onset}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/onset_run/{{onset}}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        # minutes; an N = 500 run of the authors' length may take hours (authors.yaml)
        runtime=lambda wc: runtime_minutes(RUN_LENGTH_RUNS[wc.onset]),
    conda:
        SHEARED_ENV
    shell:
        "NUMBA_NUM_THREADS=1 sheared onset-run --phi {params.spec[phi]} -N {params.spec[N]}"
        " --seed {params.spec[seed]} --gamma0 {params.spec[gamma0]} --Sr {params.spec[Sr]}"
        " --max-periods {params.spec[max_periods]} --extra {params.extra} {params.seed_file}"
        " --steps-per-period {params.spec[steps_per_period]}"
        " {params.skipping}"
        " -o {output:q}"
        " > {log:q} 2>&1"


rule run_length:
    input:
        onsets=expand(f"{RUN_LENGTH_DIR}/runs/{{onset}}.json", onset=RUN_LENGTH_RUNS),
        compare=RUN_LENGTH_COMPARE,
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        f"{FITS_DIR}/run_length.nc",
    params:
        compare=" ".join(f"--compare {shlex.quote(p)}" for p in RUN_LENGTH_COMPARE),
        default_periods=config["sweeps"]["oscillatory"]["periods"],
        authors_periods=config["run_length"]["authors_periods"],
        gamma0_ref=config["run_length"]["gamma0"][0],
    log:
        f"{RESULTS}/logs/run_length.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/run_length.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared run-length {input.onsets:q} {params.compare} --default-periods"
        " {params.default_periods} --authors-periods {params.authors_periods} --gamma0-ref"
        " {params.gamma0_ref} -o {output:q} > {log:q} 2>&1"


# What inertia and pre-shear change in the onset (report, "What sets Sr_c"; issue 13): the
# measurements take hours at N = 500, so the workflow reads committed copies of the benchmark
# results named by protocol_effects.inertia / .pre_shear (data/simulations/, relative to the
# workflow folder; "" = not measured) and writes their numbers as one product.
PROTOCOL_EFFECTS = {
    key: str(Path(workflow.basedir) / path)
    for key, path in config["protocol_effects"].items()
    if path
}


rule protocol_effects:
    input:
        measured=list(PROTOCOL_EFFECTS.values()),
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        f"{FITS_DIR}/protocol_effects.nc",
    params:
        files=" ".join(
            f"--{key.replace('_', '-')} {shlex.quote(path)}"
            for key, path in PROTOCOL_EFFECTS.items()
        ),
    log:
        f"{RESULTS}/logs/protocol_effects.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/protocol_effects.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        SHEARED_ENV
    shell:
        "sheared protocol-effects {params.files} -o {output:q} > {log:q} 2>&1"
