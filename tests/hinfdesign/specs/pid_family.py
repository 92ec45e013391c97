"""Shared controllers for the specs tests: the servo PID of Eqs. (12)-(17) at a pole scale."""

import numpy as np

from hinfdesign.paper.servo import servo_pid_design


def servo_pid(scale: float, inertia_est: float, damping: float = 0.9):
    """The PID whose closed-loop poles are scale (-zeta +/- j sqrt(1 - zeta^2)) and -scale (servo.py's family)."""
    pair = scale * (-damping + 1j * np.sqrt(1.0 - damping**2))
    return servo_pid_design(poles=(pair, pair.conjugate(), -scale), inertia_est=inertia_est)
