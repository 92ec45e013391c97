r"""Independent certification of H-infinity norms.

A synthesis never reports its solver's gamma: it reports the norm of the
returned controller on the exact problem, computed here by two methods that
share no code with any solver:

1. the two-step Hamiltonian algorithm of Bruinsma and Steinbuch (1990), "A fast
   algorithm to compute the H-infinity norm of a transfer function matrix",
   Systems & Control Letters 14, 287-293. For gamma > sigma_max(D) the
   Hamiltonian

       H(gamma) = [[A - B R^-1 D^T C,          -gamma B R^-1 B^T],
                   [gamma C^T S^-1 C,    -A^T + C^T D R^-1 B^T]],
       R = D^T D - gamma^2 I,   S = D D^T - gamma^2 I,

   has an eigenvalue j omega iff gamma is a singular value of G(j omega); the
   algorithm raises a lower bound by evaluating G at the midpoints of the
   imaginary eigenvalues until none remain, which certifies an upper bound;
2. a dense logarithmic frequency grid whose local maxima are refined by a
   bounded scalar search (golden section / Brent, scipy).

The system is frequency-scaled (s = omega0 s') and balanced before the
Hamiltonian step, since this project's data span 1e-2 to 1e4.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
import scipy.optimize

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_continuous_time
from hinfdesign.numerics.polynomials import geometric_mean_magnitude

__all__ = ["NormCertificate", "GridPeak", "hinf_norm", "frequency_response", "grid_peak"]

# Relative width of the Hamiltonian bracket [lower, upper] on exit.
DEFAULT_RTOL = 1e-9
# An eigenvalue of H counts as imaginary when |Re| <= this times (1 + |lambda|), on the scaled system.
_IMAG_AXIS_TOL = 1e-7
# Two certificates are consistent when the grid and Hamiltonian values agree to this relative tolerance.
_CONSISTENCY_RTOL = 1e-6
_MAX_ITERATIONS = 100
_CHUNK = 256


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
    grid_value : float
        The independent dense-grid estimate, refined at its local maxima.
    stable : bool
        Whether every pole of the realisation lies in the open left half-plane.
    consistent : bool
        Whether the Hamiltonian and grid estimates agree to 1e-6 relative.
    """

    value: float
    upper: float
    peak_frequency: float
    grid_value: float
    stable: bool
    consistent: bool

    def __str__(self) -> str:
        if not self.stable:
            return "H-infinity norm: inf (unstable)"
        return (f"H-infinity norm {self.value:.10g} at {self.peak_frequency:.6g} rad/s "
                f"(certified upper bound {self.upper:.10g}; grid {self.grid_value:.10g})")


def _as_state_space(system) -> control.StateSpace:
    if isinstance(system, (control.TransferFunction, control.StateSpace)):
        require_continuous_time("system", system)
    if isinstance(system, control.TransferFunction):
        return control.ss(system)
    if isinstance(system, control.StateSpace):
        return system
    raise InvalidArgumentError("system", type(system).__name__, "a control.TransferFunction or control.StateSpace")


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
    ss = _as_state_space(system)
    a, b, c, d = (np.asarray(x, dtype=float) for x in (ss.A, ss.B, ss.C, ss.D))
    omega = np.asarray(omega, dtype=float).ravel()
    n = a.shape[0]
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


def hinf_norm(system, *, rtol: float = DEFAULT_RTOL, grid_points: int = 2000) -> NormCertificate:
    """Certify ||G||_inf of a stable LTI system by the Hamiltonian method and a refined grid.

    Parameters
    ----------
    system : control.TransferFunction or control.StateSpace
        A proper system; pass a minimal realisation (cancel shared poles first,
        e.g. the weight's integrators against the sensitivity's zeros).
    rtol : float
        Relative width of the Hamiltonian bracket.
    grid_points : int
        Size of the independent cross-check grid.

    Returns
    -------
    NormCertificate
        ``value`` = inf for an unstable system. A warning is issued when the
        two methods disagree by more than 1e-6 relative.
    """
    ss = _as_state_space(system)
    a = np.asarray(ss.A, dtype=float)
    if a.size and np.max(np.linalg.eigvals(a).real) >= 0:
        return NormCertificate(value=math.inf, upper=math.inf, peak_frequency=math.nan, grid_value=math.inf,
                               stable=False, consistent=True)
    grid = grid_peak(ss, points=grid_points)
    grid_value, grid_w = grid.gain, grid.frequency
    ham = _hamiltonian_peak(ss, rtol)
    if grid_value > ham.upper:
        # The grid attained more than the Hamiltonian claimed as an upper bound: restart
        # the iteration from the grid's (attained) value instead of trusting the bracket.
        ham = _hamiltonian_peak(ss, rtol, start=grid_value)
        if ham.lower <= grid_value:
            ham = _Bracket(lower=ham.lower, upper=ham.upper, frequency=grid_w)
    ham_value, ham_upper, ham_w = ham.lower, ham.upper, ham.frequency
    value, peak_w = (ham_value, ham_w) if ham_value >= grid_value else (grid_value, grid_w)
    consistent = abs(ham_value - grid_value) <= _CONSISTENCY_RTOL * max(ham_value, grid_value, 1e-300) \
        and value <= ham_upper * (1 + _CONSISTENCY_RTOL)
    if not consistent:
        warnings.warn(f"H-infinity norm estimates disagree: Hamiltonian {ham_value:.10g} (upper {ham_upper:.10g}), "
                      f"grid {grid_value:.10g}", RuntimeWarning, stacklevel=2)
    return NormCertificate(value=value, upper=max(ham_upper, value), peak_frequency=peak_w,
                           grid_value=grid_value, stable=True, consistent=consistent)


def _hamiltonian_peak(ss: control.StateSpace, rtol: float, *, start: float = 0.0) -> _Bracket:
    """Two-step Bruinsma-Steinbuch iteration on the extended (inverse-free) Hamiltonian pencil.

    Returns the largest gain found, a certified upper bound and the gain's frequency. ``start``
    is a gain already known to be attained (e.g. from the grid), used as the
    initial lower bound.
    """
    a, b, c, d = (np.asarray(x, dtype=float) for x in (ss.A, ss.B, ss.C, ss.D))
    n = a.shape[0]
    d_gain = float(np.linalg.norm(d, 2)) if d.size else 0.0
    if n == 0:
        return _Bracket(lower=d_gain, upper=d_gain, frequency=math.inf)
    poles = np.linalg.eigvals(a)
    # the scale of the poles' magnitudes; a realisation with a pole at s = 0 keeps unit scale
    omega0 = geometric_mean_magnitude(poles) if np.all(np.abs(poles) > 0) else 1.0
    a_s, t = scipy.linalg.matrix_balance(a / omega0, permute=False, separate=False)
    scale = np.diag(t)
    b_s = (b / omega0) / scale[:, None]
    c_s = c * scale[None, :]
    scaled = control.ss(a_s, b_s, c_s, d)
    candidates = np.concatenate([[0.0], np.abs(poles) / omega0, np.abs(poles.imag) / omega0])
    gains = _sigma_max(scaled, candidates)
    best = int(np.argmax(gains))
    lower, best_w = float(gains[best]), float(candidates[best])
    if d_gain >= lower:
        lower, best_w = d_gain, math.inf
    if start > lower:
        lower = start
    m, p = b.shape[1], c.shape[0]
    for _ in range(_MAX_ITERATIONS):
        gamma = (1.0 + 2.0 * rtol) * lower
        omegas = _imaginary_eigenvalues(a_s, b_s, c_s, d, gamma, m, p)
        if omegas.size == 0:
            return _Bracket(lower=lower, upper=gamma, frequency=best_w * omega0)
        probes = np.concatenate([omegas, 0.5 * (omegas[:-1] + omegas[1:])])
        probe_gains = _sigma_max(scaled, probes)
        k = int(np.argmax(probe_gains))
        if probe_gains[k] <= lower * (1.0 + rtol):
            # Near-axis eigenvalues whose gains do not exceed the bound: gamma is within
            # the bracket tolerance of the peak.
            return _Bracket(lower=lower, upper=gamma, frequency=best_w * omega0)
        lower, best_w = float(probe_gains[k]), float(probes[k])
    return _Bracket(lower=lower, upper=(1.0 + 2.0 * rtol) * lower, frequency=best_w * omega0)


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
