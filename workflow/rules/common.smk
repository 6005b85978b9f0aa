# Shared helpers for the rules. Values reach jobs through params:, never through globals read
# inside shell commands.


from collections import namedtuple

from sheared.code_dependencies import module_files
from sheared.config import flatten_settings, load_yaml, merge_configs, validate
from sheared.provenance import canonical_json, config_sha256


def config_json(section=None):
    """Canonical JSON of the validated config (or one section), for params:."""
    return canonical_json(config if section is None else config[section])


def config_settings():
    """The validated config as KEY=JSON strings, one per setting (sheared.config.flatten_settings)."""
    return flatten_settings(config)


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
FIGURE_CONFIG_SECTIONS = {
    "fig1": ("results_dir", "experiments", "figures"),
    # Fig. 6 reads the run-length product alone (the sweeps' run length reaches it through
    # that product's params)
    "fig6": ("results_dir", "run_length", "figures"),
}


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


def code_inputs(*roots):
    """Source files of sheared's modules that a rule's command can run, from the import graph
    of ``roots`` (the module holding the command's handler, or a script's path; see
    sheared.code_dependencies). Listed as inputs, so that editing any of them reruns the rule:
    Snakemake tracks only a rule's own shell command. Derived at DAG time, so no list goes
    stale. Simulations and packings do not list theirs (a refactoring of the engine must not
    rerun every run); every other computing rule does."""
    return module_files(*roots)


# The modules holding each stage's command (`sheared analyse`; `sheared aggregate|fit|hamaker|
# phase-diagram`; `sheared ingest`; `sheared numbers|paper`).
RUN_ANALYSIS_CODE = code_inputs("sheared.analysis.cli")
WORKFLOW_ANALYSIS_CODE = code_inputs("sheared.analysis.workflow_cli")
EXPERIMENTS_CODE = code_inputs("sheared.experiments.cli")
REPORT_CODE = code_inputs("sheared.report.cli")


def figure_code(name):
    """Code inputs of figure ``name``: its module is imported by name (sheared.figures.
    figure_module), which no import statement shows, so it is a root beside the command's."""
    return code_inputs("sheared.figures.cli", f"sheared.figures.{name}")


# Benchmarks (workflow/rules/benchmarks.smk).
Benchmark = namedtuple("Benchmark", "writes runtime mem_mb needs threads", defaults=(1,))
BENCHMARKS_DIR = f"{RESULTS}/benchmarks"
BENCHMARK_SCRIPTS = Path(workflow.basedir) / "benchmarks"
# Every benchmark, once: the script benchmarks/<name>.py, the kinds of file it writes
# (<name>.<ext> in results/benchmarks/), its runtime (minutes), memory (MB), the other
# benchmarks' results it reads and its threads (numba's, default 1).
BENCHMARKS = {
    "engine": Benchmark(("json",), 30, 2000, ()),
    "steady_physics": Benchmark(("json",), 60, 2000, ()),
    "work_precision": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    # the pre-sheared state work_precision.py leaves beside its results
    "linear_solvers": Benchmark(("json",), 30, 2000, ("work_precision.nc",)),
    "irreversibility_floor": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    "stability": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    "scaling": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    "attraction_onset": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    "spurious_contacts": Benchmark(("nc", "pdf", "png"), 120, 4000, ()),
    # ~45 CPU minutes (Verlet runs); its runs are kept and reused by the script
    "inertial_contacts": Benchmark(("nc",), 120, 2000, ()),
    # Verlet references of 20 periods (~7 CPU minutes each) and the implicit_inertial ladder
    "inertia": Benchmark(("json", "pdf", "png"), 180, 4000, ()),
    # issue #13 experiment 3: 200-period runs, overdamped and inertial, Sr = inf, 100, 10
    "inertia_onset": Benchmark(("json", "pdf", "png"), 240, 4000, ()),
    # issue #13 experiment 4, definitions: f_a, beta, P(n) at three contact thresholds, from
    # the run files inertia_onset.py leaves (a few minutes)
    "contact_thresholds": Benchmark(("json", "pdf", "png"), 30, 4000, ("inertia_onset.json",)),
    # issue #13 experiment 4: pre-sheared against fresh starts, 100 periods each
    "pre_shear": Benchmark(("json",), 120, 4000, ()),
    # ~4 CPU minutes (25 before the period recall): brute force over 200-300 periods beside
    # period skipping
    "long_runs": Benchmark(("json", "pdf", "png"), 120, 4000, ()),
    # ~35 CPU minutes: onset runs that stop at their first contact (issue 13, experiments 1-2)
    "run_length": Benchmark(("json",), 120, 2000, ()),
    # issue 13: the measured cost of workflow/configs/authors.yaml (its onset ladder in full,
    # ~40 CPU minutes; the sweeps' cost per period in contact-free and contact-rich states)
    "workflow_cost": Benchmark(("json",), 180, 4000, ()),
    # issue 15: fp_contact_steps heun against iterate in a contact-rich N = 100 state (~3 min)
    "contact_steps": Benchmark(("json",), 30, 2000, ()),
    # issue 15: first-contact periods against steps per period, phi = 0.50 (~25 CPU minutes)
    "onset_convergence": Benchmark(("json",), 90, 4000, ()),
    # issue 15: the CG product on numba's threads, at 1 and 2 threads (a few minutes)
    "threads": Benchmark(("json",), 30, 4000, (), 2),
    # issue 15: the default sweeps' Heun against the creep-free ladder, phi = 0.50 sweep
    # points, 80 periods each (~15 CPU minutes)
    "sweep_numerics": Benchmark(("json",), 60, 4000, ()),
}


def benchmarks_writing(*exts):
    """Wildcard constraint: the benchmarks whose files are exactly ``exts``."""
    return "|".join(name for name, b in BENCHMARKS.items() if b.writes == exts)


def benchmark_script(wildcards):
    return str(BENCHMARK_SCRIPTS / f"{wildcards.name}.py")


def benchmark_inputs(wildcards):
    """The script, the code it runs (sheared.code_dependencies) and the results it reads."""
    script = benchmark_script(wildcards)
    needs = [f"{BENCHMARKS_DIR}/{f}" for f in BENCHMARKS[wildcards.name].needs]
    return {"script": script, "code": code_inputs(script), "needs": needs}


# The paper-fidelity config (the embedded default overlaid with workflow/configs/paper.yaml,
# as `--configfile` would), validated: the report sets this run's sampling against it.
PAPER_CONFIG = Path(workflow.basedir) / "workflow" / "configs" / "paper.yaml"


def paper_config_json():
    base = load_yaml(Path(workflow.basedir) / "config.yaml")
    merged = merge_configs(base, load_yaml(PAPER_CONFIG))
    return canonical_json(validate(merged, CONFIG_SCHEMA, source=str(PAPER_CONFIG)))
