"""Editing a module of the package reruns exactly the rules whose commands run it.

Dry runs in a scratch working directory whose outputs are faked up to date, with an editable
copy of the package imported instead of the installed one (``PYTHONPATH``). Each case edits
one module and reads what ``snakemake -n`` schedules; the edit is then undone (text and
modification time), so the cases share one faked directory. The code inputs come from the
import graph (sheared.code_dependencies), not from lists: the modules the hand-written lists
missed (analysis/parameters.py, _common.py, geometry.py) are among the cases.
"""

from __future__ import annotations

import os
import re
import shutil
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from test_workflow_dag import ALL_STAGES, CI_CONFIG, REPO, fake_outputs, planned, snakemake

from sheared.code_dependencies import module_files

#: The rules of the analysis stages (`sheared aggregate|fit|hamaker|phase-diagram`).
WORKFLOW_CLI_RULES = (
    "aggregate_viscosity",
    "aggregate_microstructure",
    "stress_budget",
    "fit_rheology",
    "fit_microstructure",
    "hamaker",
    "phase_diagram",
    "cluster_snapshot",
    "run_length",
    "protocol_effects",
)
#: They and everything downstream of them.
FITS_AND_DOWNSTREAM = {
    *WORKFLOW_CLI_RULES,
    *(f"figure:fig{k}" for k in range(2, 7)),
    "contact_sheet",
    "numbers",
    "all",
}
# onset_run lists only its driver, sheared/onset_runs.py (like simulate, not the engine)
NEVER = {"packing", "simulate", "record_config", "onset_run"}

#: module edited -> rules a dry run of the default target schedules (spec, written by hand;
#: the slow test below covers every module).
CASES = {
    # eta0, eps^2, Sr_c: the Hamaker constant, the fits and the experiments' onset check
    "analysis/parameters.py": ALL_STAGES - NEVER - {"analyse_run"},
    # used by the per-run analysis and by the tables
    "analysis/geometry.py": ALL_STAGES - NEVER - {"ingest_experiments", "figure:fig1"},
    "analysis/_common.py": ALL_STAGES - NEVER - {"ingest_experiments", "figure:fig1"},
    "analysis/hamaker_product.py": FITS_AND_DOWNSTREAM,
    "experiments/layouts.py": {
        "ingest_experiments",
        "figure:fig1",
        "hamaker",
        "phase_diagram",
        "figure:fig2",
        "figure:fig5",
        "contact_sheet",
        "numbers",
        "all",
    },
    "figures/fig5.py": {"figure:fig5", "contact_sheet", "numbers", "all"},
    "figures/fig6.py": {"figure:fig6", "contact_sheet", "numbers", "all"},
    # the onset runs' driver: its runs and what reads them, nothing else
    "onset_runs.py": {"onset_run", "run_length", "figure:fig6", "contact_sheet", "numbers", "all"},
    "report/numbers.py": {"numbers", "all"},
    # the engine: a refactoring must not rerun every run
    "kernels/forces.py": set(),
}


@pytest.fixture(scope="module")
def scratch(tmp_path_factory) -> tuple[Path, Path, dict[str, str]]:
    """(working directory, config, environment): the CI config's outputs faked up to date."""
    cwd = tmp_path_factory.mktemp("code_inputs")
    config = cwd / "ci.yaml"
    shutil.copy(CI_CONFIG, config)
    src = cwd / "src"
    shutil.copytree(
        REPO / "src" / "sheared", src / "sheared", ignore=shutil.ignore_patterns("__pycache__")
    )
    env = {"PYTHONPATH": str(src)}
    fake_outputs(cwd, config, env=env)
    return cwd, config, env


@contextmanager
def edited(path: Path) -> Iterator[None]:
    """Append a comment to ``path`` (newer than every output), then restore text and times."""
    text, stat = path.read_text(), path.stat()
    try:
        path.write_text(text + "\n# an edit\n")
        later = time.time() + 5
        os.utime(path, (later, later))
        yield
    finally:
        path.write_text(text)
        os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))


def scheduled(module: str, scratch: tuple[Path, Path, dict[str, str]]) -> set[str]:
    cwd, config, env = scratch
    with edited(cwd / "src" / "sheared" / module):
        rules, runs = planned("--configfile", str(config), cwd=cwd, env=env)
    assert not runs or "simulate" in rules
    return set(rules)


@pytest.mark.parametrize("module", sorted(CASES))
def test_editing_a_module_reruns_the_rules_that_run_it(module, scratch):
    assert scheduled(module, scratch) == CASES[module]


# Each computing rule and the modules its command starts from (as in workflow/rules/*.smk);
# the one figure rule by its jobs, one per figure, as planned() and _downstream() name them.
COMMAND_ROOTS = {
    "analyse_run": ("sheared.analysis.cli",),
    **{rule: ("sheared.analysis.workflow_cli",) for rule in WORKFLOW_CLI_RULES},
    "ingest_experiments": ("sheared.experiments.cli",),
    **{f"figure:fig{k}": ("sheared.figures.cli", f"sheared.figures.fig{k}") for k in range(1, 7)},
    "contact_sheet": ("sheared.figures.cli", "sheared.figures.contact_sheet"),
    "numbers": ("sheared.report.cli",),
}


def _job_name(rule: str, wildcards: str) -> str:
    """A job as :func:`planned` counts it: the rule, or ``figure:<fig>`` for the figure rule."""
    return f"figure:{wildcards.split(': ', 1)[1]}" if rule == "figure" else rule


def _downstream(cwd: Path, config: Path, env: dict[str, str]) -> dict[str, set[str]]:
    """job name -> the job names that consume its outputs, directly or not (from --dag).

    Job level, not rule level: the one figure rule is five jobs, and a module a single figure
    imports reruns that figure only (--rulegraph would show one node ``figure``).
    """
    dot = snakemake("--configfile", str(config), "--dag", cwd=cwd, env=env).stdout
    labels = re.findall(r'^\s*(\d+)\[label = "(\w+)(?:\\n([^"]*))?"', dot, flags=re.M)
    names = {node: _job_name(rule, wildcards) for node, rule, wildcards in labels}
    consumers: dict[str, set[str]] = {node: set() for node in names}
    for a, b in re.findall(r"^\s*(\d+) -> (\d+)", dot, flags=re.M):
        consumers[a].add(b)
    closed: dict[str, set[str]] = {name: set() for name in names.values()}
    for node in consumers:
        todo, seen = [node], set()
        while todo:
            for nxt in consumers[todo.pop()] - seen:
                seen.add(nxt)
                todo.append(nxt)
        closed[names[node]] |= {names[k] for k in seen}
    return closed


@pytest.mark.slow
def test_every_module_reruns_exactly_the_rules_whose_commands_import_it(scratch):
    """Every module of the package, one dry run each (about 3 s apiece)."""
    cwd, config, env = scratch
    package = cwd / "src" / "sheared"
    downstream = _downstream(cwd, config, env)
    runs_it = {
        rule: {
            Path(f).relative_to(package).as_posix()
            for f in module_files(*roots, package_dir=package)
        }
        for rule, roots in COMMAND_ROOTS.items()
    }
    # its driver only, not what the driver imports (workflow/rules/run_length.smk)
    runs_it["onset_run"] = {"onset_runs.py"}
    modules = sorted(p.relative_to(package).as_posix() for p in package.rglob("*.py"))
    wrong = {}
    for module in modules:
        direct = {rule for rule, files in runs_it.items() if module in files}
        expected = direct.union(*(downstream[r] for r in direct)) if direct else set()
        got = scheduled(module, scratch)
        if got != expected:
            wrong[module] = {"missing": expected - got, "extra": got - expected}
    assert not wrong, wrong
    rules, _ = planned("--configfile", str(config), cwd=cwd, env=env)
    assert not rules, f"the edits were not undone: {rules}"
