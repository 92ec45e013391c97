r"""The design model: the joint simulator's linearisation over an inertia interval.

The bare model of the paper is G_I(s) = 1/(I s^2) (Eq. 11). The simulator
(``studies.simulation``) adds three dynamics in series, and the design model
keeps all three, linearised:

1. **The force loops**, the first-order lag F(s) = omega_b/(s + omega_b). Section 2 of
   Boulet and Hayward: "The closed-loop force bandwidth of the actuators was
   experimentally determined to be between 50Hz for large amplitudes (up to 510N)
   and 100Hz for small amplitudes (20N)"; the default is the worst case, 50 Hz. The
   simulator's lag has this bandwidth at 510 N and a higher one below; a fixed lag is
   its linearisation at the amplitude where the loop has least phase.
2. **The sample hold** at the rate 1/T. A sampler followed by a zero-order hold is
   (1 - e^{-sT})/(sT) = e^{-sT/2} sinc(w T/2) on the axis: a delay of T/2 and a
   magnitude within 1.6 percent of one below a tenth of the rate. The delay is kept,
   the magnitude and the Tustin warping of the controller (under 3 percent below the
   velocity filter's corner) are not. The delay is replaced by its [m/m] Pade
   approximant R_m (``pade_order`` m, default 2), all-pass on the imaginary axis
   (its numerator is its denominator at -s), so only the phase is in error. The
   remainder of the [m/m] approximant of e^{-x} is (Baker and Graves-Morris,
   *Pade Approximants*, 1996, Sec. 1.2)

       e^{-x} - R_m(x) = (-1)^{m+1} (m!)^2 / ((2m)! (2m+1)!) x^{2m+1} + O(x^{2m+2}),

   and for x = j w tau, tau = T/2, w tau <= 1 the leading term bounds the error
   (:meth:`DesignModel.hold_error_bound`; the tests check it against the exact
   exponential): at 1 kHz, m = 2 and the 100 Hz velocity filter's corner (628 rad/s,
   w tau = 0.31) the error is below 5e-6, so the peaks of |S| and |T| move by less than
   that times |L| |S|^2, far below the figures' last digit. The sampled loop itself is
   not analysed: the margin of the continuous loop with the half-sample delay is the
   usual design-stage model of a loop sampled 20 or more times faster than its
   crossover (Astrom and Wittenmark, *Computer-Controlled Systems*, 1997, Sec. 7.4), and
   keeping it continuous keeps the loop rational in s and affine in the gain g below.
3. **The velocity filter**: a controller improper by one (the ideal PID of Eqs. 16-17)
   is realised as the simulator does (``studies.simulation.discretize``): split
   C = d_1 s + C_p with C_p proper, the derivative acts on the analytic reference
   velocity and on the measured angle through the filtered differentiator
   omega_f s/(s + omega_f), so the feedback realised is

       C_fb(s) = C_p(s) + d_1 omega_f s/(s + omega_f),    C(s) - C_fb(s) = d_1 s^2/(s + omega_f),

   and the reference path is C itself. The simulator's corner is min(100 Hz, rate/10)
   (:meth:`DesignModel.of_simulator`). A proper controller is realised as it is.

With the plant P_I = m/(I s^2 q) (m = n_F n_H, q = d_F d_H) and C_fb = a/b, the
loop at the true inertia I is g L with L = n/d the loop at the estimate I_hat,

    n = m a,   d = I_hat s^2 q b,   g = I_hat / I,

so the closed-loop characteristic polynomial d + g n is affine in g, the form the
interval analysis (:mod:`hinfdesign.specs.interval_margin`) needs.

Tracking. The torque is tau = I_ff r'' + C r - C_fb y (Figure 3 of the paper, with the
derivative on the reference velocity as above), so y = P (I_ff s^2 + C) r/(1 + P C_fb)
and the error e = r - y is, after the exact cancellations P s^2 = m/(I q) and
P (C - C_fb) = d_1 m/(I q (s + omega_f)),

    e/r = s^2 d_C [I q w - m (d_1 + I_ff w)] / (I s^2 q b + m a),    b = d_C w,

with w = s + omega_f when the derivative is filtered and w = 1 otherwise (then d_1 = 0
or the derivative is ideal). It is affine in I_ff: e = E_0 r - I_ff E_1 r.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.polynomials import tf_coefficients, trim
from hinfdesign.robust.inertia_range import InertiaRange
from hinfdesign.validation import require_positive

__all__ = ["DesignModel", "RealisedController", "DEFAULT_FORCE_BANDWIDTH_HZ", "DEFAULT_RATE_HZ",
           "DEFAULT_VELOCITY_FILTER_HZ", "simulator_velocity_filter_hz"]

#: Section 2: the force bandwidth at large amplitude (510 N), the worst case of 50-100 Hz.
DEFAULT_FORCE_BANDWIDTH_HZ = 50.0
#: The simulator's controller rate (Hz).
DEFAULT_RATE_HZ = 1000.0
#: The simulator's velocity-filter corner at 1 kHz, min(100 Hz, rate/10).
DEFAULT_VELOCITY_FILTER_HZ = 100.0
_MAX_PADE_ORDER = 6


def simulator_velocity_filter_hz(rate_hz: float) -> float:
    """The simulator's default velocity-filter corner, min(100 Hz, rate/10) (module docstring, item 3).

    Parameters
    ----------
    rate_hz : float
        The controller rate (Hz).

    Returns
    -------
    float
    """
    return min(DEFAULT_VELOCITY_FILTER_HZ, require_positive("rate_hz", rate_hz) / 10.0)


@dataclass(frozen=True, eq=False)
class RealisedController:
    """A feedback C = n_C/d_C as the design model realises it (module docstring, item 3).

    Attributes
    ----------
    num, den : numpy.ndarray
        n_C and d_C, the controller as given (improper by at most one).
    derivative_gain : float
        d_1, the coefficient of s in C (0 for a proper C).
    filter_rad_s : float or None
        omega_f when the derivative is filtered, None when C is proper or the derivative ideal.
    fb_num, fb_den : numpy.ndarray
        a and b of the realised feedback C_fb = a/b.
    """

    num: np.ndarray
    den: np.ndarray
    derivative_gain: float
    filter_rad_s: float | None
    fb_num: np.ndarray
    fb_den: np.ndarray

    @property
    def filter_factor(self) -> np.ndarray:
        """w(s) = s + omega_f with a filtered derivative, else 1 (module docstring, tracking)."""
        return np.array([1.0, self.filter_rad_s]) if self.filter_rad_s is not None else np.ones(1)

    @property
    def feedback(self) -> control.TransferFunction:
        """C_fb(s) = a/b, the feedback path realised."""
        return control.tf(self.fb_num, self.fb_den)

    def __repr__(self) -> str:
        corner = "none" if self.filter_rad_s is None else f"{self.filter_rad_s:.4g} rad/s"
        return f"RealisedController(order {self.fb_den.size - 1}, d_1={self.derivative_gain:.4g}, filter {corner})"


@dataclass(frozen=True)
class DesignModel:
    """The joint's linear design model over [I_min, I_max] (module docstring).

    Attributes
    ----------
    inertia_min, inertia_max : float
        The interval of true inertias (kg m^2), 0 < I_min <= I_max.
    inertia_est : float or None
        I_hat, the inertia the feedback is designed for; None: sqrt(I_min I_max).
    force_bandwidth_hz : float or None
        The force loop's -3 dB bandwidth omega_b/(2 pi); None: no lag (ideal actuators).
    rate_hz : float or None
        The controller rate 1/T; None: no hold (a continuous controller).
    velocity_filter_hz : float or None
        The corner of the filtered differentiator of an improper controller; None: ideal derivative.
        Must lie below the Nyquist frequency rate/2.
    pade_order : int
        m of the [m/m] Pade approximant of the delay T/2.
    """

    inertia_min: float
    inertia_max: float
    inertia_est: float | None = None
    force_bandwidth_hz: float | None = DEFAULT_FORCE_BANDWIDTH_HZ
    rate_hz: float | None = DEFAULT_RATE_HZ
    velocity_filter_hz: float | None = DEFAULT_VELOCITY_FILTER_HZ
    pade_order: int = 2

    def __post_init__(self):
        rng = InertiaRange(self.inertia_min, self.inertia_max)
        object.__setattr__(self, "inertia_min", rng.minimum)
        object.__setattr__(self, "inertia_max", rng.maximum)
        i_hat = rng.geometric_mean if self.inertia_est is None else require_positive("inertia_est", self.inertia_est)
        object.__setattr__(self, "inertia_est", float(i_hat))
        for name in ("force_bandwidth_hz", "rate_hz", "velocity_filter_hz"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, require_positive(name, value))
        if self.rate_hz is not None and self.velocity_filter_hz is not None \
                and self.velocity_filter_hz >= self.rate_hz / 2.0:
            raise InvalidArgumentError("velocity_filter_hz", self.velocity_filter_hz,
                                       f"a corner below the Nyquist frequency {self.rate_hz / 2:g} Hz")
        order = self.pade_order
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 1 <= order <= _MAX_PADE_ORDER:
            raise InvalidArgumentError("pade_order", order, f"an integer in [1, {_MAX_PADE_ORDER}]")
        object.__setattr__(self, "pade_order", int(order))

    @classmethod
    def of_simulator(cls, inertia_range, *, inertia_est: float | None = None,
                     force_bandwidth_hz: float = DEFAULT_FORCE_BANDWIDTH_HZ, rate_hz: float = DEFAULT_RATE_HZ,
                     pade_order: int = 2) -> "DesignModel":
        """The model of the simulator at ``rate_hz``, its velocity filter at min(100 Hz, rate/10).

        Parameters
        ----------
        inertia_range : InertiaRange or (float, float)
            [I_min, I_max].
        inertia_est : float, optional
            I_hat; default sqrt(I_min I_max).
        force_bandwidth_hz, rate_hz : float, optional
            The force loop's bandwidth (default 50 Hz, Section 2) and the rate (default 1 kHz).
        pade_order : int, optional
            The delay's Pade order.

        Returns
        -------
        DesignModel
        """
        rng = InertiaRange.of(inertia_range)
        return cls(rng.minimum, rng.maximum, inertia_est=inertia_est, force_bandwidth_hz=force_bandwidth_hz,
                   rate_hz=rate_hz, velocity_filter_hz=simulator_velocity_filter_hz(rate_hz), pade_order=pade_order)

    @classmethod
    def bare(cls, inertia_range, *, inertia_est: float | None = None) -> "DesignModel":
        """The paper's model 1/(I s^2) alone: no lag, no hold, ideal derivative (Eq. 11).

        Parameters
        ----------
        inertia_range : InertiaRange or (float, float)
            [I_min, I_max].
        inertia_est : float, optional
            I_hat; default sqrt(I_min I_max).

        Returns
        -------
        DesignModel
        """
        rng = InertiaRange.of(inertia_range)
        return cls(rng.minimum, rng.maximum, inertia_est=inertia_est, force_bandwidth_hz=None, rate_hz=None,
                   velocity_filter_hz=None)

    @property
    def inertia_range(self) -> InertiaRange:
        return InertiaRange(self.inertia_min, self.inertia_max)

    @property
    def gain_range(self) -> tuple[float, float]:
        """(g_min, g_max) = (I_hat/I_max, I_hat/I_min), the loop-gain factors of the interval."""
        return self.inertia_est / self.inertia_max, self.inertia_est / self.inertia_min

    @property
    def hold_delay(self) -> float:
        """tau = T/2 (s); 0 without a hold."""
        return 0.5 / self.rate_hz if self.rate_hz is not None else 0.0

    def actuator_polynomials(self) -> tuple[np.ndarray, np.ndarray]:
        """(m, q): the force lag times the hold's Pade approximant, F R_m = m/q, constant terms 1.

        Returns
        -------
        m, q : numpy.ndarray
            Coefficients, highest power first.
        """
        m, q = np.ones(1), np.ones(1)
        if self.force_bandwidth_hz is not None:
            q = np.polymul(q, [1.0 / (2.0 * math.pi * self.force_bandwidth_hz), 1.0])
        if self.rate_hz is not None:
            num, den = control.pade(self.hold_delay, self.pade_order)
            num, den = np.asarray(num, float), np.asarray(den, float)
            m, q = np.polymul(m, num / den[-1]), np.polymul(q, den / den[-1])
        return trim(m), trim(q)

    def plant(self, inertia: float | None = None) -> control.TransferFunction:
        """P_I(s) = F(s) R_m(s)/(I s^2), torque command to angle (module docstring).

        Parameters
        ----------
        inertia : float, optional
            The true inertia I; default I_hat.

        Returns
        -------
        control.TransferFunction
        """
        inertia = self.inertia_est if inertia is None else require_positive("inertia", inertia)
        m, q = self.actuator_polynomials()
        return control.tf(m, inertia * np.polymul([1.0, 0.0, 0.0], q))

    def realise(self, feedback) -> RealisedController:
        """The feedback path C_fb the model realises for the controller C (module docstring, item 3).

        Parameters
        ----------
        feedback : control.TransferFunction or control.StateSpace
            C(s), acting on the error, of relative degree >= -1.

        Returns
        -------
        RealisedController

        Raises
        ------
        InvalidArgumentError
            If C is not SISO continuous-time or is improper by more than one.
        """
        num, den = tf_coefficients(feedback)
        if num.size > den.size + 1:
            raise InvalidArgumentError("feedback", f"relative degree {den.size - num.size}",
                                       "a controller of relative degree >= -1 (at most an ideal PID)")
        if num.size < den.size + 1 or self.velocity_filter_hz is None:
            quotient = np.polydiv(num, den)[0] if num.size == den.size + 1 else np.zeros(1)
            return RealisedController(num=num, den=den, derivative_gain=float(quotient[0]) if quotient.size == 2
                                      else 0.0, filter_rad_s=None, fb_num=num, fb_den=den)
        quotient, remainder = np.polydiv(num, den)
        d1 = float(quotient[0])
        proper_num = trim(np.polyadd(remainder, quotient[1] * den))
        wf = 2.0 * math.pi * self.velocity_filter_hz
        fb_num = trim(np.polyadd(np.polymul(proper_num, [1.0, wf]), d1 * wf * np.polymul([1.0, 0.0], den)))
        return RealisedController(num=num, den=den, derivative_gain=d1, filter_rad_s=wf, fb_num=fb_num,
                                  fb_den=trim(np.polymul(den, [1.0, wf])))

    def loop_polynomials(self, feedback) -> tuple[np.ndarray, np.ndarray]:
        """(n, d) of the loop L = n/d at I_hat: n = m a, d = I_hat s^2 q b (module docstring).

        Parameters
        ----------
        feedback : control.TransferFunction or control.StateSpace or RealisedController
            The controller C.

        Returns
        -------
        n, d : numpy.ndarray
            At the true inertia I the loop is g n/d and the characteristic polynomial d + g n, g = I_hat/I.
        """
        real = feedback if isinstance(feedback, RealisedController) else self.realise(feedback)
        m, q = self.actuator_polynomials()
        return (trim(np.polymul(m, real.fb_num)),
                trim(self.inertia_est * np.polymul(np.polymul([1.0, 0.0, 0.0], q), real.fb_den)))

    def loop(self, feedback, inertia: float | None = None) -> control.TransferFunction:
        """L_I = P_I C_fb at the true inertia ``inertia`` (default I_hat).

        Parameters
        ----------
        feedback : control.TransferFunction or control.StateSpace
            The controller C.
        inertia : float, optional
            The true inertia I.

        Returns
        -------
        control.TransferFunction
        """
        inertia = self.inertia_est if inertia is None else require_positive("inertia", inertia)
        n, d = self.loop_polynomials(feedback)
        return control.tf(n * (self.inertia_est / inertia), d)

    def tracking_error(self, feedback, *, inertia: float, feedforward_inertia: float = 0.0
                       ) -> control.TransferFunction:
        """e/r at the true inertia, with acceleration feedforward I_ff r'' (module docstring, tracking).

        Parameters
        ----------
        feedback : control.TransferFunction or control.StateSpace or RealisedController
            The controller C.
        inertia : float
            The true inertia I.
        feedforward_inertia : float, optional
            I_ff >= 0 (0: no feedforward).

        Returns
        -------
        control.TransferFunction
            Biproper, e(inf)/r(inf) = 1; its poles are the closed loop's.
        """
        inertia = require_positive("inertia", inertia)
        i_ff = float(feedforward_inertia)
        if not math.isfinite(i_ff) or i_ff < 0:
            raise InvalidArgumentError("feedforward_inertia", feedforward_inertia, "a finite number >= 0")
        e0, e1, chi = self._tracking_parts(feedback, inertia)
        return control.tf(trim(np.polysub(e0, i_ff * e1)), chi)

    def tracking_parts(self, feedback, *, inertia: float
                       ) -> tuple[control.TransferFunction, control.TransferFunction]:
        """(E_0, E_1) with e = E_0 r - I_ff E_1 r: the error without feedforward and per unit of I_ff.

        Parameters
        ----------
        feedback : control.TransferFunction or control.StateSpace or RealisedController
            The controller C.
        inertia : float
            The true inertia I.

        Returns
        -------
        tuple of control.TransferFunction
        """
        e0, e1, chi = self._tracking_parts(feedback, require_positive("inertia", inertia))
        return control.tf(e0, chi), control.tf(e1, chi)

    def _tracking_parts(self, feedback, inertia: float):
        real = feedback if isinstance(feedback, RealisedController) else self.realise(feedback)
        m, q = self.actuator_polynomials()
        w = real.filter_factor
        s2dc = np.polymul([1.0, 0.0, 0.0], real.den)
        # With an ideal derivative (no filter) C_fb = C and the d_1 term of the error vanishes.
        d1 = real.derivative_gain if real.filter_rad_s is not None else 0.0
        e0 = np.polymul(s2dc, np.polysub(inertia * np.polymul(q, w), d1 * m))
        e1 = np.polymul(s2dc, np.polymul(m, w))
        chi = np.polyadd(inertia * np.polymul(np.polymul([1.0, 0.0, 0.0], q), real.fb_den),
                         np.polymul(m, real.fb_num))
        return trim(e0), trim(e1), trim(chi)

    def hold_error_bound(self, omega) -> np.ndarray:
        """The leading Pade remainder (m!)^2/((2m)!(2m+1)!) (w tau)^{2m+1} at each ``omega`` (module docstring).

        Parameters
        ----------
        omega : array_like
            Frequencies (rad/s).

        Returns
        -------
        numpy.ndarray
            A bound on |e^{-j w tau} - R_m(j w)| for w tau <= 1; zeros without a hold.
        """
        x = np.abs(np.asarray(omega, dtype=float)) * self.hold_delay
        m = self.pade_order
        return math.factorial(m) ** 2 / (math.factorial(2 * m) * math.factorial(2 * m + 1)) * x ** (2 * m + 1)

    def __str__(self) -> str:
        lag = "no force lag" if self.force_bandwidth_hz is None else f"{self.force_bandwidth_hz:g} Hz force lag"
        hold = "no hold" if self.rate_hz is None else \
            f"hold T/2 at {self.rate_hz:g} Hz (Pade {self.pade_order})"
        vf = "ideal derivative" if self.velocity_filter_hz is None else \
            f"{self.velocity_filter_hz:g} Hz velocity filter"
        return (f"design model 1/(I s^2), I in [{self.inertia_min:g}, {self.inertia_max:g}], "
                f"I_hat = {self.inertia_est:.4g}; {lag}; {hold}; {vf}")
