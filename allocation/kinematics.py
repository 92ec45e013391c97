"""Kinematics of the dual-actuator joint (Boulet and Hayward, Sec. 3, Eqs. 1-7).

The joint is described by the separating angle ``psi``, the crank arm length
``r`` and the shortest actuator length ``k``; ``lambda = r + k`` (Fig. 2).

Valid angle range
-----------------
Each length stays in ``[k, k + 2 r]`` for every angle, but the arccos of
Eq. 3 returns ``|gamma|`` in ``[0, pi]`` and that of Eq. 4 returns
``|psi - gamma|``. Eq. 3 is therefore exact on ``[0, pi]`` and Eq. 4 on
``[psi - pi, psi]``. Using the identity

    cos(gamma) - cos(psi - gamma) = -2 sin(psi / 2) sin(gamma - psi / 2),

``rho1 > rho2`` exactly when ``gamma`` lies in ``(psi/2, psi/2 + pi)``. The
paper's rule (Eq. 3 when ``rho1 > rho2``, else Eq. 4) thus recovers ``gamma``
on ``[psi - pi, psi/2]`` with Eq. 4 and on ``(psi/2, pi]`` with Eq. 3, i.e. on

    VALID RANGE = [psi - pi, pi]          (for 0 < psi < pi),

where ``rho1`` reaches ``k + 2 r`` at ``gamma = pi`` and ``rho2`` reaches it
at ``gamma = psi - pi``. This is the range the class accepts.

Rank of the Jacobian
--------------------
``j1 = 0`` only at ``gamma in {0, pi}`` and ``j2 = 0`` only at
``gamma in {psi, psi - pi}`` (mod 2 pi). Both vanish together iff ``psi`` is
a multiple of ``pi``; hence ``J^T`` has rank one on the whole valid range iff
``psi`` is not a multiple of ``pi``. ``psi`` in ``(pi, 2 pi)`` is the mirror
image of ``2 pi - psi`` with the actuators relabelled, so the class accepts
``0 < psi < pi`` only.

Default geometry
----------------
The paper gives no dimensions. :data:`DEFAULT_GEOMETRY` takes ``psi = 90 deg``,
``r = 0.05 m``, ``k = 0.20 m`` (actuator stroke ``2 r = 0.10 m``). The moment
arm ``|j_i|`` peaks at ``r`` when an actuator is tangent to the crank circle.
With the actuators' 510 N (Sec. 2) the infinity-norm torque capacity
``510 (|j1| + |j2|)`` is 41.4 N m at mid range (``gamma = psi/2``) and at least
25.0 N m over the valid range: a plausible small robot joint that, with the
paper's inertia of 0.71 kg m^2, accelerates at up to about 58 rad/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_finite_array, require_positive

__all__ = ["JointGeometry", "DEFAULT_GEOMETRY", "ACTUATOR_FORCE_LIMIT_N"]

#: Largest force of the paper's hydraulic actuators (Sec. 2), in newtons.
ACTUATOR_FORCE_LIMIT_N = 510.0

# Slack on the valid range and on the length range: round-off of a round trip
# gamma -> rho -> gamma at an end point is a few ulps, far below this.
_ANGLE_SLACK = 1e-9
_LENGTH_SLACK_REL = 1e-12


@dataclass(frozen=True)
class JointGeometry:
    """Geometry of the joint of Fig. 2.

    Parameters
    ----------
    psi : float
        Separating angle in rad, ``0 < psi < pi`` (see the module docstring).
    crank : float
        Crank arm length ``r`` in m, > 0.
    min_length : float
        Shortest actuator length ``k`` in m, > 0.
    """

    psi: float
    crank: float
    min_length: float

    def __post_init__(self):
        psi = float(np.asarray(self.psi)) if np.ndim(self.psi) == 0 and _is_number(self.psi) else None
        if psi is None or not math.isfinite(psi) or not 0.0 < psi < math.pi:
            raise InvalidArgumentError(
                "psi", self.psi, "a separating angle in (0, pi) rad: a multiple of pi makes J^T "
                "rank deficient, and (pi, 2 pi) is the mirror image of (0, pi)")
        object.__setattr__(self, "psi", psi)
        object.__setattr__(self, "crank", require_positive("crank", self.crank))
        object.__setattr__(self, "min_length", require_positive("min_length", self.min_length))

    @property
    def lam(self) -> float:
        """``lambda = r + k``, the distance from the joint axis to an actuator's base."""
        return self.crank + self.min_length

    @property
    def max_length(self) -> float:
        """Longest actuator length ``k + 2 r``."""
        return self.min_length + 2.0 * self.crank

    @property
    def angle_range(self) -> tuple[float, float]:
        """Valid joint angles ``(psi - pi, pi)`` where the sensor rule inverts Eqs. 1-2."""
        return (self.psi - math.pi, math.pi)

    def lengths(self, gamma) -> tuple[np.ndarray, np.ndarray]:
        """Actuator lengths ``rho1, rho2`` at joint angle ``gamma`` (Eqs. 1-2).

        Parameters
        ----------
        gamma : array_like
            Joint angles (rad).

        Returns
        -------
        rho1, rho2 : numpy.ndarray
            Lengths (m), the shape of ``gamma``.
        """
        g = self._angles(gamma)
        lam, r = self.lam, self.crank
        rho1 = np.sqrt(lam**2 + r**2 - 2.0 * lam * r * np.cos(g))
        rho2 = np.sqrt(lam**2 + r**2 - 2.0 * lam * r * np.cos(self.psi - g))
        return rho1, rho2

    def angle_from_lengths(self, rho1, rho2) -> np.ndarray:
        """Joint angle from the two measured lengths (Eqs. 3-4 and the sensor rule).

        Eq. 3 when ``rho1 > rho2``, otherwise Eq. 4. Eq. 3's arccos gives
        ``|gamma|``; the rule only uses it when ``gamma`` is in ``(psi/2, pi]``,
        where ``gamma > 0``, so ``gamma = |gamma|``. Likewise Eq. 4 is only used
        when ``psi - gamma >= psi/2 > 0``. The rule is what removes the sign
        ambiguity, and it also keeps each arccos away from its steep end at the
        actuator's shortest length (``gamma = 0`` for Eq. 3, ``gamma = psi`` for
        Eq. 4), where ``d gamma / d rho`` is unbounded.

        Parameters
        ----------
        rho1, rho2 : array_like
            Measured lengths (m).

        Returns
        -------
        numpy.ndarray
            Joint angles (rad) in :attr:`angle_range`.
        """
        r1 = self._lengths("rho1", rho1)
        r2 = self._lengths("rho2", rho2)
        r1, r2 = np.broadcast_arrays(r1, r2)
        lam, r = self.lam, self.crank
        c1 = np.clip((lam**2 + r**2 - r1**2) / (2.0 * lam * r), -1.0, 1.0)
        c2 = np.clip((lam**2 + r**2 - r2**2) / (2.0 * lam * r), -1.0, 1.0)
        return np.where(r1 > r2, np.arccos(c1), self.psi - np.arccos(c2))  # Eq. 3 / Eq. 4

    def jacobian(self, gamma) -> np.ndarray:
        """``J = d rho / d gamma`` (Eq. 7); the joint torque is ``tau = J^T f`` (Eq. 6).

        Parameters
        ----------
        gamma : array_like
            Joint angles (rad).

        Returns
        -------
        numpy.ndarray, shape gamma.shape + (2,)
            (m / rad).
        """
        g = self._angles(gamma)
        rho1, rho2 = self.lengths(g)
        lam_r = self.lam * self.crank
        return np.stack([lam_r * np.sin(g) / rho1, -lam_r * np.sin(self.psi - g) / rho2], axis=-1)

    def _angles(self, gamma) -> np.ndarray:
        g = require_finite_array("gamma", gamma)
        low, high = self.angle_range
        if np.any(g < low - _ANGLE_SLACK) or np.any(g > high + _ANGLE_SLACK):
            raise InvalidArgumentError("gamma", gamma, f"angles in the valid range [{low:.6g}, {high:.6g}] rad "
                                                       "(psi - pi .. pi)")
        return g

    def _lengths(self, name: str, rho) -> np.ndarray:
        arr = require_finite_array(name, rho)
        slack = _LENGTH_SLACK_REL * self.max_length
        if np.any(arr < self.min_length - slack) or np.any(arr > self.max_length + slack):
            raise InvalidArgumentError(name, rho, f"lengths in [k, k + 2 r] = [{self.min_length:g}, "
                                                  f"{self.max_length:g}] m")
        return arr

    def describe(self) -> str:
        """The geometry in words, for reports and terminals."""
        low, high = self.angle_range
        return (f"separating angle psi = {math.degrees(self.psi):.6g} deg, crank r = {self.crank:g} m, shortest "
                f"actuator length k = {self.min_length:g} m; valid angles {low:.4g} to {high:.4g} rad")

    def __str__(self) -> str:
        low, high = self.angle_range
        return (f"JointGeometry(psi={math.degrees(self.psi):.6g} deg, r={self.crank:g} m, k={self.min_length:g} m; "
                f"angles {low:.4g}..{high:.4g} rad)")


def _is_number(value) -> bool:
    """A real number (not a bool), also as a 0-d numpy array such as ``np.array(1.0)``."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    return not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))


#: A plausible geometry (the paper gives none): see the module docstring.
DEFAULT_GEOMETRY = JointGeometry(psi=math.pi / 2, crank=0.05, min_length=0.20)
