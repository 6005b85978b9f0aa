# Figures: one rule, `figure`, draws every figure listed in sheared.figures.FIGURES as PDF and
# PNG in results/figures/, by `sheared figure {fig}`. Its inputs are the products the figure's
# module declares (INPUTS: option -> product key), mapped to files by FIGURE_PRODUCTS (figure_inputs.smk);
# its settings are the config's figures.<key> for the module's CONFIG_OPTIONS. The module and
# the shared style are inputs too, so editing a figure script redraws that figure (and what
# depends on it) but never reruns a simulation or an analysis. To add a figure, write its
# module and add its name to FIGURES: nothing here changes unless it reads a new product.
include: "figure_inputs.smk"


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
        # plain paths: the report flags stay on the figure jobs' outputs, whose params carry
        # the captions (flagged here, the files would enter the report under this rule)
        expand(f"{FIGURES_DIR}/{{fig}}.{{ext}}", fig=FIGURES, ext=FIGURE_FORMATS),
        rules.contact_sheet.output if "png" in FIGURE_FORMATS else [],
