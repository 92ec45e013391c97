"""Shared pieces of the specs tests: the PID family of Eqs. (12)-(17), a short reference, a brute-force sweep."""

import control
import numpy as np

from hinfdesign.paper.servo import servo_pid_design


def servo_pid(scale: float, inertia_est: float, damping: float = 0.9):
    """The PID whose closed-loop poles are scale (-zeta +/- j sqrt(1 - zeta^2)) and -scale (servo.py's family)."""
    pair = scale * (-damping + 1j * np.sqrt(1.0 - damping**2))
    return servo_pid_design(poles=(pair, pair.conjugate(), -scale), inertia_est=inertia_est)


def quintic_move(*, amplitude: float = 0.5, rest: float = 0.25, move: float = 1.0, hold: float = 1.0,
                 rate_hz: float = 500.0):
    """(t, r): rest, one quintic rest-to-rest move 10 x^3 - 15 x^4 + 6 x^5 of ``amplitude`` rad, hold."""
    t = np.arange(0.0, rest + move + hold, 1.0 / rate_hz)
    x = np.clip((t - rest) / move, 0.0, 1.0)
    return t, amplitude * (10 * x**3 - 15 * x**4 + 6 * x**5)


def brute_force_peaks(model, feedback, inertias, omega):
    """max |S| and max |T| over the inertia x frequency grid, from python-control closed loops."""
    peak_s = peak_t = 0.0
    for inertia in inertias:
        loop = model.loop(feedback, inertia)
        s = np.abs(control.frequency_response(control.feedback(1, loop), omega).complex).ravel()
        t = np.abs(control.frequency_response(control.feedback(loop, 1), omega).complex).ravel()
        peak_s, peak_t = max(peak_s, s.max()), max(peak_t, t.max())
    return peak_s, peak_t
