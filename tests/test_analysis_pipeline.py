"""End to end on synthetic run files, along the workflow's one path: per-run products, the
tables over them, the budget, D^inf, the fits (Sr_c, alpha, beta), the Hamaker constant and
the phase diagram, with provenance (every product lists its run files with their config
hashes), and the ``analyse`` command."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest
import xarray as xr
from synthetic_runs import oscillatory_run, random_walk, steady_run, write_run

from sheared.analysis import (
    analyse_run,
    diffusivity_inf,
    normalised_diffusivity,
    source_runs,
    stress_budget,
)
from sheared.analysis.cli import register
from sheared.analysis.hamaker_product import hamaker_product
from sheared.analysis.microstructure_fits import microstructure_fits
from sheared.analysis.phase_diagram_product import phase_diagram_product
from sheared.analysis.rheology import oscillatory_rheology
from sheared.analysis.rheology_fits import rheology_fits
from sheared.analysis.tables import (
    microstructure_table,
    oscillatory_viscosity_table,
    steady_viscosity_table,
)
from sheared.netcdf import write_dataset

SR = [1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0]
PHI = {0.4: 0.25, 0.5: 0.15}  # alpha per phi
SR_C = 100.0
N, K, BOX, GAMMA0 = 200, 12, 14.0, 0.05


def _rate_factor(phi, sr):
    """|eta*| ~ Sr^-alpha below SR_C, a plateau above: every contribution scales alike."""
    return (min(sr, SR_C) / SR_C) ** -PHI[phi]


def _stk(phi, sr):
    return (1 + 2.5 * phi) * _rate_factor(phi, sr)


def _lub(phi, sr):
    return 3.0 * _rate_factor(phi, sr)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    folder = tmp_path_factory.mktemp("runs")
    rng = np.random.default_rng(42)
    paths = []
    for phi in PHI:
        for sr in SR:
            d = 0.02 * max(1.0, (sr / SR_C) ** -0.5)
            pos = random_walk(K + 1, N, BOX, 2 * d * 4 * GAMMA0, rng=rng)
            n_active = round(N * 0.1 * max(1.0, (sr / SR_C) ** -0.4))
            active = np.zeros((K, N), dtype=np.int8)
            active[:, :n_active] = 1
            contacts = [(f, 2 * m, 2 * m + 1) for f in range(1, K + 1) for m in range(20)]
            contacts += [
                (f, 40 + 3 * m + e, 41 + 3 * m + e)
                for f in range(1, K + 1)
                for m in range(10)
                for e in (0, 1)
            ]
            run = oscillatory_run(
                phi=phi,
                Sr=sr,
                gamma0=GAMMA0,
                n_periods=K,
                samples_per_period=16,
                eta_prime={"stk": _stk(phi, sr), "lub": _lub(phi, sr), "ctt": 0.0, "vdw": 0.0},
                eta_double_prime={"stk": 0.0, "lub": 0.0, "ctt": 0.0, "vdw": 0.0},
                n_particles=N,
                box_length=BOX,
                positions=pos,
                active=active,
                contacts=contacts,
                seed=int(sr * 10 + phi * 100),
            )
            paths.append(write_run(run, folder / f"os_phi{phi}_Sr{sr:g}.nc"))
    steady = [
        write_run(steady_run(Sr=sr, seed=int(sr), eta={"lub": 3.0}), folder / f"ss_Sr{sr:g}.nc")
        for sr in (1.0, 100.0)
    ]
    return paths, steady


def _records(paths):
    out = []
    for p in paths:
        with xr.open_dataset(p) as ds:
            out.append({"path": str(p), "config_sha256": ds.attrs["config_sha256"]})
    return out


@pytest.fixture(scope="module")
def products(sweep):
    """The per-run products (``sheared analyse``) of the oscillatory and the steady runs."""
    return [analyse_run(p, n_boot=50) for p in sweep[0]], [analyse_run(p) for p in sweep[1]]


@pytest.fixture(scope="module")
def viscosity(products):
    return oscillatory_viscosity_table(products[0])


@pytest.fixture(scope="module")
def micro(products):
    return microstructure_table(products[0])


@pytest.fixture(scope="module")
def rheology(viscosity, products):
    return rheology_fits(viscosity, steady_viscosity_table(products[1]), n_boot=100)


def test_tables_carry_every_run_and_its_config_hash(sweep, viscosity, micro, tmp_path):
    expected = _records(sweep[0])
    assert len({r["config_sha256"] for r in expected}) == len(expected)
    for table in (viscosity, micro):
        assert source_runs(table) == expected
        assert table["source"].values.tolist() == [r["path"] for r in expected]
        assert table["config_sha256"].values.tolist() == [r["config_sha256"] for r in expected]
    write_dataset(viscosity, tmp_path / "table.nc")  # netCDF-ready: metadata complete
    write_dataset(micro, tmp_path / "micro.nc")


def test_table_values(sweep, viscosity, micro):
    cases = list(zip(viscosity["phi"].values, viscosity["Sr"].values, strict=True))
    lub = viscosity["eta_prime"].sel(contribution="lub").values
    np.testing.assert_allclose(lub, [_lub(phi, sr) for phi, sr in cases], rtol=1e-10)
    stk = viscosity["eta_prime"].sel(contribution="stk").values
    np.testing.assert_allclose(stk, [_stk(phi, sr) for phi, sr in cases], rtol=1e-10)
    # the table holds each run's own rheology, unchanged
    direct = oscillatory_rheology(sweep[0][3])
    for name, source in (
        ("eta_abs", "eta_abs_mean"),
        ("eta_abs_se", "eta_abs_mean_se"),
        ("eta_double_prime_ci95", "eta_double_prime_mean_ci95"),
    ):
        np.testing.assert_array_equal(viscosity[name].values[3], direct[source].values)
    assert micro["D"].dims == ("case", "xyz")
    assert np.all(micro["f_a_inf"].values >= 0.1 - 1e-12)


def test_stress_budget_for_fig3(sweep, viscosity, products, tmp_path):
    ss = steady_viscosity_table(products[1])
    budget = stress_budget(viscosity, ss)
    parts = budget["eta"].sel(contribution=["stk", "lub", "ctt", "vdw"]).sum("contribution")
    np.testing.assert_allclose(parts.values, budget["eta"].sel(contribution="total").values)
    assert budget["protocol"].values.tolist().count("steady") == 2
    assert source_runs(budget) == _records(sweep[0]) + _records(sweep[1])
    write_dataset(budget, tmp_path / "budget.nc")


def test_critical_rate_alpha_and_beta(sweep, rheology, micro):
    assert int(rheology["Sr_c_fitted"]) == 1
    assert float(rheology["Sr_c"]) == pytest.approx(SR_C, rel=1e-8)
    np.testing.assert_allclose(rheology["onset_exponent"].values, [-PHI[0.4], -PHI[0.5]], atol=1e-9)
    np.testing.assert_allclose(rheology["alpha"].values, [PHI[0.4], PHI[0.5]], atol=1e-9)
    assert rheology["phi"].values.tolist() == [0.4, 0.5]
    assert source_runs(rheology) == _records(sweep[0]) + _records(sweep[1])
    fits = microstructure_fits(micro, rheology)
    assert int(fits["beta_fitted"]) == 1
    assert float(fits["beta"]) == pytest.approx(-0.4, abs=0.02)
    assert source_runs(fits) == _records(sweep[0]) + _records(sweep[1])


def test_diffusivity_normalisation_for_fig4a(sweep, micro):
    dinf = diffusivity_inf(micro)
    assert dinf["n_runs"].values.tolist() == [1, 1]
    assert dinf["Sr_min_used"].values.tolist() == [1000.0, 1000.0]
    np.testing.assert_allclose(dinf["D_inf"].values, 0.02, rtol=0.35)
    norm = normalised_diffusivity(micro, dinf)
    at_inf = norm["D_norm"].values[micro["Sr"].values == 1000.0]
    np.testing.assert_allclose(at_inf, 1.0, rtol=1e-12)
    low = norm["D_norm"].sel(xyz="x").values[micro["Sr"].values == 1.0]
    assert np.all(low > 5)  # D grows 10x from Sr = 100 to 1
    assert source_runs(norm) == _records(sweep[0])


def test_hamaker_and_phase_diagram_keep_provenance(sweep, rheology, tmp_path):
    rate = np.logspace(0.5, 3.5, 13)
    master = xr.Dataset(
        {
            "eta_star_R": ("point", np.where(rate < 94, 30 * (rate / 94) ** -0.2, 30.0)),
            "rate": ("point", rate),
            "phi": ("point", np.full(rate.size, 0.4)),
        }
    )
    ham = hamaker_product(master, rheology, n_boot=50)
    assert float(ham["onset_rate"]) == pytest.approx(94.0, rel=1e-6)
    assert float(ham["hamaker_constant"]) == pytest.approx(4.068e-19, rel=1e-3)
    runs = _records(sweep[0]) + _records(sweep[1])
    assert source_runs(ham) == runs
    pd = phase_diagram_product(ham, phi=(0.3, 0.4, 2), omega_tau_a=(1.0, 10.0, 2))
    assert source_runs(pd) == runs
    write_dataset(ham, tmp_path / "hamaker.nc")
    write_dataset(pd, tmp_path / "phase.nc")


def _cli(argv):
    parser = argparse.ArgumentParser(prog="sheared")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_analyse_writes_a_traceable_product(sweep, tmp_path, capsys):
    run = sweep[0][0]
    out = tmp_path / "analysis.nc"
    assert _cli(["analyse", str(run), "-o", str(out)]) == 0
    with xr.open_dataset(out) as ds, xr.open_dataset(run) as src:
        assert json.loads(ds.attrs["source_runs"]) == [
            {"path": str(run), "config_sha256": src.attrs["config_sha256"]}
        ]
        config = json.loads(ds.attrs["config_json"])
        assert config["source_runs"][0]["config_sha256"] == src.attrs["config_sha256"]
        assert config["analysis"]["n_boot"] == 200
        assert {"eta_prime_mean", "D", "f_a_inf", "f_a_disp_inf", "cluster_P"} <= set(ds)
        assert ds["D"].attrs["units"] == "a_1^2"
    assert _cli(["analyse", str(sweep[1][0]), "-o", str(tmp_path / "ss.nc")]) == 0
    with xr.open_dataset(tmp_path / "ss.nc") as ds:
        assert "eta_r_mean" in ds


def test_cli_reports_bad_input(tmp_path, capsys):
    assert _cli(["analyse", str(tmp_path / "missing.nc"), "-o", str(tmp_path / "x.nc")]) == 2
    assert "missing.nc: run file not found" in capsys.readouterr().err
    assert not (tmp_path / "x.nc").exists()
