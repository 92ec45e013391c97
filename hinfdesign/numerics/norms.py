r"""Independent certification of H-infinity norms.

A synthesis never reports its solver's gamma: it reports the norm of the
returned controller on the exact problem, computed here by one method that
shares no code with any solver, the two-step Hamiltonian algorithm of
Bruinsma and Steinbuch (1990), "A fast algorithm to compute the H-infinity
norm of a transfer function matrix", Systems & Control Letters 14, 287-293.
For gamma > sigma_max(D) the Hamiltonian

    H(gamma) = [[A - B R^-1 D^T C,          -gamma B R^-1 B^T],
                [gamma C^T S^-1 C,    -A^T + C^T D R^-1 B^T]],
    R = D^T D - gamma^2 I,   S = D D^T - gamma^2 I,

has an eigenvalue j omega iff gamma is a singular value of G(j omega); the
algorithm raises a lower bound by evaluating G at the midpoints of the
imaginary eigenvalues until none remain, which certifies an upper bound.
The iteration is seeded by a coarse logarithmic grid (a starting lower bound
only: the Hamiltonian test finds every crossing whatever the start).

The system is frequency-scaled (s = omega0 s') and balanced before the
Hamiltonian step, since this project's data span 1e-2 to 1e4. A realisation
whose float64 evaluation cannot be trusted (near pole-zero cancellations: the
coarse seed exceeds the Hamiltonian's upper bound) is arbitrated by
:func:`extended_precision_peak`: the gain is maximised locally around each
candidate peak with every evaluation done in ``EXTENDED_DIGITS``-digit
arithmetic (mpmath), and that value is reported instead of either float64
estimate.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
import scipy.optimize

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_continuous_time
from hinfdesign.numerics.polynomials import geometric_mean_magnitude

__all__ = ["NormCertificate", "GridPeak", "hinf_norm", "frequency_response", "grid_peak", "extended_precision_peak",
           "EXTENDED_DIGITS", "CONSISTENCY_RTOL"]

# Relative width of the Hamiltonian bracket [lower, upper] on exit.
DEFAULT_RTOL = 1e-9
# An eigenvalue of H counts as imaginary when |Re| <= this times (1 + |lambda|), on the scaled system: a few
# thousand times the eigenvalue accuracy of a balanced pencil of unit scale (float64 eps 2.2e-16 times the
# condition numbers met on well-posed loops, up to ~1e5).
_IMAG_AXIS_TOL = 1e-7
#: Two estimates of one gain agree when they differ by at most this, relative: the certificates' accuracy.
CONSISTENCY_RTOL = 1e-6
#: Decimal digits of the extended-precision arbitration: 40 digits absorb a condition number of 1e30
#: and still give the 1e-6 of ``CONSISTENCY_RTOL``.
EXTENDED_DIGITS = 40
_MAX_ITERATIONS = 100
_CHUNK = 256
# Iterative-refinement steps of extended_resolvent: each gains -log10(eps cond) digits, so a condition number up
# to 1e8 reaches EXTENDED_DIGITS in five; beyond, the full extended LU is used.
_REFINEMENT_STEPS = 5
# The seed grid: this many points per decade over the poles' range widened by _SEED_MARGIN_DECADES either way.
_SEED_POINTS_PER_DECADE = 10
_SEED_MARGIN_DECADES = 2.0
# The extended-precision local search spans a factor exp(+-this) around each candidate, to this log-frequency.
_ARBITRATION_HALF_WIDTH = 0.05
_ARBITRATION_XATOL = 1e-10


@dataclass(frozen=True)
class GridPeak:
    """The largest gain found on a refined frequency grid (a lower bound on the H-infinity norm).

    Attributes
    ----------
    gain : float
        The largest singular value found.
    frequency : float
        Where it is attained (rad/s); inf when the gain at infinity is the largest.
    """

    gain: float
    frequency: float


@dataclass(frozen=True)
class _Bracket:
    """The Hamiltonian iteration's result: an attained gain, a certified upper bound and the gain's frequency."""

    lower: float
    upper: float
    frequency: float


@dataclass(frozen=True)
class NormCertificate:
    """An H-infinity norm with its bracket and the frequency where it is attained.

    Attributes
    ----------
    value : float
        The norm: the largest gain found (attained at ``peak_frequency``), inf if the system is unstable.
    upper : float
        Certified upper bound from the Hamiltonian test (no imaginary eigenvalue at this level).
    peak_frequency : float
        Frequency (rad/s) of the peak; ``inf`` when the peak is D (at infinite frequency).
    seed_value : float
        The coarse grid's largest gain (an attained lower bound, the iteration's start).
    stable : bool
        Whether every pole of the realisation lies in the open left half-plane.
    consistent : bool
        Whether the seed does not exceed the Hamiltonian's upper bound (``CONSISTENCY_RTOL``); when it does,
        ``value`` is the extended-precision arbitration (:func:`extended_precision_peak`).
    arbitrated : bool
        Whether ``value`` comes from the extended-precision arbitration.
    """

    value: float
    upper: float
    peak_frequency: float
    seed_value: float
    stable: bool
    consistent: bool
    arbitrated: bool = False

    def __str__(self) -> str:
        if not self.stable:
            return "H-infinity norm: inf (unstable)"
        how = "; extended-precision arbitration" if self.arbitrated else ""
        return (f"H-infinity norm {self.value:.10g} at {self.peak_frequency:.6g} rad/s "
                f"(certified upper bound {self.upper:.10g}{how})")


def _as_state_space(system) -> control.StateSpace:
    if isinstance(system, (control.TransferFunction, control.StateSpace)):
        require_continuous_time("system", system)
    if isinstance(system, control.TransferFunction):
        return control.ss(system)
    if isinstance(system, control.StateSpace):
        return system
    raise InvalidArgumentError("system", type(system).__name__, "a control.TransferFunction or control.StateSpace")


def _matrices(system) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    if isinstance(system, tuple):
        return system
    ss = _as_state_space(system)
    return tuple(np.atleast_2d(np.asarray(x, dtype=float)) for x in (ss.A, ss.B, ss.C, ss.D))


def frequency_response(system, omega: np.ndarray) -> np.ndarray:
    """G(j omega) by batched linear solves (no polynomial evaluation).

    Parameters
    ----------
    system : control.TransferFunction or control.StateSpace
        A proper LTI system.
    omega : numpy.ndarray
        Frequencies (rad/s), finite.

    Returns
    -------
    numpy.ndarray
        Complex, shape (len(omega), outputs, inputs).
    """
    a, b, c, d = _matrices(system)
    omega = np.asarray(omega, dtype=float).ravel()
    n = a.shape[0] if a.size else 0
    out = np.empty((omega.size, d.shape[0], d.shape[1]), dtype=complex)
    if n == 0:
        out[:] = d
        return out
    eye = np.eye(n)
    for start in range(0, omega.size, _CHUNK):
        w = omega[start:start + _CHUNK]
        lhs = 1j * w[:, None, None] * eye - a
        out[start:start + _CHUNK] = c @ np.linalg.solve(lhs, np.broadcast_to(b, (w.size, *b.shape))) + d
    return out


def _sigma_max(system, omega: np.ndarray) -> np.ndarray:
    response = frequency_response(system, omega)
    if response.shape[1] == 1 or response.shape[2] == 1:
        return np.sqrt(np.sum(np.abs(response) ** 2, axis=(1, 2)))
    return np.linalg.svd(response, compute_uv=False)[:, 0]


def grid_peak(system, *, points: int = 2000, omega_range: tuple[float, float] | None = None) -> GridPeak:
    """The peak gain on a dense log grid, refined by a bounded scalar search at its eight largest local maxima.

    A reference for tests and studies; :func:`hinf_norm` does not use it.

    Parameters
    ----------
    system : control.TransferFunction or control.StateSpace
        A proper LTI system.
    points : int, optional
        Grid size (plus the point omega = 0).
    omega_range : (float, float), optional
        The grid's range (rad/s); default 1e-4 times the smallest to 1e4 times the largest nonzero pole magnitude.

    Returns
    -------
    GridPeak
        The largest gain found, including the gain at infinity ||D||_2.
    """
    ss = _as_state_space(system)
    poles = np.linalg.eigvals(np.asarray(ss.A, dtype=float)) if ss.nstates else np.array([])
    if omega_range is None:
        mags = np.abs(poles[np.abs(poles) > 0])
        low = (mags.min() if mags.size else 1.0) * 1e-4
        high = (mags.max() if mags.size else 1.0) * 1e4
    else:
        low, high = omega_range
    omega = np.concatenate([[0.0], np.geomspace(low, high, points)])
    gains = _sigma_max(ss, omega)
    best = int(np.argmax(gains))
    best_gain, best_w = float(gains[best]), float(omega[best])
    log_w = np.log(omega[1:])
    interior = np.flatnonzero((gains[1:-1] >= gains[:-2]) & (gains[1:-1] >= gains[2:])) + 1
    for i in interior[np.argsort(-gains[interior])][:8]:
        lo_i, hi_i = max(i - 1, 1) - 1, min(i + 1, omega.size - 1) - 1
        result = scipy.optimize.minimize_scalar(
            lambda x: -_sigma_max(ss, np.array([math.exp(x)]))[0],
            bounds=(log_w[lo_i], log_w[hi_i]), method="bounded", options={"xatol": 1e-12})
        if -result.fun > best_gain:
            best_gain, best_w = float(-result.fun), math.exp(result.x)
    d_gain = float(np.linalg.norm(np.asarray(ss.D, dtype=float), 2)) if ss.D.size else 0.0
    if d_gain > best_gain:
        best_gain, best_w = d_gain, math.inf
    return GridPeak(gain=best_gain, frequency=best_w)


def seed_frequencies(poles: np.ndarray) -> np.ndarray:
    """The coarse seed grid (rad/s): 0, the poles' moduli and imaginary parts, and a log grid around them."""
    mags = np.abs(poles[np.abs(poles) > 0]) if poles.size else np.zeros(0)
    low, high = (mags.min(), mags.max()) if mags.size else (1.0, 1.0)
    low, high = low * 10 ** -_SEED_MARGIN_DECADES, high * 10 ** _SEED_MARGIN_DECADES
    points = max(int(_SEED_POINTS_PER_DECADE * math.log10(high / low)), 2)
    return np.concatenate([[0.0], np.geomspace(low, high, points), mags, np.abs(poles.imag)])


def hinf_norm(system, *, rtol: float = DEFAULT_RTOL, seed: GridPeak | None = None,
              extended_gain: Callable | None = None) -> NormCertificate:
    """Certify ||G||_inf of a stable LTI system by the Hamiltonian method (module docstring).

    Parameters
    ----------
    system : control.TransferFunction, control.StateSpace or (A, B, C, D)
        A proper system; pass a minimal realisation (cancel shared poles first,
        e.g. the weight's integrators against the sensitivity's zeros).
    rtol : float
        Relative width of the Hamiltonian bracket.
    seed : GridPeak, optional
        A gain known to be attained (e.g. from an independent formula), added to the coarse grid's seed.
    extended_gain : callable, optional
        omega (mpmath.mpf, rad/s) -> the gain at j omega in extended precision, for the arbitration; default
        the realisation itself evaluated at ``EXTENDED_DIGITS`` digits.

    Returns
    -------
    NormCertificate
        ``value`` = inf for an unstable system.
    """
    a, b, c, d = _matrices(system)
    poles = np.linalg.eigvals(a) if a.size else np.zeros(0, dtype=complex)
    if poles.size and np.max(poles.real) >= 0:
        return NormCertificate(value=math.inf, upper=math.inf, peak_frequency=math.nan, seed_value=math.inf,
                               stable=False, consistent=True)
    omega = seed_frequencies(poles)
    gains = _sigma_max((a, b, c, d), omega)
    k = int(np.argmax(gains))
    start = GridPeak(gain=float(gains[k]), frequency=float(omega[k]))
    if seed is not None and seed.gain > start.gain:
        start = seed
    ham = _refine_flat_peak((a, b, c, d), _hamiltonian_peak((a, b, c, d), poles, rtol, start=start), rtol)
    consistent = start.gain <= ham.upper * (1.0 + CONSISTENCY_RTOL)
    if consistent:
        return NormCertificate(value=ham.lower, upper=ham.upper, peak_frequency=ham.frequency,
                               seed_value=start.gain, stable=True, consistent=True)
    gain = extended_gain if extended_gain is not None else _extended_realisation_gain((a, b, c, d))
    peak = extended_precision_peak(gain, [ham.frequency, start.frequency],
                                   float_gain=lambda w: _sigma_max((a, b, c, d), w))
    warnings.warn(f"H-infinity norm estimates disagree: Hamiltonian {ham.lower:.10g} (upper {ham.upper:.10g}), "
                  f"seed {start.gain:.10g}; {EXTENDED_DIGITS}-digit arbitration {peak.gain:.10g}",
                  RuntimeWarning, stacklevel=2)
    return NormCertificate(value=peak.gain, upper=max(ham.upper, peak.gain), peak_frequency=peak.frequency,
                           seed_value=start.gain, stable=True, consistent=False, arbitrated=True)


def extended_resolvent(a: np.ndarray, b: np.ndarray) -> Callable:
    """omega (mpmath number) -> x = (j omega I - A)^-1 b (b one column) as mpmath numbers, ``EXTENDED_DIGITS`` digits.

    Iterative refinement (Wilkinson; Higham 2002, Ch. 12): the float64 LU solution is corrected by solves of
    the residual b - (j omega I - A) x computed in extended precision, O(n^2) extended operations per step,
    which converges to the extended-precision solution while eps times the condition number is below 1; when
    the corrections stop shrinking, a full extended-precision LU solve (mpmath) is used instead.
    """
    import mpmath

    n = a.shape[0]
    with mpmath.workdps(EXTENDED_DIGITS):
        a_mp = [[mpmath.mpf(float(v)) for v in row] for row in a]
        b_mp = [mpmath.mpf(float(v)) for v in b[:, 0]]

    def solve(omega):
        with mpmath.workdps(EXTENDED_DIGITS):
            w = float(omega)
            lhs = 1j * w * np.eye(n) - a
            x = [mpmath.mpc(complex(v)) for v in np.linalg.solve(lhs, b[:, 0].astype(complex))]
            s = mpmath.mpc(0, omega)
            tol = mpmath.mpf(10) ** (-EXTENDED_DIGITS + 2)
            previous = mpmath.inf
            for _ in range(_REFINEMENT_STEPS):
                residual = [b_mp[i] - s * x[i] + mpmath.fsum(a_mp[i][j] * x[j] for j in range(n)) for i in range(n)]
                dx = np.linalg.solve(lhs, np.array([complex(r) for r in residual]))
                size = max(abs(v) for v in dx)
                x = [x[i] + mpmath.mpc(complex(dx[i])) for i in range(n)]
                scale = max(abs(v) for v in x) or 1
                if size <= tol * scale:
                    return x
                if size >= previous / 2:
                    break
                previous = size
            lhs_mp = s * mpmath.eye(n) - mpmath.matrix(a_mp)
            exact = mpmath.lu_solve(lhs_mp, mpmath.matrix(b_mp))
            return [exact[i] for i in range(n)]
    return solve


def _extended_realisation_gain(matrices) -> Callable:
    """omega -> sigma_max(C (j omega I - A)^-1 B + D) in ``EXTENDED_DIGITS``-digit arithmetic (column or row G)."""
    import mpmath

    a, b, c, d = (mpmath.matrix(x.tolist()) for x in matrices)
    n = matrices[0].shape[0]

    def gain(omega):
        with mpmath.workdps(EXTENDED_DIGITS):
            if omega == mpmath.inf:
                response = d
            else:
                lhs = mpmath.mpc(0, omega) * mpmath.eye(n) - a
                response = c * mpmath.lu_solve(lhs, b) + d if n else d
            if response.rows == 1 or response.cols == 1:
                return mpmath.sqrt(sum(abs(x) ** 2 for x in response))
            return max(mpmath.svd_c(response, compute_uv=False))
    return gain


def extended_precision_peak(gain: Callable, candidates, *, float_gain: Callable | None = None) -> GridPeak:
    """The largest local maximum near ``candidates`` (rad/s) of a gain evaluated by ``gain`` in mpmath.

    Each finite positive candidate w is refined by a bounded scalar search (Brent) on log omega in
    [w exp(-h), w exp(h)], h = ``_ARBITRATION_HALF_WIDTH``; 0 and inf are evaluated as they are. The search
    runs on ``float_gain`` (float64, vectorised: omega array -> gains) when given, since a peak is flat to
    second order and only its value needs the extended precision; the value is then ``gain`` at the point
    found, and the search is repeated on ``gain`` itself where the two disagree by more than
    ``CONSISTENCY_RTOL``.
    """
    import mpmath

    def search(w, evaluate):
        result = scipy.optimize.minimize_scalar(
            lambda x: -evaluate(math.exp(x)),
            bounds=(math.log(w) - _ARBITRATION_HALF_WIDTH, math.log(w) + _ARBITRATION_HALF_WIDTH),
            method="bounded", options={"xatol": _ARBITRATION_XATOL})
        return math.exp(result.x)

    def extended(w):
        return float(gain(mpmath.inf if math.isinf(w) else mpmath.mpf(w)))

    best = GridPeak(gain=-math.inf, frequency=math.nan)
    for w in candidates:
        if not w >= 0:
            continue
        if w == 0 or math.isinf(w):
            found = GridPeak(gain=extended(w), frequency=float(w))
        else:
            at = search(w, (lambda v: float(float_gain(np.array([v]))[0])) if float_gain is not None else extended)
            value = extended(at)
            if float_gain is not None and abs(value - float(float_gain(np.array([at]))[0])) > CONSISTENCY_RTOL * value:
                at = search(w, extended)
                value = extended(at)
            found = GridPeak(gain=value, frequency=at)
            if float_gain is None or float(float_gain(np.array([w]))[0]) > value:
                at_w = extended(w)
                if at_w > found.gain:
                    found = GridPeak(gain=at_w, frequency=float(w))
        if found.gain > best.gain:
            best = found
    return best


def _refine_flat_peak(matrices, ham: _Bracket, rtol: float) -> _Bracket:
    """The bracket with its peak maximised locally (Brent on log omega within the seed grid's spacing).

    Near a flat peak the two imaginary eigenvalues of H(gamma) that meet there form a near-double pair,
    perturbed off the axis by ~sqrt(eps) and missed by the imaginary-axis test; the Hamiltonian then stops
    up to ~1e-7 below the peak. The local maximum found is attained; where it exceeds the upper bound, that
    bound is the peak plus the bracket's width (the only crossings missed are those of this pair).
    """
    w = ham.frequency
    if not (math.isfinite(w) and w > 0):
        return ham
    half = math.log(10.0) / _SEED_POINTS_PER_DECADE
    result = scipy.optimize.minimize_scalar(
        lambda x: -_sigma_max(matrices, np.array([math.exp(x)]))[0],
        bounds=(math.log(w) - half, math.log(w) + half), method="bounded", options={"xatol": 1e-10})
    value = float(-result.fun)
    if value <= ham.lower:
        return ham
    return _Bracket(lower=value, upper=max(ham.upper, (1.0 + 2.0 * rtol) * value), frequency=math.exp(result.x))


def _hamiltonian_peak(matrices, poles: np.ndarray, rtol: float, *, start: GridPeak) -> _Bracket:
    """Two-step Bruinsma-Steinbuch iteration on the extended (inverse-free) Hamiltonian pencil.

    Returns the largest gain found, a certified upper bound and the gain's frequency. ``start``
    is a gain already known to be attained (the seed), the initial lower bound.
    """
    a, b, c, d = matrices
    n = a.shape[0] if a.size else 0
    d_gain = float(np.linalg.norm(d, 2)) if d.size else 0.0
    lower, best_w = (d_gain, math.inf) if d_gain >= start.gain else (start.gain, start.frequency)
    if n == 0:
        return _Bracket(lower=d_gain, upper=d_gain, frequency=math.inf)
    # the scale of the poles' magnitudes; a realisation with a pole at s = 0 keeps unit scale
    omega0 = geometric_mean_magnitude(poles) if np.all(np.abs(poles) > 0) else 1.0
    a_s, t = scipy.linalg.matrix_balance(a / omega0, permute=False, separate=False)
    scale = np.diag(t)
    b_s = (b / omega0) / scale[:, None]
    c_s = c * scale[None, :]
    scaled = (a_s, b_s, c_s, d)
    m, p = b.shape[1], c.shape[0]
    for _ in range(_MAX_ITERATIONS):
        gamma = (1.0 + 2.0 * rtol) * lower
        omegas = _imaginary_eigenvalues(a_s, b_s, c_s, d, gamma, m, p)
        if omegas.size == 0:
            return _Bracket(lower=lower, upper=gamma, frequency=best_w)
        probes = np.concatenate([omegas, 0.5 * (omegas[:-1] + omegas[1:])])
        probe_gains = _sigma_max(scaled, probes)
        k = int(np.argmax(probe_gains))
        if probe_gains[k] <= lower * (1.0 + rtol):
            # Near-axis eigenvalues whose gains do not exceed the bound: gamma is within
            # the bracket tolerance of the peak.
            return _Bracket(lower=lower, upper=gamma, frequency=best_w)
        lower, best_w = float(probe_gains[k]), float(probes[k]) * omega0
    return _Bracket(lower=lower, upper=(1.0 + 2.0 * rtol) * lower, frequency=best_w)


def _imaginary_eigenvalues(a, b, c, d, gamma: float, m: int, p: int) -> np.ndarray:
    r"""Frequencies w >= 0 where gamma is a singular value of G(j w).

    Uses the extended pencil (no inverse of D^T D - gamma^2 I, which is singular
    when gamma approaches sigma_max(D)): lambda E - M with variables [x, z, u, y],

        M = [[A, 0, B, 0], [0, -A^T, 0, -C^T], [0, B^T, -gamma I, D^T], [C, 0, D, -gamma I]],
        E = diag(I, I, 0, 0),

    whose finite eigenvalues are those of the Hamiltonian H(gamma).
    """
    n = a.shape[0]
    z_nm, z_np = np.zeros((n, m)), np.zeros((n, p))
    big = np.block([
        [a, np.zeros((n, n)), b, z_np],
        [np.zeros((n, n)), -a.T, z_nm, -c.T],
        [z_nm.T, b.T, -gamma * np.eye(m), d.T],
        [c, z_np.T, d, -gamma * np.eye(p)],
    ])
    e = np.zeros_like(big)
    e[: 2 * n, : 2 * n] = np.eye(2 * n)
    eig = scipy.linalg.eigvals(big, e)
    eig = eig[np.isfinite(eig)]
    on_axis = np.abs(eig.real) <= _IMAG_AXIS_TOL * (1.0 + np.abs(eig))
    return np.unique(np.round(np.sort(np.abs(eig.imag[on_axis])), 14))
