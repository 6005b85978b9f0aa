"""The run driver: ``simulate(run_config, out_path)``.

Orchestrates the compiled kernels: builds the initial state, calls the integrator once per
stress sample, records stress, diagnostics and stroboscopic frames, checkpoints, and writes
the run file (layout: docs/run_file.md). Re-running the same call after a kill resumes from the
checkpoint ``<out_path>.checkpoint.npz`` and gives arrays identical to an uninterrupted run.
"""

from __future__ import annotations

import math
import os
import sys
import time
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from sheared.checkpoint import checkpoint_path, load_checkpoint, save_checkpoint
from sheared.config import ConfigError, ConfigWarning, load_yaml, package_schema, validate
from sheared.dimensionless import (
    OSCILLATORY,
    SR_DEFINITIONS,
    CodeParameters,
    code_parameters,
    contact_damping_ratio,
    largest_implicit_stokes,
    largest_verlet_step,
    squeeze_relaxation_time,
    verlet_unstable_gap,
)
from sheared.envelope import EXTRAPOLATE, REJECT, EnvelopeController, SkipSettings
from sheared.errors import SimulationError
from sheared.kernels import active_set as ka
from sheared.kernels import forces as kf
from sheared.kernels import implicit as ki
from sheared.kernels import inertia as kin
from sheared.kernels import layout as kl
from sheared.kernels import protocol as kp
from sheared.kernels import resistance as kr
from sheared.kernels import solver as ksv
from sheared.kernels import stage as ks
from sheared.kernels import verlet as kv
from sheared.kernels.neighbours import build_pair_list, rebuild_pairs
from sheared.kernels.sampling import sample_inertial_state, sample_state
from sheared.packing import Packing, random_packing, read_seed_file
from sheared.preshear import pre_sheared_packing
from sheared.provenance import config_sha256
from sheared.schedule import Schedule

#: integrator.scheme values (run.schema.yaml)
IMPLICIT, IMPLICIT_INERTIAL, VERLET = "implicit", "implicit_inertial", "verlet"
#: the loosest CG tolerance at which implicit_inertial was measured against Verlet
#: (benchmarks/inertia.py: the same errors as at 1e-8, in every case)
INERTIAL_CG_TOLERANCE = 1e-6
#: run-config names of the implicit solver's preconditioners (kernels/solver.py)
PRECONDITIONERS = {
    "incomplete_cholesky": ksv.PC_INCOMPLETE_CHOLESKY,
    "block_jacobi": ksv.PC_BLOCK_JACOBI,
}


def load_run_config(source: Mapping[str, Any] | str | os.PathLike[str]) -> dict[str, Any]:
    """Validate a run config (a mapping or a YAML path) and fill in its defaults."""
    schema = package_schema("run")
    if isinstance(source, Mapping):
        config = validate(dict(source), schema, source="run config")
    else:
        config = validate(load_yaml(source), schema, source=str(source))
    if config["initial"]["packing"] == "file" and not config["initial"]["file"]:
        raise ConfigError(
            "run config: key 'initial.file' must name a seed file when packing = file"
        )
    skipping = config["integrator"]["period_skipping"]
    if skipping["enabled"] and (
        config["protocol"] != OSCILLATORY or config["integrator"]["scheme"] != "implicit"
    ):
        raise ConfigError(
            "run config: key 'integrator.period_skipping.enabled' needs protocol = oscillatory "
            f"and integrator.scheme = implicit (got {config['protocol']}, "
            f"{config['integrator']['scheme']})"
        )
    return config


def initial_packing(config: Mapping[str, Any]) -> Packing:
    """The initial configuration requested by ``config['initial']``."""
    initial = config["initial"]
    if initial["packing"] == "file":
        packing = read_seed_file(initial["file"])
        if packing.n_particles != config["N"]:
            raise ConfigError(
                f"run config: N = {config['N']} but {initial['file']} holds "
                f"{packing.n_particles} particles"
            )
        if abs(packing.volume_fraction - config["phi"]) > 1e-3:
            raise ConfigError(
                f"run config: phi = {config['phi']} but {initial['file']} is at "
                f"{packing.volume_fraction:.4f}"
            )
        return packing
    return random_packing(
        config["N"],
        config["phi"],
        size_ratio=config["size_ratio"],
        volume_ratio=config["volume_ratio"],
        seed=config["seed"],
        min_gap=initial["min_gap"],
    )


class State:
    """All mutable arrays of a run; saved whole in checkpoints."""

    ARRAYS = (
        "pos",
        "vel",
        "spin",
        "acc",
        "ang_acc",
        "vel6",
        "pairs",
        "n_pairs",
        "stretch",
        "touching",
        "disp",
        "list_state",
        "closest",
        "dt_next",
        "steps_done",
        "energy",
        "recall_dt",
        "recall_step",
        "recall_velocity",
    )

    def __init__(self, packing: Packing, capacity: int, recall_slots: int = 0):
        n = packing.n_particles
        self.pos = packing.positions.astype(np.float64).copy()
        self.vel = np.zeros((n, 3))
        self.spin = np.zeros((n, 3))
        self.acc = np.zeros((n, 3))
        self.ang_acc = np.zeros((n, 3))
        self.vel6 = np.zeros((n, 6))
        self.pairs = np.zeros((2, capacity), dtype=np.int64)
        self.n_pairs = np.zeros(1, dtype=np.int64)
        self.stretch = np.zeros((capacity, 3))
        self.touching = np.zeros(capacity, dtype=np.int8)
        self.disp = np.zeros((n, 3))
        self.list_state = np.zeros(2)
        # smallest surface gap of each sphere since the last stroboscopic frame (a_1; inf:
        # no neighbour inside the interaction range), lowered by the pair kernels
        self.closest = np.full(n, np.inf)
        self.dt_next = np.zeros(1)
        self.steps_done = np.zeros(1, dtype=np.int64)
        # energy integrals since t = 0 and the last powers (forces.E_* indices)
        self.energy = np.zeros(kf.N_ENERGY)
        # the trapezoidal stepper's period recall (kernels/implicit.RECALL_FIELDS); a dt of 0
        # marks an empty slot
        self.recall_dt = np.zeros(recall_slots)
        self.recall_step = np.zeros((recall_slots, n, 3))
        self.recall_velocity = np.zeros((recall_slots, n, 6))

    def velocities(self, scheme: str) -> tuple[np.ndarray, np.ndarray]:
        """(translational, angular) velocities of the integrator that ran."""
        if scheme == VERLET:
            return self.vel, self.spin
        return self.vel6[:, :3].copy(), self.vel6[:, 3:].copy()


class Recorder:
    """Accumulates the per-sample series and stroboscopic frames in memory."""

    SERIES = (
        "stress",
        "dt",
        "steps",
        "cg_iterations",
        "fp_iterations",
        "fp_unconverged",
        "max_overlap",
        "max_tangential_stretch",
        "min_gap",
        "n_contacts",
        "n_large_overlaps",
        "n_list_builds",
        "energy_work",
        "energy_stored",
        "energy_initial",  # not a series: the stored energies at t = 0
        "extrapolated",  # per period: 1 if extrapolated by period skipping (envelope.py)
    )

    def __init__(self, n_samples: int, n_frames: int, n_particles: int, stroboscopic: bool):
        self.stress = np.zeros((n_samples, 4, 6))
        self.dt = np.zeros(n_samples)
        self.steps = np.zeros(n_samples, dtype=np.int64)
        self.cg_iterations = np.zeros(n_samples, dtype=np.int64)
        self.fp_iterations = np.zeros(n_samples, dtype=np.int64)
        self.fp_unconverged = np.zeros(n_samples)
        self.max_overlap = np.zeros(n_samples)
        self.max_tangential_stretch = np.zeros(n_samples)
        self.min_gap = np.zeros(n_samples)
        self.n_contacts = np.zeros(n_samples, dtype=np.int64)
        self.n_large_overlaps = np.zeros(n_samples, dtype=np.int64)
        self.n_list_builds = np.zeros(n_samples, dtype=np.int64)
        self.energy_work = np.zeros((n_samples, kf.N_WORK))
        self.energy_stored = np.zeros((n_samples, kf.N_STORES))
        self.energy_initial = np.zeros(kf.N_STORES)
        self.extrapolated = np.zeros(max(n_frames - 1, 0), dtype=np.int8)
        self.stroboscopic = stroboscopic
        if stroboscopic:
            self.positions = np.zeros((n_frames, n_particles, 3))
            self.frame_shift = np.zeros(n_frames)
            self.active = np.zeros((max(n_frames - 1, 0), n_particles), dtype=np.int8)
            self.closest_gap = np.full((max(n_frames - 1, 0), n_particles), np.inf, np.float32)
            self.contact_frame: list[np.ndarray] = []
            self.contact_pairs: list[np.ndarray] = []


class Setup:
    """Everything fixed during a run, as the plain arrays the kernels take."""

    def __init__(self, packing: Packing, params: CodeParameters, config: Mapping[str, Any]):
        self.box = packing.box_length
        self.volume = self.box**3
        self.radius = packing.radii.astype(np.float64)
        self.species, species_radii = kr.species_of(self.radius)
        self.lub_table = kr.resistance_table(species_radii)
        mass = params.density * 4.0 / 3.0 * math.pi * self.radius**3
        self.inv_mass = 1.0 / mass
        self.inv_inertia = 1.0 / (0.4 * mass * self.radius**2)
        self.mass = mass
        self.inertia = 0.4 * mass * self.radius**2
        self.einstein = 1.0 + 10.0 / 3.0 * math.pi * float(np.sum(self.radius**3)) / self.volume
        vector = np.zeros(kf.N_PARAMS)
        vector[kf.P_BOX] = self.box
        vector[kf.P_KN] = params.k_n
        vector[kf.P_KT] = params.k_t
        vector[kf.P_MU_C] = params.mu_c
        vector[kf.P_H_INNER] = params.h_inner
        vector[kf.P_H_OUTER] = params.h_outer
        vector[kf.P_HAMAKER] = params.hamaker
        vector[kf.P_EPS2] = params.eps2
        vector[kf.P_LARGE_OVERLAP] = config["limits"]["large_overlap"]
        vector[kf.P_OVERLAP_LIMIT] = config["limits"]["max_overlap"]
        vector[kf.P_LUB_TAPER] = taper = config["lubrication_taper"]
        if taper >= 2.0 * (params.h_outer - params.h_inner):
            raise ConfigError(
                f"run config: lubrication_taper = {taper} must be below "
                f"2 (h_outer - h_inner) = {2.0 * (params.h_outer - params.h_inner):g}"
            )
        vector[kf.P_UNSTABLE_GAP] = -math.inf
        self.stokes = params.density
        self.verlet_dt_limit = math.nan  # only a Verlet run has one (for its error message)
        if config["integrator"]["scheme"] == VERLET:
            on = config["interactions"]
            smallest = float(self.radius.min())
            self.verlet_dt_limit = largest_verlet_step(
                smallest, params, on["lubrication"], on["contact"]
            )
            vector[kf.P_UNSTABLE_GAP] = verlet_unstable_gap(
                smallest, params, config["integrator"]["dt"], on["lubrication"], on["contact"]
            )
        self.params = vector
        #: the first step of an inertial run (kernels/inertia.STEP_GROWTH), 1/gdot_ref
        self.startup_dt = math.nan
        if config["integrator"]["scheme"] == IMPLICIT_INERTIAL:
            _check_implicit_stokes(float(self.radius.max()), params)
            self.startup_dt = max(
                squeeze_relaxation_time(
                    float(self.radius.min()), params, config["interactions"]["lubrication"]
                ),
                config["integrator"]["dt_min"],
            )
            if taper == 0.0:
                warnings.warn(
                    "run config: integrator.scheme = implicit_inertial with "
                    "lubrication_taper = 0: every crossing of the lubrication cutoff kicks the "
                    "inertial velocities by a step-size-dependent amount, which raises the "
                    "stroboscopic MSD 1.7-3 fold at 50-100 steps per period against Verlet; "
                    "set lubrication_taper: 0.02 (docs/integrators.md)",
                    ConfigWarning,
                    stacklevel=2,
                )
            if config["integrator"]["cg_tolerance"] > INERTIAL_CG_TOLERANCE:
                warnings.warn(
                    f"run config: integrator.scheme = implicit_inertial with cg_tolerance = "
                    f"{config['integrator']['cg_tolerance']:g}: the scheme's agreement with "
                    f"the Verlet reference was measured at cg_tolerance <= "
                    f"{INERTIAL_CG_TOLERANCE:g} (docs/integrators.md); set cg_tolerance: "
                    f"{INERTIAL_CG_TOLERANCE:g}",
                    ConfigWarning,
                    stacklevel=2,
                )
        flags = 0
        if config["interactions"]["lubrication"]:
            flags |= kf.USE_LUBRICATION
        if config["interactions"]["contact"]:
            flags |= kf.USE_CONTACT
            if params.mu_c > 0 and params.k_t > 0:
                flags |= kf.USE_FRICTION
        if params.hamaker > 0:
            flags |= kf.USE_ATTRACTION
        self.flags = flags
        skin = config["integrator"]["skin"]
        self.shear = kp.shear_vector(
            params.protocol == OSCILLATORY,
            params.gamma0,
            params.omega,
            params.rate,
            2.0 * self.radius.max() + params.h_outer + 0.5 * taper + skin,
            skin,
        )
        integrator = config["integrator"]
        control = np.zeros(ks.N_CONTROL)
        control[ks.C_TOL] = integrator["tolerance"]
        control[ks.C_DT_MAX] = integrator["dt_max"]
        control[ks.C_DT_MIN] = integrator["dt_min"]
        control[ks.C_CG_TOL] = integrator["cg_tolerance"]
        control[ks.C_CG_MAXITER] = 20 * packing.n_particles
        control[ks.C_PRECONDITIONER] = PRECONDITIONERS[integrator["preconditioner"]]
        control[ks.C_PREDICT_SLIDES] = float(integrator["predict_slides"])
        control[ks.C_PC_REFRESH] = float(integrator["preconditioner_refresh"] == "contact_solves")
        control[ks.C_PC_LAZY] = float(integrator["lazy_preconditioner"])
        if integrator["stepper"] == "trapezoidal":
            control[ks.C_FP_TOL] = integrator["fp_tolerance"]
            control[ks.C_FP_MAXITER] = integrator["fp_max_iterations"]
            control[ks.C_FP_DEPTH] = integrator["fp_anderson_depth"]
            control[ks.C_FP_STALL] = integrator["fp_stall_iterations"]
            control[ks.C_FP_CONTACT] = float(integrator["fp_contact_steps"] == "heun")
        self.control = control
        self.capacity = max(64, config["limits"]["max_neighbours"] * packing.n_particles // 2)
        #: the kernels' model tuple (layout.MODEL_FIELDS)
        self.model = (self.radius, self.species, self.lub_table, self.params, self.flags)
        #: the Verlet scheme's inertia tuple (layout.INERTIA_FIELDS)
        self.masses = (self.mass, self.inertia, self.inv_mass, self.inv_inertia)


class Stepper:
    """Advances a run from one sampling instant to the next with one of the integrators."""

    def __init__(self, setup: Setup, state: State, schedule: Schedule):
        self.setup = setup
        self.state = state
        self.schedule = schedule
        #: (extra corrector solves, largest unconverged change in a_1) of the last sample
        self.corrector = (0, 0.0)
        n = state.pos.shape[0]
        cap = setup.capacity
        scratch = {
            "scratch_i": np.zeros(cap, dtype=np.int64),
            "scratch_j": np.zeros(cap, dtype=np.int64),
            "scratch_stretch": np.zeros((cap, 3)),
            "scratch_touching": np.zeros(cap, dtype=np.int8),
        }
        # The kernels take the pair-list state as one tuple; the arrays stay those of ``state``
        # (checkpoints restore them in place, so the tuple stays valid).
        self.plist = tuple(
            scratch[name] if name in scratch else getattr(state, name)
            for name in kl.PAIR_LIST_FIELDS
        )
        self.force = np.zeros((n, 3))
        self.torque = np.zeros((n, 3))
        self.stress = np.zeros((len(kf.CONTRIBUTIONS), len(kf.COMPONENTS)))
        self.out = (self.force, self.torque, self.stress)
        self.fail_step = np.zeros(1, dtype=np.int64)
        self.stats = np.zeros(ks.N_ISTAT)
        if schedule.scheme == VERLET:
            self.vel_pred = np.zeros((n, 3))
            self.spin_pred = np.zeros((n, 3))
            self.motion = (
                state.pos, state.vel, state.spin, state.acc, state.ang_acc,
                self.vel_pred, self.spin_pred,
            )  # fmt: skip
        else:
            self.act_k = np.zeros(cap, dtype=np.int64)
            self.act = np.zeros((cap, ka.N_ACOL))
            self.solver = (
                self.act_k,
                self.act,
                kl.new_preconditioner(n, cap, ksv.DROP_BELOW_DRAGS),
                np.zeros((4, n, 6)),
                np.zeros((n, 6)),
                np.zeros((n, 3)),  # net van der Waals force per sphere (energy balance)
                np.zeros(cap + 1, dtype=np.int64),  # contact and cross-face rows (ditto)
                # masses and moments of inertia: zero for the overdamped scheme
                np.column_stack((setup.mass, setup.inertia))
                if schedule.scheme == IMPLICIT_INERTIAL
                else np.zeros((n, 2)),
                np.zeros((n, 2)),  # their ratios to the step being solved
                np.zeros((n, 6)),  # velocities at the start of the step
            )
            #: the Heun step's work arrays, made once (kernels/implicit.heun_workspace)
            self.heun = ki.heun_workspace(n, cap, int(setup.control[ks.C_FP_DEPTH]))

    def tally(self, diag: np.ndarray) -> tuple[np.ndarray, ...]:
        """The kernels' tally tuple (layout.TALLY_FIELDS) of a sample with diagnostics ``diag``."""
        return (diag, self.state.closest, self.state.energy, self.stats)

    def initialise(self) -> None:
        """Pair list, affine start velocities and (Verlet) the initial accelerations."""
        su, st = self.setup, self.state
        shift0, u_shift0 = kp.lees_edwards_shift(0.0, su.box, su.shear)
        m = build_pair_list(st.pos, su.box, shift0, su.shear[kp.S_R_LIST], st.pairs[0], st.pairs[1])
        if m < 0:
            raise SimulationError(_failure_message(kf.STATUS_NEIGHBOUR_OVERFLOW, 0, 0.0, None))
        st.n_pairs[0] = m
        gdot0 = kp.shear_rate(0.0, su.shear)
        st.vel[:, 0] = gdot0 * (st.pos[:, 1] - 0.5 * su.box)
        st.vel6[:, 0] = st.vel[:, 0]
        st.vel6[:, 5] = -0.5 * gdot0
        st.dt_next[0] = self.schedule.dt
        if self.schedule.scheme == IMPLICIT_INERTIAL:
            # from the affine start onto the slow manifold (kernels/inertia.STEP_GROWTH)
            st.dt_next[0] = min(self.schedule.dt, su.startup_dt)
            # no powers carried into the first step yet (inertia.carried_rates)
            st.energy[kf.E_RATE : kf.E_RATE + kf.N_POWERS] = np.nan
        if self.schedule.scheme != VERLET:
            return
        diag = kf.new_diagnostics()
        status, _ = kf.compute_forces(
            st.pos,
            st.vel,
            st.spin,
            su.model,
            self.plist,
            (shift0, u_shift0, gdot0),
            self.schedule.dt,
            False,
            self.out,
            self.tally(diag),
            True,
        )
        if status != kf.STATUS_OK:
            raise SimulationError(_failure_message(status, 0, 0.0, diag, su))
        st.energy[kf.E_RATE + kf.E_INERTIAL] = kv.inertial_power(
            st.pos,
            st.vel,
            st.spin,
            su.mass,
            su.inertia,
            su.box,
            gdot0,
            kp.shear_acceleration(0.0, su.shear),
        )
        st.acc[...] = self.force * su.inv_mass[:, None]
        st.ang_acc[...] = self.torque * su.inv_inertia[:, None]
        st.closest[:] = np.inf

    def advance(self, k: int, diag: np.ndarray) -> tuple[int, int, float]:
        """Integrate from sample k-1 to sample k; stresslet sums are left in ``self.stress``.

        Returns (steps taken, CG iterations, smallest step used).
        """
        self.stress[...] = 0.0
        if self.schedule.scheme == VERLET:
            return self._advance_verlet(k, diag)
        return self._advance_implicit(k, diag)

    def _advance_verlet(self, k, diag):
        su, st, sc = self.setup, self.state, self.schedule
        t0 = sc.time(k - 1)
        status = kv.advance(
            sc.steps_per_sample,
            t0,
            sc.dt,
            self.motion,
            su.model,
            su.masses,
            su.shear,
            self.plist,
            self.out,
            self.tally(diag),
            self.fail_step,
        )
        if status != kf.STATUS_OK:
            step = int(st.steps_done[0]) + int(self.fail_step[0])
            t_fail = t0 + (int(self.fail_step[0]) + 1) * sc.dt
            raise SimulationError(_failure_message(status, step, t_fail, diag, su))
        st.steps_done[0] += sc.steps_per_sample
        return sc.steps_per_sample, 0, sc.dt

    def _advance_implicit(self, k, diag):
        su, st, sc = self.setup, self.state, self.schedule
        t0, t1 = sc.time(k - 1), sc.time(k)
        stats = self.stats
        stats[:] = 0.0
        stats[ks.I_DT_MIN] = np.inf
        tally = self.tally(diag)
        status, dt_next = ki.advance_implicit(
            t0,
            t1,
            float(st.dt_next[0]),
            st.pos,
            st.vel6,
            su.model,
            su.shear,
            su.control,
            self.plist,
            self.solver,
            tally,
            (st.recall_dt, st.recall_step, st.recall_velocity),
            # a State made without the schedule's recall slots runs without the recall
            sc.recall_slot(k - 1) if st.recall_dt.size == sc.recall_slots else -1,
            self.heun,
        )
        steps = int(stats[ks.I_STEPS])
        if status != kf.STATUS_OK:
            raise SimulationError(
                _failure_message(status, int(st.steps_done[0]) + steps, t0, diag)
                + f" [implicit integrator, last dt {dt_next:.3g}]"
            )
        st.steps_done[0] += steps
        st.dt_next[0] = dt_next
        self.corrector = (int(stats[ks.I_FP_ITERS]), float(stats[ks.I_FP_LEFT]))
        if self.schedule.scheme == IMPLICIT_INERTIAL:
            status = sample_inertial_state(
                t1, st.pos, st.vel6, su.model, su.shear, self.plist, self.solver, tally,
                self.stress, self.heun[ki.H_NO_OVERRIDE],
            )  # fmt: skip
        else:
            status = sample_state(
                t1, st.pos, st.vel6, su.model, su.shear, su.control, self.plist, self.solver,
                tally, self.stress, self.heun[ki.H_NO_OVERRIDE],
            )  # fmt: skip
        if status == ks.STATUS_CG_FAILED:
            raise SimulationError(
                f"conjugate gradients did not converge at the sampling instant t = {t1:.9g}"
            )
        if status != kf.STATUS_OK:
            raise SimulationError(_failure_message(status, int(st.steps_done[0]), t1, diag))
        return steps, int(stats[ks.I_CG_ITERS]), float(stats[ks.I_DT_MIN])

    def stored_energy(self, t: float) -> np.ndarray:
        """Energy held at time ``t`` (forces.STORES order): springs, attraction and, for the
        inertial scheme, the kinetic energy of the motion relative to the imposed flow."""
        su, st = self.setup, self.state
        shift, _ = kp.lees_edwards_shift(t, su.box, su.shear)
        out = np.zeros(kf.N_STORES)
        out[: kf.S_VDW + 1] = kf.stored_energy(st.pos, su.model, self.plist, shift)
        if self.schedule.scheme == IMPLICIT_INERTIAL:
            out[kf.S_KINETIC] = kin.kinetic_energy_6(
                st.pos, st.vel6, self.solver[kl.SV_MASSES], su.box, kp.shear_rate(t, su.shear)
            )
        elif self.schedule.scheme == VERLET:
            gdot = kp.shear_rate(t, su.shear)
            rel = st.vel.copy()
            rel[:, 0] -= gdot * (st.pos[:, 1] - 0.5 * su.box)
            rot = st.spin.copy()
            rot[:, 2] += 0.5 * gdot
            out[kf.S_KINETIC] = 0.5 * float(
                np.sum(su.mass * np.sum(rel**2, axis=1))
                + np.sum(su.inertia * np.sum(rot**2, axis=1))
            )
        return out


def _check_implicit_stokes(radius: float, params: CodeParameters) -> None:
    """Refuse an St at which touching spheres bounce: the implicit-inertia scheme would damp
    the bounce (dimensionless.contact_damping_ratio)."""
    largest = largest_implicit_stokes(radius, params)
    if params.density > largest:
        raise ConfigError(
            f"run config: integrator.St = {params.density:g} is beyond the implicit_inertial "
            f"scheme's range: touching spheres of radius {radius:g} a_1 would bounce (squeeze-"
            f"mode damping ratio {contact_damping_ratio(radius, params, params.density):.2f} "
            f"< 1 at h_inner = {params.h_inner:g}, stiffness k_n = {params.k_n:.4g}); use "
            f"St <= {largest:.3g} or the verlet scheme"
        )


def _failure_message(
    status: int, step: int, t: float, diag: np.ndarray | None, setup: Setup | None = None
) -> str:
    if status == kf.STATUS_OVERLAP:
        return (
            f"overlap {diag[kf.D_BAD_VALUE]:.4g} a_1 between particles {int(diag[kf.D_BAD_I])} "
            f"and {int(diag[kf.D_BAD_J])} exceeds limits.max_overlap at step {step} "
            f"(t = {t:.9g} / gdot_ref)"
        )
    if status == kf.STATUS_UNSTABLE_STEP:
        return (
            f"particles {int(diag[kf.D_BAD_I])} and {int(diag[kf.D_BAD_J])} came within "
            f"h = {diag[kf.D_BAD_VALUE]:.4g} a_1 at step {step} (t = {t:.9g} / gdot_ref), where "
            "integrator.dt is beyond the verlet scheme's stability limit (the squeeze velocity "
            "the forces see reverses every step: the pair would stall instead of closing); "
            f"lower integrator.dt below the limit of {setup.verlet_dt_limit:.3g} at "
            f"St = {setup.stokes:g} (docs/integrators.md)"
        )
    if status == kf.STATUS_NONFINITE:
        return f"non-finite force, position or velocity at step {step} (t = {t:.9g} / gdot_ref)"
    if status == kf.STATUS_NEIGHBOUR_OVERFLOW:
        return (
            f"neighbour list overflow at step {step} (t = {t:.9g} / gdot_ref): more pairs than "
            "limits.max_neighbours x N / 2; the configuration has probably blown up"
        )
    if status == ks.STATUS_STEP_TOO_SMALL:
        return (
            f"the displacement budget needs a step below integrator.dt_min at step {step} "
            f"(t = {t:.9g} / gdot_ref): raise integrator.tolerance or lower dt_min"
        )
    if status == ks.STATUS_CG_FAILED:
        return (
            f"conjugate gradients did not converge in 20 N iterations at step {step} "
            f"(t = {t:.9g} / gdot_ref)"
        )
    return f"integrator status {status} at step {step} (t = {t:.9g})"


def simulate(
    run_config: Mapping[str, Any] | str | os.PathLike[str],
    out_path: str | os.PathLike[str],
    *,
    stop_after_samples: int | None = None,
    stop_when: Callable[[int, np.ndarray, np.ndarray], bool] | None = None,
) -> Path:
    """Run one simulation and write its run file to ``out_path`` (netCDF, atomically).

    ``run_config`` is a mapping or a YAML file valid against ``schemas/run.schema.yaml``.
    ``stop_after_samples`` (for tests) checkpoints and returns early after that many samples of
    this call, as a kill would. ``stop_when(periods_done, active, extrapolated)``, if given, is
    asked at every period end of an oscillatory run with the per-period ``active`` flags
    (period, particle) and ``extrapolated`` flags (period) of the periods done; True
    checkpoints and returns early the same way (sheared.onset_runs stops a run so after its
    first contact, without a checkpoint per chunk). Raises :class:`SimulationError` on NaN,
    excessive overlap or neighbour overflow, naming the step, the time and the pair.
    """
    from sheared.netcdf import write_dataset
    from sheared.runfile import build_run_dataset

    config = load_run_config(run_config)
    sha = config_sha256(config)
    params = code_parameters(config)
    packing = initial_packing(config)
    if config["initial"]["pre_shear_strain"] > 0:
        packing, _ = pre_sheared_packing(config, out_path, simulate, load_run_config)
    schedule = Schedule(config, params)
    setup = Setup(packing, params, config)
    stroboscopic = bool(config["record"]["stroboscopic"])
    if stop_when is not None and not stroboscopic:
        raise ConfigError(
            "simulate: stop_when needs the per-period active flags, i.e. a run config with "
            "record.stroboscopic = true"
        )
    state = State(packing, setup.capacity, schedule.recall_slots)
    rec = Recorder(schedule.n_samples, schedule.n_frames, packing.n_particles, stroboscopic)
    stepper = Stepper(setup, state, schedule)

    skipper = _envelope_controller(config, params, setup)
    ckpt = checkpoint_path(out_path)
    start_sample = 0
    wall_before = 0.0
    if ckpt.exists():
        extra: dict[str, np.ndarray] = {}
        start_sample, wall_before = load_checkpoint(ckpt, sha, state, rec, extra)
        if skipper is not None:
            skipper.restore(extra)
    else:
        stepper.initialise()
        rec.energy_initial[:] = stepper.stored_energy(0.0)
        if stroboscopic:
            rec.positions[0] = state.pos
            rec.frame_shift[0] = kp.lees_edwards_shift(0.0, setup.box, setup.shear)[0]

    progress = _progress(config, schedule.n_samples, start_sample)
    wall_start = time.perf_counter()
    last_checkpoint = wall_start
    every_samples = config["checkpoint"]["every_samples"]
    every_seconds = config["checkpoint"]["every_seconds"]
    stop_at = schedule.n_samples
    if stop_after_samples is not None:
        stop_at = min(stop_at, start_sample + stop_after_samples)
    per_period = schedule.samples_per_period
    k = start_sample
    try:
        while k < stop_at:
            k_before = k
            if skipper is not None and k % per_period == 0:
                # idempotent: a run resumed at a period boundary repeats it identically
                skipper.start_period(state.pos, state.energy)
            k += 1
            diag = kf.new_diagnostics()
            steps, cg_iterations, dt_min = stepper.advance(k, diag)
            _record_sample(rec, k - 1, stepper, setup, schedule, diag, steps, cg_iterations, dt_min)
            if skipper is not None:
                shift, _ = kp.lees_edwards_shift(schedule.time(k), setup.box, setup.shear)
                contact = diag[kf.D_N_CONTACTS] > 0 or diag[kf.D_MAX_OVERLAP] > 0.0
                skipper.track_sample(state.pos, shift, int(contact), float(diag[kf.D_MIN_GAP]))
            # (only a skipping run, always oscillatory, asks for the period's end)
            period_end = skipper is not None and k % per_period == 0
            # the spheres the kernels saw touch in the period, before a frame resets them
            touched = state.closest < 0.0 if period_end else None
            if stroboscopic and k % schedule.per_frame == 0:
                _record_frame(rec, k, state, setup, schedule)
            elif touched is not None:
                state.closest[:] = np.inf
            if period_end:
                period = k // per_period
                action = skipper.end_of_period(
                    period, state.pos, schedule.n_periods - period, touched
                )
                if action == EXTRAPOLATE:
                    k = _extrapolate(k, skipper, stepper, setup, schedule, rec)
                elif action == REJECT:
                    k = _reject(skipper, state, schedule, rec)
            if stop_when is not None and k % per_period == 0:
                done = k // per_period
                if stop_when(done, rec.active[:done], rec.extrapolated[:done]):
                    stop_at = k
            progress.update(k - k_before)
            now = time.perf_counter()
            due = (every_samples and k // every_samples > k_before // every_samples) or (
                every_seconds and now - last_checkpoint >= every_seconds
            )
            if due and k < schedule.n_samples:
                save_checkpoint(
                    ckpt, sha, k, state, rec, wall_before + now - wall_start, _extra(skipper)
                )
                last_checkpoint = now
    finally:
        progress.close()
    wall = wall_before + time.perf_counter() - wall_start
    if k < schedule.n_samples:
        save_checkpoint(ckpt, sha, k, state, rec, wall, _extra(skipper))
        return ckpt

    ds = build_run_dataset(
        config=config,
        params=params,
        packing=packing,
        schedule=schedule,
        state=state,
        recorder=rec,
        wall_time=wall,
        sr_definition=SR_DEFINITIONS[params.protocol],
        skipping=None if skipper is None else skipper.summary(),
    )
    write_dataset(ds, out_path)
    ckpt.unlink(missing_ok=True)
    return Path(out_path)


def _envelope_controller(config, params, setup) -> EnvelopeController | None:
    settings = SkipSettings.from_config(config)
    if not settings.enabled:
        return None
    return EnvelopeController(settings, setup.radius, setup.box, params.h_inner)


def _extra(skipper):
    return None if skipper is None else skipper.arrays()


def _extrapolate(k, skipper, stepper, setup, schedule, rec) -> int:
    """Jump the pending number of periods from sample k (a period end); returns the new k.

    Positions x + K Delta; the work integrals advanced by K times the last period's (so the
    cumulative series stay continuous); the pair list rebuilt from the new positions at the
    same Lees-Edwards phase (whole periods), carrying the tangential history of pairs in
    contact (a jump from a period with a steady contact pattern, sheared.envelope). The
    extrapolated periods are recorded as NaN stresses and frames (but the last frame, the
    jump's result) and flagged in ``rec.extrapolated``: the analysis never sees them as
    simulated ones (nor their contacts: no active flags)."""
    state = stepper.state
    jump = skipper.pending
    skipper.take_snapshot({name: getattr(state, name) for name in State.ARRAYS})
    per = schedule.samples_per_period
    k_new = k + jump * per
    work_period = state.energy[: kf.N_WORK] - skipper.energy_start[: kf.N_WORK]
    state.pos[...] = skipper.extrapolated_positions(state.pos)
    state.energy[: kf.N_WORK] += jump * work_period
    shift, _ = kp.lees_edwards_shift(schedule.time(k_new), setup.box, setup.shear)
    m = rebuild_pairs(state.pos, setup.box, shift, setup.shear[kp.S_R_LIST], stepper.plist)
    if m < 0:
        raise SimulationError(_failure_message(kf.STATUS_NEIGHBOUR_OVERFLOW, 0, 0.0, None))
    state.n_pairs[0] = m
    state.list_state[kl.L_STRAIN_SINCE_BUILD] = 0.0
    state.list_state[kl.L_N_BUILDS] += 1
    state.disp[...] = 0.0
    rows = slice(k, k_new)
    for name in ("stress", "dt", "fp_unconverged", "max_overlap", "max_tangential_stretch"):
        getattr(rec, name)[rows] = np.nan
    for name in ("min_gap", "energy_work", "energy_stored"):
        getattr(rec, name)[rows] = np.nan
    for name in ("steps", "cg_iterations", "fp_iterations", "n_contacts", "n_large_overlaps"):
        getattr(rec, name)[rows] = 0
    rec.n_list_builds[rows] = int(state.list_state[kl.L_N_BUILDS])
    first, last = k // per, k_new // per  # periods first+1 .. last are extrapolated
    rec.extrapolated[first:last] = 1
    if rec.stroboscopic:
        # frames inside the jump do not exist; its last one holds the jump's result, the state
        # the next simulated period starts from (flagged through period_extrapolated)
        rec.positions[first + 1 : last] = np.nan
        rec.positions[last] = state.pos
        rec.frame_shift[first + 1 : last + 1] = shift
        rec.active[first:last] = 0
        rec.closest_gap[first:last] = np.nan
    return k_new


def _reject(skipper, state, schedule, rec) -> int:
    """Undo the last jump: restore the state at its base period; returns the base sample."""
    for name, value in skipper.snapshot.items():
        getattr(state, name)[...] = value
    base = skipper.base
    rec.extrapolated[base:] = 0
    if rec.stroboscopic and rec.contact_frame:
        frames = np.concatenate(rec.contact_frame)
        pairs = np.concatenate(rec.contact_pairs)
        keep = frames <= base
        rec.contact_frame = [frames[keep]]
        rec.contact_pairs = [pairs[keep]]
    return base * schedule.samples_per_period


def _record_sample(rec, i, stepper, setup, schedule, diag, steps, cg_iterations, dt_min):
    t = schedule.time(i + 1)
    rec.stress[i] = stepper.stress / setup.volume
    rec.stress[i, kf.C_STK, :] = 0.0
    rec.stress[i, kf.C_STK, 3] = kp.shear_rate(t, setup.shear) * setup.einstein
    rec.dt[i] = dt_min
    rec.steps[i] = steps
    rec.cg_iterations[i] = cg_iterations
    rec.fp_iterations[i], rec.fp_unconverged[i] = stepper.corrector
    rec.max_overlap[i] = diag[kf.D_MAX_OVERLAP]
    rec.max_tangential_stretch[i] = diag[kf.D_MAX_STRETCH]
    rec.min_gap[i] = diag[kf.D_MIN_GAP]
    rec.n_contacts[i] = int(diag[kf.D_N_CONTACTS])
    rec.n_large_overlaps[i] = int(diag[kf.D_N_LARGE_OVERLAP])
    rec.n_list_builds[i] = int(stepper.state.list_state[kl.L_N_BUILDS])
    rec.energy_work[i] = stepper.state.energy[: kf.N_WORK]
    rec.energy_stored[i] = stepper.stored_energy(t)


def _record_frame(rec, k, state, setup, schedule):
    frame = k // schedule.per_frame
    shift, _ = kp.lees_edwards_shift(schedule.time(k), setup.box, setup.shear)
    rec.positions[frame] = state.pos
    rec.frame_shift[frame] = shift
    rec.closest_gap[frame - 1] = state.closest
    rec.active[frame - 1] = state.closest < 0.0
    state.closest[:] = np.inf
    contacts = kf.list_contacts(
        state.pos,
        setup.radius,
        state.pairs,
        int(state.n_pairs[0]),
        setup.box,
        shift,
    )
    rec.contact_frame.append(np.full(contacts.shape[0], frame, dtype=np.int64))
    rec.contact_pairs.append(contacts)


def _progress(config: Mapping[str, Any], total: int, initial: int):
    from tqdm import tqdm

    interactive = sys.stderr.isatty()
    return tqdm(
        total=total,
        initial=initial,
        unit="sample",
        file=sys.stderr,
        disable=not config["progress"],
        mininterval=0.5 if interactive else 60.0,
        dynamic_ncols=interactive,
        desc="simulate",
    )
