"""The three controllers of the paper as one type: feedback C(s) plus acceleration feedforward.

Figure 3's loop: tau = I_ff gamma_ddot_des + C(s) (gamma_des - gamma_m), with
I_ff = I_hat when acceleration feedforward is used (Section 5 uses it with
every controller) and 0 otherwise. ``paper_controller`` builds:

- ``"hinf"``: the lead controller of Eq. (22) (:mod:`hinfdesign.paper.analytic`);
- ``"pid"``: the robust-servomechanism PID of Eqs. (12)-(17) (:mod:`hinfdesign.paper.servo`);
- ``"pd"``: the baseline PD of Figure 4.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control

from hinfdesign.paper.analytic import analytic_hinf_design
from hinfdesign.paper.plant import PAPER_INERTIA_ESTIMATE
from hinfdesign.paper.servo import DEFAULT_PD_POLES, DEFAULT_PID_POLES, pd_design, servo_pid_design
from hinfdesign.validation import require_choice, require_positive
from hinfdesign.paper.weights import PAPER_OMEGA_A

__all__ = ["CONTROLLER_NAMES", "JointController", "paper_controller"]

CONTROLLER_NAMES = ("hinf", "pid", "pd")


@dataclass(frozen=True)
class JointController:
    """A joint-angle controller designed for the inertia estimate I_hat.

    Attributes
    ----------
    name : str
        Short name ("hinf", "pid", "pd", or a user's label).
    feedback : control.TransferFunction or control.StateSpace
        C(s), acting on the error gamma_des - gamma_m and producing torque.
    inertia_est : float
        I_hat, the inertia the design assumed.
    feedforward : bool
        Whether I_hat gamma_ddot_des is added to the torque (Section 5).
    design : object
        The design record it came from (``AnalyticDesign``, ``ServoPIDDesign``, ...).
    """

    name: str
    feedback: control.TransferFunction | control.StateSpace
    inertia_est: float
    feedforward: bool = True
    design: object = field(default=None, compare=False)

    def __str__(self) -> str:
        return f"{self.name} controller (I_hat = {self.inertia_est:g}, feedforward {'on' if self.feedforward else 'off'})"


def paper_controller(name: str, *, inertia_est: float = PAPER_INERTIA_ESTIMATE, omega_a: float = PAPER_OMEGA_A,
                     pid_poles=DEFAULT_PID_POLES, pd_poles=DEFAULT_PD_POLES, feedforward: bool = True
                     ) -> JointController:
    """The paper's controller ``name`` designed for ``inertia_est``.

    Parameters
    ----------
    name : {"hinf", "pid", "pd"}
        The lead of Eq. (22), the servo PID of Eqs. (12)-(17), or the baseline PD of Eq. (12).
    inertia_est : float, optional
        I_hat, default 0.71.
    omega_a : float, optional
        The H-infinity weight's corner (rad/s), default 15 (``"hinf"`` only).
    pid_poles, pd_poles : sequence of complex, optional
        Closed-loop poles of the PID and of the PD (module :mod:`hinfdesign.paper.servo`).
    feedforward : bool, optional
        Add the acceleration feedforward I_hat gamma_ddot_des.

    Returns
    -------
    JointController

    Raises
    ------
    InvalidArgumentError
        For an unknown ``name`` or invalid design parameters.
    """
    require_choice("controller", name, CONTROLLER_NAMES)
    inertia_est = require_positive("inertia_est", inertia_est)
    if name == "hinf":
        design = analytic_hinf_design(omega_a=omega_a, inertia_est=inertia_est)
    elif name == "pid":
        design = servo_pid_design(poles=pid_poles, inertia_est=inertia_est)
    else:
        design = pd_design(poles=pd_poles, inertia_est=inertia_est)
    return JointController(name=name, feedback=design.controller, inertia_est=inertia_est,
                           feedforward=feedforward, design=design)
