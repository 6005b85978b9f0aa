# The numbers of the report: the claims table (published vs reproduced, with statuses decided
# by sheared.report.claims) and paper/numbers.tex, then the LaTeX report itself.

NUMBERS_TEX = "paper/numbers.tex"
PAPER_SOURCE = str(Path(workflow.basedir) / "paper" / "reproduction.tex")


rule numbers:
    input:
        rheology=rules.fit_rheology.output[0],
        microstructure=rules.fit_microstructure.output[0],
        hamaker=rules.hamaker.output[0],
        phase_diagram=rules.phase_diagram.output[0],
        budget=rules.stress_budget.output[0],
        run_length=rules.run_length.output[0],
        protocol_effects=rules.protocol_effects.output[0],
        figures=rules.figures.input,
        # the claims' rules and tolerances: editing them re-decides the statuses
        code=REPORT_CODE,
    output:
        tex=NUMBERS_TEX,
        claims=f"{RESULTS}/report/claims.csv",
    params:
        config=config_json(),
        reference=paper_config_json(),
    log:
        f"{RESULTS}/logs/numbers.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/numbers.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared numbers --rheology {input.rheology:q} --microstructure {input.microstructure:q}"
        " --hamaker {input.hamaker:q} --phase-diagram {input.phase_diagram:q}"
        " --budget {input.budget:q} --run-length {input.run_length:q}"
        " --protocol-effects {input.protocol_effects:q}"
        " --figures {input.figures:q}"
        " --config-json {params.config:q} --reference-config-json {params.reference:q}"
        " -o {output.tex:q} --claims-csv {output.claims:q}"
        " > {log:q} 2>&1"


# Needs latexmk and a TeX installation (Debian packages: sheared.report.latex.DEBIAN_PACKAGES;
# `sheared paper` names them if latexmk is missing), so it is not part of the default target.
# latexmk runs in a scratch directory: no auxiliary file lands in paper/, and the PDF appears
# only when the build succeeded. The log holds latexmk's output and the TeX log.
rule paper:
    input:
        source=PAPER_SOURCE,
        numbers=rules.numbers.output.tex,
        figures=rules.figures.input,
        code=REPORT_CODE,
    output:
        "paper/reproduction.pdf",
    params:
        numbers_dir=lambda wildcards, input: str(Path(input.numbers).parent),
        figures_dir=lambda wildcards, input: str(Path(input.figures[0]).parent),
    log:
        f"{RESULTS}/logs/paper.log",
    benchmark:
        f"{RESULTS}/benchmarks/rules/paper.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        SHEARED_ENV
    shell:
        "sheared paper {input.source:q} -o {output:q} --search-dir {params.numbers_dir:q}"
        " --search-dir {params.figures_dir:q} --log {log:q}"
