r"""Discretisation of a joint controller at the sample rate, ideal PID included.

Any :class:`hinfdesign.paper.controllers.JointController` has a feedback C(s) = n(s)/d(s)
of relative degree >= -1 (the lead of Eq. 22 is proper; the servo PID of Eqs.
16-17, C = I_hat (Kt_d s^2 + Kt_p s + Kt_i)/s, and the PD are improper by one).
Polynomial division splits it as

    C(s) = d_1 s + C_p(s),     C_p proper,

and the controller computes, at every sample t_k = k/rate,

    tau_k = I_ff gamma_ddot_des(t_k) + C_p[e]_k + d_1 (gamma_dot_des(t_k) - v_k),   e = gamma_des - gamma_m,

where I_ff = I_hat with feedforward (Section 5), C_p[.] is the Tustin (bilinear)
discretisation of C_p, and v_k is the velocity estimate: the measured angle
through the filtered differentiator

    V(s) = omega_f s / (s + omega_f) gamma_m(s),   also discretised by Tustin:
    v_k = ((2/T - omega_f) v_{k-1} + (2 omega_f/T)(gamma_m,k - gamma_m,k-1)) / (2/T + omega_f).

The derivative of the ideal PID thus acts on the analytic reference velocity and
on the filtered measured velocity; in continuous time the realised feedback is
C_fb(s) = C_p(s) + d_1 s omega_f/(s + omega_f) (:meth:`DiscreteController.realised_feedback`),
and the reference path C_ref(s) = C(s).

Filter bandwidth. ``velocity_filter_hz`` defaults to min(100 Hz, rate/10): at
1 kHz that is 100 Hz = 628 rad/s, about 25 times the PID's nominal crossover
(25 rad/s) and 42 times the lead's (15 rad/s), so it adds 2.3 degrees of phase
lag at the PID crossover; it equals the actuators' small-signal bandwidth
(Section 2), beyond which the loop cannot act anyway, and sits a decade below
the sample rate so that Tustin's frequency warping stays under 3 percent.

Rate check. The rate must be at least :data:`MIN_SAMPLES_PER_BANDWIDTH` times
the fastest of the controller's poles and zeros and the nominal loop crossover
(in Hz): the usual rule of thumb of sampling 10 to 30 times the closed-loop
bandwidth (Astrom and Wittenmark, Computer-Controlled Systems, Sec. 8.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hinfdesign.paper.controllers import JointController
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.polynomials import tf_coefficients, trim
from hinfdesign.validation import require_positive

__all__ = ["MIN_SAMPLES_PER_BANDWIDTH", "DiscreteController", "discretize_controller",
           "default_velocity_filter_hz"]

#: Samples per (fastest controller frequency, in Hz) required by the rate check.
MIN_SAMPLES_PER_BANDWIDTH = 20.0
_MAX_VELOCITY_FILTER_HZ = 100.0


def default_velocity_filter_hz(rate_hz: float) -> float:
    """The default velocity-filter corner, min(100 Hz, rate/10) (module docstring).

    Parameters
    ----------
    rate_hz : float
        The controller's sampling rate (Hz).

    Returns
    -------
    float
    """
    return min(_MAX_VELOCITY_FILTER_HZ, rate_hz / 10.0)


@dataclass(frozen=True, eq=False)
class DiscreteController:
    """A joint controller discretised at ``rate_hz`` (module docstring for the realisation).

    Attributes
    ----------
    ad, bd, cd, dd : ndarray
        Tustin state-space of the proper part C_p acting on the error (x' = ad x + bd e, u = cd x + dd e).
    derivative_gain : float
        d_1 (N m per rad/s of error rate); 0 for a proper controller.
    velocity_filter_hz : float
        Bandwidth of the filtered differentiator that estimates the joint velocity.
    """

    name: str
    rate_hz: float
    inertia_est: float
    feedforward: bool
    ad: np.ndarray = field(repr=False)
    bd: np.ndarray = field(repr=False)
    cd: np.ndarray = field(repr=False)
    dd: float
    derivative_gain: float
    velocity_filter_hz: float
    proper_num: np.ndarray = field(repr=False)
    proper_den: np.ndarray = field(repr=False)
    fastest_rad_s: float

    @property
    def sample_time(self) -> float:
        return 1.0 / self.rate_hz

    @property
    def states(self) -> int:
        return self.ad.shape[0]

    def velocity_filter_coefficients(self) -> tuple[float, float]:
        """(a, b) with v_k = a v_{k-1} + b (gamma_k - gamma_{k-1}) (Tustin, module docstring).

        Returns
        -------
        tuple of float
        """
        t, wf = self.sample_time, 2.0 * math.pi * self.velocity_filter_hz
        return (2.0 / t - wf) / (2.0 / t + wf), (2.0 * wf / t) / (2.0 / t + wf)

    def realised_feedback(self):
        """Continuous C_fb(s) = C_p(s) + d_1 s omega_f/(s + omega_f), the feedback path actually realised.

        Returns
        -------
        control.TransferFunction
        """
        import control

        wf = 2.0 * math.pi * self.velocity_filter_hz
        cp = control.tf(self.proper_num, self.proper_den)
        return cp + control.tf([self.derivative_gain * wf, 0.0], [1.0, wf])

    def __str__(self) -> str:
        deriv = (f", derivative {self.derivative_gain:.4g} N m s/rad on a {self.velocity_filter_hz:g} Hz "
                 "filtered velocity" if self.derivative_gain else "")
        return (f"{self.name} controller, Tustin at {self.rate_hz:g} Hz ({self.states} states{deriv}; "
                f"feedforward {'on' if self.feedforward else 'off'})")


def discretize_controller(controller: JointController, *, rate_hz: float = 1000.0,
                          velocity_filter_hz: float | None = None) -> DiscreteController:
    """Discretise ``controller`` at ``rate_hz`` (module docstring).

    Parameters
    ----------
    controller : JointController
        The continuous controller.
    rate_hz : float, optional
        Sampling rate (Hz).
    velocity_filter_hz : float, optional
        The velocity filter's corner (Hz); default :func:`default_velocity_filter_hz`.

    Returns
    -------
    DiscreteController

    Raises
    ------
    InvalidArgumentError
        If the rate is below :data:`MIN_SAMPLES_PER_BANDWIDTH` times the controller's fastest
        frequency, if the velocity filter is not below the Nyquist frequency, or if C(s) has
        relative degree below -1.
    """
    import control
    from scipy.signal import cont2discrete, tf2ss

    from hinfdesign.analysis import phase_margin

    rate_hz = require_positive("rate", rate_hz)
    vf = default_velocity_filter_hz(rate_hz) if velocity_filter_hz is None else \
        require_positive("velocity_filter_hz", velocity_filter_hz)
    if vf >= rate_hz / 2.0:
        raise InvalidArgumentError("velocity_filter_hz", vf, f"a bandwidth below the Nyquist frequency "
                                                             f"{rate_hz / 2:g} Hz")
    num, den = tf_coefficients(controller.feedback)
    if num.size > den.size + 1:
        raise InvalidArgumentError("controller", controller.name,
                                   "a controller whose C(s) has relative degree >= -1 (at most an ideal PID)")
    if num.size == den.size + 1:
        quotient, remainder = np.polydiv(num, den)
        d1 = float(quotient[0])
        proper_num = trim(np.polyadd(remainder, quotient[1] * den))
    else:
        d1, proper_num = 0.0, num
    proper_num = proper_num if np.any(proper_num) else np.zeros(1)

    chars = [abs(z) for z in np.concatenate([np.roots(num), np.roots(den)]) if abs(z) > 0]
    _, crossover = phase_margin(num, np.polymul(controller.inertia_est * np.array([1.0, 0.0, 0.0]), den))
    if math.isfinite(crossover):
        chars.append(crossover)
    fastest = max(chars) if chars else 0.0
    needed = MIN_SAMPLES_PER_BANDWIDTH * fastest / (2.0 * math.pi)
    if rate_hz < needed:
        raise InvalidArgumentError("rate", rate_hz, f"a sample rate >= {needed:.4g} Hz for the {controller.name} "
                                                    f"controller ({MIN_SAMPLES_PER_BANDWIDTH:g} x its fastest "
                                                    f"frequency {fastest:.4g} rad/s)")

    if isinstance(controller.feedback, control.StateSpace) and controller.feedback.nstates:
        # A given realisation (e.g. a balanced one from synthesis) is discretised as it is:
        # going through polynomial coefficients and a companion form is ill-conditioned at high order.
        a, b, c, d = (np.asarray(m, dtype=float) for m in (controller.feedback.A, controller.feedback.B,
                                                          controller.feedback.C, controller.feedback.D))
    else:
        a, b, c, d = tf2ss(proper_num, den)
    if den.size == 1 or a.size == 0:
        static_gain = float(proper_num[-1] / den[0]) if den.size == 1 else float(np.squeeze(d))
        ad, bd, cd, dd = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), static_gain
    else:
        ad, bd, cd, ddm, _ = cont2discrete((a, b, c, d), 1.0 / rate_hz, method="bilinear")
        dd = float(np.squeeze(ddm))
    return DiscreteController(name=controller.name, rate_hz=rate_hz, inertia_est=controller.inertia_est,
                              feedforward=controller.feedforward, ad=np.asarray(ad), bd=np.asarray(bd),
                              cd=np.asarray(cd), dd=dd, derivative_gain=d1, velocity_filter_hz=vf,
                              proper_num=proper_num, proper_den=den, fastest_rad_s=fastest)
