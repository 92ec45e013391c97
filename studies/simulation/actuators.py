r"""Force-controlled actuator models for the joint simulator (Boulet and Hayward, Section 2).

Section 2: "The force-controlled nonlinear hydraulic actuators can be considered
as linear voltage-to-force transducers ... The closed-loop force bandwidth of
the actuators was experimentally determined to be between 50 Hz for large
amplitudes (up to 510 N) and 100 Hz for small amplitudes (20 N)."

:class:`HydraulicActuator` models each actuator's force loop as the first-order lag

    f_dot = omega_b(A) (sat(f_cmd) - f),    sat(u) = clip(u, -f_max, f_max),

whose bandwidth omega_b falls linearly with the amplitude A = |sat(f_cmd)| from
100 Hz at 20 N to 50 Hz at 510 N (held constant outside that range), times a
``bandwidth_scale`` (1 nominal; Monte Carlo varies it). A first-order loop is
the simplest linear model with the measured -3 dB bandwidth; the amplitude
dependence is the "nonlinear" part. An optional rate limit bounds |f_dot|.

Over one integration step h with the command held (zero-order hold), the lag
has the exact solution f(t) = f_t + (f_0 - f_t) e^{-omega t}, and the joint
needs its mean and its double integral (:meth:`HydraulicActuator.step`):

    mean   = f_t + (f_0 - f_t) (1 - E)/(omega h),                E = e^{-omega h},
    double = f_t + (f_0 - f_t) 2 (omega h - 1 + E)/(omega h)^2,  int_0^h int_0^s f = h^2/2 double.

With a rate limit the clipped force is not exponential; mean and double are then
the trapezoid values of the clipped path (first order in h).

:class:`IdealActuator` delivers the commanded force exactly, without limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from allocation.kinematics import ACTUATOR_FORCE_LIMIT_N
from hinfdesign.validation import require_positive

__all__ = ["ActuatorStep", "HydraulicActuator", "IdealActuator", "ACTUATOR_MODELS", "make_actuator"]

#: Section 2: small-amplitude (20 N) and large-amplitude (510 N) force bandwidths.
SMALL_AMPLITUDE_N, SMALL_AMPLITUDE_BANDWIDTH_HZ = 20.0, 100.0
LARGE_AMPLITUDE_N, LARGE_AMPLITUDE_BANDWIDTH_HZ = 510.0, 50.0

ACTUATOR_MODELS = ("hydraulic", "ideal")
_BANDWIDTH_SLOPE = (LARGE_AMPLITUDE_BANDWIDTH_HZ - SMALL_AMPLITUDE_BANDWIDTH_HZ) / (LARGE_AMPLITUDE_N - SMALL_AMPLITUDE_N)
# The constants of :meth:`HydraulicActuator.advance` as 0-d arrays: called once per simulated
# step on small batches, its cost is call overhead, and numpy broadcasts 0-d arrays faster
# than Python floats (same values, same results).
_SMALL_N, _LARGE_N, _ONE, _TWO = (np.array(v) for v in (SMALL_AMPLITUDE_N, LARGE_AMPLITUDE_N, 1.0, 2.0))


@dataclass(frozen=True)
class ActuatorStep:
    """Forces over one integration step: ``final`` at its end, ``mean`` and ``double`` (module docstring)."""

    final: np.ndarray
    mean: np.ndarray
    double: np.ndarray
    saturated: np.ndarray


@dataclass(frozen=True)
class HydraulicActuator:
    """Amplitude-dependent first-order force loop with saturation (Section 2; module docstring).

    Parameters
    ----------
    force_limit : float
        Saturation |f| <= force_limit in N (510 N, Section 2).
    rate_limit : float or None
        Optional bound on |f_dot| in N/s.
    """

    force_limit: float = ACTUATOR_FORCE_LIMIT_N
    rate_limit: float | None = None
    name = "hydraulic"

    def __post_init__(self):
        object.__setattr__(self, "force_limit", require_positive("force_limit", self.force_limit))
        if self.rate_limit is not None:
            object.__setattr__(self, "rate_limit", require_positive("rate_limit", self.rate_limit))
        object.__setattr__(self, "_limits", (np.array(-self.force_limit), np.array(self.force_limit)))

    @staticmethod
    def bandwidth_hz(amplitude, *, bandwidth_scale=1.0) -> np.ndarray:
        """-3 dB bandwidth in Hz at force amplitude ``amplitude`` (N): 100 Hz at 20 N, 50 Hz at 510 N.

        Linear in the amplitude between those two points and constant outside them (Section 2).

        Parameters
        ----------
        amplitude : array_like
            Force amplitudes (N).
        bandwidth_scale : float or array_like, optional
            A factor on the bandwidth.

        Returns
        -------
        numpy.ndarray
        """
        a = np.minimum(np.maximum(np.abs(amplitude), SMALL_AMPLITUDE_N), LARGE_AMPLITUDE_N)
        return (SMALL_AMPLITUDE_BANDWIDTH_HZ + _BANDWIDTH_SLOPE * (a - SMALL_AMPLITUDE_N)) * bandwidth_scale

    def step(self, force, command, h: float, *, bandwidth_scale=1.0) -> ActuatorStep:
        """Advance the forces ``force`` by ``h`` seconds under the held ``command`` (same shapes).

        Parameters
        ----------
        force : array_like
            Forces at the start of the step (N).
        command : array_like
            The commanded forces, held over the step (N).
        h : float
            Step (s).
        bandwidth_scale : float or array_like, optional
            A factor on the bandwidth.

        Returns
        -------
        ActuatorStep
        """
        return self.advance(force, command, h, self.omega_h_coefficients(h, bandwidth_scale))

    @staticmethod
    def omega_h_coefficients(h: float, bandwidth_scale=1.0) -> tuple:
        """(c0, c1) with omega h = c0 + c1 A for A clipped to [20, 510] N (the linear law, times 2 pi h).

        Parameters
        ----------
        h : float
            Step (s).
        bandwidth_scale : float or array_like, optional
            A factor on the bandwidth.

        Returns
        -------
        tuple
            (c0, c1).
        """
        scale = 2.0 * math.pi * h * np.asarray(bandwidth_scale, dtype=float)
        return (scale * (SMALL_AMPLITUDE_BANDWIDTH_HZ - _BANDWIDTH_SLOPE * SMALL_AMPLITUDE_N),
                scale * _BANDWIDTH_SLOPE)

    def advance(self, force, command, h: float, coefficients: tuple) -> ActuatorStep:
        """:meth:`step` with the coefficients of :meth:`omega_h_coefficients` computed once per run.

        Parameters
        ----------
        force, command : array_like
            As :meth:`step`.
        h : float
            Step (s).
        coefficients : tuple
            From :meth:`omega_h_coefficients`.

        Returns
        -------
        ActuatorStep
        """
        low, high = self._limits
        target = np.minimum(np.maximum(command, low), high)
        saturated = target != command
        amplitude = np.minimum(np.maximum(np.abs(target), _SMALL_N), _LARGE_N)
        omega_h = coefficients[0] + coefficients[1] * amplitude
        decay = np.exp(-omega_h)
        gap = force - target
        final = target + gap * decay
        if self.rate_limit is None:
            phi1 = (_ONE - decay) / omega_h
            mean = target + gap * phi1
            double = target + gap * (_TWO * (_ONE - phi1) / omega_h)  # 2 (omega h - 1 + E)/(omega h)^2
        else:
            bound = self.rate_limit * h
            final = force + np.minimum(np.maximum(final - force, -bound), bound)
            mean = 0.5 * (force + final)
            double = (2.0 * force + final) / 3.0
        return ActuatorStep(final=final, mean=mean, double=double, saturated=saturated)

    def __str__(self) -> str:
        rate = "no rate limit" if self.rate_limit is None else f"rate limit {self.rate_limit:g} N/s"
        return (f"hydraulic force loop: {SMALL_AMPLITUDE_BANDWIDTH_HZ:g} Hz at {SMALL_AMPLITUDE_N:g} N to "
                f"{LARGE_AMPLITUDE_BANDWIDTH_HZ:g} Hz at {LARGE_AMPLITUDE_N:g} N, saturation "
                f"+-{self.force_limit:g} N, {rate}")


@dataclass(frozen=True)
class IdealActuator:
    """Forces exactly as commanded: no dynamics, no saturation."""

    name = "ideal"

    def step(self, force, command, h: float, *, bandwidth_scale=1.0) -> ActuatorStep:
        """The commanded forces, reached at once (parameters as :meth:`HydraulicActuator.step`).

        Returns
        -------
        ActuatorStep
            Every force equal to ``command``, never saturated.
        """
        return self.advance(force, command, h, ())

    @staticmethod
    def omega_h_coefficients(h: float, bandwidth_scale=1.0) -> tuple:
        """No coefficients: the ideal actuator has no dynamics (parameters as :meth:`HydraulicActuator.omega_h_coefficients`).

        Returns
        -------
        tuple
            ``()``.
        """
        return ()

    def advance(self, force, command, h: float, coefficients: tuple) -> ActuatorStep:
        """:meth:`step` (parameters as :meth:`HydraulicActuator.advance`).

        Returns
        -------
        ActuatorStep
        """
        command = np.asarray(command, dtype=float)
        return ActuatorStep(final=command, mean=command, double=command,
                            saturated=np.zeros(command.shape, dtype=bool))

    def __str__(self) -> str:
        return "ideal actuators (forces as commanded, no limits)"


def make_actuator(name: str, *, rate_limit: float | None = None,
                  force_limit: float = ACTUATOR_FORCE_LIMIT_N) -> HydraulicActuator | IdealActuator:
    """The actuator model ``name``.

    Parameters
    ----------
    name : {"hydraulic", "ideal"}
        The model.
    rate_limit : float, optional
        Bound on |f_dot| (N/s) of the hydraulic model.
    force_limit : float, optional
        Saturation (N) of the hydraulic model, default 510 (Section 2).

    Returns
    -------
    HydraulicActuator or IdealActuator

    Raises
    ------
    InvalidArgumentError
        For an unknown name or a non-positive limit.
    """
    from hinfdesign.validation import require_choice

    require_choice("actuator", name, ACTUATOR_MODELS)
    if name == "ideal":
        return IdealActuator()
    return HydraulicActuator(force_limit=force_limit, rate_limit=rate_limit)
