"""The joint's rigid-body model, paper Eq. (11): I gamma_ddot = tau, so G(s) = 1/(I s^2).

The paper's experiments use an inertia estimate I_hat = 0.71 (Section 5; the
unit is not stated, kg m^2 is assumed). The actuators' force loops (50-100 Hz,
Section 2) are not part of this design model; ``studies.simulation`` adds them.
"""

from __future__ import annotations

import control

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_positive

__all__ = ["PAPER_INERTIA_ESTIMATE", "INERTIA_RANGE", "joint_plant"]

#: I_hat of Section 5 (kg m^2 assumed).
PAPER_INERTIA_ESTIMATE = 0.71
#: Inertias whose products with the other coefficients of a design stay normal doubles (a denormal I makes
#: the coprime factors NaN and the least-squares solves that follow never converge).
INERTIA_RANGE = (1e-150, 1e150)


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
        If ``inertia`` is not a finite number in :data:`INERTIA_RANGE`.

    References
    ----------
    Boulet and Hayward, Eq. (11).
    """
    inertia = require_positive("inertia", inertia)
    if not INERTIA_RANGE[0] <= inertia <= INERTIA_RANGE[1]:
        raise InvalidArgumentError("inertia", inertia, f"a number in [{INERTIA_RANGE[0]:g}, {INERTIA_RANGE[1]:g}]")
    return control.tf([1.0], [inertia, 0.0, 0.0])
