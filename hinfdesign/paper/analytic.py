r"""The paper's closed-form H-infinity weighted-sensitivity design, Eqs. (18)-(22).

Why Eq. (21) is optimal
-----------------------
Let G(s) = 1/(I_hat s^2) and W be Eq. (20). For any proper controller C that
stabilises the loop:

1. *Internal stability* (interpolation at the plant's poles). G has a double
   pole at s = 0, so S = 1/(1 + C G) must have a double zero there; W has the
   same double pole, so S W is bounded at s = 0 exactly when S has it.
2. *Properness* (interpolation at infinity). G is strictly proper with relative
   degree 2 and C is proper, so L = C G = O(s^-2) and
   S(s) = 1 - L + L^2 - ... = 1 + O(s^-2). In particular S(inf) = 1.
3. Hence ||S W||_inf >= |S(inf) W(inf)| = |W(inf)| = b / omega_a^3 for *every*
   admissible controller: a lower bound independent of C.
4. Eq. (21), S = k s^2 (s/b + 1)/(s/omega_a + 1)^3 with k = b/omega_a^3, gives
   S W = k at every frequency, so it attains the bound and is optimal among all
   S that are admissible. It is stable, has the double zero at 0, and tends to
   1 at infinity; expanding at infinity,
   S = 1 + (b - 3 omega_a)/s + O(s^-2),
   so the O(s^-1) term of condition 2 vanishes iff b = 3 omega_a. That is why
   the paper selects b = 3 omega_a: only then is C = (1 - S)/(G S) proper, and
   gamma* = ||S W||_inf = 3 / omega_a^2 (0.013333 for omega_a = 15 rad/s).
   For b != 3 omega_a Eq. (21) itself is inadmissible, but the bound can
   still be attained when b > 3 omega_a: with delta = b - 3 omega_a > 0 and any
   beta > 0, S' = S (s + beta)/(s + beta + delta) is stable, keeps the double
   zero, and S' = 1 + O(s^-2) (the O(s^-1) terms +delta and -delta cancel),
   while |W S'| = k |j w + beta|/|j w + beta + delta| <= k with the supremum k
   reached only as w -> inf. For b < 3 omega_a the same factor would need
   delta < 0, i.e. |W S'| > k somewhere: the bound is approached, not attained,
   by finite-order designs (:mod:`hinfdesign.synthesis.youla.design` shows the slow convergence).
5. With b = 3 omega_a, S = s^2 (s + 3 omega_a)/(s + omega_a)^3, so
   T = 1 - S = omega_a^2 (3 s + omega_a)/(s + omega_a)^3 and
   C = T/(G S) = I_hat omega_a^2 (3 s + omega_a)/(s + 3 omega_a)
     = I_hat omega_a^2 (3 s/omega_a + 1) / (3 (s/(3 omega_a) + 1)),   Eq. (22),
   a lead controller. Its loop L = omega_a^2 (3 s + omega_a)/(s^2 (s + 3 omega_a))
   satisfies |L(j omega)| = 1 iff (x^2 - 1)(x^4 + 10 x^2 + 1) = 0 with
   x = omega/omega_a, so the crossover is exactly omega_a and the phase margin
   is atan(3) - atan(1/3) = atan(4/3) = 53.13 degrees ("a little more than 50",
   Section 4.2). The closed loop rho s^3/omega_a + 3 rho s^2 + 3 omega_a s + omega_a^2
   (rho = I/I_hat) is Hurwitz for every rho > 0 by Routh (9 rho omega_a > rho omega_a):
   the gain margin is infinite both ways.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from hinfdesign.errors import InfeasibleDesignError
from hinfdesign.paper.plant import PAPER_INERTIA_ESTIMATE, joint_plant
from hinfdesign.validation import require_positive
from hinfdesign.paper.weights import PAPER_B_RATIO, PAPER_OMEGA_A, sensitivity_weight, weight_at_infinity

__all__ = [
    "AnalyticDesign",
    "optimal_sensitivity",
    "lead_controller",
    "lead_phase_margin_deg",
    "analytic_hinf_design",
]

# Relative tolerance for accepting b == 3 omega_a (the design exists only there).
_B_RATIO_TOL = 1e-12


@dataclass(frozen=True)
class AnalyticDesign:
    """The closed-form optimal weighted-sensitivity design of Section 4.2.

    Attributes
    ----------
    omega_a, b, inertia_est : float
        Weight parameters (Eq. 20) and the inertia estimate I_hat.
    gain_k : float
        k = b / omega_a^3 of Eq. (21).
    gamma_star : float
        The optimal level ||S W||_inf = k (= 3/omega_a^2 for b = 3 omega_a).
    plant, weight, sensitivity, complementary, controller : control.TransferFunction
        G, W, S (Eq. 21), T = 1 - S, and C (Eq. 22).
    """

    omega_a: float
    b: float
    inertia_est: float
    gain_k: float
    gamma_star: float
    plant: control.TransferFunction
    weight: control.TransferFunction
    sensitivity: control.TransferFunction
    complementary: control.TransferFunction
    controller: control.TransferFunction

    def __str__(self) -> str:
        num, den = _coefficients(self.controller)
        return (f"Analytic H-infinity design (omega_a = {self.omega_a:g} rad/s, b = {self.b:g} rad/s, "
                f"I_hat = {self.inertia_est:g}): gamma* = {self.gamma_star:.6g}; "
                f"C(s) = ({_poly_str(num)}) / ({_poly_str(den)})")


def optimal_sensitivity(omega_a: float = PAPER_OMEGA_A, b: float | None = None) -> control.TransferFunction:
    """The optimal sensitivity of Eq. (21), S(s) = k s^2 (s/b + 1) / (s/omega_a + 1)^3 with k = b / omega_a^3.

    Parameters
    ----------
    omega_a : float, optional
        The weight's triple zero (rad/s), default 15.
    b : float, optional
        The weight's pole (rad/s), default 3 omega_a.

    Returns
    -------
    control.TransferFunction
        S, for which S W = k is all-pass (module docstring).

    Raises
    ------
    InvalidArgumentError
        If ``omega_a`` or ``b`` is not a finite number > 0.

    References
    ----------
    Boulet and Hayward, Eq. (21).
    """
    omega_a = require_positive("omega_a", omega_a)
    b = PAPER_B_RATIO * omega_a if b is None else require_positive("b", b)
    k = weight_at_infinity(omega_a, b)
    numerator = k * np.array([1.0 / b, 1.0, 0.0, 0.0])
    denominator = np.polynomial.polynomial.polypow([1.0, 1.0 / omega_a], 3)[::-1]
    return control.tf(numerator, denominator)


def lead_controller(omega_a: float = PAPER_OMEGA_A, inertia_est: float = PAPER_INERTIA_ESTIMATE
                    ) -> control.TransferFunction:
    """The lead controller of Eq. (22), C(s) = I_hat omega_a^2 (3 s/omega_a + 1) / (3 (s/(3 omega_a) + 1)).

    Parameters
    ----------
    omega_a : float, optional
        The weight's triple zero (rad/s), default 15.
    inertia_est : float, optional
        I_hat of G(s) = 1/(I_hat s^2), default 0.71.

    Returns
    -------
    control.TransferFunction

    Raises
    ------
    InvalidArgumentError
        If ``omega_a`` or ``inertia_est`` is not a finite number > 0.

    References
    ----------
    Boulet and Hayward, Eq. (22).
    """
    omega_a = require_positive("omega_a", omega_a)
    inertia_est = require_positive("inertia_est", inertia_est)
    gain = inertia_est * omega_a**2 / 3.0
    return control.tf(gain * np.array([3.0 / omega_a, 1.0]), [1.0 / (3.0 * omega_a), 1.0])


def lead_phase_margin_deg() -> float:
    """The phase margin of the Eq. (22) loop at its crossover omega_a: atan(4/3) in degrees (module docstring).

    Returns
    -------
    float
        53.13 degrees, for every omega_a and I_hat.
    """
    return math.degrees(math.atan(3.0) - math.atan(1.0 / 3.0))


def analytic_hinf_design(*, omega_a: float = PAPER_OMEGA_A, b: float | None = None,
                         inertia_est: float = PAPER_INERTIA_ESTIMATE) -> AnalyticDesign:
    """The closed-form optimal design of Section 4.2.

    Parameters
    ----------
    omega_a : float
        Weight corner frequency, rad/s (the paper uses 15).
    b : float, optional
        Weight pole, rad/s; defaults to 3 omega_a, the only value for which a
        proper optimal controller exists in closed form (module docstring, item 4).
    inertia_est : float
        The inertia estimate I_hat used in G(s) = 1/(I_hat s^2).

    Returns
    -------
    AnalyticDesign
        gamma* = |W(inf)| (Eq. 21), the optimal S and T and the lead controller (Eq. 22).

    Raises
    ------
    InvalidArgumentError
        For non-positive or non-finite arguments.
    InfeasibleDesignError
        If ``b`` differs from 3 omega_a: Eq. (21) then needs an improper
        controller; use :func:`hinfdesign.synthesis.youla.design.youla_synthesis` instead.

    References
    ----------
    Boulet and Hayward, Eqs. (20)-(22).
    """
    omega_a = require_positive("omega_a", omega_a)
    b = PAPER_B_RATIO * omega_a if b is None else require_positive("b", b)
    inertia_est = require_positive("inertia_est", inertia_est)
    if abs(b - PAPER_B_RATIO * omega_a) > _B_RATIO_TOL * b:
        raise InfeasibleDesignError(
            f"b={b:g} != 3*omega_a={3 * omega_a:g}: the closed-form optimum of Eq. (21) needs an "
            "improper controller (S = 1 + (b - 3 omega_a)/s + ...); use numerical synthesis (jointdesign synth)")
    sensitivity = optimal_sensitivity(omega_a, b)
    k = weight_at_infinity(omega_a, b)
    complementary = control.tf(omega_a**2 * np.array([3.0, omega_a]),
                               np.polynomial.polynomial.polypow([omega_a, 1.0], 3)[::-1])
    return AnalyticDesign(omega_a=omega_a, b=b, inertia_est=inertia_est, gain_k=k, gamma_star=k,
                          plant=joint_plant(inertia_est), weight=sensitivity_weight(omega_a, b),
                          sensitivity=sensitivity, complementary=complementary,
                          controller=lead_controller(omega_a, inertia_est))


def _coefficients(system: control.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    return np.atleast_1d(np.squeeze(system.num[0][0])), np.atleast_1d(np.squeeze(system.den[0][0]))


def _poly_str(coefficients: np.ndarray) -> str:
    order = len(coefficients) - 1
    terms = []
    for power, c in zip(range(order, -1, -1), coefficients):
        if c == 0:
            continue
        terms.append(f"{c:.6g}" + ("" if power == 0 else " s" if power == 1 else f" s^{power}"))
    return " + ".join(terms) or "0"
