# Shared helpers for the rules. Values reach jobs through params:, never through globals read
# inside shell commands.


from importlib.util import find_spec

from sheared.config import load_yaml, merge_configs, validate
from sheared.provenance import canonical_json, config_sha256


def config_json(section=None):
    """Canonical JSON of the validated config (or one section), for params:."""
    return canonical_json(config if section is None else config[section])


def config_json_of(value):
    """Canonical JSON of any mapping, for params:."""
    return canonical_json(value)


# Conda environment of every rule (used only with --sdm conda).
SHEARED_ENV = "../envs/sheared.yaml"


# Products of the analysis stages (workflow/rules/analysis.smk).
ANALYSIS_DIR = f"{RESULTS}/analysis"
TABLES_DIR = f"{RESULTS}/tables"
FITS_DIR = f"{RESULTS}/fits"


def analyses(ids):
    """Per-run analysis products of the run ids."""
    return [f"{ANALYSIS_DIR}/runs/{rid}.nc" for rid in ids]


# Figures (workflow/rules/figures.smk).
FIGURES_DIR = f"{RESULTS}/figures"
FIGURE_FORMATS = config["figures"]["formats"]
# The config sections a figure depends on, if not the whole config. Fig. 1 shows only the
# experiments, so editing a sweep must not redraw it (its hash would change otherwise).
FIGURE_CONFIG_SECTIONS = {"fig1": ("results_dir", "experiments", "figures")}


def figure_config_sha256(name):
    """sha256 recorded in the figure's metadata: of the whole workflow config (the hash in
    provenance/config.nc), or of the sections listed in FIGURE_CONFIG_SECTIONS."""
    sections = FIGURE_CONFIG_SECTIONS.get(name)
    return config_sha256(config if sections is None else {k: config[k] for k in sections})


def figure_outputs(name):
    """The figure's files, one per configured format, each in the Snakemake report with the
    caption workflow/report/<name>.rst."""
    paths = expand(f"{FIGURES_DIR}/{name}.{{ext}}", ext=FIGURE_FORMATS)
    return [_in_report(path, name) for path in paths]


def _in_report(path, name):
    return report(path, caption=f"../report/{name}.rst", category="Figures", subcategory=name)


def module_sources(*modules):
    """Source files of the package modules a rule's products are computed by (the installed
    package's own files). Listed as inputs, so that editing them reruns the rule: Snakemake
    tracks only a rule's own code. Simulations do not list theirs (a refactoring of the
    engine must not rerun every run); analyses, tables, fits and figures do."""
    return [find_spec(m).origin for m in modules]


def figure_sources(*modules):
    """Source files of the modules that draw a figure."""
    return module_sources("sheared.figures.style", *modules)


# The analysis modules behind each stage (analysis.smk).
RUN_ANALYSIS_CODE = module_sources(
    *(
        f"sheared.analysis.{m}"
        for m in ("aggregate", "rheology", "diffusion", "activity", "clusters", "stats", "powerlaw")
    )
)
TABLES_CODE = module_sources("sheared.analysis.tables")
FITS_CODE = module_sources(
    *(f"sheared.analysis.{m}" for m in ("pipeline", "fits", "hamaker", "phase_diagram"))
)


# The paper-fidelity config (the embedded default overlaid with workflow/configs/paper.yaml,
# as `--configfile` would), validated: the report sets this run's sampling against it.
PAPER_CONFIG = Path(workflow.basedir) / "workflow" / "configs" / "paper.yaml"


def paper_config_json():
    base = load_yaml(Path(workflow.basedir) / "config.yaml")
    merged = merge_configs(base, load_yaml(PAPER_CONFIG))
    return canonical_json(validate(merged, CONFIG_SCHEMA, source=str(PAPER_CONFIG)))
