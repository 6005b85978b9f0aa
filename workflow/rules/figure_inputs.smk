# Helpers of the figure rules (figures.smk): which products a figure reads, its settings and
# its report entries, all from the figure module's declarations (sheared.figures).
import json
import shlex

from sheared.figures import FIGURES, PRODUCTS, figure_config_options, figure_inputs


# Every product a figure may read (keys of sheared.figures.PRODUCTS) -> its file.
FIGURE_PRODUCTS = {
    "experiments_oscillatory": rules.ingest_experiments.output.oscillatory,
    "experiments_steady": rules.ingest_experiments.output.steady,
    "master_curve": rules.ingest_experiments.output.master_curve,
    "oscillatory_table": rules.aggregate_viscosity.output.oscillatory,
    "steady_table": rules.aggregate_viscosity.output.steady,
    "budget": rules.stress_budget.output[0],
    "microstructure_table": rules.aggregate_microstructure.output[0],
    "rheology_fits": rules.fit_rheology.output[0],
    "microstructure_fits": rules.fit_microstructure.output[0],
    "cluster_snapshot": rules.cluster_snapshot.output[0],
    "hamaker": rules.hamaker.output[0],
    "phase_diagram": rules.phase_diagram.output[0],
    "run_length": rules.run_length.output[0],
}
if unmapped := sorted(set(PRODUCTS) - set(FIGURE_PRODUCTS)):
    raise ValueError(f"figures.smk: no file for the figure products {unmapped}")


def figure_files(name):
    """The files of figure `name` (a name or "{fig}"), one per configured format, each in the
    Snakemake report with the caption workflow/report/<name>.rst (through params.caption)."""
    caption = "../report/figure.rst"
    paths = [f"{FIGURES_DIR}/{name}.{ext}" for ext in FIGURE_FORMATS]
    return [report(p, caption=caption, category="Figures", subcategory=name) for p in paths]


def figure_caption(wildcards):
    return (Path(workflow.basedir) / "workflow" / "report" / f"{wildcards.fig}.rst").read_text()


def figure_input_files(wildcards):
    """The products figure {fig} reads (option -> file) and its drawing code."""
    files = {opt: FIGURE_PRODUCTS[key] for opt, key in figure_inputs(wildcards.fig).items()}
    files["code"] = figure_code(wildcards.fig)
    return files


def figure_product_options(wildcards):
    """The product options of `sheared figure {fig}`: --name file, in INPUTS order."""
    return " ".join(
        f"--{opt.replace('_', '-')} {shlex.quote(FIGURE_PRODUCTS[key])}"
        for opt, key in figure_inputs(wildcards.fig).items()
    )


def figure_settings_json(wildcards):
    """The figure's settings from the config's figures section (its CONFIG_OPTIONS)."""
    return json.dumps(
        {k: config["figures"][k] for k in figure_config_options(wildcards.fig)}, sort_keys=True
    )
