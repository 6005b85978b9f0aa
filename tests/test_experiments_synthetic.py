"""The synthetic demonstration set: deterministic, labelled, in the real TRIOS 5 layout."""

from __future__ import annotations

import subprocess
import sys

import pytest

from sheared.experiments import SYNTHETIC_LABEL
from sheared.experiments.exports import read_export

FILES = ("synthetic_phi20.txt", "synthetic_phi30.txt", "synthetic_phi40.txt")


@pytest.fixture(scope="module")
def data_dir(repo_root):
    return repo_root / "data" / "experiments"


def test_regenerating_gives_byte_identical_files(data_dir, tmp_path):
    script = data_dir / "generate_synthetic.py"
    subprocess.run(
        [sys.executable, str(script), "-o", str(tmp_path)], check=True, capture_output=True
    )
    for name in FILES:
        assert (tmp_path / name).read_bytes() == (data_dir / name).read_bytes(), name
    # and the --check mode agrees with the committed files
    check = subprocess.run([sys.executable, str(script), "--check"], capture_output=True)
    assert check.returncode == 0, check.stderr


def test_check_mode_detects_stale_files(data_dir, tmp_path):
    for name in FILES:
        (tmp_path / name).write_bytes((data_dir / name).read_bytes())
    (tmp_path / FILES[1]).write_text("edited by hand\n")
    check = subprocess.run(
        [sys.executable, str(data_dir / "generate_synthetic.py"), "--check", "-o", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert check.returncode == 1 and FILES[1] in check.stderr


def test_files_are_small_and_trios5(data_dir):
    assert sum((data_dir / n).stat().st_size for n in FILES) < 300_000
    for name in FILES:
        text = (data_dir / name).read_text(encoding="utf-8")
        assert text.startswith("[Version]\nTA Instruments LIMS export format version\t0\n")
        export = read_export(data_dir / name)
        assert export.layout == "trios5"
        assert len(export.steps) == 1 + 27  # flow sweep + 9 amplitudes x 3 frequencies


def test_headers_carry_the_label(data_dir):
    for name in FILES:
        export = read_export(data_dir / name)
        assert export.header["Header/Document ID"] == SYNTHETIC_LABEL
        assert SYNTHETIC_LABEL in export.header["Sample/Notes"]
        assert "checks the pipeline, not the physics" in export.header["Sample/Notes"]


def test_readme_documents_model_and_label(repo_root):
    readme = (repo_root / "data" / "README.md").read_text(encoding="utf-8")
    assert SYNTHETIC_LABEL in readme
    assert "checks the pipeline, not the physics" in readme
    for symbol in ("r_c", "alpha", "Krieger", "g_relax", "generate_synthetic.py"):
        assert symbol in readme
