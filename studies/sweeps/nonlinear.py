"""Nonlinear robustness sweep: tracking metrics of the simulated joint over I / I_hat.

One batched simulation (:func:`studies.simulation.simulate`) with the true inertia
I = rho I_hat for every ratio rho, the controller designed for I_hat.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hinfdesign.paper.controllers import JointController
from hinfdesign.validation import require_finite_array

from studies.simulation.joint import JointParameters, TrackingMetrics, simulate

__all__ = ["SimulatedSweep", "simulated_sweep", "require_simulated_sweep_fits"]

# Bytes held per simulated joint (its parameters, state and metrics arrays, without the time series).
_JOINT_BYTES = 1000


def require_simulated_sweep_fits(ratios: int, controllers: int = 1, *, duration: float, rate_hz: float,
                                 name: str = "sim_points") -> None:
    """Refuse a simulated sweep of ``ratios`` joints per controller beyond this machine (:mod:`studies.resources`).

    Called before the ratios themselves are built, so that a size beyond memory is refused, not allocated.
    """
    from studies.resources import require_resources, simulation_seconds

    steps = duration * rate_hz
    require_resources(name, ratios, what=f"{controllers} x {ratios} joints, {steps:.0f} steps",
                      memory_bytes=ratios * _JOINT_BYTES, seconds=controllers * simulation_seconds(steps, ratios))


@dataclass(frozen=True, eq=False)
class SimulatedSweep:
    """Tracking metrics per ratio (see :class:`~studies.simulation.joint.TrackingMetrics`)."""

    controller: str
    ratios: np.ndarray
    metrics: TrackingMetrics = field(repr=False)
    description: str = ""

    def to_dict(self) -> dict:
        """The sweep as a JSON-ready dict.

        Returns
        -------
        dict
        """
        out = {"controller": self.controller, "ratios": self.ratios}
        out.update(self.metrics.to_dict())
        return out

    def __str__(self) -> str:
        stable = self.metrics.stable
        return (f"{self.controller}: simulated {self.ratios.size} ratios, {int(stable.sum())} stable; "
                f"RMS error on the stable ones {np.min(self.metrics.rms_error_rad[stable], initial=np.inf):.3g}.."
                f"{np.max(self.metrics.rms_error_rad[stable], initial=0):.3g} rad")


def simulated_sweep(controller: JointController, ratios, trajectory, *, duration: float, **options) -> SimulatedSweep:
    """Simulate ``controller`` at I = ratio * I_hat for each ratio.

    Parameters
    ----------
    controller : JointController
        The controller.
    ratios : array_like
        Inertia ratios > 0.
    trajectory
        A :mod:`studies.simulation.trajectories` object.
    duration : float
        Simulated time (s).
    **options
        Passed to :func:`studies.simulation.joint.simulate`.

    Returns
    -------
    SimulatedSweep
    """
    ratios = require_finite_array("ratios", ratios, ndim=(1,))
    require_simulated_sweep_fits(ratios.size, duration=duration, rate_hz=options.get("rate_hz", 1000.0),
                                 name="ratios")
    params = JointParameters.batch(inertia=controller.inertia_est * ratios)
    result = simulate(controller, params, trajectory, duration=duration, record=False, **options)
    return SimulatedSweep(controller=controller.name, ratios=ratios, metrics=result.metrics,
                          description=result.description)
