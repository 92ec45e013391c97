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
  per ratio, 1000 steps (evaluated as products of matrix powers in blocks of 32
  steps, not step by step; no eigendecomposition, so repeated poles are exact).

Cost: the crossovers are found by bisection on the sorted ratios (only crossing
(ratio, interval) pairs are evaluated); peak |S| and the bandwidth need one
real pass over the ratios x frequencies block, in cache-sized chunks.

Unstable ratios get peak |S| = inf, zero gain margins, and inf overshoot and
settling time; ``stable`` says which.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hinfdesign.analysis import closed_loop_polynomial, stable_inertia_ratios
from hinfdesign.paper.controllers import JointController
from hinfdesign.numerics.polynomials import tf_coefficients
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_finite_array

__all__ = ["LinearSweep", "linear_sweep", "default_ratios", "default_frequencies", "require_sweep_fits"]

_CHUNK = 256  # ratios per block of the ratios x grid arrays (2 MB: stays in cache)
_STEP_POINTS = 1000
_SETTLING_BAND = 0.02
_HORIZON_TIME_CONSTANTS = 12.0
_HALF_POWER = 1.0 / math.sqrt(2.0)


# Bytes held at once per (ratio, frequency) pair of a block and per ratio (its step response of _STEP_POINTS
# samples and the tests on it dominate); seconds per pair (about 10 ns measured, doubled).
_PAIR_BYTES = 32
_RATIO_BYTES = 24 * _STEP_POINTS
_PAIR_SECONDS = 2e-8


def require_sweep_fits(ratios: int, frequencies: int, *, names: tuple[str, str] = ("ratios", "omega")) -> None:
    """Refuse a sweep of ``ratios`` x ``frequencies`` that does not fit this machine (:mod:`studies.resources`).

    ``names`` name the two sizes in the message: the frequencies are judged first (one block of ratios over
    them), then the ratios.
    """
    from studies.resources import require_resources

    what = f"{ratios} ratios x {frequencies} frequencies"
    block = min(ratios, _CHUNK) * frequencies * _PAIR_BYTES + frequencies * _PAIR_BYTES
    require_resources(names[1], frequencies, what=what, memory_bytes=block,
                      seconds=min(ratios, _CHUNK) * frequencies * _PAIR_SECONDS)
    require_resources(names[0], ratios, what=what, memory_bytes=block + ratios * _RATIO_BYTES,
                      seconds=ratios * frequencies * _PAIR_SECONDS)


def default_ratios(points: int = 2001, ratio_min: float = 0.01, ratio_max: float = 100.0) -> np.ndarray:
    """Log-spaced I / I_hat from ``ratio_min`` to ``ratio_max``.

    Parameters
    ----------
    points : int
        Number of ratios.
    ratio_min, ratio_max : float
        The ends.

    Returns
    -------
    numpy.ndarray
    """
    return np.logspace(math.log10(ratio_min), math.log10(ratio_max), points)


def default_frequencies(points: int = 1000) -> np.ndarray:
    """1e-3 to 1e5 rad/s, log-spaced: every crossover of the paper's loops for rho in [0.01, 100].

    Parameters
    ----------
    points : int
        Number of frequencies.

    Returns
    -------
    numpy.ndarray
    """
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
        """The sweep as a JSON-ready dict.

        Returns
        -------
        dict
        """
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
    """Sweep the loop of ``controller`` over I / I_hat = ``ratios`` (module docstring).

    Parameters
    ----------
    controller : JointController
        The controller.
    ratios : array_like, optional
        Inertia ratios > 0; default :func:`default_ratios`.
    omega : array_like, optional
        Frequencies for the margins, peak |S| and bandwidth; default :func:`default_frequencies`.
    step_metrics : bool
        Compute the step overshoot and settling time.

    Returns
    -------
    LinearSweep

    Raises
    ------
    InvalidArgumentError
        For non-positive ratios or invalid frequencies.
    """
    ratios = default_ratios() if ratios is None else require_finite_array("ratios", ratios, ndim=(1,))
    if np.any(ratios <= 0):
        raise_ratio(ratios)
    omega = default_frequencies() if omega is None else require_finite_array("omega", omega, ndim=(1,))
    if ratios.size < 1:
        raise InvalidArgumentError("ratios", ratios, "at least one ratio")
    if omega.size < 2 or np.any(omega <= 0):
        raise InvalidArgumentError("omega", omega, "at least two frequencies > 0 (rad/s)")
    require_sweep_fits(ratios.size, omega.size)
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

    pm = _phase_margins(log_l0, phase, np.log(ratios))
    peak_s, bandwidth = _sensitivity_peak_and_bandwidth(l0, omega, log_w, ratios)
    peak_s = np.where(stable, peak_s, np.inf)

    overshoot = np.full(ratios.size, np.inf)
    settling = np.full(ratios.size, np.inf)
    if step_metrics and np.any(stable):
        overshoot[stable], settling[stable] = _step_metrics(companion[stable], chi[stable], q, poles[stable])
    return LinearSweep(controller=controller.name, ratios=ratios, stable=stable, stable_by_eigenvalues=by_eig,
                       gain_margin_upper=gm_up, gain_margin_lower=gm_low, phase_margin_deg=pm,
                       peak_sensitivity=peak_s, bandwidth_rad_s=bandwidth, overshoot_pct=overshoot,
                       settling_time_s=settling, stable_inertia_ratios=intervals)


def _phase_margins(log_l0, phase, log_rho):
    """Least phase margin over the crossovers of each ratio, ``inf`` without one (module docstring).

    ``log|L_0| - log rho`` changes sign between grid points i and i + 1 iff
    min(a, b) <= log rho < max(a, b) with a, b = log|L_0| at i, i + 1 (the same
    test as comparing both differences with 0, exactly in IEEE arithmetic). With
    the ratios sorted, the ratios crossing in each grid interval are one
    contiguous run, found by bisection, so only the (ratio, interval) pairs that
    do cross are evaluated: O(crossings + grid log ratios) instead of
    ratios x grid. The interpolation is the same expression, pair by pair.
    """
    order = np.argsort(log_rho, kind="stable")
    ordered = log_rho[order]
    a, b = log_l0[:-1], log_l0[1:]
    first = np.searchsorted(ordered, np.minimum(a, b), side="left")
    counts = np.searchsorted(ordered, np.maximum(a, b), side="left") - first
    interval = np.repeat(np.arange(a.size), counts)
    run_start = np.cumsum(counts) - counts
    rows = order[np.arange(interval.size) - np.repeat(run_start - first, counts)]
    lr = log_rho[rows]
    g0, g1 = log_l0[interval] - lr, log_l0[interval + 1] - lr
    ph = phase[interval] + (g0 / (g0 - g1)) * (phase[interval + 1] - phase[interval])
    margin = (np.degrees(ph) + 180.0 + 180.0) % 360.0 - 180.0
    pm = np.full(log_rho.size, np.inf)
    np.minimum.at(pm, rows, margin)
    return pm


def _sensitivity_peak_and_bandwidth(l0, omega, log_w, ratios):
    """Peak of |S_rho| on the grid and the -3 dB bandwidth of T_rho, per ratio (module docstring).

    With D = |rho + L_0|^2 = (rho + Re L_0)^2 + (Im L_0)^2 (real arithmetic on
    the ratios x grid block, no complex magnitude per element): max |S| =
    rho / sqrt(min D), and |T| < 1/sqrt(2) iff 2 |L_0|^2 < D. The interpolation
    at the first such frequency uses |T| = |L_0| / |rho + L_0| at its two grid
    points, as before.
    """
    nr = ratios.size
    re, im2 = np.ascontiguousarray(l0.real), np.ascontiguousarray(l0.imag) ** 2
    mag = np.abs(l0)
    twice_mag2 = 2.0 * mag * mag
    min_d = np.empty(nr)
    first = np.empty(nr, dtype=np.intp)
    buf = np.empty((min(_CHUNK, nr), omega.size))
    for lo in range(0, nr, _CHUNK):
        rho = ratios[lo:lo + _CHUNK, None]
        d = buf[:rho.shape[0]]
        np.add(rho, re, out=d)
        np.multiply(d, d, out=d)
        d += im2
        d.min(axis=1, out=min_d[lo:lo + _CHUNK])
        np.argmax(d > twice_mag2, axis=1, out=first[lo:lo + _CHUNK])
    peak_s = ratios / np.sqrt(min_d)
    prev = first - 1
    t_lo = mag[prev] / np.abs(ratios + l0[prev])
    t_hi = mag[first] / np.abs(ratios + l0[first])
    at_first = ratios + re[first]
    has = twice_mag2[first] < at_first * at_first + im2[first]  # the block's test at ``first`` (argmax is 0 if none)
    w = (t_lo - _HALF_POWER) / np.where(t_lo != t_hi, t_lo - t_hi, 1.0)
    bandwidth = np.where(has & (first > 0), np.exp(log_w[prev] + w * (log_w[first] - log_w[prev])),
                         np.where(has, omega[0], np.inf))
    return peak_s, bandwidth


def raise_ratio(ratios):
    """Raise the error for inertia ratios that are not all > 0.

    Parameters
    ----------
    ratios : array_like
        The offending ratios.

    Raises
    ------
    InvalidArgumentError
        Always.
    """
    raise InvalidArgumentError("ratios", ratios, "inertia ratios I / I_hat > 0")


def _step_metrics(companion, chi, q, poles):
    """Overshoot (%) and 2 % settling time of q/chi for each stable loop (module docstring)."""
    nb, n, _ = companion.shape
    # controllable canonical form (as scipy.signal.tf2ss): A = companion (first row -chi[1:]/chi0,
    # ones below the diagonal), B = e_1, C = num[1:] - d chi[1:]/chi0, D = d.
    lead = chi[:, :1]
    num = q[None, :] / lead                      # q / chi0, degree n, coefficients n + 1
    d = num[:, 0]
    c = num[:, 1:] - d[:, None] * (chi[:, 1:] / lead)
    decay = np.min(-poles.real, axis=1)
    horizon = _HORIZON_TIME_CONSTANTS / decay
    dt = horizon / _STEP_POINTS
    aug = np.zeros((nb, n + 1, n + 1))
    aug[:, :n, :n] = companion * dt[:, None, None]
    aug[:, 0, n] = dt
    y = _step_samples(_expm(aug), np.concatenate([c, d[:, None]], axis=1), _STEP_POINTS)
    final = q[-1] / chi[:, -1]
    overshoot = 100.0 * np.maximum(np.max(y, axis=1) - final, 0.0) / np.abs(final)
    band = _SETTLING_BAND * np.abs(final)
    dev = np.abs(y - final[:, None])
    outside = dev > band[:, None]
    last = _STEP_POINTS - np.argmax(outside[:, ::-1], axis=1)  # first sample of the final stay inside the band
    rows = np.arange(nb)
    idx = np.minimum(last, _STEP_POINTS)
    before, after = dev[rows, idx - 1], dev[rows, idx]
    frac = np.clip((before - band) / np.where(before != after, before - after, 1.0), 0.0, 1.0)
    settling = np.where(outside.any(axis=1), (idx - 1 + frac) * dt, 0.0)
    settling = np.where(outside[:, -1], np.inf, settling)
    return overshoot, settling


def _step_samples(m, c_aug, steps):
    r"""Samples y_k = c_aug M^k e_last, k = 0..steps, of each batch member: shape (B, steps + 1).

    M = [[Phi, Gamma], [0, 1]] is the zero-order-hold matrix of the augmented
    state z = [x; 1] (x_{k+1} = Phi x_k + Gamma, x_0 = 0, y_k = C x_k + D), so
    this is the recursion x_{k+1} = Phi x_k + Gamma regrouped in blocks of L:
    y_{jL+i} = (c_aug M^i) (M^{jL} e_last), i, j < L, from 2 L batched
    vector-matrix products and one batched (L x n+1) (n+1 x L) product, instead
    of ``steps`` sequential steps (a Python loop over time). Equal to the
    recursion to round-off (``tests/studies/test_linear_sweep.py``).
    """
    nb, size, _ = m.shape
    block = max(1, math.isqrt(steps) + 1)        # L^2 >= steps + 1
    rows = np.empty((nb, size, block))           # column i: (c_aug M^i)^T
    rows[:, :, 0] = c_aug
    for i in range(1, block):
        rows[:, :, i] = (rows[:, None, :, i - 1] @ m)[:, 0]
    jump = m
    for _ in range(block - 1):                   # M^L by L - 1 products (as the recursion; no squaring)
        jump = jump @ m
    cols = np.empty((nb, block, size))           # row j: (M^{jL} e_last)^T
    cols[:, 0] = 0.0
    cols[:, 0, -1] = 1.0
    for j in range(1, block):
        cols[:, j] = (jump @ cols[:, j - 1, :, None])[:, :, 0]
    return (cols @ rows).reshape(nb, block * block)[:, :steps + 1]  # (j, i) -> k = j L + i


# Higham (2005) degree-13 Pade coefficients and the 1-norm up to which it is exact to double precision.
_PADE13 = (64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
           129060195264000.0, 10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0,
           40840800.0, 960960.0, 16380.0, 182.0, 1.0)
_THETA13 = 5.371920351148152


def _expm(a):
    """Matrix exponentials of a batch (B, n, n): scaling and squaring with the degree-13 Pade approximant.

    The algorithm of :func:`scipy.linalg.expm` for large norms, applied to the
    whole batch at once (scipy loops over the batch in Python), each matrix
    scaled by its own power of two; tested against scipy to round-off.
    """
    b = _PADE13
    norm = np.abs(a).sum(axis=1).max(axis=1)
    with np.errstate(divide="ignore"):
        squarings = np.maximum(0, np.ceil(np.log2(norm / _THETA13))).astype(int)
    a = a * np.ldexp(1.0, -squarings)[:, None, None]
    ident = np.eye(a.shape[1])
    a2 = a @ a
    a4 = a2 @ a2
    a6 = a2 @ a4
    u = a @ (a6 @ (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * ident)
    v = a6 @ (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * ident
    r = np.linalg.solve(v - u, v + u)
    for k in range(int(squarings.max(initial=0))):
        todo = squarings > k
        r[todo] = r[todo] @ r[todo]
    return r
