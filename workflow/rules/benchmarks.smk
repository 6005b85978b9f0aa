# Integrator benchmarks (not part of `all`): `snakemake --cores 1 benchmarks`.
import os

# Each runs on one thread (numba's), but for `threads`, which measures threads: timings compare
# integrators measured in the same job. The benchmarks are listed once, in BENCHMARKS
# (common.smk).

# Shared by the four rules below, which differ only in the files their scripts write.
BENCHMARK_RULE = dict(
    log=f"{RESULTS}/logs/benchmarks/{{name}}.log",
    benchmark=f"{RESULTS}/benchmarks/rules/benchmark_{{name}}.tsv",
    mem_mb=lambda wc: BENCHMARKS[wc.name].mem_mb,
    runtime=lambda wc: BENCHMARKS[wc.name].runtime,
    threads=lambda wc: BENCHMARKS[wc.name].threads,
    shell="SHEARED_BENCHMARK_DIR={params.outdir:q} NUMBA_NUM_THREADS={threads} "
    "python {input.script:q} > {log:q} 2>&1",
)


rule benchmark_summary:
    input:
        unpack(benchmark_inputs),
    output:
        f"{BENCHMARKS_DIR}/{{name}}.json",
    wildcard_constraints:
        name=benchmarks_writing("json"),
    log:
        BENCHMARK_RULE["log"],
    benchmark:
        BENCHMARK_RULE["benchmark"]
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
    threads: BENCHMARK_RULE["threads"]
    resources:
        mem_mb=BENCHMARK_RULE["mem_mb"],
        runtime=BENCHMARK_RULE["runtime"],
    conda:
        SHEARED_ENV
    shell:
        BENCHMARK_RULE["shell"]


rule benchmark_integrator:
    input:
        unpack(benchmark_inputs),
    output:
        f"{BENCHMARKS_DIR}/{{name}}.nc",
        f"{BENCHMARKS_DIR}/{{name}}.pdf",
        f"{BENCHMARKS_DIR}/{{name}}.png",
    wildcard_constraints:
        name=benchmarks_writing("nc", "pdf", "png"),
    log:
        BENCHMARK_RULE["log"],
    benchmark:
        BENCHMARK_RULE["benchmark"]
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
    threads: BENCHMARK_RULE["threads"]
    resources:
        mem_mb=BENCHMARK_RULE["mem_mb"],
        runtime=BENCHMARK_RULE["runtime"],
    conda:
        SHEARED_ENV
    shell:
        BENCHMARK_RULE["shell"]


rule benchmark_dataset:
    input:
        unpack(benchmark_inputs),
    output:
        f"{BENCHMARKS_DIR}/{{name}}.nc",
    wildcard_constraints:
        name=benchmarks_writing("nc"),
    log:
        BENCHMARK_RULE["log"],
    benchmark:
        BENCHMARK_RULE["benchmark"]
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
    threads: BENCHMARK_RULE["threads"]
    resources:
        mem_mb=BENCHMARK_RULE["mem_mb"],
        runtime=BENCHMARK_RULE["runtime"],
    conda:
        SHEARED_ENV
    shell:
        BENCHMARK_RULE["shell"]


rule benchmark_summary_figure:
    input:
        unpack(benchmark_inputs),
    output:
        f"{BENCHMARKS_DIR}/{{name}}.json",
        f"{BENCHMARKS_DIR}/{{name}}.pdf",
        f"{BENCHMARKS_DIR}/{{name}}.png",
    wildcard_constraints:
        name=benchmarks_writing("json", "pdf", "png"),
    log:
        BENCHMARK_RULE["log"],
    benchmark:
        BENCHMARK_RULE["benchmark"]
    params:
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
    threads: BENCHMARK_RULE["threads"]
    resources:
        mem_mb=BENCHMARK_RULE["mem_mb"],
        runtime=BENCHMARK_RULE["runtime"],
    conda:
        SHEARED_ENV
    shell:
        BENCHMARK_RULE["shell"]


rule benchmarks:
    input:
        [f"{BENCHMARKS_DIR}/{name}.{ext}" for name, b in BENCHMARKS.items() for ext in b.writes],
