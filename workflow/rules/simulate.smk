# Simulations: one packing per (phi, N, seed), one run per sweep point.
from sheared.sweeps import RUN_ID_WILDCARD, packing_id, packing_parameters, run_config, run_ids


wildcard_constraints:
    run=RUN_ID_WILDCARD,
    packing=r"phi[0-9.eE+-]+_N[0-9]+_seed[0-9]+",


rule packing:
    output:
        f"{RESULTS}/packings/{{packing}}.dat",
    params:
        p=lambda wc: packing_parameters(config, wc.packing),
    log:
        f"{RESULTS}/logs/packing/{{packing}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/packing/{{packing}}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared pack --phi {params.p[phi]} -N {params.p[n_particles]} "
        "--size-ratio {params.p[size_ratio]} --volume-ratio {params.p[volume_ratio]} "
        "--seed {params.p[seed]} --min-gap {params.p[min_gap]} -o {output:q} > {log:q} 2>&1"


rule simulate:
    input:
        packing=lambda wc: f"{RESULTS}/packings/{packing_id(config, wc.run)}.dat",
    output:
        f"{RESULTS}/runs/{{run}}.nc",
    params:
        run=lambda wc, input: config_json_of(run_config(config, wc.run, input.packing)),
    log:
        f"{RESULTS}/logs/simulate/{{run}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/simulate/{{run}}.tsv"
    threads: 1
    # A retry (profiles/slurm: retries) after a kill for memory or time asks for twice as much.
    resources:
        mem_mb=lambda wc, attempt: 2000 * attempt,
        runtime=lambda wc, attempt: 24 * 60 * attempt,
    conda:
        SHEARED_ENV
    shell:
        "NUMBA_NUM_THREADS={threads} sheared simulate --config-json {params.run:q} "
        "-o {output:q} > {log:q} 2>&1"


rule runs:
    input:
        [f"{RESULTS}/runs/{rid}.nc" for rid in run_ids(config)],
