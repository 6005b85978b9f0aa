# sheared: reproduction workflow for Ge, Martone, Brandt & Minale, PRF 6, L101301 (2021).
# Rules stay thin: each calls the `sheared` command line, which holds the logic.
import time
from pathlib import Path

from snakemake.utils import min_version

from sheared.config import ConfigError, load_schema, validate
from sheared.sweeps import check_selection
from sheared.workflow_summary import error_summary, success_summary


min_version("9.0")

WORKFLOW_STARTED = time.time()


configfile: "config.yaml"


CONFIG_SCHEMA = load_schema(Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml")
# Stop before any job runs if a key is unknown, mistyped or out of range.
config.update(validate(config, CONFIG_SCHEMA, source="workflow config"))
# A figure whose run selection is empty would fail late; say so now.
if problems := check_selection(config):
    raise ConfigError("workflow config: " + "; ".join(problems))
RESULTS = config["results_dir"]


include: "workflow/rules/common.smk"
include: "workflow/rules/provenance.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/experiments.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/run_length.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/benchmarks.smk"


# Rule chain: packing -> simulate -> analyse_run -> aggregate_viscosity / aggregate_microstructure
# / stress_budget -> fit_rheology -> fit_microstructure, hamaker (+ ingest_experiments) ->
# phase_diagram -> fig1 ... fig5 -> numbers -> paper (the last needs LaTeX, so not in all).
rule all:
    input:
        f"{RESULTS}/provenance/config.nc",
        rules.ingest_experiments.output,
        rules.figures.input,
        rules.numbers.output,
    default_target: True


# What the console says at the end (the text is made by sheared.workflow_summary): where the
# figures, the claims table and the report are, the claims table and the wall time; or which
# job failed and where its log is. Per-job progress stays in the logs (results/logs/).
onsuccess:
    print(
        success_summary(
            figures_dir=FIGURES_DIR,
            claims_csv=rules.numbers.output.claims,
            numbers_tex=rules.numbers.output.tex,
            report_pdf=rules.paper.output[0],
            logs_dir=f"{RESULTS}/logs",
            started=WORKFLOW_STARTED,
        )
    )


onerror:
    print(error_summary(log, logs_dir=f"{RESULTS}/logs", started=WORKFLOW_STARTED))
