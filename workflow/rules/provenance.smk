# The resolved workflow config as a netCDF record (results/provenance/config.nc).
rule record_config:
    output:
        f"{RESULTS}/provenance/config.nc",
    # One param per setting ("run_defaults.N=500", ...): when the config changes, Snakemake's
    # rerun reason lists the settings that differ, not two whole configs.
    params:
        *config_settings(),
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
        "sheared record-config --settings {params:q} -o {output:q} > {log:q} 2>&1"
