# sheared: reproduction workflow for Ge, Martone, Brandt & Minale, PRF 6, L101301 (2021).
# Rules stay thin: each calls the `sheared` command line, which holds the logic.
from pathlib import Path

from sheared.config import load_yaml, validate


configfile: "config.yaml"


# Stop before any job runs if a key is unknown, mistyped or out of range.
config.update(
    validate(
        config,
        load_yaml(Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"),
        source="workflow config",
    )
)
RESULTS = config["results_dir"]


include: "workflow/rules/common.smk"
include: "workflow/rules/provenance.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/experiments.smk"
include: "workflow/rules/benchmarks.smk"


rule all:
    input:
        f"{RESULTS}/provenance/config.nc",
        rules.ingest_experiments.output,
        rules.plot_experiments_fig1.output,
    default_target: True
