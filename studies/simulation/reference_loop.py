r"""The simulated closed loop in continuous time, integrated by scipy's solve_ivp (benchmark reference).

Same joint (Eqs. 1-7 kinematics), same Section 2 force loops (amplitude-dependent
first-order lag with saturation), same minimum 2-norm allocation (Eq. 8) and the
same realised controller as :mod:`studies.simulation`, but continuous: C_p by its
continuous state space, the velocity estimate by z' = omega_f (gamma - z),
v = z', no sampling and no sensor noise. States: gamma, gamma_dot, f_1, f_2,
the controller's states, z. The difference from the sampled loop is the
discretisation (Tustin at the sample rate and the zero-order hold).

Friction, when asked: viscous ``b gamma_dot`` as in the sampled loop, and the
Coulomb friction with stiction regularised as ``F_c tanh(gamma_dot / v_c)``
(with a small ``v_c`` the joint creeps at most ``v_c |T| / F_c`` where the
stiction model holds it); the regularised equation is stiff, so it is then
integrated by LSODA instead of RK45.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from allocation.kinematics import DEFAULT_GEOMETRY

__all__ = ["ReferenceRun", "reference_simulation"]


@dataclass(frozen=True)
class ReferenceRun:
    """The continuous loop's joint angle, sampled.

    Attributes
    ----------
    time : numpy.ndarray
        Sample times (s) at the output rate.
    angle : numpy.ndarray
        gamma (rad) at those times.
    """

    time: np.ndarray
    angle: np.ndarray


def reference_simulation(controller, inertia: float, trajectory, *, duration: float, rate_hz: float = 1000.0,
                         velocity_filter_hz: float | None = None, force_limit: float = 510.0,
                         rtol: float = 1e-6, atol: float = 1e-9, viscous: float = 0.0, coulomb: float = 0.0,
                         coulomb_velocity: float = 1e-6) -> ReferenceRun:
    """Integrate the continuous loop with an adaptive ODE solver, as an independent reference.

    Parameters
    ----------
    controller : JointController
        The controller.
    inertia : float
        True inertia I.
    trajectory
        A :mod:`studies.simulation.trajectories` object.
    duration : float
        Simulated time (s).
    rate_hz : float
        Output sampling rate.
    velocity_filter_hz : float, optional
        As :func:`studies.simulation.discretize.discretize_controller`.
    force_limit : float
        Actuator saturation (N).
    rtol, atol : float
        Tolerances of :func:`scipy.integrate.solve_ivp`.
    viscous, coulomb : float
        Viscous (N m s/rad) and Coulomb (N m) friction; Coulomb friction is regularised
        over ``coulomb_velocity`` (rad/s; module docstring).

    Returns
    -------
    ReferenceRun
        Sample times at ``rate_hz`` and the joint angle there.
    """
    from scipy.integrate import solve_ivp
    from scipy.signal import tf2ss

    from studies.simulation.actuators import HydraulicActuator
    from studies.simulation.discretize import discretize_controller

    dc = discretize_controller(controller, rate_hz=rate_hz, velocity_filter_hz=velocity_filter_hz)
    a, b, c, d = tf2ss(dc.proper_num, dc.proper_den)
    n = a.shape[0] if dc.proper_den.size > 1 else 0
    d = float(np.squeeze(d)) if n else float(dc.proper_num[-1] / dc.proper_den[0])
    wf = 2.0 * math.pi * dc.velocity_filter_hz
    geom = DEFAULT_GEOMETRY
    lam_r, a_sq, b_cos, psi = geom.lam * geom.crank, geom.lam**2 + geom.crank**2, 2 * geom.lam * geom.crank, geom.psi
    iff = dc.inertia_est if dc.feedforward else 0.0

    def rhs(t, y):
        gamma, omega, f1, f2, z = y[0], y[1], y[2], y[3], y[4]
        xc = y[5:]
        ref = trajectory.sample(np.array([t]))
        rho1 = math.sqrt(a_sq - b_cos * math.cos(gamma))
        rho2 = math.sqrt(a_sq - b_cos * math.cos(psi - gamma))
        j1, j2 = lam_r * math.sin(gamma) / rho1, -lam_r * math.sin(psi - gamma) / rho2
        e = ref.position[0] - gamma
        v_est = wf * (gamma - z)
        u = d * e + dc.derivative_gain * (ref.velocity[0] - v_est) + (float((c @ xc)[0]) if n else 0.0)
        tau = iff * ref.acceleration[0] + u
        scale = tau / (j1 * j1 + j2 * j2)  # Eq. 8
        dy = np.empty_like(y)
        for i, (f, cmd) in enumerate(((f1, j1 * scale), (f2, j2 * scale))):
            target = min(max(cmd, -force_limit), force_limit)
            w = 2 * math.pi * float(HydraulicActuator.bandwidth_hz(target))
            dy[2 + i] = w * (target - f)
        drag = viscous * omega + (coulomb * math.tanh(omega / coulomb_velocity) if coulomb else 0.0)
        dy[0], dy[1], dy[4] = omega, (j1 * f1 + j2 * f2 - drag) / inertia, v_est
        if n:
            dy[5:] = a @ xc + b[:, 0] * e
        return dy

    ref0 = trajectory.sample(np.zeros(1))
    y0 = np.zeros(5 + n)
    y0[0], y0[1], y0[4] = ref0.position[0], ref0.velocity[0], ref0.position[0]
    t_eval = np.arange(int(round(duration * rate_hz))) / rate_hz
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), y0, t_eval=t_eval, rtol=rtol, atol=atol, max_step=1.0 / rate_hz,
                    method="LSODA" if coulomb else "RK45")
    return ReferenceRun(time=sol.t, angle=sol.y[0])
