r"""PID control from robust servomechanism theory, paper Eqs. (12)-(17), and the baseline PD.

Reconstruction of the OCR-damaged equations
-------------------------------------------
Eq. (12): I gamma_ddot = I_hat (-K_d gamma_dot_m - K_p gamma_m + K_p u).
Eq. (13) reads "K_p(u - u_d) = (I/I_hat) gamma_ddot_ddot - ..."; the doubled
accent is OCR noise. Dividing Eq. (12) by I_hat and subtracting the reference
that defines u_d, K_p u_d = gamma_ddot_des + K_d gamma_dot_des + K_p gamma_des,
gives the reading taken here:

    K_p (u - u_d) = (I/I_hat) gamma_ddot - gamma_ddot_des
                    + K_d (gamma_dot_m - gamma_dot_des) + K_p (gamma_m - gamma_des).

With y = gamma - gamma_des and v = u - u_d this is Eq. (14),
y_ddot + K_d y_dot + K_p y = K_p v - e. The robust part is a state feedback
v = -(K_1 z + K_2 y + K_3 y_dot) on the augmented state x = [z, y, y_dot] in R^3
with z_dot = y (the integral of the error), placing the three closed-loop poles:

    x_dot = A x + B v,  A = [[0, 1, 0], [0, 0, 1], [0, -K_p, -K_d]],  B = [0, 0, K_p]^T,
    det(sI - A + B K) = s^3 + (K_d + K_p K_3) s^2 + K_p (1 + K_2) s + K_p K_1.

Eqs. (16)-(17) are split across two lines by the OCR; read as one control law:

    tau = I_hat [gamma_ddot_des + Kt_p e + Kt_d e_dot + Kt_i int_0^t e],  e = gamma_des - gamma_m,
    Kt_p = K_p (1 + K_2),  Kt_d = K_d + K_p K_3,  Kt_i = K_p K_1.

The feedback part is C(s) = I_hat (Kt_d s^2 + Kt_p s + Kt_i)/s acting on the
error; the feedforward part is I_hat gamma_ddot_des (used with every controller
in Section 5).

Default poles
-------------
The paper gives margins, not poles: a lower gain margin of about -18 dB and a
phase margin of 70 degrees. With the closed-loop characteristic polynomial
(s + w)(s^2 + 2 zeta w s + w^2), Routh on s^3 + g(Kt_d s^2 + Kt_p s + Kt_i)
gives stability iff g > Kt_i/(Kt_d Kt_p) = 1/(1 + 2 zeta)^2 (independent of w):
zeta = 0.9 gives 20 log10(1/2.8^2) = -17.9 dB, and the phase margin is then
69.9 degrees. The scale w = 10 rad/s keeps the PID faster than the H-infinity
loop at low frequency (Figure 4: the H-infinity design has the largest |S|),
far below the actuators' 50-100 Hz force bandwidth. The baseline PD places
the complex pair alone (the first stage of the design, Eq. 12).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.plant import PAPER_INERTIA_ESTIMATE
from hinfdesign.validation import require_finite_array, require_positive

__all__ = [
    "DEFAULT_PID_POLES",
    "DEFAULT_PD_POLES",
    "PDDesign",
    "ServoPIDDesign",
    "pd_design",
    "servo_pid_design",
]

_SCALE_RAD_S = 10.0
_ZETA = 0.9
_PAIR = _SCALE_RAD_S * np.array([-_ZETA + 1j * np.sqrt(1 - _ZETA**2), -_ZETA - 1j * np.sqrt(1 - _ZETA**2)])
#: Closed-loop poles of the baseline PD (rad/s): the complex pair, zeta = 0.9, |p| = 10.
DEFAULT_PD_POLES = tuple(complex(p) for p in _PAIR)
#: Closed-loop poles of the servo PID (rad/s): the PD pair plus a real pole at -10.
DEFAULT_PID_POLES = (*DEFAULT_PD_POLES, complex(-_SCALE_RAD_S))


@dataclass(frozen=True)
class PDDesign:
    """PD state feedback of Eq. (12): tau = I_hat (K_p e + K_d e_dot + gamma_ddot_des)."""

    poles: tuple[complex, ...]
    inertia_est: float
    kp: float
    kd: float
    controller: control.TransferFunction

    def __str__(self) -> str:
        return (f"PD (poles {', '.join(f'{p:.4g}' for p in self.poles)}; I_hat = {self.inertia_est:g}): "
                f"K_p = {self.kp:.6g}, K_d = {self.kd:.6g}")


@dataclass(frozen=True)
class ServoPIDDesign:
    """The robust-servomechanism PID of Eqs. (12)-(17) (module docstring for the derivation).

    Attributes
    ----------
    pd : PDDesign
        The first-stage PD (gains K_p, K_d of Eq. 12).
    augmented_gains : tuple of float
        (K_1, K_2, K_3), the state feedback in the augmented space R^3.
    kp, kd, ki : float
        The combined gains Kt_p, Kt_d, Kt_i of Eqs. (16)-(17).
    controller : control.TransferFunction
        C(s) = I_hat (Kt_d s^2 + Kt_p s + Kt_i)/s (improper: an ideal PID).
    """

    poles: tuple[complex, ...]
    inertia_est: float
    pd: PDDesign
    augmented_gains: tuple[float, float, float]
    kp: float
    kd: float
    ki: float
    controller: control.TransferFunction

    @property
    def lower_gain_ratio(self) -> float:
        """Kt_i/(Kt_d Kt_p): the loop is stable iff the gain factor exceeds this (Routh)."""
        return self.ki / (self.kd * self.kp)

    def __str__(self) -> str:
        return (f"Servo PID (poles {', '.join(f'{p:.4g}' for p in self.poles)}; I_hat = {self.inertia_est:g}): "
                f"Kt_p = {self.kp:.6g}, Kt_d = {self.kd:.6g}, Kt_i = {self.ki:.6g}")


def pd_design(*, poles=DEFAULT_PD_POLES, inertia_est: float = PAPER_INERTIA_ESTIMATE) -> PDDesign:
    """Place the two poles of y_ddot + K_d y_dot + K_p y = 0 (Eq. 14 with v = e = 0).

    Parameters
    ----------
    poles : sequence of 2 complex, optional
        Closed-loop poles (rad/s), conjugate-closed, in the open left half-plane.
    inertia_est : float, optional
        I_hat.

    Returns
    -------
    PDDesign
        K_p = p_1 p_2 and K_d = -(p_1 + p_2), and C(s) = I_hat (K_d s + K_p).

    Raises
    ------
    InvalidArgumentError
        If the poles are not two stable, conjugate-closed values, or I_hat <= 0.

    References
    ----------
    Boulet and Hayward, Eqs. (12) and (14).
    """
    inertia_est = require_positive("inertia_est", inertia_est)
    poles_arr = _stable_conjugate_poles("poles", poles, count=2)
    _, kd, kp = np.real(np.poly(poles_arr))
    controller = control.tf(inertia_est * np.array([kd, kp]), [1.0])
    return PDDesign(poles=tuple(complex(p) for p in poles_arr), inertia_est=inertia_est,
                    kp=float(kp), kd=float(kd), controller=controller)


def servo_pid_design(*, poles=DEFAULT_PID_POLES, pd_poles=None,
                     inertia_est: float = PAPER_INERTIA_ESTIMATE) -> ServoPIDDesign:
    """Design the PID of Eqs. (12)-(17) by pole placement in the augmented space R^3.

    Parameters
    ----------
    poles : sequence of 3 complex
        Closed-loop poles of the PID loop (rad/s), conjugate-closed, in the open left half-plane.
    pd_poles : sequence of 2 complex, optional
        Poles of the first-stage PD; default: the two poles of ``poles`` with the
        largest imaginary part magnitude (the complex pair for the defaults).
    inertia_est : float
        I_hat.

    Returns
    -------
    ServoPIDDesign
        The PD stage, the augmented gains (K_1, K_2, K_3) and the combined gains of Eqs. (16)-(17).

    Raises
    ------
    InvalidArgumentError
        If the poles are not stable and conjugate-closed, or I_hat <= 0.

    References
    ----------
    Boulet and Hayward, Eqs. (12)-(17) (module docstring for the reconstruction).
    """
    inertia_est = require_positive("inertia_est", inertia_est)
    poles_arr = _stable_conjugate_poles("poles", poles, count=3)
    if pd_poles is None:
        order = np.argsort(-np.abs(poles_arr.imag), kind="stable")
        pd_poles = poles_arr[order[:2]]
    pd = pd_design(poles=pd_poles, inertia_est=inertia_est)
    a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -pd.kp, -pd.kd]])
    b = np.array([[0.0], [0.0], [pd.kp]])
    k1, k2, k3 = np.real(control.acker(a, b, poles_arr)).ravel()
    kp = pd.kp * (1.0 + k2)
    kd = pd.kd + pd.kp * k3
    ki = pd.kp * k1
    controller = control.tf(inertia_est * np.array([kd, kp, ki]), [1.0, 0.0])
    return ServoPIDDesign(poles=tuple(complex(p) for p in poles_arr), inertia_est=inertia_est, pd=pd,
                          augmented_gains=(float(k1), float(k2), float(k3)),
                          kp=float(kp), kd=float(kd), ki=float(ki), controller=controller)


def _stable_conjugate_poles(name: str, poles, *, count: int) -> np.ndarray:
    try:
        arr = np.asarray(poles, dtype=complex).ravel()
    except (TypeError, ValueError):
        raise InvalidArgumentError(name, poles, f"{count} complex numbers") from None
    allowed = f"{count} finite poles with negative real part, closed under conjugation"
    if arr.size != count or not np.all(np.isfinite(arr)) or not np.all(arr.real < 0):
        raise InvalidArgumentError(name, poles, allowed)
    if not np.allclose(np.sort_complex(arr), np.sort_complex(arr.conj()), rtol=1e-9, atol=0):
        raise InvalidArgumentError(name, poles, allowed)
    require_finite_array(name, arr.real)
    return arr
