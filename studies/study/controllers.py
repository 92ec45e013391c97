"""The controllers of a study file: each ``[[controllers]]`` table as a :class:`JointController`."""

from __future__ import annotations

import math

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.controllers import JointController, paper_controller
from hinfdesign.paper.servo import pd_design, servo_pid_design

from studies.study.config import ControllerConfig, StudyConfig, StudyFileError, controller_line

__all__ = ["build_controller", "build_controllers"]


def _pid_poles(scale: float, zeta: float, *, with_integrator: bool):
    pair = [scale * complex(-zeta, math.sqrt(max(1 - zeta**2, 0.0))),
            scale * complex(-zeta, -math.sqrt(max(1 - zeta**2, 0.0)))]
    return (*pair, complex(-scale)) if with_integrator else tuple(pair)


def build_controller(spec: ControllerConfig, inertia_est: float, *, plant: str = "",
                     rate_hz: float = 1000.0) -> JointController:
    """A :class:`JointController` from one ``[[controllers]]`` table of a study file.

    Parameters
    ----------
    spec : ControllerConfig
        The table (kind analytic, pid, pd or a synthesis method).
    inertia_est : float
        I_hat.

    plant : str
        The study's ``[plant]`` expression, the plant "synthesis" controllers are designed for.
    rate_hz : float
        The study's loop rate (``simulation.rate_hz``): a synthesised controller keeps its poles inside the band
        where Tustin at this rate is faithful, and its sampled loop is certified there.

    Returns
    -------
    JointController
        Named as the table names it.
    """
    if spec.kind == "analytic":
        controller = paper_controller("hinf", inertia_est=inertia_est, omega_a=spec.omega_a)
    elif spec.kind == "pid":
        design = servo_pid_design(poles=_pid_poles(spec.pole_scale_rad_s, spec.zeta, with_integrator=True),
                                  inertia_est=inertia_est)
        controller = JointController("pid", design.controller, inertia_est, design=design)
    elif spec.kind == "pd":
        design = pd_design(poles=_pid_poles(spec.pole_scale_rad_s, spec.zeta, with_integrator=False),
                           inertia_est=inertia_est)
        controller = JointController("pd", design.controller, inertia_est, design=design)
    elif spec.kind == "file":
        from studies.design_file import load_design
        controller = load_design(spec.file).joint_controller(inertia_est)
    else:
        from studies.study.synthesis import synthesised_controller
        controller = synthesised_controller(spec, inertia_est, plant=plant, rate_hz=rate_hz)
    return JointController(spec.name, controller.feedback, inertia_est, controller.feedforward, controller.design)


def build_controllers(config: StudyConfig) -> dict[str, JointController]:
    """Every controller of the study, by name.

    Parameters
    ----------
    config : StudyConfig
        The study.

    Returns
    -------
    dict of str to JointController
    """
    controllers = {}
    for spec in config.controllers:
        try:
            controllers[spec.name] = build_controller(spec, config.inertia.estimate, plant=config.plant.expression,
                                                 rate_hz=config.simulation.rate_hz)
        except InvalidArgumentError as exc:
            if isinstance(exc, StudyFileError):
                raise
            raise StudyFileError(f"{config.source or '<study>'}, line {controller_line(config, spec.name)}: "
                                 f"controller {spec.name!r} cannot be designed: {' '.join(str(exc).split())}") \
                from None
    return controllers
