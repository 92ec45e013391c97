r"""Exact integration of the joint's viscous and Coulomb friction over one step, with stiction.

The joint's velocity obeys, per batch member,

    I omega_dot = T - b omega - F_c sgn(omega),

with ``T`` the applied torque (held constant over the step at its mean), ``b >= 0``
the viscous and ``F_c >= 0`` the Coulomb friction. Stiction (Karnopp's model,
Karnopp 1985, "Computer simulation of stick-slip friction in mechanical dynamic
systems"): at ``omega = 0`` the joint stays at rest while ``|T| <= F_c``, and
otherwise starts in the direction of ``T`` against ``F_c``.

While the sign ``s`` of ``omega`` is fixed the equation is linear with the
constant torque ``T_s = T - s F_c``, and with ``a = b / I``

    omega(t) = omega_0 e^{-a t} + (T_s / I) phi(t),      phi(t) = (1 - e^{-a t}) / a,
    x(t)     = omega_0 phi(t)   + (T_s / I) psi(t),      psi(t) = (t - phi(t)) / a

(``phi = t``, ``psi = t^2 / 2`` at ``a = 0``). When ``s T_s < 0`` friction decelerates
the joint, and it reaches ``omega = 0`` at

    t* = log(1 + a u) / a,   u = I |omega_0| / |T_s|   (t* = u at a = 0);

if ``t* < h`` the rest of the step starts from rest under the stiction rule. So
friction never reverses the velocity, and the step never adds energy: with
``T = 0``, ``|omega|`` decreases monotonically (exactly ``e^{-a h}`` per step for
viscous friction alone), and it stops for good at ``t* = I |omega_0| / F_c`` under
Coulomb friction alone. The update is unconditionally stable for any ``b`` and
``F_c``, unlike the explicit step (unstable for ``b h / I > 2``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FrictionStep", "friction_step", "step_functions"]

# Below this a h, phi and psi by their Taylor series (error (a h)^4 / 120 relative, under 1e-17).
_SERIES = 1e-3


@dataclass(frozen=True, slots=True)
class FrictionStep:
    """Velocity at the end of the step, displacement over it, and where the joint ends the step at rest."""

    omega: np.ndarray
    displacement: np.ndarray
    stuck: np.ndarray


def step_functions(a: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(e^{-a t}, phi(t), psi(t))`` of the module docstring, accurate for every ``a t >= 0``."""
    a, t = np.asarray(a, dtype=float), np.asarray(t, dtype=float)
    x = a * t
    decay = np.exp(-x)
    small = x < _SERIES
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = np.where(small, t * (1.0 - x / 2.0 + x * x / 6.0 - x * x * x / 24.0), -np.expm1(-x) / a)
        psi = np.where(small, t * t * (0.5 - x / 6.0 + x * x / 24.0 - x * x * x / 120.0), (t - phi) / a)
    return decay, phi, psi


def friction_step(omega0, torque, inertia, viscous, coulomb, h: float, coefficients=None) -> FrictionStep:
    """Advance ``I omega_dot = T - b omega - F_c sgn(omega)`` exactly over ``h`` (module docstring).

    Parameters
    ----------
    omega0, torque, inertia, viscous, coulomb : ndarray (B,)
        Initial velocity (rad/s), applied torque held over the step (N m), inertia (kg m^2),
        viscous (N m s/rad) and Coulomb (N m) friction, all ``>= 0`` except ``omega0`` and ``torque``.
    h : float
        Step in s.
    coefficients : tuple, optional
        ``step_functions(viscous / inertia, h)``, computed once per run by the caller.

    Returns
    -------
    FrictionStep
        ``omega`` at ``h``, ``displacement`` = the integral of ``omega`` over the step, and ``stuck``
        (at rest at ``h`` under stiction).
    """
    a = viscous / inertia
    decay, phi, psi = step_functions(a, h) if coefficients is None else coefficients
    sign = np.sign(omega0)
    driven = torque - sign * coulomb                   # T_s, the net constant torque while moving
    omega = omega0 * decay + driven / inertia * phi
    disp = omega0 * phi + driven / inertia * psi
    stops = (sign * driven < 0) & (sign * omega <= 0)    # moving (sign != 0), decelerated through 0 within h
    rest = sign == 0
    if np.any(stops | rest):
        disp = np.where(rest, 0.0, disp)                   # at rest from the start: moves only if it breaks away
        t_stop = np.zeros_like(omega)
        if np.any(stops):
            with np.errstate(divide="ignore", invalid="ignore"):
                u = inertia * np.abs(omega0) / np.abs(driven)
                x = a * u
                t_stop = np.where(stops, u * np.where(x > 1e-12, np.log1p(x) / np.where(x > 0, x, 1.0),
                                                      1.0 - x / 2.0), 0.0)
            t_stop = np.minimum(t_stop, h)
            _, phi_s, psi_s = step_functions(a, t_stop)
            disp = np.where(stops, omega0 * phi_s + driven / inertia * psi_s, disp)
        starting = stops | rest
        breaks = starting & (np.abs(torque) > coulomb)     # leaves rest in the direction of T
        remaining = h - t_stop
        _, phi_r, psi_r = step_functions(a, remaining)
        start_torque = torque - np.sign(torque) * coulomb
        omega = np.where(starting, np.where(breaks, start_torque / inertia * phi_r, 0.0), omega)
        disp = np.where(breaks, disp + start_torque / inertia * psi_r, disp)
        stuck = starting & ~breaks
    else:
        stuck = np.zeros(omega.shape, dtype=bool)
    return FrictionStep(omega=omega, displacement=disp, stuck=stuck)
