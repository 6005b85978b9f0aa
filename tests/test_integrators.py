"""The two integrators: order of accuracy, agreement with each other, sliding contacts."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import solve_ivp
from test_simulation import base_config, lattice_seed, shear_plane_pair_seed, two_sphere_seed

from sheared.kernels import resistance as kr
from sheared.packing import Packing, random_packing, write_seed_file
from sheared.runinfo import mean_viscosity
from sheared.simulation import checkpoint_path, simulate


def observed_order(steps, errors):
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    return slope


def test_implicit_scheme_is_second_order_on_two_sphere_squeeze(tmp_path):
    """Overdamped approach under van der Waals attraction; exact rate from the resistances."""
    gap0, eps2, sr = 0.15, 0.01, 0.01
    seed, packing = two_sphere_seed(tmp_path, gap0)
    hamaker = 12 * math.pi * eps2 / sr

    def rate(_t, h):
        force = hamaker / (12 * (h[0] ** 2 + eps2))
        x_a = kr.r_xa1(1.0) / h[0] + kr.r_xa2(1.0) * math.log(1 / h[0])
        return [-2 * force / (6 * math.pi + 2 * x_a)]

    steps, errors = [], []
    for dt in (2e-3, 1e-3, 5e-4):
        config = base_config(
            seed,
            packing,
            protocol="steady",
            Sr=sr,
            eps2=eps2,
            mu_c=0.0,
            length={"strain": 0.04},
            sampling={"per_strain": 25},
            # tolerance 1 leaves dt_max in charge, so the step is fixed
            integrator={"scheme": "implicit", "tolerance": 1.0, "dt_max": dt},
        )
        simulate(config, tmp_path / "squeeze.nc")
        with xr.open_dataset(tmp_path / "squeeze.nc") as ds:
            t = ds.time.values
            exact = solve_ivp(rate, (0, t[-1]), [gap0], t_eval=t, rtol=1e-12, atol=1e-14).y[0]
            errors.append(np.abs(ds.min_gap.values - exact).max())
            steps.append(dt)
    assert errors[-1] < 1e-5
    assert observed_order(steps, errors) == pytest.approx(2.0, abs=0.25)


def free_sphere_x(packing, st, gamma0, t):
    """Flow-direction positions (wrapped) at time t of free spheres of radius 1 that start at
    rest relative to the oscillatory flow gamma0 sin(omega t), omega = 1 / gamma0 (code
    units): the exact solution of m dv/dt = -6 pi a (v - U_inf(y, t)), tau = 2 St / 9."""
    omega, box = 1 / gamma0, packing.box_length
    tau = 2 / 9 * st
    x0, y0 = packing.positions[:, 0], packing.positions[:, 1]
    amp = y0 - box / 2
    r = 1 + (omega * tau) ** 2
    c = amp * (omega * tau) ** 2 / r
    lag = amp / r * (math.sin(omega * t) / omega + tau * (1 - math.cos(omega * t)))
    return (x0 + lag + c * tau * (1 - math.exp(-t / tau))) % box


def free_sphere_error(tmp_path, seed, packing, integrator, st, gamma0):
    """Largest flow-direction error after one period of free spheres run with ``integrator``
    against :func:`free_sphere_x`."""
    box, period = packing.box_length, 2 * math.pi * gamma0
    config = base_config(
        seed,
        packing,
        protocol="oscillatory",
        gamma0=gamma0,
        length={"periods": 1},
        sampling={"per_period": 10},
        integrator=integrator,
    )
    simulate(config, tmp_path / "free.nc")
    with xr.open_dataset(tmp_path / "free.nc") as ds:
        expected = free_sphere_x(packing, st, gamma0, period)
        diff = (ds.final_position.values[:, 0] - expected + box / 2) % box - box / 2
    return np.abs(diff).max()


def test_reference_scheme_is_first_order_for_drag(tmp_path):
    """Groot-Warren velocity-Verlet (lambda = 1/2) evaluates the drag at the predicted
    velocity, which makes it first order for velocity-dependent forces. Checked on free
    spheres lagging an oscillatory flow: m dv/dt = -6 pi a (v - U_inf(t))."""
    seed, packing = lattice_seed(tmp_path)
    st, gamma0 = 0.2, 0.05
    period = 2 * math.pi * gamma0
    steps, errors = [], []
    for n in (10, 20, 40):
        dt = period / (10 * n) * (1 + 1e-7)
        integrator = {"scheme": "verlet", "St": st, "dt": dt}
        errors.append(free_sphere_error(tmp_path, seed, packing, integrator, st, gamma0))
        steps.append(dt)
    assert observed_order(steps, errors) == pytest.approx(1.0, abs=0.1)


def n100_config(tmp_path, scheme, **integrator):
    # gaps down to the lubrication cutoff, so that the first period has contacts to compare
    packing = random_packing(100, 0.4, seed=2, min_gap=1e-3)
    seed = tmp_path / "n100.dat"
    write_seed_file(packing, seed)
    return base_config(
        seed,
        packing,
        protocol="oscillatory",
        gamma0=0.05,
        Sr=10.0,
        mu_c=0.5,
        length={"periods": 1},
        sampling={"per_period": 100},
        integrator={"scheme": scheme, **integrator},
    )


def test_implicit_and_reference_agree_on_first_period_viscosity(tmp_path):
    """Same initial state, N = 100, phi = 0.4: eta' of the first period within 2%."""
    results = {}
    for scheme, integrator in (("verlet", {"St": 0.005, "dt": 1e-6}), ("implicit", {})):
        out = tmp_path / f"{scheme}.nc"
        simulate(n100_config(tmp_path, scheme, **integrator), out)
        with xr.open_dataset(out) as ds:
            results[scheme] = mean_viscosity(ds)
            assert ds.n_contacts.max() > 0, "the comparison must involve contacts"
    ref, imp = results["verlet"]["eta'_total"], results["implicit"]["eta'_total"]
    assert abs(imp - ref) / ref < 0.02, (imp, ref)
    for part in ("lub", "ctt"):
        assert (
            abs(results["implicit"][f"eta'_{part}"] - results["verlet"][f"eta'_{part}"])
            < 0.02 * ref
        )


def compressional_pair(tmp_path):
    """Two touching spheres (overlap 1e-4) on the compressional axis of the shear plane."""
    return shear_plane_pair_seed(tmp_path, 2.0 - 1e-4, -45)


def test_rotating_contact_pair_matches_reference(tmp_path):
    """A touching pair on the compressional axis is pressed, rotated and released by steady
    shear. With large steps a forward-Euler predictor would open it spuriously (gap drift
    dt^2 |du_t|^2 / 2d); the implicit scheme must follow the reference gap and contact stress."""
    seed, packing = compressional_pair(tmp_path)
    out = {}
    for scheme, integrator in (("verlet", {"St": 0.005, "dt": 1e-6}), ("implicit", {})):
        config = base_config(
            seed,
            packing,
            protocol="steady",
            mu_c=0.0,
            length={"strain": 3.0},
            sampling={"per_strain": 10},
            integrator={"scheme": scheme, **integrator},
        )
        simulate(config, tmp_path / f"{scheme}.nc")
        out[scheme] = xr.open_dataset(tmp_path / f"{scheme}.nc")
    ref, imp = out["verlet"], out["implicit"]
    assert int(imp.steps.sum()) < 1e-3 * int(ref.steps.sum())
    np.testing.assert_allclose(imp.min_gap[-5:], ref.min_gap[-5:], rtol=0.02)
    ctt = lambda ds: ds.stress.sel(contribution="ctt", component="xy").values[:4]  # noqa: E731
    np.testing.assert_allclose(ctt(imp), ctt(ref), rtol=0.06)


def test_implicit_coulomb_sliding_force(tmp_path):
    """Two spheres held in contact by attraction, stacked along the gradient, are dragged past
    each other by the flow: the contact slides with |F_t| = mu_c |F_n| exactly."""
    box, mu_c = 12.0, 0.02
    pos = np.array([[6.0, 5.0, 6.0], [6.0, 7.0 - 2e-5, 6.0]])
    path = tmp_path / "stack.dat"
    write_seed_file(Packing(positions=pos, radii=np.ones(2), box_length=box), path)
    packing = Packing(positions=pos, radii=np.ones(2), box_length=box)
    config = base_config(
        path,
        packing,
        protocol="steady",
        Sr=0.05,
        mu_c=mu_c,
        length={"strain": 0.05},
        sampling={"per_strain": 100},
        integrator={"scheme": "implicit"},
    )
    out = tmp_path / "slide.nc"
    simulate(config, out)
    with xr.open_dataset(out) as ds:
        assert ds.sizes["final_contact"] == 1, "the pair must still touch"
        r = ds.final_position.values[1] - ds.final_position.values[0]
        overlap = 2.0 - float(np.linalg.norm(r))
        assert overlap > 0
        k_n, k_t = float(ds.attrs["k_n"]), float(ds.attrs["k_t"])
        tangential = k_t * np.linalg.norm(ds.final_stretch.values[0])
        # the cap uses the normal force of the step's (second-order) kinematics; the final
        # geometric overlap differs from it by the third-order drift of the step, ~1e-5 of it
        assert tangential == pytest.approx(mu_c * k_n * overlap, rel=1e-4)
        assert float(ds.max_tangential_stretch.max()) * k_t <= mu_c * k_n * 1.01 * float(
            ds.max_overlap.max()
        )


def test_implicit_restart_gives_identical_arrays(tmp_path):
    config = n100_config(tmp_path, "implicit")
    config["length"] = {"periods": 2}
    simulate(config, tmp_path / "whole.nc")
    simulate(config, tmp_path / "split.nc", stop_after_samples=77)
    assert checkpoint_path(tmp_path / "split.nc").exists()
    simulate(config, tmp_path / "split.nc")
    with xr.open_dataset(tmp_path / "whole.nc") as a, xr.open_dataset(tmp_path / "split.nc") as b:
        for name in a.data_vars:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
