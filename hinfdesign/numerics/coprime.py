r"""Coprime factorisation of a SISO plant over RH-infinity and a stabilising base controller.

Reference: Zhou, Doyle and Glover, *Robust and Optimal Control* (1996), Sec. 5.4
(doubly coprime factorisations, Youla parameterisation); Boyd and Barratt,
*Linear Controller Design* (1991), Ch. 7 (the Q-parameterisation).

All polynomials are held in a scaled frequency x = s / omega0 with the plant
gain normalised by g0 (G(omega0 x) = g0 n(x)/d(x), d monic), because the
paper's data span 1e-2 to 1e4. With n = deg d, a stable monic f of degree n,
a stable monic h of degree n - 1, the factors are N = n/f and M = d/f
(stable, proper, coprime in RH-inf since n and d are coprime) and the base
controller C0 = y/x solves the Bezout (pole-placement) equation

    x d + y n = f h,                deg x = deg y = n - 1,

so X = x/h, Y = y/h satisfy X M + Y N = 1. Every stabilising controller of
G is then (ZDG Thm 5.6, SISO form)

    C = (Y + M Q) / (X - N Q),   Q in RH-inf,

with S = M (X - N Q), T = N (Y + M Q) and C S = M (Y + M Q), all affine in Q.

Choice of f and h. By default f has the plant's own stable poles, the mirror
images -conj(p) of its open right-half-plane poles, and in place of each
imaginary-axis pole j w a pole of the same modulus at damping 1/2
(-|w|/2 +- j |w| sqrt(3)/2; -a for a pole at 0, a the axis pole); h = (x + a)^(n-1).
Then M is all-pass times a factor that is 1 on the plant's stable part: a
stable plant gets M = 1, X = 1, Y = 0 exactly (the internal-model
parameterisation Q = C S), and no coprime pole can come close to a plant
pole, whatever their spread. With ``coprime_pole`` given, f = (x + a)^n and
h = (x + a)^(n-1) instead (the classical pole-placement choice).

The plant may have stable, unstable and imaginary-axis poles: each appears in
d, and only in M's numerator. A weight W whose imaginary-axis poles the plant
shares (W = 1/s^2 against G = 1/(I s^2)) is cancelled exactly against M's
numerator by :meth:`CoprimeFactorization.weight_times_m`, so W M is a stable
proper rational function and nothing is regularised.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError
from hinfdesign.numerics.polynomials import scale_polynomial, tf_coefficients, trim
from hinfdesign.validation import require_positive

__all__ = ["CoprimeFactorization", "coprime_factorization", "rational_response",
           "realize_common_denominator", "split_imaginary_axis_factor"]

# A root counts as on the imaginary axis when |Re| <= this times (1 + |root|), in scaled frequency.
IMAGINARY_AXIS_TOL = 1e-8
# Relative remainder accepted when dividing the plant denominator by a weight's imaginary-axis factor.
_DIVISION_RTOL = 1e-9
# Bezout residual accepted (relative to the coefficients of f h).
_BEZOUT_RTOL = 1e-9
# A plant zero within this relative distance of a plant pole is a common factor.
_CANCELLATION_RTOL = 1e-8



def rational_response(num, den, omega) -> np.ndarray:
    """num(j omega) / den(j omega); omega = inf gives the limit (0 if strictly proper, inf if improper).

    Parameters
    ----------
    num, den : array_like
        Coefficients, highest power first.
    omega : array_like
        Frequencies (rad/s, or scaled units matching the coefficients); inf allowed.

    Returns
    -------
    numpy.ndarray
        Complex values, flattened to one dimension.
    """
    num, den = trim(num), trim(den)
    omega = np.asarray(omega, dtype=float).ravel()
    out = np.empty(omega.size, dtype=complex)
    finite = np.isfinite(omega)
    s = 1j * omega[finite]
    out[finite] = np.polyval(num, s) / np.polyval(den, s)
    if num.size > den.size:
        out[~finite] = np.inf
    else:
        out[~finite] = num[0] / den[0] if num.size == den.size else 0.0
    return out


def realize_common_denominator(numerators, den) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Controllable canonical realisation (A, B, C, D) of the column [num_i / den].

    Parameters
    ----------
    numerators : sequence of array_like
        The numerators num_i, each of degree <= deg den.
    den : array_like
        The common denominator, monic.

    Returns
    -------
    a, b, c, d : numpy.ndarray
        A (n, n) companion matrix, B (n, 1), C (len(numerators), n), D (len(numerators), 1).
    """
    den = trim(den)
    den = den / den[0]
    n = den.size - 1
    rows_c, rows_d = [], []
    for num in numerators:
        num = trim(num)
        if num.size > den.size:
            raise InvalidArgumentError("numerator", num.tolist(), "a polynomial of degree <= the denominator's")
        padded = np.concatenate([np.zeros(den.size - num.size), num])
        d = padded[0]
        remainder = padded[1:] - d * den[1:]
        rows_c.append(remainder[::-1])
        rows_d.append(d)
    a = np.zeros((n, n))
    if n:
        a[:-1, 1:] = np.eye(n - 1)
        a[-1, :] = -den[1:][::-1]
    b = np.zeros((n, 1))
    if n:
        b[-1, 0] = 1.0
    return a, b, np.array(rows_c).reshape(len(rows_c), n), np.array(rows_d).reshape(len(rows_d), 1)


def split_imaginary_axis_factor(den) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split den = axis * rest, where ``axis`` (monic) collects the imaginary-axis roots.

    Exact factors s^k are taken from trailing zero coefficients; other
    imaginary-axis roots (+-j w pairs) are found by root finding. Open
    right-half-plane roots stay in ``rest``.

    Parameters
    ----------
    den : array_like
        Coefficients, highest power first.

    Returns
    -------
    axis : numpy.ndarray
        The monic factor whose roots are on the imaginary axis.
    rest : numpy.ndarray
        den / axis.
    roots : numpy.ndarray
        The roots of ``axis``.
    """
    den = trim(den)
    k = 0
    while den.size > 1 and den[-1] == 0.0:
        den, k = den[:-1], k + 1
    roots = np.roots(den) if den.size > 1 else np.zeros(0, dtype=complex)
    on_axis = np.abs(roots.real) <= IMAGINARY_AXIS_TOL * (1.0 + np.abs(roots))
    axis_roots = roots[on_axis]
    axis_other = np.real(np.poly(1j * axis_roots.imag)) if axis_roots.size else np.array([1.0])
    if axis_roots.size:
        rest, remainder = np.polydiv(den, axis_other)
    else:
        rest = den.copy()
    axis = np.polymul(axis_other, np.concatenate([[1.0], np.zeros(k)]))
    all_roots = np.concatenate([np.zeros(k, dtype=complex), 1j * axis_roots.imag])
    return axis, trim(rest), all_roots


@dataclass(frozen=True)
class CoprimeFactorization:
    """Scaled coprime factors N = n/f, M = d/f and Bezout pair X = x/h, Y = y/h (module docstring).

    Attributes
    ----------
    omega0, gain0 : float
        Frequency and gain scales: G(omega0 x) = gain0 n(x)/d(x).
    n, d : ndarray
        Scaled plant numerator and monic denominator (highest power first).
    f, h, x, y : ndarray
        Polynomials of the factors and of the base controller C0 = y/x (scaled units).
    coprime_pole : float
        a, the (scaled) root -a of f and h; closed-loop poles of the base controller.
    """

    omega0: float
    gain0: float
    n: np.ndarray
    d: np.ndarray
    f: np.ndarray
    h: np.ndarray
    x: np.ndarray
    y: np.ndarray
    coprime_pole: float

    @property
    def order(self) -> int:
        return self.d.size - 1

    def responses(self, omega) -> dict[str, np.ndarray]:
        """N, M, X, Y at j omega (module docstring, the Bezout identity X M + Y N = 1).

        Parameters
        ----------
        omega : array_like
            Scaled frequencies x = omega / omega0; inf allowed.

        Returns
        -------
        dict of str to numpy.ndarray
            ``{"N": ..., "M": ..., "X": ..., "Y": ...}``, complex.
        """
        return {"N": rational_response(self.n, self.f, omega), "M": rational_response(self.d, self.f, omega),
                "X": rational_response(self.x, self.h, omega), "Y": rational_response(self.y, self.h, omega)}

    def weight_times_m(self, weight_num, weight_den, *, name: str = "weight") -> tuple[np.ndarray, np.ndarray]:
        """(num, den) of W M, W's imaginary-axis poles cancelled exactly against M's numerator.

        Parameters
        ----------
        weight_num, weight_den : array_like
            W in scaled frequency, highest power first.
        name : str, optional
            The weight's name in error messages.

        Returns
        -------
        num, den : numpy.ndarray
            W M with the shared imaginary-axis factor removed.

        Raises
        ------
        InvalidArgumentError
            If W is improper, has open right-half-plane poles, or has imaginary-axis
            poles that the plant does not share.
        """
        wn, wd = trim(weight_num), trim(weight_den)
        _check_weight(wn, wd, name)
        axis, rest, axis_roots = split_imaginary_axis_factor(wd)
        d_rest, remainder = np.polydiv(self.d, axis)
        if np.max(np.abs(remainder), initial=0.0) > _DIVISION_RTOL * np.max(np.abs(self.d)):
            where = ", ".join(f"{r.imag * self.omega0:+.6g}j" for r in axis_roots)
            raise InvalidArgumentError(
                name, f"poles at {where} rad/s",
                "a weight whose imaginary-axis poles are poles of the plant (they cancel against the "
                "stabilising closed loop's zeros); move them into the left half-plane or drop them")
        return trim(np.polymul(wn, trim(d_rest))), trim(np.polymul(rest, self.f))

    def weight_times_n(self, weight_num, weight_den, *, name: str = "weight") -> tuple[np.ndarray, np.ndarray]:
        """(num, den) of W N; W must be proper with no poles on the imaginary axis or in the right half-plane.

        Parameters
        ----------
        weight_num, weight_den : array_like
            W in scaled frequency, highest power first.
        name : str, optional
            The weight's name in error messages.

        Returns
        -------
        num, den : numpy.ndarray
            The product's coefficients.

        Raises
        ------
        InvalidArgumentError
            If W is improper or has poles on the imaginary axis or in the right half-plane.
        """
        wn, wd = trim(weight_num), trim(weight_den)
        _check_weight(wn, wd, name)
        axis, _, axis_roots = split_imaginary_axis_factor(wd)
        if axis.size > 1:
            where = ", ".join(f"{r.imag * self.omega0:+.6g}j" for r in axis_roots)
            raise InvalidArgumentError(name, f"poles at {where} rad/s",
                                       "a weight on T with no imaginary-axis poles (T need not vanish there)")
        return trim(np.polymul(wn, self.n)), trim(np.polymul(wd, self.f))

    def to_dict(self) -> dict:
        """The factorisation's polynomials and scales as JSON-ready lists and floats.

        Returns
        -------
        dict
        """
        return {"omega0": self.omega0, "gain0": self.gain0, "coprime_pole": self.coprime_pole * self.omega0,
                "base_controller_num": self.y, "base_controller_den": self.x}


def _check_weight(wn: np.ndarray, wd: np.ndarray, name: str) -> None:
    if wn.size > wd.size:
        raise InvalidArgumentError(name, f"degree {wn.size - 1}/{wd.size - 1}",
                                   "a proper weight (numerator degree <= denominator degree); add high-frequency "
                                   "poles, e.g. multiply by 1/(s/(10 omega)+1)")
    roots = np.roots(trim(np.trim_zeros(wd, "b"))) if trim(np.trim_zeros(wd, "b")).size > 1 else np.zeros(0)
    unstable = roots[roots.real > IMAGINARY_AXIS_TOL * (1.0 + np.abs(roots))]
    if unstable.size:
        raise InvalidArgumentError(name, f"poles at {', '.join(f'{r:.4g}' for r in unstable)} (scaled)",
                                   "a weight with no open right-half-plane poles")


def coprime_factorization(plant, *, omega0: float = 1.0, coprime_pole: float | None = None,
                          axis_pole: float | None = None) -> CoprimeFactorization:
    """Factor a SISO plant G = N/M over RH-infinity and solve the Bezout equation (module docstring).

    Parameters
    ----------
    plant : control.TransferFunction or control.StateSpace
        A proper SISO plant; its numerator and denominator must be coprime.
    omega0 : float
        Frequency scale: everything is stored in x = s/omega0.
    coprime_pole : float, optional
        If given, the single root -a (rad/s) of f = (x + a)^n and h = (x + a)^(n-1), hence the
        closed-loop poles of the base controller. By default f is built from the plant's poles
        (module docstring).
    axis_pole : float, optional
        a (rad/s) of the default choice: the pole that replaces a plant pole at s = 0 in f and the
        root of h; defaults to omega0.

    Returns
    -------
    CoprimeFactorization
        N, M and the Bezout solution X, Y, in scaled frequency.

    Raises
    ------
    InvalidArgumentError
        For an improper plant or a non-positive pole.
    InfeasibleDesignError
        If the plant has an unstable pole-zero cancellation (the Bezout equation has no solution).

    References
    ----------
    Zhou, Doyle and Glover, *Robust and Optimal Control*, 1996, Sec. 5.4 and Thm 5.6
    (coprime factorisation over RH-infinity, the Bezout identity, the Youla parameterisation).
    """
    omega0 = require_positive("omega0", omega0)
    num, den = tf_coefficients(plant)
    if num.size > den.size:
        raise InvalidArgumentError("plant", f"degree {num.size - 1}/{den.size - 1}", "a proper plant")
    if not np.any(num):
        raise InvalidArgumentError("plant", "0", "a nonzero plant")
    num_s, den_s = scale_polynomial(num, omega0), scale_polynomial(den, omega0)
    lead = den_s[0]
    num_s, den_s = num_s / lead, den_s / lead
    gain0 = float(np.max(np.abs(num_s)))
    num_s = num_s / gain0
    order = den_s.size - 1
    if order == 0:
        raise InvalidArgumentError("plant", "a static gain", "a dynamic plant (order >= 1)")
    if coprime_pole is not None:
        a = require_positive("coprime_pole", coprime_pole) / omega0
        f = np.atleast_1d(np.poly(np.full(order, -a)))
    else:
        a = 1.0 if axis_pole is None else require_positive("axis_pole", axis_pole) / omega0
        f = _stabilised_denominator(den_s, a)
    h = np.atleast_1d(np.poly(np.full(order - 1, -a)))
    target = np.polymul(f, h)
    if coprime_pole is None and f.size == den_s.size and np.array_equal(f, den_s):
        x, y = h.copy(), np.zeros(1)  # stable plant: M = 1, X = 1, Y = 0 exactly
    else:
        _check_cancellation(num_s, den_s)
        x, y = _solve_bezout(den_s, num_s, target)
    return CoprimeFactorization(omega0=omega0, gain0=gain0, n=trim(num_s), d=den_s, f=f, h=h, x=x, y=y,
                                coprime_pole=a)


def _stabilised_denominator(d: np.ndarray, a: float) -> np.ndarray:
    """Monic f with d's stable roots, its unstable roots mirrored and its axis roots moved to damping 1/2."""
    axis, rest, axis_roots = split_imaginary_axis_factor(d)
    rest_roots = np.roots(rest) if rest.size > 1 else np.zeros(0, dtype=complex)
    if np.all(rest_roots.real < 0):
        stable_part = rest / rest[0]  # keep the plant's own coefficients exactly (f = d for a stable plant)
    else:
        stable_part = np.real(np.poly(np.where(rest_roots.real < 0, rest_roots, -rest_roots.conj())))
    moved = [complex(-a) if abs(r) == 0.0 else abs(r) * complex(-0.5, np.sign(r.imag) * np.sqrt(3.0) / 2.0)
             for r in axis_roots]
    axis_part = np.real(np.poly(moved)) if moved else np.array([1.0])
    return np.polymul(stable_part, axis_part)


def _check_cancellation(n: np.ndarray, d: np.ndarray) -> None:
    """Raise if a root of n coincides with a root of d relative to its own modulus (a real common factor)."""
    n = trim(n)
    finite_part = np.trim_zeros(n, "b")
    zeros = np.concatenate([np.roots(finite_part) if finite_part.size > 1 else np.zeros(0),
                            np.zeros(n.size - finite_part.size)])
    poles = np.roots(d)
    for z in zeros:
        for p in poles:
            if abs(z - p) <= _CANCELLATION_RTOL * max(abs(p), abs(z), 1e-300) or (z == 0 and p == 0):
                raise InfeasibleDesignError(
                    f"the plant's numerator and denominator share a root (s = {complex(p):.6g} omega0) "
                    "(a pole-zero cancellation): no controller stabilises it if it is unstable; "
                    "cancel the common factor")


def _solve_bezout(d: np.ndarray, n: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve x d + y n = target with deg x, deg y <= deg d - 1 (Sylvester matrix, backward-stable check)."""
    order = d.size - 1
    size = 2 * order
    n_pad = np.concatenate([np.zeros(d.size - n.size), n])
    sylvester = np.zeros((size, size))
    for j in range(order):  # coefficient of x^(order-1-j) in x(s), times d
        sylvester[j:j + d.size, j] = d
        sylvester[j:j + n_pad.size, order + j] = n_pad
    rhs = np.concatenate([np.zeros(size - target.size), target])
    sylvester = sylvester[-size:]
    rows = np.max(np.abs(sylvester), axis=1)
    rows = np.where(rows > 0, rows, 1.0)
    solution, *_ = np.linalg.lstsq(sylvester / rows[:, None], rhs / rows, rcond=None)
    x, y = solution[:order], solution[order:]
    residual = sylvester @ solution - rhs
    scale = np.abs(sylvester) @ np.abs(solution) + np.abs(rhs)
    if not np.all(np.abs(residual) <= _BEZOUT_RTOL * np.max(scale)) or not np.any(x):
        raise InfeasibleDesignError("the Bezout equation x d + y n = f h has no accurate solution: the plant's "
                                    "numerator and denominator nearly share a root (a pole-zero cancellation)")
    return trim(x), trim(y)
