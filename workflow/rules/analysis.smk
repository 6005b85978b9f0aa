# Analysis: one product per run, the tables over runs, the fits, the Hamaker constant and the
# phase diagram. Each aggregate lists exactly the runs its consumers need, so a target schedules
# only those (Fig. 3 needs the runs at analysis.budget_phi, Fig. 4 the microstructure runs).
from sheared.sweeps import budget_run_ids, microstructure_run_ids, run_ids, snapshot_run_id


rule analyse_run:
    input:
        run=f"{RESULTS}/runs/{{run}}.nc",
        code=RUN_ANALYSIS_CODE,
    output:
        f"{ANALYSIS_DIR}/runs/{{run}}.nc",
    log:
        f"{RESULTS}/logs/analyse_run/{{run}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/analyse_run/{{run}}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        SHEARED_ENV
    shell:
        "sheared analyse {input.run:q} -o {output:q} > {log:q} 2>&1"


rule aggregate_viscosity:
    input:
        products=analyses(run_ids(config)),
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        oscillatory=f"{TABLES_DIR}/oscillatory.nc",
        steady=f"{TABLES_DIR}/steady.nc",
    log:
        f"{RESULTS}/logs/aggregate_viscosity.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/aggregate_viscosity.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        SHEARED_ENV
    shell:
        "sheared aggregate viscosity {input.products:q} --oscillatory-out {output.oscillatory:q}"
        " --steady-out {output.steady:q} > {log:q} 2>&1"


rule aggregate_microstructure:
    input:
        products=analyses(microstructure_run_ids(config)),
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        f"{TABLES_DIR}/microstructure.nc",
    log:
        f"{RESULTS}/logs/aggregate_microstructure.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/aggregate_microstructure.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        SHEARED_ENV
    shell:
        "sheared aggregate microstructure {input.products:q} -o {output:q} > {log:q} 2>&1"


rule stress_budget:
    input:
        products=analyses(budget_run_ids(config)),
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        f"{TABLES_DIR}/budget.nc",
    log:
        f"{RESULTS}/logs/stress_budget.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/stress_budget.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared aggregate budget {input.products:q} -o {output:q} > {log:q} 2>&1"


rule fit_rheology:
    input:
        oscillatory=rules.aggregate_viscosity.output.oscillatory,
        steady=rules.aggregate_viscosity.output.steady,
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        f"{FITS_DIR}/rheology.nc",
    params:
        n_boot=config["analysis"]["n_boot"],
        seed=config["analysis"]["seed"],
    log:
        f"{RESULTS}/logs/fit_rheology.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/fit_rheology.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    conda:
        SHEARED_ENV
    shell:
        "sheared fit rheology --oscillatory {input.oscillatory:q} --steady {input.steady:q}"
        " --n-boot {params.n_boot} --seed {params.seed} -o {output:q} > {log:q} 2>&1"


rule fit_microstructure:
    input:
        microstructure=rules.aggregate_microstructure.output[0],
        rheology=rules.fit_rheology.output[0],
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        f"{FITS_DIR}/microstructure.nc",
    log:
        f"{RESULTS}/logs/fit_microstructure.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/fit_microstructure.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    conda:
        SHEARED_ENV
    shell:
        "sheared fit microstructure --microstructure {input.microstructure:q}"
        " --rheology {input.rheology:q} -o {output:q} > {log:q} 2>&1"


rule hamaker:
    input:
        master_curve=rules.ingest_experiments.output.master_curve,
        rheology=rules.fit_rheology.output[0],
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        f"{FITS_DIR}/hamaker.nc",
    params:
        n_boot=config["analysis"]["n_boot"],
        seed=config["analysis"]["seed"],
    log:
        f"{RESULTS}/logs/hamaker.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/hamaker.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    conda:
        SHEARED_ENV
    shell:
        "sheared hamaker --master-curve {input.master_curve:q} --rheology {input.rheology:q}"
        " --n-boot {params.n_boot} --seed {params.seed} -o {output:q} > {log:q} 2>&1"


rule phase_diagram:
    input:
        hamaker=rules.hamaker.output[0],
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        f"{FITS_DIR}/phase_diagram.nc",
    log:
        f"{RESULTS}/logs/phase_diagram.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/phase_diagram.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared phase-diagram --hamaker {input.hamaker:q} -o {output:q} > {log:q} 2>&1"


# Fig. 4d's clusters: one run (sheared.sweeps.snapshot_run_id) at its last frame.
rule cluster_snapshot:
    input:
        run=f"{RESULTS}/runs/{snapshot_run_id(config)}.nc",
        code=WORKFLOW_ANALYSIS_CODE,
    output:
        f"{ANALYSIS_DIR}/cluster_snapshot.nc",
    log:
        f"{RESULTS}/logs/cluster_snapshot.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/cluster_snapshot.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared cluster-snapshot {input.run:q} -o {output:q} > {log:q} 2>&1"
