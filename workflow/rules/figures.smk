# Figures: one rule, `figure`, draws every figure listed in sheared.figures.FIGURES as PDF and
# PNG in results/figures/, by `sheared figure {fig}`. Its inputs are the products the figure's
# module declares (INPUTS: option -> product key), mapped to files by FIGURE_PRODUCTS below;
# its settings are the config's figures.<key> for the module's CONFIG_OPTIONS. The module and
# the shared style are inputs too, so editing a figure script redraws that figure (and what
# depends on it) but never reruns a simulation or an analysis. To add a figure, write its
# module and add its name to FIGURES: nothing here changes unless it reads a new product.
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


rule figure:
    input:
        unpack(figure_input_files),
    output:
        figure_files("{fig}"),
    wildcard_constraints:
        fig="|".join(FIGURES),
    params:
        products=figure_product_options,
        settings=figure_settings_json,
        stem=lambda wildcards, output: str(Path(output[0]).with_suffix("")),
        formats=" ".join(FIGURE_FORMATS),
        dpi=config["figures"]["dpi"],
        sha=lambda wildcards: figure_config_sha256(wildcards.fig),
        caption=figure_caption,
    log:
        f"{RESULTS}/logs/figure/{{fig}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/figure/{{fig}}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared figure {wildcards.fig} {params.products} --options-json {params.settings:q}"
        " -o {params.stem:q} --formats {params.formats} --dpi {params.dpi}"
        " --rule figure:{wildcards.fig} --config-sha256 {params.sha} > {log:q} 2>&1"


# All figures on one page, for the report and the README.
rule contact_sheet:
    input:
        pngs=expand(f"{FIGURES_DIR}/{{fig}}.png", fig=FIGURES),
        code=code_inputs("sheared.figures.cli", "sheared.figures.contact_sheet"),
    output:
        f"{FIGURES_DIR}/contact_sheet.png",
    params:
        sha=figure_config_sha256("contact_sheet"),
    log:
        f"{RESULTS}/logs/contact_sheet.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/contact_sheet.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared figure contact-sheet {input.pngs:q} -o {output:q} --rule contact_sheet"
        " --config-sha256 {params.sha} > {log:q} 2>&1"


rule figures:
    input:
        [figure_files(name) for name in FIGURES],
        rules.contact_sheet.output if "png" in FIGURE_FORMATS else [],
