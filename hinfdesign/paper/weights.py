"""Sensitivity weights, paper Eq. (20): W(s) = (s/omega_a + 1)^3 / (s^2 (s/b + 1)).

W has the plant's double pole at s = 0 (so that S W stays bounded only if S
has the double zero that internal stability forces, Section 4.2), three zeros
at -omega_a (which become closed-loop poles) and a pole at -b. Its value at
infinity, |W(inf)| = b / omega_a^3, is a lower bound on ||S W||_inf for any
proper controller (see :mod:`hinfdesign.analytic`).
"""

from __future__ import annotations

import control
import numpy as np

from hinfdesign.validation import require_in_range

__all__ = ["PAPER_OMEGA_A", "PAPER_B_RATIO", "OMEGA_A_RANGE", "B_RANGE", "sensitivity_weight", "weight_at_infinity"]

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
    """Return W(s) of Eq. (20), with ``b`` defaulting to the paper's 3 omega_a.

    Raises
    ------
    InvalidArgumentError
        If ``omega_a`` or ``b`` is outside :data:`OMEGA_A_RANGE` or :data:`B_RANGE`.
    """
    omega_a, b = _corners(omega_a, b)
    numerator = np.polynomial.polynomial.polypow([1.0, 1.0 / omega_a], 3)[::-1]
    denominator = np.array([1.0 / b, 1.0, 0.0, 0.0])
    return control.tf(numerator, denominator)


def weight_at_infinity(omega_a: float = PAPER_OMEGA_A, b: float | None = None) -> float:
    """Return |W(inf)| = b / omega_a^3, the leading-coefficient ratio of Eq. (20)."""
    omega_a, b = _corners(omega_a, b)
    return b / omega_a**3


def _corners(omega_a, b) -> tuple[float, float]:
    omega_a = require_in_range("omega_a", omega_a, *OMEGA_A_RANGE)
    b = PAPER_B_RATIO * omega_a if b is None else b
    return omega_a, require_in_range("b", b, *B_RANGE)
