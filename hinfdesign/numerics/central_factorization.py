r"""Doubly coprime factors of a SISO plant around a given stabilising controller (the central controller).

Reference: Zhou, Doyle and Glover, *Robust and Optimal Control* (1996), Sec. 5.4
and Thm 5.6 (the Youla parameterisation is centred at any stabilising
controller with a doubly coprime factorisation built from it); Vidyasagar,
*Control System Synthesis* (1985), Sec. 5.2.

In scaled frequency x = s/omega0 (:mod:`hinfdesign.numerics.coprime`), let the
plant be G = g0 n/d and a stabilising controller C0 = (nk/dk)/g0 (dk monic).
Its closed-loop characteristic polynomial

    chi = d dk + n nk

is Hurwitz, of degree n + k (n = deg d, k = deg dk). Split its roots into a
monic f of degree n and h of degree k, f h = chi; then N = n/f, M = d/f,
X = dk/h, Y = nk/h are stable and proper and X M + Y N = chi/(f h) = 1, so
every stabilising controller is C = (Y + M Q)/(X - N Q) with Q = 0 giving C0
itself. The weighted maps a + b Q of the Youla program are then centred at C0:
where C0 already meets a weight of large gain (|W1(0)| = 1e8 needs S(0) of
order gamma 1e-8), the program's constant part is of the order of gamma
instead of |W1|, and no coefficient has to cancel it to eight digits.

The split gives f the closed-loop roots nearest the roots of the plant's own
factor (:func:`~hinfdesign.numerics.coprime.coprime_factorization`), so that
M stays near its default (1 for a stable plant); when complex pairs make the
degree n unreachable, or the roots are too inaccurate for the identity to hold
to 1e-8, f keeps the default roots and h = chi, X = dk f/chi, Y = nk f/chi,
which satisfies it exactly (at the price of n states that cancel in C0).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.coprime import CoprimeFactorization
from hinfdesign.numerics.polynomials import geometric_mean_magnitude, scale_polynomial, tf_coefficients, trim

__all__ = ["factorization_about"]

# Relative Bezout residual accepted for the factors built from the closed-loop roots.
_BEZOUT_RTOL = 1e-8


def _root_groups(roots: np.ndarray) -> list[tuple[complex, ...]]:
    """Real roots alone and complex roots as conjugate pairs (one group per pair, from its Im > 0 member)."""
    return [(complex(r), complex(r).conjugate()) if r.imag > 0 else (complex(r.real),)
            for r in roots if r.imag >= 0]


def _split(chi_roots: np.ndarray, targets: np.ndarray, degree: int):
    """Root groups of ``chi_roots`` for f (total degree ``degree``, nearest ``targets``), or None."""
    groups = _root_groups(chi_roots)

    def distance(group):
        return min((abs(group[0] - t) / max(abs(t), abs(group[0]), 1e-300) for t in targets), default=0.0)

    chosen, rest, remaining = [], [], degree
    for group in sorted(groups, key=distance):
        if len(group) <= remaining:
            chosen.append(group)
            remaining -= len(group)
        else:
            rest.append(group)
    if remaining:
        return None
    return [r for g in chosen for r in g], [r for g in rest for r in g]


def _monic(roots) -> np.ndarray:
    return np.atleast_1d(np.real(np.poly(np.asarray(roots, dtype=complex)))) if len(roots) else np.array([1.0])


def factorization_about(factorization: CoprimeFactorization, controller) -> CoprimeFactorization:
    """The factorization of the same plant whose base controller (Q = 0) is ``controller`` (module docstring).

    Parameters
    ----------
    factorization : CoprimeFactorization
        The plant's default factors (gives omega0, g0, n, d and the target roots of f).
    controller : control.TransferFunction or control.StateSpace
        A proper SISO controller (physical units) that stabilises the plant: the roots of
        chi (the closed-loop poles, scaled) are all in the open left half-plane.

    Returns
    -------
    CoprimeFactorization
        With ``x``, ``y``, ``h`` (and possibly ``f``) of the central controller;
        ``coprime_pole`` is the geometric mean of the roots of f h (scaled), a representative scale.

    Raises
    ------
    InvalidArgumentError
        If the controller is improper, the closed loop is not stable, or the
        Bezout identity cannot be met to 1e-8 (relative).
    """
    fact = factorization
    omega0 = fact.omega0
    num, den = tf_coefficients(controller)
    num, den = trim(num), trim(den)
    if num.size > den.size:
        raise InvalidArgumentError("warm_start", f"degree {num.size - 1}/{den.size - 1}", "a proper controller")
    num_s, den_s = scale_polynomial(num, omega0), scale_polynomial(den, omega0)
    nk, dk = num_s * fact.gain0 / den_s[0], den_s / den_s[0]
    chi = trim(np.polyadd(np.polymul(dk, fact.d), np.polymul(nk, fact.n)))
    poles = np.roots(chi)
    if chi.size != fact.order + dk.size or not np.all(poles.real < 0):
        raise InvalidArgumentError("warm_start", "a controller whose closed loop has poles "
                                   f"{', '.join(f'{p * omega0:.4g}' for p in poles if p.real >= 0)}",
                                   "a controller that stabilises the plant")
    split = _split(poles, np.roots(fact.f), fact.order)
    candidates = [] if split is None else [(_monic(split[0]), _monic(split[1]), dk, nk)]
    # the exact form: f kept, h = chi (monic), X = dk f/chi, Y = nk f/chi (no roots involved)
    candidates.append((fact.f, chi / chi[0], np.polymul(dk, fact.f) / chi[0], np.polymul(nk, fact.f) / chi[0]))
    for f, h, x, y in candidates:
        target = np.polymul(f, h)
        lhs = np.polyadd(np.polymul(x, fact.d), np.polymul(y, fact.n))
        scale = np.polyadd(np.abs(np.polymul(x, fact.d)), np.abs(np.polymul(y, fact.n)))
        if lhs.size == target.size and np.all(np.abs(lhs - target) <= _BEZOUT_RTOL * np.maximum(scale, np.abs(target))):
            break
    else:
        raise InvalidArgumentError("warm_start", "its closed-loop polynomial",
                                   "a controller for which x d + y n = f h holds to 1e-8 (relative)")
    return dataclasses.replace(fact, f=trim(f), h=trim(h), x=trim(x), y=trim(y),
                               coprime_pole=geometric_mean_magnitude(poles))
