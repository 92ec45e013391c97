r"""A SISO LTI plant in a sampled loop: ZOH plant, Tustin controller, saturation, noise, disturbance.

The loop runs at ``rate_hz`` (sample time T = 1/rate). Between samples the control is held
(zero-order hold), so the plant is discretised exactly: for a realisation (A, B, C, D) of
G(s), balanced by a diagonal similarity first (LAPACK's ``gebal``, as
:func:`scipy.linalg.matrix_balance`: rows and columns of A of comparable norm),

    Ap = e^{A T},   Bp = int_0^T e^{A s} ds B,   Cp = C,   Dp = D

(Franklin, Powell and Workman, *Digital Control of Dynamic Systems*, 3rd ed., Sec. 4.3.3;
:func:`scipy.signal.cont2discrete` with ``method="zoh"``, as ``control.c2d``). The controller
is discretised by Tustin's rule s = (2/T)(z - 1)/(z + 1) on its own state space, as the
exported controller runs it (:mod:`studies.export`). At every sample k

    e_k = r_k - (y_k + n_k),   u_k = sat(Cc xc_k + Dc e_k),   y_k = Cp xp_k + Dp (u_k + d_k),
    xc_{k+1} = Ac xc_k + Bc e_k,   xp_{k+1} = Ap xp_k + Bp (u_k + d_k),

with n_k Gaussian measurement noise, d_k an input disturbance and sat the clipping to
[-u_max, u_max]. A biproper plant (Dp != 0) makes e_k and u_k an algebraic loop, solved
exactly without saturation (the loop is well posed when 1 + Dp Dc != 0); a saturated sample
then measures y_k with the held saturated u_k.

Verdict. The loop is judged by its closed-loop poles, the eigenvalues of the linear sampled
loop's state matrix (:attr:`SampledLoop.poles`): ``stable`` when every one lies inside the
unit circle, else ``unstable``, whatever the simulated signals show (a loop at rest stays at
rest however unstable it is). A run of a stable linear loop whose output leaves
``DIVERGENCE_FACTOR`` times the reference's scale (saturation can destabilise an unstable
plant) is ``diverged``. Runs are batched: arrays of noise levels and disturbances give one
run each in the same time loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_positive

__all__ = ["RampTrajectory", "SampledLoop", "PlantRun", "sampled_loop", "close_sampled_loop", "simulate_plant", "DIVERGENCE_FACTOR"]

#: A run diverges when |y| exceeds this many times (1 + the reference's largest magnitude).
DIVERGENCE_FACTOR = 1e6


@dataclass(frozen=True)
class RampTrajectory:
    """r(t) = center + slope (t - t0) for t >= t0, center before (velocity ``slope`` after t0)."""

    slope: float = 1.0
    t0: float = 0.0
    center: float = 0.0
    name = "ramp"

    def sample(self, time):
        from studies.simulation.trajectories import TrajectorySamples

        t = np.asarray(time, dtype=float)
        on = t >= self.t0
        return TrajectorySamples(time=t, position=self.center + self.slope * np.where(on, t - self.t0, 0.0),
                                 velocity=self.slope * on, acceleration=np.zeros_like(t))

    @property
    def default_duration(self) -> float:
        return self.t0 + 10.0

    def __str__(self) -> str:
        return f"ramp of {self.slope:g} per s from t = {self.t0:g} s"


def _siso_state_space(name: str, system):
    import control

    if not isinstance(system, (control.TransferFunction, control.StateSpace)) or \
            system.ninputs != 1 or system.noutputs != 1:
        raise InvalidArgumentError(name, system, "a SISO control.TransferFunction or control.StateSpace")
    if isinstance(system, control.TransferFunction):
        from hinfdesign.numerics.polynomials import tf_coefficients

        num, den = tf_coefficients(system)
        if num.size > den.size:
            raise InvalidArgumentError(name, f"relative degree {den.size - num.size}", "a proper system "
                                       "(relative degree >= 0)")
        system = control.ss(system)
    return tuple(np.atleast_2d(np.asarray(m, dtype=float)).reshape(shape) for m, shape in
                 ((system.A, (system.nstates, system.nstates)), (system.B, (system.nstates, 1)),
                  (system.C, (1, system.nstates)), (system.D, (1, 1))))


def _balanced(a, b, c):
    """A diagonal similarity that balances A (module docstring): (T^-1 A T, T^-1 B, C T)."""
    from scipy.linalg import matrix_balance

    if a.size == 0:
        return a, b, c
    _, (scale, _) = matrix_balance(a, permute=False, separate=True)
    return a * scale[None, :] / scale[:, None], b / scale[:, None], c * scale[None, :]


def _closed_loop(plant, controller):
    """(A, B, C, D) from (r, d, n) to (y, u) of the discrete plant and controller (module docstring)."""
    ap, bp, cp, dp = plant
    ac, bc, cc, dc = controller
    npl, nc = ap.shape[0], ac.shape[0]
    delta = 1.0 + float(dp[0, 0] * dc[0, 0])
    ex = -np.hstack([cp, dp[0, 0] * cc]) / delta          # e = ex x + ew (r, d, n)
    ew = np.array([[1.0, -dp[0, 0], -1.0]]) / delta
    ux = np.hstack([np.zeros((1, npl)), cc]) + dc[0, 0] * ex  # u = ux x + uw w
    uw = dc[0, 0] * ew
    uw_d = uw + np.array([[0.0, 1.0, 0.0]])                  # the plant's input u + d
    a = np.block([[ap, np.zeros((npl, nc))], [np.zeros((nc, npl)), ac]]) + np.vstack([bp @ ux, bc @ ex])
    b = np.vstack([bp @ uw_d, bc @ ew])
    c = np.vstack([np.hstack([cp, np.zeros((1, nc))]) + dp @ ux, ux])
    d = np.vstack([dp @ uw_d, uw])
    return a, b, c, d


@dataclass(frozen=True, eq=False)
class SampledLoop:
    """The discretised plant and controller at ``rate_hz`` and the linear loop's poles (module docstring).

    Attributes
    ----------
    rate_hz : float
    plant, controller : tuple of ndarray
        (A, B, C, D) of the ZOH plant and of the Tustin controller.
    poles : ndarray
        Eigenvalues z of the closed loop's state matrix.
    """

    rate_hz: float
    plant: tuple = field(repr=False)
    controller: tuple = field(repr=False)
    poles: np.ndarray = field(repr=False)

    @property
    def spectral_radius(self) -> float:
        """max |z| over the closed-loop poles (0 for a static loop)."""
        return float(np.max(np.abs(self.poles))) if self.poles.size else 0.0

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0

    def closed_loop(self):
        """(A, B, C, D) of the linear loop from (r, d, n) to (y, u) (module docstring)."""
        return _closed_loop(self.plant, self.controller)

    def steady_state(self, inputs) -> np.ndarray:
        """(y, u) at rest under constant (r, d, n): C (I - A)^-1 B w + D w; requires a stable loop."""
        a, b, c, d = self.closed_loop()
        w = np.asarray(inputs, dtype=float)
        x = np.linalg.solve(np.eye(a.shape[0]) - a, b @ w) if a.size else np.zeros(0)
        return c @ x + d @ w

    def __str__(self) -> str:
        return (f"sampled loop at {self.rate_hz:g} Hz: {'stable' if self.stable else 'UNSTABLE'}, "
                f"largest closed-loop |z| = {self.spectral_radius:.6g}")


def sampled_loop(plant, controller, *, rate_hz: float = 1000.0) -> SampledLoop:
    """Discretise ``plant`` (ZOH) and ``controller`` (Tustin) at ``rate_hz`` and close the loop.

    Parameters
    ----------
    plant, controller : control.TransferFunction or control.StateSpace
        Proper SISO G(s) and C(s); the controller acts on the error r - y.
    rate_hz : float
        The loop's sample rate (Hz).

    Raises
    ------
    InvalidArgumentError
        For an improper or non-SISO system, or a loop that is not well posed (1 + Dp Dc = 0).
    """
    from scipy.signal import cont2discrete

    rate_hz = require_positive("rate", rate_hz)
    ka, kb, kc, kd = _siso_state_space("controller", controller)
    if ka.size:
        ka, kb, kc, kd, _ = cont2discrete((ka, kb, kc, kd), 1.0 / rate_hz, method="bilinear")
    return close_sampled_loop(plant, (ka, kb, kc, kd), rate_hz=rate_hz)


def close_sampled_loop(plant, controller, *, rate_hz: float) -> SampledLoop:
    """Close a discrete ``controller`` (A, B, C, D at ``rate_hz``, acting on r - y) around ``plant`` held by a ZOH.

    Parameters
    ----------
    plant : control.TransferFunction or control.StateSpace
        Proper SISO G(s), discretised here (balanced, then zero-order hold).
    controller : tuple of array_like
        The discrete controller's (A, B, C, D), e.g. its Tustin image (with or without prewarping).
    rate_hz : float
        The loop's sample rate (Hz).

    Raises
    ------
    InvalidArgumentError
        For an improper or non-SISO plant, or a loop that is not well posed (1 + Dp Dc = 0).
    """
    from scipy.signal import cont2discrete

    rate_hz = require_positive("rate", rate_hz)
    a, b, c, d = _siso_state_space("plant", plant)
    a, b, c = _balanced(a, b, c)
    if a.size:
        a, b, c, d, _ = cont2discrete((a, b, c, d), 1.0 / rate_hz, method="zoh")
    ka = np.asarray(controller[0], dtype=float)
    order = ka.shape[0] if ka.size else 0
    ka, kb, kc, kd = (np.asarray(m, dtype=float).reshape(shape) for m, shape in
                      zip(controller, ((order, order), (order, 1), (1, order), (1, 1))))
    if abs(1.0 + float(d[0, 0] * kd[0, 0])) <= 1e-12 * max(1.0, abs(float(d[0, 0] * kd[0, 0]))):
        raise InvalidArgumentError("controller", f"D = {float(kd[0, 0]):.6g} with the plant's D = {float(d[0, 0]):.6g}",
                                   "a well-posed sampled loop (1 + Dp Dc != 0)")
    acl = _closed_loop((a, b, c, d), (ka, kb, kc, kd))[0]
    return SampledLoop(rate_hz=rate_hz, plant=(a, b, c, d), controller=(ka, kb, kc, kd),
                       poles=np.linalg.eigvals(acl) if acl.size else np.zeros(0))


@dataclass(frozen=True, eq=False)
class PlantRun:
    """A simulated sampled loop (module docstring); signals have shape (runs, samples).

    Attributes
    ----------
    time : ndarray
    reference, output, control, error : ndarray
        r, y, the applied (saturated) u and the measured error e.
    loop : SampledLoop
    verdict : ndarray of str
        "stable", "unstable" (from the loop's poles) or "diverged", per run.
    divergence_time_s : ndarray
        inf unless the run diverged.
    saturated_fraction : ndarray
    description : str
    """

    time: np.ndarray = field(repr=False)
    reference: np.ndarray = field(repr=False)
    output: np.ndarray = field(repr=False)
    control: np.ndarray = field(repr=False)
    error: np.ndarray = field(repr=False)
    loop: SampledLoop
    verdict: np.ndarray
    divergence_time_s: np.ndarray
    saturated_fraction: np.ndarray
    description: str

    @property
    def runs(self) -> int:
        return int(self.output.shape[0])

    def rms_error(self) -> np.ndarray:
        """RMS of r - y per run (inf for a diverged run)."""
        err = self.reference - self.output
        return np.where(np.isfinite(self.divergence_time_s), math.inf, np.sqrt(np.mean(err**2, axis=1)))


def simulate_plant(plant, controller, trajectory, *, duration: float, rate_hz: float = 1000.0,
                   u_max: float | None = None, noise=0.0, disturbance=0.0, seed: int = 0) -> PlantRun:
    """Simulate the sampled loop of ``plant`` and ``controller`` following ``trajectory`` (module docstring).

    Parameters
    ----------
    plant, controller : control.TransferFunction or control.StateSpace
        Proper SISO G(s) and C(s).
    trajectory
        A reference with ``sample(time)`` (:mod:`studies.simulation.trajectories`, :class:`RampTrajectory`).
    duration : float
        Simulated time (s); ``round(duration * rate_hz)`` samples from t = 0.
    rate_hz : float
        The loop's sample rate (Hz).
    u_max : float, optional
        Saturation of the control signal (none by default).
    noise, disturbance : float or array_like
        Standard deviation of the measurement noise and the constant input disturbance; arrays
        (broadcast together) give one run each.
    seed : int
        Seed of the noise.

    Returns
    -------
    PlantRun
    """
    from studies.resources import require_resources, simulation_seconds

    duration = require_positive("duration", duration)
    limit = math.inf if u_max is None else require_positive("u_max", u_max)
    noise, disturbance = np.broadcast_arrays(np.atleast_1d(np.asarray(noise, dtype=float)),
                                             np.atleast_1d(np.asarray(disturbance, dtype=float)))
    if noise.ndim != 1 or not np.all(np.isfinite(noise)) or np.any(noise < 0):
        raise InvalidArgumentError("noise", noise, "finite standard deviations >= 0 (a number or a 1-D array)")
    if not np.all(np.isfinite(disturbance)):
        raise InvalidArgumentError("disturbance", disturbance, "finite numbers")
    loop = sampled_loop(plant, controller, rate_hz=rate_hz)
    steps = int(round(duration * loop.rate_hz))
    if steps < 2:
        raise InvalidArgumentError("duration", duration, f"at least 2 samples at {loop.rate_hz:g} Hz")
    runs = noise.size
    require_resources("duration", duration, what=f"{steps} samples x {runs} runs",
                      seconds=simulation_seconds(steps, runs), memory_bytes=5 * 8.0 * steps * runs)
    time = np.arange(steps) / loop.rate_hz
    ref = np.asarray(trajectory.sample(time).position, dtype=float)
    rng = np.random.default_rng(seed)
    meas = rng.standard_normal((steps, runs)) * noise if np.any(noise > 0) else np.zeros((steps, runs))
    out = _time_loop(loop, ref, meas, disturbance, limit)
    y, u, e, sat, div = out
    verdict = np.full(runs, "unstable") if not loop.stable else np.where(np.isfinite(div), "diverged", "stable")
    description = (f"{trajectory} on the ZOH plant with the Tustin controller at {loop.rate_hz:g} Hz"
                   + ("" if u_max is None else f", |u| <= {limit:g}"))
    return PlantRun(time=time, reference=np.broadcast_to(ref, y.shape), output=y, control=u, error=e, loop=loop,
                    verdict=verdict, divergence_time_s=div, saturated_fraction=sat / steps,
                    description=description)


def _time_loop(loop: SampledLoop, ref, meas, disturbance, limit):
    """The per-sample recursion of the module docstring over a batch of runs, on the joint state x = (xp, xc).

    A diverged run is frozen at zero state and its samples from then on are NaN.
    """
    ap, bp, cp, dp = loop.plant
    ac, bc, cc, dc = loop.controller
    npl, nc = ap.shape[0], ac.shape[0]
    steps, runs = meas.shape
    dpv, dcv = float(dp[0, 0]), float(dc[0, 0])
    delta = 1.0 + dpv * dcv
    free_y = np.concatenate([cp[0], dpv * cc[0]])        # y with the error's share left out, less Dp d
    from_u = np.concatenate([np.zeros(npl), cc[0]])      # u = from_u x + Dc e
    to_y = np.concatenate([cp[0], np.zeros(nc)])         # y = to_y x + Dp (u + d)
    transition = np.block([[ap, np.zeros((npl, nc))], [np.zeros((nc, npl)), ac]]).T
    by_error = np.concatenate([np.zeros(npl), bc[:, 0]])
    by_input = np.concatenate([bp[:, 0], np.zeros(nc)])
    x = np.zeros((runs, npl + nc))
    y, u, e = (np.empty((runs, steps)) for _ in range(3))
    sat = np.zeros(runs)
    div = np.full(runs, math.inf)
    threshold = DIVERGENCE_FACTOR * (1.0 + float(np.max(np.abs(ref))))
    alive = np.ones(runs, dtype=bool)
    dpd = dpv * disturbance
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(steps):
            e_k = (ref[k] - meas[k] - x @ free_y - dpd) / delta   # the algebraic loop, solved
            u_cmd = x @ from_u + dcv * e_k
            u_k = np.clip(u_cmd, -limit, limit)
            y_k = x @ to_y + dpv * (u_k + disturbance)
            if limit < math.inf:
                clipped = u_k != u_cmd
                sat += clipped
                if dpv and clipped.any():  # the held saturated u is what the sample measures
                    e_k = np.where(clipped, ref[k] - meas[k] - y_k, e_k)
            y[:, k], u[:, k], e[:, k] = y_k, u_k, e_k
            if not np.max(np.abs(y_k)) <= threshold:
                bad = alive & ~(np.abs(y_k) <= threshold)
                div[bad] = k / loop.rate_hz
                alive &= ~bad
                x[~alive] = 0.0
                if not alive.any():
                    break
            x = x @ transition + e_k[:, None] * by_error + (u_k + disturbance)[:, None] * by_input
    frozen = np.arange(steps)[None, :] >= np.round(div * loop.rate_hz)[:, None]
    for signal in (y, u, e):
        signal[frozen] = np.nan
    return y, u, e, sat, div
