# Experimental data: the rheometer exports listed in the manifest become the oscillatory,
# master-curve and steady-shear products (Fig. 1 is rule fig1 in figures.smk). The default manifest
# lists the synthetic demonstration set; listing real exports there needs no change here.

from sheared.experiments.manifest import listed_files, resolve_manifest_path

# A relative manifest path resolves against the working directory, else against the workflow's
# folder. Its exports are inputs, so changed data trigger a rerun; reading it here validates it
# at parse time, so a bad manifest stops the workflow before any job runs.
EXPERIMENTS_MANIFEST = resolve_manifest_path(config["experiments"]["manifest"], workflow.basedir)
EXPERIMENTS_DIR = f"{RESULTS}/experiments"


rule ingest_experiments:
    input:
        manifest=EXPERIMENTS_MANIFEST,
        exports=listed_files(EXPERIMENTS_MANIFEST),
        code=EXPERIMENTS_CODE,
    output:
        oscillatory=f"{EXPERIMENTS_DIR}/oscillatory.nc",
        master_curve=f"{EXPERIMENTS_DIR}/master_curve.nc",
        steady=f"{EXPERIMENTS_DIR}/steady.nc",
    params:
        outdir=lambda wildcards, output: str(Path(output.oscillatory).parent),
        last_fraction=config["experiments"]["last_fraction"],
        min_points=config["experiments"]["min_points"],
        rtol=config["experiments"]["identity_rtol"],
    log:
        f"{RESULTS}/logs/ingest_experiments.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/ingest_experiments.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared ingest --manifest {input.manifest:q} -o {params.outdir:q}"
        " --last-fraction {params.last_fraction} --min-points {params.min_points}"
        " --identity-rtol {params.rtol} > {log:q} 2>&1"
