r"""Batched closed-loop simulation of the nonlinear joint (Boulet and Hayward, Secs. 2-5).

The plant, per batch member (one Python loop over time, arrays over the batch):

    I gamma_ddot = J(gamma)^T f + w - F_c sgn(gamma_dot) - b gamma_dot,

with the true kinematics J(gamma) of Eqs. 1-7 (:class:`allocation.kinematics.JointGeometry`),
a constant disturbance torque w and optional Coulomb friction with stiction and viscous
friction. Each actuator force f_i follows :mod:`studies.simulation.actuators`.

The controller, at the sample rate (:mod:`studies.simulation.discretize`):

1. sensors: both lengths rho_1, rho_2 (Eqs. 1-2) plus Gaussian noise, the angle
   gamma_m from the sensor-redundancy rule (Eq. 3 if rho_1 > rho_2, else Eq. 4),
   the velocity estimate from the filtered differentiator;
2. torque tau = I_hat gamma_ddot_des + C[gamma_des - gamma_m] (Fig. 3, Section 5);
3. forces from the allocator (:mod:`studies.simulation.allocators`) with J(gamma_m).

The commanded forces are held over the sample; the joint is advanced with the
actuators' exact mean and double-integral forces (:mod:`studies.simulation.actuators`), J
being evaluated at the true angle at the start of each of ``substeps`` physics
steps, so that with ideal actuators and no friction the double integrator is
integrated exactly under zero-order hold. Friction is integrated exactly for the
step's mean applied torque (:mod:`studies.simulation.friction`): passive and stable
for any friction, the velocity never reversed by friction, and a joint at rest
stays at rest while the applied torque does not exceed the Coulomb level.

Divergence verdict. A run *diverges* when the angle leaves the valid range
(psi - pi, pi) (the mechanism's ends), becomes non-finite, or the tracking error
exceeds ``divergence_error_rad`` (default max(1 rad, twice the reference's
excursion)); it is then frozen and its RMS and maximum errors are reported as
``inf`` with the divergence time. A run whose error envelope over the last
third of the run exceeds twice that of the third before (and 1 mrad) is
reported as *growing*; one whose actuators are saturated during more than half
of the last third is reported as a *limit-cycle* (a loop that chatters between
the force limits is not tracking, even if it stays in range). All three give
``stable = False``.

Cost. The time loop is one Python iteration per sample; for small batches its
cost is numpy call overhead, so the loop's scalars are 0-d arrays, the
reference is indexed as 1-element views, and the tracking statistics are
buffered and reduced in blocks (:class:`_Tally`); the trajectories are the same
to the bit as a step-by-step formulation, the RMS sums to round-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from allocation.kinematics import DEFAULT_GEOMETRY, JointGeometry
from hinfdesign.paper.controllers import JointController
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_instance, require_positive

from studies.simulation.actuators import HydraulicActuator
from studies.simulation.allocators import Allocator
from studies.simulation.discretize import discretize_controller
from studies.simulation.friction import friction_step, step_functions
from studies.simulation.trajectories import TrajectorySamples, check_sampled, check_within_range
from studies.resources import require_resources, simulation_seconds

__all__ = ["JointParameters", "TrackingMetrics", "SimulationResult", "simulate"]

_GROWTH_FACTOR = 2.0
_GROWTH_FLOOR_RAD = 1e-3
_LIMIT_CYCLE_SATURATION = 0.5
# Bytes held per time step: the reference and its temporaries; and per joint and step when recording.
_REFERENCE_BYTES = 64
_RECORD_BYTES = 40


@dataclass(frozen=True, eq=False)
class JointParameters:
    """One value per batch member (arrays of shape (B,)): the true joint and its uncertain parts.

    inertia (kg m^2), coulomb_friction (N m), viscous_friction (N m s/rad),
    disturbance (N m), bandwidth_scale (factor on the actuators' bandwidth),
    length_noise (m, standard deviation of each length sensor's noise).
    """

    inertia: np.ndarray
    coulomb_friction: np.ndarray
    viscous_friction: np.ndarray
    disturbance: np.ndarray
    bandwidth_scale: np.ndarray
    length_noise: np.ndarray

    @classmethod
    def batch(cls, *, inertia, coulomb_friction=0.0, viscous_friction=0.0, disturbance=0.0,
              bandwidth_scale=1.0, length_noise=0.0) -> "JointParameters":
        """Broadcast the arguments to one batch, checking signs (inertia and bandwidth > 0, others >= 0).

        Parameters
        ----------
        inertia : array_like
            True inertias (kg m^2).
        coulomb_friction, viscous_friction : array_like, optional
            N m and N m s/rad.
        disturbance : array_like, optional
            A constant disturbance torque (N m).
        bandwidth_scale : array_like, optional
            A factor on the actuators' bandwidth.
        length_noise : array_like, optional
            Standard deviation of the length sensors' noise (m).

        Returns
        -------
        JointParameters

        Raises
        ------
        InvalidArgumentError
            For a value of the wrong sign or shapes that do not broadcast.
        """
        values = dict(inertia=inertia, coulomb_friction=coulomb_friction, viscous_friction=viscous_friction,
                      disturbance=disturbance, bandwidth_scale=bandwidth_scale, length_noise=length_noise)
        arrays = {}
        for name, value in values.items():
            arr = np.atleast_1d(np.asarray(value, dtype=float))
            if arr.ndim != 1 or not np.all(np.isfinite(arr)):
                raise InvalidArgumentError(name, value, "a finite number or 1-D array")
            positive = name in ("inertia", "bandwidth_scale")
            if np.any(arr <= 0) if positive else (name != "disturbance" and np.any(arr < 0)):
                raise InvalidArgumentError(name, value, "values > 0" if positive else "values >= 0")
            arrays[name] = arr
        try:
            shape = np.broadcast_shapes(*(a.shape for a in arrays.values()))
        except ValueError:
            raise InvalidArgumentError("parameters", {k: a.shape for k, a in arrays.items()},
                                       "arrays of one common batch length") from None
        return cls(**{k: np.broadcast_to(a, shape).copy() for k, a in arrays.items()})

    @property
    def size(self) -> int:
        return self.inertia.size


@dataclass(frozen=True, eq=False)
class TrackingMetrics:
    """Per-run metrics (arrays of shape (B,); peak_forces (B, 2)); see the module docstring for the verdict."""

    rms_error_rad: np.ndarray
    max_error_rad: np.ndarray
    peak_forces_N: np.ndarray
    saturated_fraction: np.ndarray
    verdict: np.ndarray
    divergence_time_s: np.ndarray

    @property
    def stable(self) -> np.ndarray:
        return self.verdict == "stable"

    def run(self, i: int) -> dict:
        """Metrics of run ``i`` as a plain dict (``divergence_time_s`` None unless it diverged).

        Parameters
        ----------
        i : int
            The batch member.

        Returns
        -------
        dict
        """
        t = float(self.divergence_time_s[i])
        return {"rms_error_rad": float(self.rms_error_rad[i]), "max_error_rad": float(self.max_error_rad[i]),
                "peak_forces_N": [float(v) for v in self.peak_forces_N[i]],
                "saturated_fraction": float(self.saturated_fraction[i]), "stable": bool(self.stable[i]),
                "verdict": str(self.verdict[i]), "divergence_time_s": t if math.isfinite(t) else None}

    def to_dict(self) -> dict:
        """Every run's metrics as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"rms_error_rad": self.rms_error_rad, "max_error_rad": self.max_error_rad,
                "peak_forces_N": self.peak_forces_N, "saturated_fraction": self.saturated_fraction,
                "stable": self.stable, "verdict": [str(v) for v in self.verdict],
                "divergence_time_s": [float(t) if math.isfinite(t) else None for t in self.divergence_time_s]}


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time series (when recorded; arrays (B, N), forces (B, N, 2)) and metrics of a batch."""

    controller: str
    description: str
    time: np.ndarray
    reference: TrajectorySamples = field(repr=False)
    metrics: TrackingMetrics
    angle: np.ndarray | None = field(default=None, repr=False)
    error: np.ndarray | None = field(default=None, repr=False)
    torque: np.ndarray | None = field(default=None, repr=False)
    forces: np.ndarray | None = field(default=None, repr=False)
    saturated: np.ndarray | None = field(default=None, repr=False)

    @property
    def samples(self) -> int:
        return self.time.size

    def __str__(self) -> str:
        m = self.metrics
        stable = int(np.sum(m.stable))
        return (f"{self.description}: {m.rms_error_rad.size} run(s) x {self.samples} samples; "
                f"{stable} stable; RMS error {np.min(m.rms_error_rad):.4g}..{np.max(m.rms_error_rad):.4g} rad")


def simulate(controller: JointController, parameters: JointParameters, trajectory, *, duration: float,
             rate_hz: float = 1000.0, actuator=None, allocator: Allocator | None = None,
             geometry: JointGeometry = DEFAULT_GEOMETRY, velocity_filter_hz: float | None = None,
             substeps: int = 1, seed: int | np.random.SeedSequence = 0, record: bool = True,
             metrics_start_s: float = 0.0, divergence_error_rad: float | None = None) -> SimulationResult:
    """Simulate ``controller`` on every joint of ``parameters`` following ``trajectory`` (module docstring).

    Parameters
    ----------
    controller : JointController
        Designed for ``controller.inertia_est``; discretised at ``rate_hz``.
    parameters : JointParameters
        The true joints, one per batch member.
    trajectory
        A :mod:`studies.simulation.trajectories` object; it must stay inside the valid angle range.
    duration : float
        Simulated time in s (> 0).
    rate_hz : float
        The controller's sampling rate.
    actuator : HydraulicActuator or IdealActuator, optional
        Default: the hydraulic force loop.
    allocator : Allocator, optional
        Default: the minimum 2-norm allocation of Section 5.
    geometry : JointGeometry
        The joint's kinematics (Eqs. 1-7).
    velocity_filter_hz : float, optional
        As :func:`studies.simulation.discretize.discretize_controller`.
    substeps : int
        Integration steps per sampling period.
    seed : int or SeedSequence
        Seeds the sensor noise; results are deterministic given it.
    record : bool
        Keep the time series (memory B x N); metrics are always computed.
    metrics_start_s : float
        RMS and maximum errors use samples from this time on.
    divergence_error_rad : float, optional
        Stop following a run once its error exceeds this (recorded as diverged).

    Returns
    -------
    SimulationResult
        The metrics of every run and, with ``record``, the time series.

    Raises
    ------
    InvalidArgumentError
        For invalid options or a trajectory outside the valid angle range.
    """
    require_instance("controller", controller, JointController, "a JointController (paper_controller('pid'))")
    duration = require_positive("duration", duration)
    substeps = int(require_positive("substeps", substeps))
    actuator = HydraulicActuator() if actuator is None else actuator
    allocator = Allocator() if allocator is None else allocator
    dc = discretize_controller(controller, rate_hz=rate_hz, velocity_filter_hz=velocity_filter_hz)
    dt = dc.sample_time
    steps = int(round(duration * rate_hz))
    if steps < 2:
        raise InvalidArgumentError("duration", duration, f"at least two samples at {rate_hz:g} Hz")
    require_resources("rate_hz", rate_hz, what=f"{steps} steps of {parameters.size} joints",
                      memory_bytes=steps * (_REFERENCE_BYTES + (_RECORD_BYTES * parameters.size if record else 0)),
                      seconds=simulation_seconds(steps, parameters.size))
    time = np.arange(steps) * dt
    check_sampled(trajectory, rate_hz)
    ref = trajectory.sample(time)
    check_within_range(ref, geometry)
    excursion = float(np.ptp(ref.position))
    threshold = max(1.0, 2.0 * excursion) if divergence_error_rad is None else \
        require_positive("divergence_error_rad", divergence_error_rad)

    p = parameters
    nb = p.size
    rng = np.random.default_rng(seed)
    noisy = bool(np.any(p.length_noise > 0))
    frictional = bool(np.any(p.coulomb_friction > 0) or np.any(p.viscous_friction > 0))
    # Scalars of the time loop as 0-d arrays: numpy broadcasts them faster than Python floats,
    # which matters when the per-step cost is call overhead (small batches); the values are unchanged.
    const = lambda v: np.array(v, dtype=float)  # noqa: E731
    lam, r, psi = geometry.lam, geometry.crank, geometry.psi
    a_sq, b_cos, lam_r = const(lam**2 + r**2), const(2.0 * lam * r), lam * r
    psi_, one, minus_one = const(psi), const(1.0), const(-1.0)
    low, high = geometry.angle_range
    low_, high_ = const(low), const(high)
    kmin, kmax = const(geometry.min_length), const(geometry.max_length)
    h = dt / substeps
    h_, half_h2 = const(h), const(0.5 * h * h)
    iff = dc.inertia_est if dc.feedforward else 0.0
    va, vb = (const(v) for v in dc.velocity_filter_coefficients())
    ad, bd, cd, dd, d1 = dc.ad, dc.bd[:, 0:1], dc.cd[0:1, :], const(dc.dd), const(dc.derivative_gain)
    inv_inertia = 1.0 / p.inertia

    signed_arm = np.array([[lam_r], [-lam_r]])
    pair = np.empty((2, nb))

    def arms(g):
        """J(g) of Eq. 7 and the lengths of Eqs. 1-2, both (2, B): row i for actuator i."""
        pair[0] = g
        np.subtract(psi_, g, pair[1])
        rho = np.sqrt(a_sq - b_cos * np.cos(pair))
        return signed_arm * np.sin(pair) / rho, rho

    gamma = np.full(nb, ref.position[0])
    omega = np.full(nb, ref.velocity[0])
    force = np.zeros((2, nb))
    xc = np.zeros((dc.states, nb))
    v_est = np.full(nb, ref.velocity[0])
    gm_prev = None
    alive = np.ones(nb, dtype=bool)
    div_time = np.full(nb, math.inf)
    start = int(math.ceil(metrics_start_s * rate_hz - 1e-9))
    threshold_ = const(threshold)
    if record:
        rec_angle, rec_torque = np.empty((steps, nb)), np.empty((steps, nb))
        rec_force, rec_sat = np.empty((steps, 2, nb)), np.empty((steps, nb), dtype=bool)
    bw_scale, disturbance = p.bandwidth_scale, p.disturbance
    # the reference per step as 1-element views (array-array operations are the cheapest calls)
    pos, vel = ref.position[:, None], ref.velocity[:, None]
    feedforward = (iff * ref.acceleration)[:, None]
    noise_std = p.length_noise
    tally = _Tally(nb, steps, start)

    scalar_state = dc.states == 1
    if scalar_state:
        a_1, b_1, c_1 = const(ad[0, 0]), const(bd[0, 0]), const(cd[0, 0])
        xc = np.zeros(nb)
    act_coeffs = actuator.omega_h_coefficients(h, bw_scale)
    if frictional:
        friction_coeffs = step_functions(p.viscous_friction / p.inertia, h)
    j_true, rho = arms(gamma)
    for k in range(steps):
        gamma_k, force_k = gamma, force
        e_true = pos[k] - gamma
        rho_m = np.minimum(np.maximum(rho + rng.standard_normal((2, nb)) * noise_std, kmin), kmax) if noisy else rho
        cosines = np.minimum(np.maximum((a_sq - rho_m * rho_m) / b_cos, minus_one), one)
        arcs = np.arccos(cosines)
        gm = np.where(rho_m[0] > rho_m[1], arcs[0], psi_ - arcs[1])  # Eqs. 3-4
        v_est = va * v_est + vb * (gm - (gm if gm_prev is None else gm_prev))
        gm_prev = gm
        e = pos[k] - gm
        u = dd * e + d1 * (vel[k] - v_est)
        if scalar_state:
            u = u + c_1 * xc
            xc = a_1 * xc + b_1 * e
        elif dc.states:
            u = u + (cd @ xc)[0]
            xc = ad @ xc + bd * e
        tau = feedforward[k] + u
        j_meas = arms(gm)[0] if noisy else j_true  # without noise gamma_m = gamma to round-off
        f_cmd = allocator.pairwise(j_meas, tau)
        for sub in range(substeps):
            if sub:
                j_true, rho = arms(gamma)
            act = actuator.advance(force, f_cmd, h, act_coeffs)
            t_mean = j_true[0] * act.mean[0] + j_true[1] * act.mean[1] + disturbance
            t_double = j_true[0] * act.double[0] + j_true[1] * act.double[1] + disturbance
            if frictional:  # exact for the mean torque; the double integral's excess moves a sliding joint
                slide = friction_step(omega, t_mean, p.inertia, p.viscous_friction, p.coulomb_friction, h,
                                      friction_coeffs)
                excess = half_h2 * (t_double - t_mean) * inv_inertia
                gamma = gamma + slide.displacement + np.where(slide.stuck, 0.0, excess)
                omega = slide.omega
            else:
                gamma = gamma + h_ * omega + half_h2 * t_double * inv_inertia
                omega = omega + h_ * t_mean * inv_inertia
            force = act.final
        sat = act.saturated[0] | act.saturated[1]
        if record:
            rec_angle[k], rec_torque[k], rec_force[k], rec_sat[k] = gamma_k, tau, force_k, sat
        ae = np.abs(e_true)
        tally.add(ae, act.mean, sat, alive)
        good = (gamma >= low_) & (gamma <= high_) & (ae <= threshold_)
        if not good.all():
            tally.flush(alive)  # the samples up to this one count with the runs alive during them
            bad = ~good
            newly = bad & alive
            div_time[newly] = (k + 1) * dt
            alive &= good
            gamma = np.where(alive, gamma, np.clip(np.nan_to_num(gamma, nan=pos[0, 0]), low, high))
            omega, v_est = np.where(alive, omega, 0.0), np.where(alive, v_est, 0.0)
            force = np.where(alive, force, 0.0)
            xc = np.where(alive, xc, 0.0)
        j_true, rho = arms(gamma)
    tally.flush(alive)
    sum_e2, max_e, peak_f, sat_count = tally.sum_e2, tally.max_e, tally.peak_f, tally.sat_count
    env_prev, env_last, sat_last, win = tally.env_prev, tally.env_last, tally.sat_last, tally.win

    counted = max(1, steps - start)
    rms = np.sqrt(sum_e2 / counted)
    growing = (env_last > _GROWTH_FACTOR * env_prev) & (env_last > _GROWTH_FLOOR_RAD)
    verdict = np.where(np.isfinite(div_time), "diverged",
                       np.where(growing, "growing",
                                np.where(sat_last > _LIMIT_CYCLE_SATURATION * win, "limit-cycle", "stable")))
    rms = np.where(np.isfinite(div_time), math.inf, rms)
    max_e = np.where(np.isfinite(div_time), math.inf, max_e)
    metrics = TrackingMetrics(rms_error_rad=rms, max_error_rad=max_e, peak_forces_N=peak_f.T.copy(),
                              saturated_fraction=sat_count / steps, verdict=verdict, divergence_time_s=div_time)
    description = f"{dc} on {actuator}, {allocator}, {trajectory}"
    if not record:
        return SimulationResult(controller=controller.name, description=description, time=time, reference=ref,
                                metrics=metrics)
    return SimulationResult(controller=controller.name, description=description, time=time, reference=ref,
                            metrics=metrics, angle=rec_angle.T.copy(), error=ref.position[None, :] - rec_angle.T,
                            torque=rec_torque.T.copy(), forces=rec_force.transpose(2, 0, 1).copy(),
                            saturated=rec_sat.T.copy())


class _Tally:
    """Per-step tracking statistics of :func:`simulate`, buffered and reduced a block of steps at a time.

    Each step stores |e|, the mean actuator forces and the saturation flags
    (three copies instead of a dozen small numpy calls); :meth:`flush` folds the
    buffered steps into the running sums and maxima: sum of e^2 and max |e| from
    ``start`` on, the error envelopes of the last two thirds, peak |f| and
    saturated steps of the runs alive (``alive`` must not change between
    flushes), saturated steps of the last third. Sums are accumulated block
    by block, so they equal the step-by-step ones to round-off; maxima and
    counts exactly.
    """

    BLOCK = 256

    def __init__(self, nb: int, steps: int, start: int):
        self.steps, self.start, self.win = steps, start, max(1, steps // 3)
        self.sum_e2, self.max_e = np.zeros(nb), np.zeros(nb)
        self.peak_f, self.sat_count = np.zeros((2, nb)), np.zeros(nb)
        self.env_prev, self.env_last, self.sat_last = np.zeros(nb), np.zeros(nb), np.zeros(nb)
        size = min(self.BLOCK, steps)
        self._ae, self._mean = np.empty((size, nb)), np.empty((size, 2, nb))
        self._sat = np.empty((size, nb), dtype=bool)
        self._k0, self._n = 0, 0  # first step in the buffer, steps buffered

    def add(self, ae, mean, sat, alive) -> None:
        n = self._n
        self._ae[n], self._mean[n], self._sat[n] = ae, mean, sat
        self._n = n + 1
        if self._n == self._ae.shape[0]:
            self.flush(alive)

    def flush(self, alive) -> None:
        n, k0 = self._n, self._k0
        if not n:
            return
        ae, sat = self._ae[:n], self._sat[:n]
        counted = ae[max(0, self.start - k0):]
        if counted.size:
            self.sum_e2 += np.sum(counted * counted, axis=0)
            np.maximum(self.max_e, counted.max(axis=0), out=self.max_e)
        np.maximum(self.peak_f, np.abs(self._mean[:n]).max(axis=0), out=self.peak_f, where=alive)
        self.sat_count += np.count_nonzero(sat, axis=0) * alive
        last, prev = self.steps - self.win, self.steps - 2 * self.win  # last third from ``last``, the one before
        if k0 + n > last:
            tail = slice(max(0, last - k0), n)
            np.maximum(self.env_last, ae[tail].max(axis=0), out=self.env_last)
            self.sat_last += np.count_nonzero(sat[tail], axis=0)
        if k0 < last and k0 + n > prev:
            mid = ae[max(0, prev - k0):min(n, last - k0)]
            np.maximum(self.env_prev, mid.max(axis=0), out=self.env_prev)
        self._k0, self._n = k0 + n, 0
