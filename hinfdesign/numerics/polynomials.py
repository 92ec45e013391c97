"""Polynomial helpers for exact SISO loop analysis (coefficients highest power first).

Roots are always found on a frequency-scaled copy (s = omega0 x), because the
paper's loops mix coefficients from 1e-2 to 1e4. This module is the one home of
the frequency scale (:func:`frequency_scale`, :func:`geometric_mean_magnitude`)
and of polynomial scaling (:func:`scale_polynomial`, :func:`scaled`).
"""

from __future__ import annotations

import control
import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_continuous_time

__all__ = [
    "tf_coefficients",
    "trim",
    "strip_common_origin_roots",
    "frequency_scale",
    "geometric_mean_magnitude",
    "scale_polynomial",
    "scaled",
    "real_imag_parts",
    "nonnegative_real_roots",
    "is_hurwitz",
]

# Roots whose imaginary part is below this (relative) count as real.
_REAL_ROOT_TOL = 1e-7


def tf_coefficients(system) -> tuple[np.ndarray, np.ndarray]:
    """The (num, den) coefficients of a SISO system, highest power first, leading zeros removed.

    Parameters
    ----------
    system : control.TransferFunction or control.StateSpace
        A SISO system (a state-space system is converted first).

    Returns
    -------
    num, den : numpy.ndarray
        Numerator and denominator coefficients.

    Raises
    ------
    InvalidArgumentError
        If ``system`` is not a continuous-time python-control LTI system or is not 1x1.
    """
    if isinstance(system, control.StateSpace):
        system = control.tf(system)
    if not isinstance(system, control.TransferFunction):
        raise InvalidArgumentError("system", type(system).__name__, "a control.TransferFunction or StateSpace")
    require_continuous_time("system", system)
    if system.ninputs != 1 or system.noutputs != 1:
        raise InvalidArgumentError("system", f"{system.noutputs}x{system.ninputs}", "a SISO system (1x1)")
    return trim(np.atleast_1d(np.squeeze(system.num[0][0]))), trim(np.atleast_1d(np.squeeze(system.den[0][0])))


def trim(poly) -> np.ndarray:
    """Drop exactly-zero leading coefficients (keep at least one).

    Parameters
    ----------
    poly : array_like
        Coefficients, highest power first.

    Returns
    -------
    numpy.ndarray
        The coefficients from the first nonzero one on; ``[0.]`` for the zero polynomial.
    """
    poly = np.atleast_1d(np.asarray(poly, dtype=float))
    nonzero = np.flatnonzero(poly)
    return poly[nonzero[0]:] if nonzero.size else np.zeros(1)


def strip_common_origin_roots(num, den) -> tuple[np.ndarray, np.ndarray]:
    """Cancel the factors s that num and den share exactly (trailing zero coefficients).

    This is exact: a weight's integrators (1/s^2) meet the sensitivity's double
    zero at s = 0 as exact zeros in the coefficient arrays, so no tolerance is needed.

    Parameters
    ----------
    num, den : array_like
        Numerator and denominator coefficients, highest power first.

    Returns
    -------
    num, den : numpy.ndarray
        The coefficients with their common factors s^k removed.
    """
    num, den = trim(num), trim(den)
    while num.size > 1 and den.size > 1 and num[-1] == 0.0 and den[-1] == 0.0:
        num, den = num[:-1], den[:-1]
    return num, den


def frequency_scale(*polys, each: str = "polynomial") -> float:
    """A frequency omega0 that balances the coefficients: a geometric mean of nonzero root magnitudes.

    Both weightings average the magnitudes of the nonzero roots on a log scale;
    they differ in what counts once:

    - ``each="polynomial"``: every polynomial's own geometric mean
      ``|c_lo / c_hi|^(1 / (lo - hi))`` (Vieta: the product of its nonzero roots' magnitudes
      is the ratio of its last and first nonzero coefficients), averaged over the
      polynomials. No roots are computed, so it is the scale used *before* root finding
      (exact loop analysis, :mod:`hinfdesign.analysis`).
    - ``each="root"``: the geometric mean over all nonzero roots of all the polynomials,
      found by ``numpy.roots`` (so a high-degree weight counts more than a low-degree
      one); the scale of the synthesis problems (:mod:`hinfdesign.synthesis.problem`) and
      of the robust envelope (:mod:`hinfdesign.robust.envelope`).

    The two agree for a single polynomial (up to round-off); the recorded designs
    use each where stated, so neither replaces the other.

    Parameters
    ----------
    *polys : array_like
        Polynomial coefficients, highest power first.
    each : {"polynomial", "root"}, optional
        The weighting (above).

    Returns
    -------
    float
        omega0 > 0; 1.0 if no polynomial has a nonzero root.
    """
    if each == "root":
        roots = [np.abs(np.roots(trim(p))) for p in polys if trim(p).size > 1]
        return geometric_mean_magnitude(np.concatenate(roots)) if roots else 1.0
    if each != "polynomial":
        raise InvalidArgumentError("each", each, "'polynomial' or 'root'")
    logs = []
    for poly in polys:
        poly = trim(poly)
        nz = np.flatnonzero(poly)
        if nz.size >= 2:
            hi, lo = nz[0], nz[-1]
            degree_span = lo - hi
            logs.append((np.log(abs(poly[lo])) - np.log(abs(poly[hi]))) / degree_span)
    return float(np.exp(np.mean(logs))) if logs else 1.0


def geometric_mean_magnitude(values) -> float:
    """The geometric mean of the nonzero, finite magnitudes ``|values|`` (1.0 if there are none).

    Parameters
    ----------
    values : array_like
        Real or complex numbers (roots, eigenvalues).

    Returns
    -------
    float
        ``exp(mean(log |v|))`` over the nonzero finite ``v``.
    """
    mags = np.abs(np.asarray(values).ravel())
    mags = mags[(mags > 0) & np.isfinite(mags)]
    return float(np.exp(np.mean(np.log(mags)))) if mags.size else 1.0


def scale_polynomial(poly, omega0: float) -> np.ndarray:
    """Coefficients of p(omega0 x) in x (highest power first), unnormalised.

    Parameters
    ----------
    poly : array_like
        Coefficients of p(s), highest power first.
    omega0 : float
        The frequency scale, s = omega0 x.

    Returns
    -------
    numpy.ndarray
        ``c_k omega0^k`` for the coefficient ``c_k`` of s^k.
    """
    poly = trim(poly)
    powers = np.arange(poly.size - 1, -1, -1, dtype=float)
    return poly * omega0 ** powers


def scaled(poly, omega0: float) -> np.ndarray:
    """:func:`scale_polynomial` (same parameters) divided by its largest magnitude.

    Returns
    -------
    numpy.ndarray
        Coefficients of p(omega0 x) in x with unit max-abs coefficient.
    """
    out = scale_polynomial(poly, omega0)
    return out / np.max(np.abs(out))


def real_imag_parts(poly) -> tuple[np.ndarray, np.ndarray]:
    """Real polynomials (R, I) in omega with p(j omega) = R(omega) + j I(omega).

    Parameters
    ----------
    poly : array_like
        Real coefficients of p(s), highest power first.

    Returns
    -------
    real, imag : numpy.ndarray
        Coefficients of R and I in omega, highest power first (the coefficient of s^k
        goes to R or I with the sign of the real or imaginary part of j^k).
    """
    poly = trim(poly)
    degree = poly.size - 1
    real = np.zeros(poly.size)
    imag = np.zeros(poly.size)
    for index, c in enumerate(poly):
        k = degree - index
        unit = (1j) ** k
        real[index] = c * unit.real
        imag[index] = c * unit.imag
    return trim(real), trim(imag)


def nonnegative_real_roots(poly) -> np.ndarray:
    """The real roots >= 0 of a real polynomial, sorted, 0 included when it is a root.

    A root counts as real when its imaginary part is at most 1e-7 (1 + |root|).

    Parameters
    ----------
    poly : array_like
        Real coefficients, highest power first.

    Returns
    -------
    numpy.ndarray
        The distinct nonnegative real roots (empty for a constant).
    """
    poly = trim(poly)
    if poly.size <= 1:
        return np.zeros(0)
    roots = np.roots(poly)
    real = roots[np.abs(roots.imag) <= _REAL_ROOT_TOL * (1.0 + np.abs(roots))].real
    real = np.where(np.abs(real) <= _REAL_ROOT_TOL, 0.0, real)
    return np.unique(real[real >= 0.0])


def is_hurwitz(poly) -> bool:
    """Whether every root of ``poly`` lies in the open left half-plane.

    The roots are found on the frequency-scaled copy :func:`scaled` (module docstring).

    Parameters
    ----------
    poly : array_like
        Real coefficients, highest power first.

    Returns
    -------
    bool
        True for a nonzero constant; False if s = 0 is a root.
    """
    poly = trim(poly)
    if poly.size <= 1:
        return bool(poly[0] != 0)
    if poly[-1] == 0.0:
        return False
    return bool(np.all(np.roots(scaled(poly, frequency_scale(poly))).real < 0.0))
