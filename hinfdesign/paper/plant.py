"""The joint's rigid-body model, paper Eq. (11): I gamma_ddot = tau, so G(s) = 1/(I s^2).

The paper's experiments use an inertia estimate I_hat = 0.71 (Section 5; the
unit is not stated, kg m^2 is assumed). The actuators' force loops (50-100 Hz,
Section 2) are not part of this design model; ``studies.simulation`` adds them.
"""

from __future__ import annotations

import control

from hinfdesign.validation import require_positive

__all__ = ["PAPER_INERTIA_ESTIMATE", "joint_plant"]

#: I_hat of Section 5 (kg m^2 assumed).
PAPER_INERTIA_ESTIMATE = 0.71


def joint_plant(inertia: float = PAPER_INERTIA_ESTIMATE) -> control.TransferFunction:
    """G(s) = 1 / (I s^2), paper Eq. (11).

    Parameters
    ----------
    inertia : float
        Joint and load inertia I > 0.

    Returns
    -------
    control.TransferFunction

    Raises
    ------
    InvalidArgumentError
        If ``inertia`` is not a finite number > 0.

    References
    ----------
    Boulet and Hayward, Eq. (11).
    """
    inertia = require_positive("inertia", inertia)
    return control.tf([1.0], [inertia, 0.0, 0.0])
