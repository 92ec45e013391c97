"""Sensitivity weights, paper Eq. (20): W(s) = (s/omega_a + 1)^3 / (s^2 (s/b + 1)).

W has the plant's double pole at s = 0 (so that S W stays bounded only if S
has the double zero that internal stability forces, Section 4.2), three zeros
at -omega_a (which become closed-loop poles) and a pole at -b. Its value at
infinity, |W(inf)| = b / omega_a^3, is a lower bound on ||S W||_inf for any
proper controller (see :mod:`hinfdesign.paper.analytic`).
"""

from __future__ import annotations

import control
import numpy as np

from hinfdesign.validation import require_in_range

__all__ = ["PAPER_OMEGA_A", "PAPER_B_RATIO", "OMEGA_A_RANGE", "B_RANGE", "sensitivity_weight",
           "weight_at_infinity", "high_frequency_gain"]

#: omega_a = 15 rad/s, Section 4.2.
PAPER_OMEGA_A = 15.0
#: b = 3 omega_a, Section 4.2.
PAPER_B_RATIO = 3.0
#: Corners (rad/s) for which Eq. (20)'s design problem stays solvable in double precision: the Youla
#: synthesis certifies the closed form from omega_a = 1e-6 to 1e5 (Clarabel fails at 1e6), and b from
#: 1e-9 to 1e8 (b / omega_a from 1e-6 to 1e6 at omega_a = 15).
OMEGA_A_RANGE = (1e-6, 1e5)
B_RANGE = (1e-9, 1e8)


def sensitivity_weight(omega_a: float = PAPER_OMEGA_A, b: float | None = None) -> control.TransferFunction:
    """W(s) of Eq. (20), with ``b`` defaulting to the paper's 3 omega_a.

    Parameters
    ----------
    omega_a : float, optional
        The triple zero (rad/s), default 15.
    b : float, optional
        The pole (rad/s), default 3 omega_a.

    Returns
    -------
    control.TransferFunction
        (s/omega_a + 1)^3 / (s^2 (s/b + 1)).

    Raises
    ------
    InvalidArgumentError
        If ``omega_a`` or ``b`` is outside :data:`OMEGA_A_RANGE` or :data:`B_RANGE`.

    References
    ----------
    Boulet and Hayward, Eq. (20).
    """
    omega_a, b = _corners(omega_a, b)
    numerator = np.polynomial.polynomial.polypow([1.0, 1.0 / omega_a], 3)[::-1]
    denominator = np.array([1.0 / b, 1.0, 0.0, 0.0])
    return control.tf(numerator, denominator)


def weight_at_infinity(omega_a: float = PAPER_OMEGA_A, b: float | None = None) -> float:
    """|W(inf)| = b / omega_a^3 of Eq. (20), the lower bound gamma* on ||S W||_inf (Eq. 21).

    The bound holds for every proper controller; the lead controller of Eq. (22)
    attains it when b = 3 omega_a (:mod:`hinfdesign.paper.analytic`).

    Parameters
    ----------
    omega_a : float, optional
        The weight's triple zero (rad/s), default 15.
    b : float, optional
        The weight's pole (rad/s), default 3 omega_a.

    Returns
    -------
    float
        b / omega_a^3 (3 / omega_a^2 = 0.013333 for the paper's values).

    Raises
    ------
    InvalidArgumentError
        If ``omega_a`` or ``b`` is outside :data:`OMEGA_A_RANGE` or :data:`B_RANGE`.

    References
    ----------
    Boulet and Hayward, Eqs. (20)-(21).
    """
    omega_a, b = _corners(omega_a, b)
    return b / omega_a**3


def high_frequency_gain(weight) -> float:
    """|W(inf)| of any proper SISO weight: the ratio of the leading coefficients (0 if strictly proper).

    The same lower bound on ||S W||_inf as :func:`weight_at_infinity` for a weight
    that is not Eq. (20)'s (S(inf) = 1 for every proper controller on a strictly
    proper plant).

    Parameters
    ----------
    weight : control.TransferFunction or control.StateSpace
        A proper SISO weight W(s).

    Returns
    -------
    float
        |lim_{s -> inf} W(s)|.

    Raises
    ------
    InvalidArgumentError
        If ``weight`` is not SISO or is improper.
    """
    from hinfdesign.errors import InvalidArgumentError
    from hinfdesign.numerics.polynomials import tf_coefficients

    num, den = tf_coefficients(weight)
    if num.size > den.size:
        raise InvalidArgumentError("weight", "improper", "a proper weight W(s)")
    return abs(num[0] / den[0]) if num.size == den.size else 0.0


def _corners(omega_a, b) -> tuple[float, float]:
    omega_a = require_in_range("omega_a", omega_a, *OMEGA_A_RANGE)
    b = PAPER_B_RATIO * omega_a if b is None else b
    return omega_a, require_in_range("b", b, *B_RANGE)
