# Experimental data: the rheometer exports listed in the manifest become the oscillatory,
# master-curve and steady-shear products, and Fig. 1 is drawn from them. The default manifest
# lists the synthetic demonstration set; listing real exports there needs no change here.

from sheared.experiments.manifest import listed_files, resolve_manifest_path

# A relative manifest path resolves against the working directory, else against the workflow's
# folder. Its exports are inputs, so changed data trigger a rerun; reading it here validates it
# at parse time, so a bad manifest stops the workflow before any job runs.
EXPERIMENTS_MANIFEST = resolve_manifest_path(config["experiments"]["manifest"], workflow.basedir)
EXPERIMENTS_DIR = f"{RESULTS}/experiments"
FIG1_STEM = f"{RESULTS}/figures/fig1_experiments"


rule ingest_experiments:
    input:
        manifest=EXPERIMENTS_MANIFEST,
        exports=listed_files(EXPERIMENTS_MANIFEST),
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


rule plot_experiments_fig1:
    input:
        oscillatory=rules.ingest_experiments.output.oscillatory,
        steady=rules.ingest_experiments.output.steady,
    output:
        expand(f"{FIG1_STEM}.{{ext}}", ext=config["figures"]["formats"]),
    params:
        indir=lambda wildcards, input: str(Path(input.oscillatory).parent),
        stem=lambda wildcards, output: str(Path(output[0]).with_suffix("")),
        formats=" ".join(config["figures"]["formats"]),
        dpi=config["figures"]["dpi"],
    log:
        f"{RESULTS}/logs/plot_experiments_fig1.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/plot_experiments_fig1.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared plot-experiments --input-dir {params.indir:q} -o {params.stem:q}"
        " --formats {params.formats} --dpi {params.dpi} > {log:q} 2>&1"
