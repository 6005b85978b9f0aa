"""The run-file schema: turning a finished simulation into an xarray Dataset (docs/run_file.md)."""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from sheared.dimensionless import OSCILLATORY
from sheared.kernels import forces as kf
from sheared.kernels.layout import COMPONENTS, CONTRIBUTIONS, STORES
from sheared.kernels.protocol import protocol_series, shear_vector
from sheared.provenance import global_attributes

RUN_FILE_VERSION = 1

ENERGY_UNITS = "mu*a_1^3*gdot_ref"
#: dissipation channels of the run file (indices into the kernels' energy accumulator)
DISSIPATION = {"drag": kf.E_DRAG, "lub": kf.E_LUB, "friction": kf.E_FRICTION}
#: pair forces whose absorbed work the run file reports (diagnostic of each channel)
ABSORBERS = {"contact": kf.E_CONTACT, "vdw": kf.E_VDW}


def energy_imbalance(work, stored, initial, per_window: int) -> tuple[np.ndarray, float]:
    """Relative energy imbalance per window of ``per_window`` samples, and over the whole run.

    ``work`` (sample, forces.N_WORK): integrals from t = 0 of the powers (forces.E_* order);
    ``stored`` (sample, forces.N_STORES): energies held at each sample; ``initial``: at t = 0.
    Over a window, residual = W_in - (D_drag + D_lub + D_friction) - Delta E - W_inertial
    (docs/energy_balance.md), divided by the larger of the input and the dissipation (so that a
    window in which stored energy is released is measured against what flowed through it).
    Signed: positive when the scheme loses energy. Returns (per-window array, whole run).
    """
    work = np.asarray(work, dtype=float)
    stored = np.asarray(stored, dtype=float)
    work0 = np.vstack([np.zeros((1, work.shape[1])), work])
    stored0 = np.vstack([np.asarray(initial, dtype=float)[None, :], stored])
    n = work.shape[0]
    ends = np.arange(per_window, n + 1, per_window) if per_window > 0 else np.zeros(0, int)

    def relative(start, end):
        dw = work0[end] - work0[start]
        d_e = (stored0[end] - stored0[start]).sum(axis=-1)
        w_in = dw[..., kf.E_INPUT]
        diss = sum(dw[..., c] for c in DISSIPATION.values())
        residual = w_in - diss - d_e - dw[..., kf.E_INERTIAL]
        scale = np.maximum(w_in, diss)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(scale > 0, residual / scale, np.where(residual == 0, 0.0, np.inf))

    per_window_values = relative(ends - per_window, ends)
    whole = float(relative(np.array(0), np.array(n)))
    return np.asarray(per_window_values, dtype=float), whole


def _var(dims, data, units: str, long_name: str, **extra) -> xr.Variable:
    return xr.Variable(dims, data, {"units": units, "long_name": long_name, **extra})


def build_run_dataset(
    *,
    config,
    params,
    packing,
    schedule,
    state,
    recorder,
    wall_time: float,
    sr_definition: str,
    skipping: dict[str, int] | None = None,
) -> xr.Dataset:
    """Assemble the run file of a finished simulation.

    ``skipping``: the period-skipping counts (envelope.EnvelopeController.summary) of a run
    that skipped periods, None otherwise."""
    velocity, spin = state.velocities(config["integrator"]["scheme"])
    n_samples = schedule.n_samples
    times = schedule.interval * np.arange(1, n_samples + 1)
    shear = shear_vector(
        params.protocol == OSCILLATORY, params.gamma0, params.omega, params.rate, 0.0, 0.0
    )
    # the imposed motion as the kernels evaluated it (gdot_ref = 1: the rate is gdot / gdot_ref)
    strain, rate, strain_total = protocol_series(times, shear)

    data: dict[str, xr.Variable] = {
        "gamma_dot": _var("sample", rate, "1", "imposed shear rate gdot(t) / gdot_ref"),
        "strain_total": _var("sample", strain_total, "1", "accumulated strain integral |gdot| dt"),
        "stress": _var(
            ("sample", "contribution", "component"),
            recorder.stress,
            "mu*gdot_ref",
            "bulk stress per contribution (tensile positive)",
            comment="stk includes the solvent 2 mu E_inf; total = sum over contribution",
        ),
        "dt": _var(
            "sample", recorder.dt, "1/gdot_ref", "smallest time step used since the previous sample"
        ),
        "steps": _var("sample", recorder.steps, "1", "time steps since the previous sample"),
        "cg_iterations": _var(
            "sample",
            recorder.cg_iterations,
            "1",
            "conjugate-gradient iterations since the previous sample (implicit)",
        ),
        "fp_iterations": _var(
            "sample",
            recorder.fp_iterations,
            "1",
            "extra corrector solves of the trapezoidal stepper since the previous sample",
        ),
        "fp_unconverged": _var(
            "sample",
            recorder.fp_unconverged,
            "a_1",
            "largest end-point change at which a trapezoidal corrector iteration stopped "
            "without reaching fp_tolerance since the previous sample (0: all converged)",
        ),
        "max_overlap": _var(
            "sample", recorder.max_overlap, "a_1", "largest overlap -h since the previous sample"
        ),
        "max_tangential_stretch": _var(
            "sample",
            recorder.max_tangential_stretch,
            "a_1",
            "largest tangential spring stretch since the previous sample",
        ),
        "min_gap": _var(
            "sample",
            recorder.min_gap,
            "a_1",
            "smallest surface gap h since the previous sample (inf: none within h_outer)",
        ),
        "n_contacts": _var("sample", recorder.n_contacts, "1", "pairs with h < 0 at the instant"),
        "n_large_overlaps": _var(
            "sample",
            recorder.n_large_overlaps,
            "1",
            "pair-steps with overlap above limits.large_overlap since the previous sample",
        ),
        "n_list_builds": _var(
            "sample", recorder.n_list_builds, "1", "neighbour-list builds so far (cumulative)"
        ),
        "radius": _var("particle", packing.radii, "a_1", "sphere radius a_i"),
        "final_position": _var(("particle", "xyz"), state.pos, "a_1", "final positions"),
        "final_velocity": _var(("particle", "xyz"), velocity, "a_1*gdot_ref", "final velocities"),
        "final_spin": _var(("particle", "xyz"), spin, "gdot_ref", "final angular velocities"),
    }
    m = int(state.n_pairs[0])
    live = np.flatnonzero(state.touching[:m])
    data["final_contact_i"] = _var(
        "final_contact", state.pairs[0, live], "1", "first particle of a touching pair at the end"
    )
    data["final_contact_j"] = _var(
        "final_contact", state.pairs[1, live], "1", "second particle of a touching pair at the end"
    )
    data["final_stretch"] = _var(
        ("final_contact", "xyz"), state.stretch[live], "a_1", "tangential spring stretch at the end"
    )
    work = recorder.energy_work
    data["energy_input"] = _var(
        "sample",
        work[:, kf.E_INPUT],
        ENERGY_UNITS,
        "work done by the imposed flow on the particles since t = 0",
        comment="int P_in dt, P_in = gdot sum_pairs [F_x r_y + (T_i + T_j)_z / 2]; "
        "the stk (solvent + Einstein) stress is excluded: see docs/energy_balance.md",
    )
    data["energy_dissipated"] = _var(
        ("sample", "dissipation"),
        work[:, list(DISSIPATION.values())],
        ENERGY_UNITS,
        "energy dissipated since t = 0 per channel",
    )
    data["energy_stored"] = _var(
        ("sample", "store"),
        recorder.energy_stored,
        ENERGY_UNITS,
        "energy held at the instant (springs, van der Waals potential, kinetic)",
        comment="kinetic: of the motion relative to the imposed flow (inertial schemes only)",
    )
    data["energy_stored_initial"] = _var(
        "store", recorder.energy_initial, ENERGY_UNITS, "energy held at t = 0"
    )
    data["energy_inertial"] = _var(
        "sample",
        work[:, kf.E_INERTIAL],
        ENERGY_UNITS,
        "work spent accelerating the particles with the imposed flow since t = 0 (verlet)",
        comment="int sum_i m_i u'_i . dU_inf/dt + I_i w'_i . dOmega_inf/dt dt",
    )
    data["energy_absorbed"] = _var(
        ("sample", "absorber"),
        work[:, list(ABSORBERS.values())],
        ENERGY_UNITS,
        "work done against the contact / van der Waals forces since t = 0",
        comment="contact = normal + tangential spring energy change + friction dissipation; "
        "vdw = change of the van der Waals potential (exact in continuous time)",
    )
    per_window = int(schedule.per_frame)
    imbalance, whole_run = energy_imbalance(
        work, recorder.energy_stored, recorder.energy_initial, per_window
    )
    data["energy_imbalance"] = _var(
        "period",
        imbalance,
        "1",
        "relative energy imbalance per period (or frame interval)",
        comment="(W_in - D - Delta E - W_inertial) / max(W_in, D); positive = energy lost",
    )
    # extrapolated periods have no energy samples (NaN): the worst simulated window counts
    finite = imbalance[np.isfinite(imbalance)]
    worst = float(np.max(np.abs(finite))) if finite.size else abs(whole_run)
    data["period_extrapolated"] = _var(
        "period",
        recorder.extrapolated,
        "1",
        "1 if the period was extrapolated by period skipping, not simulated",
        comment="its stress, diagnostics and energies are NaN (counts 0) and so is its "
        "stroboscopic frame, except the last frame of a jump, which holds the extrapolated "
        "state x_p + K Delta_p that the next simulated period starts from; active is 0. "
        "See docs/integrators.md, period skipping",
    )
    coords: dict[str, Any] = {
        "time": _var("sample", times, "1/gdot_ref", "sampling instant"),
        "strain": _var("sample", strain, "1", "box strain gamma(t)"),
        "contribution": _var("contribution", list(CONTRIBUTIONS), "1", "stress contribution"),
        "component": _var("component", list(COMPONENTS), "1", "stress tensor component"),
        "xyz": _var("xyz", ["x", "y", "z"], "1", "axis (x flow, y gradient, z vorticity)"),
        "dissipation": _var("dissipation", list(DISSIPATION), "1", "dissipation channel"),
        "store": _var("store", list(STORES), "1", "energy store"),
        "absorber": _var("absorber", list(ABSORBERS), "1", "pair force absorbing work"),
        "period": _var(
            "period",
            np.arange(1, schedule.n_samples // per_window + 1),
            "1",
            "period (or frame interval) index",
        ),
    }
    if recorder.stroboscopic:
        n_frames = schedule.n_frames
        frame_k = np.arange(n_frames) * schedule.per_frame
        frame_time = frame_k * schedule.interval
        total_at = np.concatenate([[0.0], strain_total])
        coords["frame_time"] = _var("frame", frame_time, "1/gdot_ref", "stroboscopic instant")
        data["frame_strain_total"] = _var(
            "frame", total_at[frame_k], "1", "accumulated strain at the frame"
        )
        data["frame_shift"] = _var(
            "frame",
            recorder.frame_shift,
            "a_1",
            "Lees-Edwards offset x_sh at the frame (0 in oscillation)",
        )
        data["positions"] = _var(
            ("frame", "particle", "xyz"), recorder.positions, "a_1", "positions wrapped into [0, L)"
        )
        data["active"] = _var(
            ("period", "particle"),
            recorder.active,
            "1",
            "1 if the particle had a contact (h < 0) during the period",
        )
        data["closest_gap"] = _var(
            ("period", "particle"),
            recorder.closest_gap,
            "a_1",
            "smallest surface gap h of the particle to any neighbour during the period",
            comment="over the step starts and stage evaluations of the pair forces; inf: no "
            "neighbour inside the interaction range; NaN: a period extrapolated by period "
            "skipping. active = closest_gap < 0; other contact thresholds (h_inner, eps) read "
            "from it (sheared.analysis.activity.active_fraction_below)",
        )
        frames = (
            np.concatenate(recorder.contact_frame)
            if recorder.contact_frame
            else np.zeros(0, np.int64)
        )
        pairs = (
            np.concatenate(recorder.contact_pairs)
            if recorder.contact_pairs
            else np.zeros((0, 2), np.int64)
        )
        data["contact_frame"] = _var("contact", frames, "1", "frame index of the contact pair")
        data["contact_i"] = _var("contact", pairs[:, 0], "1", "first particle (i < j)")
        data["contact_j"] = _var("contact", pairs[:, 1], "1", "second particle")

    attrs = global_attributes(
        config,
        f"sheared run: {params.protocol} shear, phi = {config['phi']}, Sr = {params.Sr}",
        extra={
            "run_file_version": RUN_FILE_VERSION,
            "protocol": params.protocol,
            "phi": float(config["phi"]),
            "N": int(packing.n_particles),
            "box_length": float(packing.box_length),
            "gamma0": params.gamma0,
            "omega": params.omega,
            "period": params.period,
            "Sr": params.Sr,  # a float, math.inf without attraction
            "Sr_definition": sr_definition,
            "hamaker": params.hamaker,
            "k_n": params.k_n,
            "k_t": params.k_t,
            "mu_c": params.mu_c,
            "h_inner": params.h_inner,
            "h_outer": params.h_outer,
            "eps2": params.eps2,
            # the overdamped scheme has no inertia, whatever the (unused) St key says
            "St": 0.0 if config["integrator"]["scheme"] == "implicit" else params.density,
            "integrator": config["integrator"]["scheme"],
            "seed": int(config["seed"]),
            "wall_time_s": float(wall_time),
            "n_steps": int(state.steps_done[0]),
            "steps_per_sample": int(schedule.steps_per_sample),
            "samples_per_period": int(schedule.samples_per_period),
            "sampling_interval": float(schedule.interval),
            "tolerance": float(config["integrator"]["tolerance"]),
            "energy_imbalance": worst,
            "energy_imbalance_run": abs(whole_run),
            "period_skipping": int(skipping is not None),
            **{f"skip_{name}": int(v) for name, v in (skipping or {}).items()},
            "completed": True,
            "units_note": "code units: a_1 = mu = gdot_ref = 1",
        },
    )
    return xr.Dataset(data, coords=coords, attrs=attrs)
