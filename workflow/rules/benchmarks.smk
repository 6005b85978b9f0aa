# Integrator benchmarks (not part of `all`): `snakemake --cores 1 benchmarks`.
import os
from collections import namedtuple

# Each runs on one thread: timings compare integrators measured in the same job.

Benchmark = namedtuple("Benchmark", "writes runtime mem_mb needs")
BENCHMARKS_DIR = f"{RESULTS}/benchmarks"
BENCHMARK_SCRIPTS = Path(workflow.basedir) / "benchmarks"
# Every benchmark, once: the script benchmarks/<name>.py, the kinds of file it writes
# (<name>.<ext> in results/benchmarks/), its runtime (minutes), memory (MB) and the other
# benchmarks' results it reads.
BENCHMARKS = {
    "engine": Benchmark(("json",), 30, 2000, ()),
    "steady_physics": Benchmark(("json",), 60, 2000, ()),
    "work_precision": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    # the pre-sheared state work_precision.py leaves beside its results
    "linear_solvers": Benchmark(("json",), 30, 2000, ("work_precision.nc",)),
    "irreversibility_floor": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    "stability": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    "scaling": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    "attraction_onset": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    "spurious_contacts": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    # ~45 CPU minutes (Verlet runs); its runs are kept and reused by the script
    "inertial_contacts": Benchmark(("nc",), 120, 2000, ()),
}


def benchmarks_writing(*exts):
    """Wildcard constraint: the benchmarks whose files are exactly ``exts``."""
    return "|".join(name for name, b in BENCHMARKS.items() if b.writes == exts)


def benchmark_script(wildcards):
    return str(BENCHMARK_SCRIPTS / f"{wildcards.name}.py")


def benchmark_inputs(wildcards):
    """The script, the code it runs (sheared.code_dependencies) and the results it reads."""
    script = benchmark_script(wildcards)
    needs = [f"{BENCHMARKS_DIR}/{f}" for f in BENCHMARKS[wildcards.name].needs]
    return {"script": script, "code": code_inputs(script), "needs": needs}


# Shared by the three rules below, which differ only in the files their scripts write.
BENCHMARK_RULE = dict(
    log=f"{RESULTS}/logs/benchmarks/{{name}}.log",
    benchmark=f"{RESULTS}/benchmarks/rules/benchmark_{{name}}.tsv",
    mem_mb=lambda wc: BENCHMARKS[wc.name].mem_mb,
    runtime=lambda wc: BENCHMARKS[wc.name].runtime,
    shell="SHEARED_BENCHMARK_DIR={params.outdir:q} NUMBA_NUM_THREADS=1 "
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
    threads: 1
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
    threads: 1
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
    threads: 1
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
