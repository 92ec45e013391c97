"""Controllers of kind "synthesis" in a study file: a numerical design, certified, as a JointController."""

from __future__ import annotations

from hinfdesign.paper.controllers import JointController
from hinfdesign.synthesis.problem import mixed_sensitivity_problem
from hinfdesign.paper.plant import joint_plant
from hinfdesign.paper.weights import sensitivity_weight

__all__ = ["synthesised_controller"]


def synthesised_controller(spec, inertia_est: float, *, plant: str = "") -> JointController:
    """Design ``spec`` (method, weights W1, W2, W3 as expressions in s) for its own plant, else ``plant``
    (the study's ``[plant]`` expression), else G = 1/(I_hat s^2) (Eq. 11).

    W1 defaults to the Eq. 20 weight at ``spec.omega_a`` when no weight is given at all. The reduced-order
    controller is used: its certified gamma is within the design's reduction tolerance of the full one
    (see ``SynthesisResult``).

    Parameters
    ----------
    spec : ControllerConfig
        A synthesis table of the study file.
    inertia_est : float
        I_hat.
    plant : str
        The study's plant expression (empty: the joint's).

    Returns
    -------
    JointController
    """
    from hinfdesign.synthesis.registry import synthesize

    w1 = spec.w1_expression or None
    w2, w3 = spec.w2 or None, spec.w3 or None
    if w1 is None and w2 is None and w3 is None:
        w1 = sensitivity_weight(spec.omega_a)
    problem = mixed_sensitivity_problem(spec.plant or plant or joint_plant(inertia_est), w1=w1, w2=w2, w3=w3,
                                        label=f"study controller {spec.name}")
    options = {"basis_size": spec.basis} if spec.method == "youla" else {}
    result = synthesize(problem, method=spec.method, **options)
    return JointController(spec.name, result.reduced.system, inertia_est, design=result)
