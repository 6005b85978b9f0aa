# Integrator benchmarks (not part of `all`): `snakemake --cores 1 benchmarks`.
import os

# Each runs on one thread: timings compare integrators measured in the same job.


rule benchmark_engine:
    input:
        script="benchmarks/engine.py",
    output:
        f"{RESULTS}/benchmarks/engine.json",
    log:
        f"{RESULTS}/logs/benchmarks/engine.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/benchmark_engine.tsv"
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        SHEARED_ENV
    shell:
        "SHEARED_BENCHMARK_DIR={params.outdir:q} NUMBA_NUM_THREADS=1 "
        "python {input.script} > {log:q} 2>&1"


rule benchmark_integrator:
    input:
        script="benchmarks/{name}.py",
    output:
        f"{RESULTS}/benchmarks/{{name}}.nc",
        f"{RESULTS}/benchmarks/{{name}}.pdf",
        f"{RESULTS}/benchmarks/{{name}}.png",
    wildcard_constraints:
        name="work_precision|irreversibility_floor|stability|scaling|attraction_onset|spurious_contacts",
    log:
        f"{RESULTS}/logs/benchmarks/{{name}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/benchmark_{{name}}.tsv"
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
    threads: 1
    resources:
        mem_mb=4000,
        runtime=120,
    conda:
        SHEARED_ENV
    shell:
        "SHEARED_BENCHMARK_DIR={params.outdir:q} NUMBA_NUM_THREADS=1 "
        "python {input.script} > {log:q} 2>&1"


rule benchmark_steady_physics:
    input:
        script="benchmarks/steady_physics.py",
    output:
        f"{RESULTS}/benchmarks/steady_physics.json",
    log:
        f"{RESULTS}/logs/benchmarks/steady_physics.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/benchmark_steady_physics.tsv"
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    conda:
        SHEARED_ENV
    shell:
        "SHEARED_BENCHMARK_DIR={params.outdir:q} NUMBA_NUM_THREADS=1 "
        "python {input.script} > {log:q} 2>&1"


# ~45 CPU minutes (Verlet runs); its runs are kept and reused by the script
rule benchmark_inertial_contacts:
    input:
        script="benchmarks/inertial_contacts.py",
    output:
        f"{RESULTS}/benchmarks/inertial_contacts.nc",
    log:
        f"{RESULTS}/logs/benchmarks/inertial_contacts.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/benchmark_inertial_contacts.tsv"
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=120,
    conda:
        SHEARED_ENV
    shell:
        "SHEARED_BENCHMARK_DIR={params.outdir:q} NUMBA_NUM_THREADS=1 "
        "python {input.script} > {log:q} 2>&1"


rule benchmarks:
    input:
        f"{RESULTS}/benchmarks/engine.json",
        f"{RESULTS}/benchmarks/steady_physics.json",
        expand(
            f"{RESULTS}/benchmarks/{{name}}.{{ext}}",
            name=[
                "work_precision",
                "irreversibility_floor",
                "stability",
                "scaling",
                "attraction_onset",
                "spurious_contacts",
            ],
            ext=["nc", "pdf", "png"],
        ),
        f"{RESULTS}/benchmarks/inertial_contacts.nc",
