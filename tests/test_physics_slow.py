"""Physics check (slow, run with `pytest -m slow`): steady-shear viscosity at phi = 0.40.

Frictionless, no attraction, N = 500 from the authors' seed, steady shear to strain 5 with the
implicit integrator: the time-averaged eta_r over strains 1..5 must fall in the band of
model.md §9 (Eilers 5.4 to Mari et al. 6.2, with 10% allowance for statistics), and friction
(mu_c = 0.5) must raise it. benchmarks/steady_physics.py runs the same check with the reference
(Verlet) integrator.
"""

from __future__ import annotations

import pytest
import xarray as xr
from conftest import FIXTURES

from sheared.simulation import simulate

SEED = FIXTURES / "seeds" / "D3N500VF0.4Bidi1.4_0.5Cubic_1_.dat"


def steady_eta(tmp_path, mu_c: float) -> float:
    config = {
        "protocol": "steady",
        "phi": 0.4,
        "N": 500,
        "Sr": "inf",
        "mu_c": mu_c,
        "progress": False,
        "length": {"strain": 5.0},
        "sampling": {"per_strain": 50},
        "record": {"stroboscopic": False},
        "integrator": {"scheme": "implicit"},
        "initial": {"packing": "file", "file": str(SEED)},
    }
    out = tmp_path / f"steady_{mu_c}.nc"
    simulate(config, out)
    with xr.open_dataset(out) as ds:
        late = ds.strain >= 1.0
        shear = ds.stress.sel(component="xy").sum("contribution") / ds.gamma_dot
        return float(shear.where(late).mean())


@pytest.mark.slow
def test_steady_viscosity_in_empirical_band_and_raised_by_friction(tmp_path):
    frictionless = steady_eta(tmp_path, 0.0)
    assert 0.9 * 5.4 <= frictionless <= 1.1 * 6.2, frictionless
    frictional = steady_eta(tmp_path, 0.5)
    assert frictional > frictionless, (frictional, frictionless)
