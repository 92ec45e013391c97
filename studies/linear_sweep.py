r"""Linear robustness sweep over the inertia ratio rho = I / I_hat, vectorised over ratios and frequencies.

For C(s) = n_C/d_C designed for I_hat and the true plant 1/(I s^2), the loop is
L_rho = L_0 / rho with L_0 = C/(I_hat s^2) (a mis-estimated inertia is a gain
factor g = 1/rho on the nominal loop, Section 4). Hence, on one frequency grid:

- crossovers: |L_rho(j w)| = 1 iff log|L_0(j w)| = log rho, found by sign changes
  of log|L_0| - log rho between grid points and interpolated in log w; the phase
  margin is 180 + arg L_0 there (a real positive factor leaves the phase
  unchanged), the least over all crossovers, ``inf`` without crossover;
- |S_rho| = rho / |rho + L_0| and |T_rho| = |L_0| / |rho + L_0|: the peak of |S|
  on the grid and the closed-loop bandwidth, the first frequency where |T| falls
  below 1/sqrt(2) (interpolated in log w);
- stability from the exact intervals of :func:`hinfdesign.analysis.stable_inertia_ratios`,
  cross-checked by the batched eigenvalues of the companion matrices of
  chi_rho = rho p_0 + q (p_0 = I_hat s^2 d_C, q = n_C);
- gain margins: rho in an exact interval (a, b) means the loop gain may grow by
  rho/a and shrink by rho/b before instability;
- step response of the feedback loop T_rho = q / chi_rho (no feedforward; a step
  has no finite acceleration): overshoot in percent and 2 % settling time, from
  the exact zero-order-hold recursion x_{k+1} = Phi x_k + Gamma with Phi, Gamma
  from one batched matrix exponential, on a horizon of 12 / (slowest decay rate)
  per ratio, 1000 steps.

Unstable ratios get peak |S| = inf, zero gain margins, and inf overshoot and
settling time; ``stable`` says which.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hinfdesign.analysis import closed_loop_polynomial, stable_inertia_ratios
from hinfdesign.controllers import JointController
from hinfdesign.polynomials import tf_coefficients
from hinfdesign.validation import require_finite_array, require_positive

__all__ = ["LinearSweep", "linear_sweep", "default_ratios", "default_frequencies"]

_CHUNK = 1024
_STEP_POINTS = 1000
_SETTLING_BAND = 0.02
_HORIZON_TIME_CONSTANTS = 12.0
_HALF_POWER = 1.0 / math.sqrt(2.0)


def default_ratios(points: int = 2001, ratio_min: float = 0.01, ratio_max: float = 100.0) -> np.ndarray:
    """Log-spaced I / I_hat from ``ratio_min`` to ``ratio_max``."""
    return np.logspace(math.log10(ratio_min), math.log10(ratio_max), points)


def default_frequencies(points: int = 1000) -> np.ndarray:
    """1e-3 to 1e5 rad/s, log-spaced: every crossover of the paper's loops for rho in [0.01, 100]."""
    return np.logspace(-3, 5, points)


@dataclass(frozen=True, eq=False)
class LinearSweep:
    """Per-ratio results of :func:`linear_sweep` (arrays of the ratios' length)."""

    controller: str
    ratios: np.ndarray
    stable: np.ndarray
    stable_by_eigenvalues: np.ndarray = field(repr=False)
    gain_margin_upper: np.ndarray = field(repr=False)
    gain_margin_lower: np.ndarray = field(repr=False)
    phase_margin_deg: np.ndarray = field(repr=False)
    peak_sensitivity: np.ndarray = field(repr=False)
    bandwidth_rad_s: np.ndarray = field(repr=False)
    overshoot_pct: np.ndarray = field(repr=False)
    settling_time_s: np.ndarray = field(repr=False)
    stable_inertia_ratios: tuple[tuple[float, float], ...] = ()

    def to_dict(self) -> dict:
        return {"controller": self.controller, "ratios": self.ratios, "stable": self.stable,
                "gain_margin_upper": self.gain_margin_upper, "gain_margin_lower": self.gain_margin_lower,
                "phase_margin_deg": self.phase_margin_deg, "peak_sensitivity": self.peak_sensitivity,
                "bandwidth_rad_s": self.bandwidth_rad_s, "overshoot_pct": self.overshoot_pct,
                "settling_time_s": self.settling_time_s,
                "stable_inertia_ratios": [list(iv) for iv in self.stable_inertia_ratios]}

    def __str__(self) -> str:
        ivs = ", ".join(f"({a:.4g}, {b:.4g})" for a, b in self.stable_inertia_ratios) or "none"
        pm = self.phase_margin_deg[self.stable]
        return (f"{self.controller}: {self.ratios.size} ratios {self.ratios[0]:.3g}..{self.ratios[-1]:.3g}, "
                f"{int(self.stable.sum())} stable (exact interval {ivs}); phase margin "
                f"{np.min(pm, initial=np.inf):.3g}..{np.max(pm, initial=-np.inf):.3g} deg on the stable ones")


def linear_sweep(controller: JointController, ratios=None, *, omega=None, step_metrics: bool = True) -> LinearSweep:
    """Sweep the loop of ``controller`` over I / I_hat = ``ratios`` (module docstring)."""
    ratios = default_ratios() if ratios is None else require_finite_array("ratios", ratios, ndim=(1,))
    if np.any(ratios <= 0):
        raise_ratio(ratios)
    omega = default_frequencies() if omega is None else require_finite_array("omega", omega, ndim=(1,))
    num_c, den_c = tf_coefficients(controller.feedback)
    s = 1j * omega
    l0 = np.polyval(num_c, s) / (controller.inertia_est * s**2 * np.polyval(den_c, s))
    log_l0, phase = np.log(np.abs(l0)), np.unwrap(np.angle(l0))
    log_w = np.log(omega)

    intervals = stable_inertia_ratios(controller)
    stable = np.zeros(ratios.size, dtype=bool)
    gm_up, gm_low = np.zeros(ratios.size), np.zeros(ratios.size)
    for a, b in intervals:
        inside = (ratios > a) & (ratios < b)
        stable |= inside
        gm_up = np.where(inside, ratios / a if a > 0 else math.inf, gm_up)
        gm_low = np.where(inside, ratios / b, gm_low)

    _, p0, q = closed_loop_polynomial(controller, controller.inertia_est)
    n = max(p0.size, q.size) - 1
    p0 = np.concatenate([np.zeros(n + 1 - p0.size), p0])
    q = np.concatenate([np.zeros(n + 1 - q.size), q])
    chi = ratios[:, None] * p0[None, :] + q[None, :]
    companion = np.zeros((ratios.size, n, n))
    companion[:, 0, :] = -chi[:, 1:] / chi[:, :1]
    companion[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    poles = np.linalg.eigvals(companion)
    by_eig = np.all(poles.real < 0, axis=1)

    pm, peak_s, bandwidth = np.empty(ratios.size), np.empty(ratios.size), np.empty(ratios.size)
    for lo in range(0, ratios.size, _CHUNK):
        sl = slice(lo, lo + _CHUNK)
        rho = ratios[sl, None]
        gap = log_l0[None, :] - np.log(rho)
        cross = (gap[:, :-1] > 0) != (gap[:, 1:] > 0)
        frac = gap[:, :-1] / np.where(cross, gap[:, :-1] - gap[:, 1:], 1.0)
        ph = phase[:-1] + frac * np.diff(phase)
        margin = (np.degrees(ph) + 180.0 + 180.0) % 360.0 - 180.0
        pm[sl] = np.min(np.where(cross, margin, np.inf), axis=1)
        denom = np.abs(rho + l0[None, :])
        peak_s[sl] = np.max(rho / denom, axis=1)
        below = np.abs(l0)[None, :] / denom < _HALF_POWER
        first = np.argmax(below, axis=1)
        has = below[np.arange(below.shape[0]), first]
        t_lo = np.abs(l0[first - 1]) / denom[np.arange(below.shape[0]), first - 1]
        t_hi = np.abs(l0[first]) / denom[np.arange(below.shape[0]), first]
        w = (t_lo - _HALF_POWER) / np.where(t_lo != t_hi, t_lo - t_hi, 1.0)
        bandwidth[sl] = np.where(has & (first > 0), np.exp(log_w[first - 1] + w * (log_w[first] - log_w[first - 1])),
                                 np.where(has, omega[0], np.inf))
    peak_s = np.where(stable, peak_s, np.inf)

    overshoot = np.full(ratios.size, np.inf)
    settling = np.full(ratios.size, np.inf)
    if step_metrics and np.any(stable):
        overshoot[stable], settling[stable] = _step_metrics(companion[stable], chi[stable], q, poles[stable])
    return LinearSweep(controller=controller.name, ratios=ratios, stable=stable, stable_by_eigenvalues=by_eig,
                       gain_margin_upper=gm_up, gain_margin_lower=gm_low, phase_margin_deg=pm,
                       peak_sensitivity=peak_s, bandwidth_rad_s=bandwidth, overshoot_pct=overshoot,
                       settling_time_s=settling, stable_inertia_ratios=intervals)


def raise_ratio(ratios):
    from hinfdesign.errors import InvalidArgumentError

    raise InvalidArgumentError("ratios", ratios, "inertia ratios I / I_hat > 0")


def _step_metrics(companion, chi, q, poles):
    """Overshoot (%) and 2 % settling time of q/chi for each stable loop (module docstring)."""
    from scipy.linalg import expm

    nb, n, _ = companion.shape
    # controllable canonical form (as scipy.signal.tf2ss): A = companion (first row -chi[1:]/chi0,
    # ones below the diagonal), B = e_1, C = num[1:] - d chi[1:]/chi0, D = d.
    a = companion
    lead = chi[:, :1]
    num = q[None, :] / lead                      # q / chi0, degree n, coefficients n + 1
    d = num[:, 0]
    c = num[:, 1:] - d[:, None] * (chi[:, 1:] / lead)
    decay = np.min(-poles.real, axis=1)
    horizon = _HORIZON_TIME_CONSTANTS / decay
    dt = horizon / _STEP_POINTS
    aug = np.zeros((nb, n + 1, n + 1))
    aug[:, :n, :n] = a * dt[:, None, None]
    aug[:, 0, n] = dt
    phi_gamma = expm(aug)
    # the recursion unrolled over the n <= 4 states: n^2 vector operations of length B per step
    phi = [[phi_gamma[:, i, j].copy() for j in range(n)] for i in range(n)]
    gamma, c_rows = [phi_gamma[:, i, n].copy() for i in range(n)], [c[:, i].copy() for i in range(n)]
    x = [np.zeros(nb) for _ in range(n)]
    y = np.empty((_STEP_POINTS + 1, nb))
    y[0] = d
    for k in range(1, _STEP_POINTS + 1):
        new = []
        for i in range(n):
            acc = gamma[i] + phi[i][0] * x[0]
            for j in range(1, n):
                acc += phi[i][j] * x[j]
            new.append(acc)
        x = new
        out = d + c_rows[0] * x[0]
        for i in range(1, n):
            out += c_rows[i] * x[i]
        y[k] = out
    final = q[-1] / chi[:, -1]
    overshoot = 100.0 * np.maximum(np.max(y, axis=0) - final, 0.0) / np.abs(final)
    band = _SETTLING_BAND * np.abs(final)
    dev = np.abs(y - final)
    outside = dev > band
    last = _STEP_POINTS - np.argmax(outside[::-1], axis=0)  # first sample of the final stay inside the band
    cols = np.arange(nb)
    idx = np.minimum(last, _STEP_POINTS)
    before, after = dev[idx - 1, cols], dev[idx, cols]
    frac = np.clip((before - band) / np.where(before != after, before - after, 1.0), 0.0, 1.0)
    settling = np.where(outside.any(axis=0), (idx - 1 + frac) * dt, 0.0)
    settling = np.where(outside[-1], np.inf, settling)
    return overshoot, settling
