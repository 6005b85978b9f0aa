rule record_config:
    output:
        f"{RESULTS}/provenance/config.nc",
    params:
        config=config_json(),
    log:
        f"{RESULTS}/logs/record_config.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/record_config.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        SHEARED_ENV
    shell:
        "sheared record-config --config-json {params.config:q} -o {output:q} > {log:q} 2>&1"
