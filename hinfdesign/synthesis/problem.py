r"""The weighted (mixed-sensitivity) H-infinity problem: minimise ||[W1 S; W2 C S; W3 T]||_inf.

Reference: Skogestad and Postlethwaite, *Multivariable Feedback Control*
(2005), Sec. 3.8 and 9.3 (the S/KS/T stack); Zhou, Doyle and Glover (1996),
Sec. 17.1 (weights with imaginary-axis poles). For a SISO loop with
S = 1/(1 + G C), C S maps an output disturbance to the control (torque) and
T = 1 - S to the output, so

- W1 on S is the performance weight (Eq. 20 of the paper),
- W2 on C S penalises control effort (the 510 N actuators; with a high-pass
  W2 it keeps the torque bandwidth below the actuators' 50-100 Hz force loops),
- W3 on T is a robustness / roll-off weight (unmodelled actuator dynamics).

The stacked map is a column, so its H-infinity norm is
sup_w sqrt(|W1 S|^2 + |W2 C S|^2 + |W3 T|^2). A problem holds the plant and
weights in physical units and a frequency scale omega0 (the log-centre of the
plant's and weights' pole and zero moduli and of the weights' unit crossovers,
:func:`problem_scale`), which every solver uses to scale. What follows from the
problem alone (its coprime factorisation, scaled weights and interpolation
lower bound) is computed once per problem object, on first use, and kept on it.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import control
import numpy as np

from hinfdesign.numerics.coprime import CoprimeFactorization, coprime_factorization, rational_response
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.plant import PAPER_INERTIA_ESTIMATE, joint_plant
from hinfdesign.numerics.polynomials import frequency_scale, scale_polynomial, tf_coefficients, trim
from hinfdesign.validation import MAX_SYSTEM_ORDER, require_continuous_time, require_order, require_positive
from hinfdesign.paper.weights import PAPER_OMEGA_A, sensitivity_weight

__all__ = ["MixedSensitivityProblem", "PaperParameters", "mixed_sensitivity_problem", "paper_problem", "OBJECTIVES",
           "stacked_response", "stacked_gain_extended"]

#: Names of the three weighted closed-loop maps, in stacking order.
OBJECTIVES = ("w1_s", "w2_cs", "w3_t")


@dataclass(frozen=True)
class PaperParameters:
    """Parameters of the paper's problem, Eqs. 19-20: weight corner, weight pole and inertia estimate."""

    omega_a: float
    b: float
    inertia_est: float


@dataclass(frozen=True, repr=False)
class MixedSensitivityProblem:
    """A SISO mixed-sensitivity problem in physical units (weights may be ``None``).

    Attributes
    ----------
    plant : control.TransferFunction
        G(s), proper.
    w1, w2, w3 : control.TransferFunction or None
        Weights on S, C S and T.
    omega0 : float
        Frequency scale (rad/s) used to scale every computation.
    label : str
        Short description for reports.
    """

    plant: control.TransferFunction
    w1: control.TransferFunction | None
    w2: control.TransferFunction | None
    w3: control.TransferFunction | None
    omega0: float
    label: str = ""
    #: The Eq. 20 parameters when the problem is the paper's (W1 = W(s) alone), else None; lets
    #: :func:`hinfdesign.synthesize` offer the closed form (Eqs. 21-22) as a method.
    paper: "PaperParameters | None" = None
    #: The closed-loop bandwidth the weights ask for (rad/s, :func:`problem_scale`): the coprime
    #: factors' replacement for a plant pole at s = 0 (:func:`~hinfdesign.numerics.coprime.coprime_factorization`).
    bandwidth: float | None = None

    def weights(self) -> dict[str, control.TransferFunction]:
        """The weights that are present, keyed by objective name."""
        return {name: w for name, w in zip(OBJECTIVES, (self.w1, self.w2, self.w3)) if w is not None}

    def factorization(self, *, coprime_pole: float | None = None) -> CoprimeFactorization:
        """Coprime factors of the plant in this problem's frequency scale (the default one computed once)."""
        if coprime_pole is None:
            return self.default_factorization
        return coprime_factorization(self.plant, omega0=self.omega0, coprime_pole=coprime_pole,
                                     axis_pole=self.bandwidth)

    @functools.cached_property
    def default_factorization(self) -> CoprimeFactorization:
        """The coprime factors with the default pole choice (:func:`~hinfdesign.numerics.coprime.coprime_factorization`).
        """
        return coprime_factorization(self.plant, omega0=self.omega0, axis_pole=self.bandwidth)

    @functools.cached_property
    def _monic_scaled_weights(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        out = {}
        for name, weight in self.weights().items():
            num, den = tf_coefficients(weight)
            num, den = scale_polynomial(num, self.omega0), scale_polynomial(den, self.omega0)
            out[name] = (num / den[0], den / den[0])
        return out

    def scaled_weights(self, factorization: CoprimeFactorization) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Weights as (num, den) in x = s/omega0, den monic; W2 absorbs 1/gain0 because C = C_scaled/gain0."""
        out = dict(self._monic_scaled_weights)
        if "w2_cs" in out:
            num, den = out["w2_cs"]
            out["w2_cs"] = (num / factorization.gain0, den)
        return out

    @functools.cached_property
    def interpolation_bound(self):
        """:func:`hinfdesign.synthesis.bounds.lower_bound` of this problem (a ``LowerBound``)."""
        from hinfdesign.synthesis.bounds import lower_bound
        return lower_bound(self)

    def lower_bound(self) -> tuple[float, str]:
        """(value, source) of :attr:`interpolation_bound`."""
        return self.interpolation_bound.value, self.interpolation_bound.source

    def to_dict(self) -> dict:
        out = {"label": self.label, "omega0": self.omega0}
        for name, system in (("plant", self.plant), *self.weights().items()):
            num, den = tf_coefficients(system)
            out[name] = {"num": num, "den": den}
        return out

    def __repr__(self) -> str:
        return (f"MixedSensitivityProblem(label={self.label!r}, objectives={tuple(self.weights())}, "
                f"omega0={self.omega0:.4g})")

    def __str__(self) -> str:
        names = ", ".join(self.weights())
        return f"mixed-sensitivity problem {self.label or ''} (objectives {names}; omega0 = {self.omega0:.4g} rad/s)"


#: A weight pole counts as in the right half-plane when Re p > this times |p|: well clear of the round-off of
#: repeated imaginary-axis roots (about sqrt(eps) relative), which the synthesis checks against the plant's.
_RIGHT_HALF_PLANE_RTOL = 1e-6


def _as_siso_tf(name: str, system) -> control.TransferFunction:
    if isinstance(system, str):
        from hinfdesign.synthesis.tf_expression import parse_tf
        system = parse_tf(system)
    if isinstance(system, (int, float)) and not isinstance(system, bool):
        system = control.tf([float(system)], [1.0])
    require_continuous_time(name, system)
    try:
        num, den = tf_coefficients(system)
    except InvalidArgumentError:
        raise InvalidArgumentError(name, system, "a SISO control.TransferFunction, StateSpace or expression in s") \
            from None
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise InvalidArgumentError(name, system, "a transfer function with finite coefficients")
    if num.size > den.size:
        raise InvalidArgumentError(name, f"degree {num.size - 1}/{den.size - 1}",
                                   "a proper transfer function (numerator degree <= denominator degree); "
                                   "add high-frequency poles")
    require_order(name, den.size - 1, MAX_SYSTEM_ORDER, what=name)
    poles = np.roots(den) if name != "plant" and den.size > 1 else np.zeros(0)
    unstable = poles[poles.real > _RIGHT_HALF_PLANE_RTOL * np.abs(poles)]
    if unstable.size:  # in rad/s, as given: the synthesis would otherwise find them in its scaled units
        raise InvalidArgumentError(name, f"{'a pole' if unstable.size == 1 else 'poles'} at s = "
                                   f"{', '.join(f'{p:.6g}' for p in unstable)} rad/s",
                                   "a weight with no open right-half-plane poles")
    if name == "plant" and not np.any(num):
        raise InvalidArgumentError(name, "0", "a nonzero plant (a zero plant has no loop to design)")
    return control.tf(num, den)


def _root_magnitudes(*systems) -> list[float]:
    """Moduli of every nonzero finite pole and zero of ``systems`` (rad/s), with multiplicity."""
    mags = []
    for system in systems:
        for poly in tf_coefficients(system):
            poly = np.trim_zeros(trim(poly), "b")
            if poly.size > 1:
                mags.extend(np.abs(np.roots(poly)).tolist())
    return [m for m in mags if m > 0 and math.isfinite(m)]


def system_frequency_scale(*systems) -> float:
    """Geometric mean of the nonzero pole and zero moduli of ``systems`` (1 if there are none).

    :func:`hinfdesign.numerics.polynomials.frequency_scale` with ``each="root"`` on their coefficients.
    """
    return frequency_scale(*(poly for system in systems for poly in tf_coefficients(system)), each="root")


def unit_crossovers(weight) -> list[float]:
    """Frequencies (rad/s) where |W(j w)| crosses 1: the bandwidth a performance weight asks for.

    Located on a log grid spanning W's corner frequencies +- 4 decades and refined by
    Brent's method on log|W| (Skogestad and Postlethwaite 2005, Sec. 2.8: |W1| = 1 at the
    required closed-loop bandwidth). A weight with imaginary-axis poles (Eq. 20's 1/s^2)
    has none: its level 1 depends on its units, not on a bandwidth.
    """
    from hinfdesign.numerics.coprime import split_imaginary_axis_factor
    if split_imaginary_axis_factor(tf_coefficients(weight)[1])[0].size > 1:
        return []
    import scipy.optimize
    num, den = tf_coefficients(weight)
    mags = _root_magnitudes(weight) or [1.0]
    omega = np.geomspace(min(mags) * 1e-4, max(mags) * 1e4, 400)
    log_gain = np.log(np.abs(rational_response(num, den, omega)))
    crossings = np.flatnonzero(np.sign(log_gain[:-1]) * np.sign(log_gain[1:]) < 0)
    out = []
    for i in crossings:
        root = scipy.optimize.brentq(lambda v: math.log(abs(rational_response(num, den, [math.exp(v)])[0])),
                                     math.log(omega[i]), math.log(omega[i + 1]))
        out.append(math.exp(root))
    return out


def problem_frequencies(plant, weights) -> list[float]:
    """The problem's characteristic frequencies: plant and weight pole/zero moduli and weight crossovers of 1."""
    mags = _root_magnitudes(plant, *weights)
    for weight in weights:
        mags.extend(unit_crossovers(weight))
    return mags


def problem_scale(plant, weights) -> float:
    """omega0 = sqrt(min * max) of :func:`problem_frequencies` (1 rad/s if there are none).

    The log-centre of the problem's frequencies, so that in x = s/omega0 the scaled
    polynomial coefficients span the smallest range either way.
    """
    mags = problem_frequencies(plant, weights)
    return math.sqrt(min(mags) * max(mags)) if mags else 1.0


def mixed_sensitivity_problem(plant, *, w1=None, w2=None, w3=None, omega0: float | None = None,
                              label: str = "") -> MixedSensitivityProblem:
    """Validate and build a problem; weights may be transfer functions or expressions in s.

    Raises
    ------
    InvalidArgumentError
        For a non-SISO or improper plant or weight, or when no weight is given.
        Imaginary-axis weight poles are checked by the synthesis (they must be plant poles).
    """
    plant = _as_siso_tf("plant", plant)
    weights = [None if w is None else _as_siso_tf(name, w) for name, w in (("w1", w1), ("w2", w2), ("w3", w3))]
    if all(w is None for w in weights):
        raise InvalidArgumentError("weights", None, "at least one of w1 (on S), w2 (on C S), w3 (on T)")
    present = [w for w in weights if w is not None]
    scale = problem_scale(plant, present)
    # the closed-loop bandwidth W1 asks for: its largest unit crossover (S&P 2005, Sec. 2.8), else its own band
    bandwidth = scale if weights[0] is None else \
        max(unit_crossovers(weights[0]), default=system_frequency_scale(weights[0]))
    omega0 = scale if omega0 is None else require_positive("omega0", omega0)
    return MixedSensitivityProblem(plant=plant, w1=weights[0], w2=weights[1], w3=weights[2], omega0=omega0,
                                   label=label, bandwidth=bandwidth)


def paper_problem(*, omega_a: float = PAPER_OMEGA_A, b: float | None = None,
                  inertia_est: float = PAPER_INERTIA_ESTIMATE, w2=None, w3=None) -> MixedSensitivityProblem:
    """The paper's problem, Eq. (19)-(20): G = 1/(I_hat s^2), W1 = W of Eq. (20); optional W2, W3."""
    omega_a = require_positive("omega_a", omega_a)
    b = 3.0 * omega_a if b is None else require_positive("b", b)
    label = f"Eq. 20, omega_a={omega_a:g}, b={b:g}, I_hat={inertia_est:g}"
    problem = mixed_sensitivity_problem(joint_plant(inertia_est), w1=sensitivity_weight(omega_a, b), w2=w2, w3=w3,
                                        label=label)
    if w2 is not None or w3 is not None:
        return problem
    return dataclasses.replace(problem, paper=PaperParameters(omega_a=omega_a, b=b, inertia_est=float(inertia_est)))


def stacked_response(problem: MixedSensitivityProblem, controller, omega) -> np.ndarray:
    """Pointwise W1 S, W2 C S, W3 T at j omega (rad/s), shape (len(omega), 3); absent weights give 0.

    Evaluated directly from G(j w), C(j w) and W(j w), independently of any
    factorisation; omega must avoid the plant's and weights' imaginary-axis poles
    (use omega > 0).
    """
    from hinfdesign.numerics.norms import frequency_response
    omega = np.asarray(omega, dtype=float).ravel()
    g = rational_response(*tf_coefficients(problem.plant), omega)
    c = frequency_response(controller, omega)[:, 0, 0]
    s = 1.0 / (1.0 + g * c)
    maps = {"w1_s": s, "w2_cs": c * s, "w3_t": g * c * s}
    out = np.zeros((omega.size, 3), dtype=complex)
    for j, name in enumerate(OBJECTIVES):
        weight = getattr(problem, name[:2])
        if weight is not None:
            out[:, j] = rational_response(*tf_coefficients(weight), omega) * maps[name]
    return out


def stacked_gain_extended(problem: MixedSensitivityProblem, controller):
    """omega (mpmath number, rad/s) -> |[W1 S; W2 C S; W3 T](j omega)|_2 in extended precision.

    The formula of :func:`stacked_response`, every operation in
    :data:`~hinfdesign.numerics.norms.EXTENDED_DIGITS`-digit arithmetic (mpmath) on the exact float64
    coefficients of G and W and the controller's state-space matrices (C(j w) = c (j w I - A)^-1 b + d,
    :func:`~hinfdesign.numerics.norms.extended_resolvent`); omega = mpmath.inf gives the limit. For the
    certificate's arbitration (:mod:`hinfdesign.synthesis.result`).
    """
    import mpmath

    from hinfdesign.numerics.norms import EXTENDED_DIGITS, extended_resolvent

    if isinstance(controller, control.TransferFunction):
        controller = control.ss(controller)
    n = int(controller.nstates)
    a, b, c, d = (np.atleast_2d(np.asarray(x, dtype=float)) for x in
                  (controller.A, controller.B, controller.C, controller.D))
    resolvent = extended_resolvent(a, b) if n else None
    with mpmath.workdps(EXTENDED_DIGITS):
        c_mp = [mpmath.mpf(float(v)) for v in c[0]] if n else []
        d_mp = mpmath.mpf(float(d[0, 0]))
        polys = {"g": tf_coefficients(problem.plant)}
        for name in ("w1", "w2", "w3"):
            if getattr(problem, name) is not None:
                polys[name] = tf_coefficients(getattr(problem, name))
        polys = {k: ([mpmath.mpf(float(x)) for x in num], [mpmath.mpf(float(x)) for x in den])
                 for k, (num, den) in polys.items()}

    def value(name, s):
        num, den = polys[name]
        if s == mpmath.inf:
            return num[0] / den[0] if len(num) == len(den) else mpmath.mpf(0)
        return mpmath.polyval(num, s) / mpmath.polyval(den, s)

    def gain(omega):
        with mpmath.workdps(EXTENDED_DIGITS):
            s = mpmath.inf if omega == mpmath.inf else mpmath.mpc(0, omega)
            if n == 0 or s == mpmath.inf:
                k = d_mp
            else:
                k = mpmath.fsum(ci * xi for ci, xi in zip(c_mp, resolvent(omega))) + d_mp
            g = value("g", s)
            sens = 1 / (1 + g * k)
            maps = {"w1": sens, "w2": k * sens, "w3": g * k * sens}
            return mpmath.sqrt(sum(abs(value(name, s) * maps[name]) ** 2 for name in maps if name in polys))
    return gain
