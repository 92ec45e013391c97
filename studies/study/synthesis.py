"""Controllers of kind "synthesis" in a study file: a numerical design, certified, as a JointController."""

from __future__ import annotations

from hinfdesign.paper.controllers import JointController
from hinfdesign.synthesis.problem import mixed_sensitivity_problem
from hinfdesign.paper.plant import joint_plant
from hinfdesign.paper.weights import sensitivity_weight

__all__ = ["synthesised_controller"]


def synthesised_controller(spec, inertia_est: float, *, plant: str = "") -> JointController:
    """Design ``spec`` (method, weight expression or the Eq. 20 weight at omega_a) for ``plant``
    (an expression in s; empty: G = 1/(I_hat s^2)).

    The reduced-order controller is used: its certified gamma is within the
    design's reduction tolerance of the full one (see ``SynthesisResult``).

    Parameters
    ----------
    spec : ControllerConfig
        A synthesis table of the study file.
    inertia_est : float
        I_hat.

    Returns
    -------
    JointController
    """
    from hinfdesign.synthesis.registry import synthesize

    weight = spec.weight or sensitivity_weight(spec.omega_a)
    problem = mixed_sensitivity_problem(plant or joint_plant(inertia_est), w1=weight,
                                        label=f"study controller {spec.name}")
    options = {"basis_size": spec.basis} if spec.method == "youla" else {}
    result = synthesize(problem, method=spec.method, **options)
    return JointController(spec.name, result.reduced.system, inertia_est, design=result)
