# Figures 1-5: PDF and PNG in results/figures/, drawn by `sheared figure figN`. The code the
# figure's command runs is an input (figure_code), so editing a figure script redraws that
# figure (and what depends on it) but never reruns a simulation or an analysis.
from sheared.sweeps import snapshot_run_id

# Shared by the five rules (each adds its config hash and its name for the metadata).
FIGURE_PARAMS = dict(
    stem=lambda wildcards, output: str(Path(output[0]).with_suffix("")),
    formats=" ".join(FIGURE_FORMATS),
    dpi=config["figures"]["dpi"],
)


rule fig1:
    input:
        oscillatory=rules.ingest_experiments.output.oscillatory,
        steady=rules.ingest_experiments.output.steady,
        code=figure_code("fig1"),
    output:
        figure_outputs("fig1"),
    params:
        **FIGURE_PARAMS,
        sha=figure_config_sha256("fig1"),
        rule_name="fig1",
    log:
        f"{RESULTS}/logs/fig1.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/fig1.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared figure fig1 --oscillatory {input.oscillatory:q} --steady {input.steady:q}"
        " -o {params.stem:q} --formats {params.formats} --dpi {params.dpi} --rule {params.rule_name}"
        " --config-sha256 {params.sha} > {log:q} 2>&1"


rule fig2:
    input:
        oscillatory=rules.aggregate_viscosity.output.oscillatory,
        steady=rules.aggregate_viscosity.output.steady,
        rheology=rules.fit_rheology.output[0],
        hamaker=rules.hamaker.output[0],
        master_curve=rules.ingest_experiments.output.master_curve,
        code=figure_code("fig2"),
    output:
        figure_outputs("fig2"),
    params:
        **FIGURE_PARAMS,
        sha=figure_config_sha256("fig2"),
        rule_name="fig2",
    log:
        f"{RESULTS}/logs/fig2.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/fig2.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared figure fig2 --oscillatory {input.oscillatory:q} --steady {input.steady:q}"
        " --rheology {input.rheology:q} --hamaker {input.hamaker:q}"
        " --master-curve {input.master_curve:q}"
        " -o {params.stem:q} --formats {params.formats} --dpi {params.dpi} --rule {params.rule_name}"
        " --config-sha256 {params.sha} > {log:q} 2>&1"


rule fig3:
    input:
        budget=rules.stress_budget.output[0],
        code=figure_code("fig3"),
    output:
        figure_outputs("fig3"),
    params:
        **FIGURE_PARAMS,
        sha=figure_config_sha256("fig3"),
        rule_name="fig3",
    log:
        f"{RESULTS}/logs/fig3.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/fig3.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared figure fig3 --budget {input.budget:q}"
        " -o {params.stem:q} --formats {params.formats} --dpi {params.dpi} --rule {params.rule_name}"
        " --config-sha256 {params.sha} > {log:q} 2>&1"


rule fig4:
    input:
        microstructure=rules.aggregate_microstructure.output[0],
        fits=rules.fit_microstructure.output[0],
        # Fig. 4d draws positions and contacts of one run, read from its run file.
        snapshot=f"{RESULTS}/runs/{snapshot_run_id(config)}.nc",
        code=figure_code("fig4"),
    output:
        figure_outputs("fig4"),
    params:
        **FIGURE_PARAMS,
        sha=figure_config_sha256("fig4"),
        rule_name="fig4",
    log:
        f"{RESULTS}/logs/fig4.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/fig4.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared figure fig4 --microstructure {input.microstructure:q} --fits {input.fits:q}"
        " --snapshot {input.snapshot:q}"
        " -o {params.stem:q} --formats {params.formats} --dpi {params.dpi} --rule {params.rule_name}"
        " --config-sha256 {params.sha} > {log:q} 2>&1"


rule fig5:
    input:
        phase_diagram=rules.phase_diagram.output[0],
        code=figure_code("fig5"),
    output:
        figure_outputs("fig5"),
    params:
        **FIGURE_PARAMS,
        sha=figure_config_sha256("fig5"),
        rule_name="fig5",
    log:
        f"{RESULTS}/logs/fig5.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/fig5.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared figure fig5 --phase-diagram {input.phase_diagram:q}"
        " -o {params.stem:q} --formats {params.formats} --dpi {params.dpi} --rule {params.rule_name}"
        " --config-sha256 {params.sha} > {log:q} 2>&1"


rule figures:
    input:
        [figure_outputs(f"fig{k}") for k in range(1, 6)],
