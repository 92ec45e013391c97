"""Controllers of kind "synthesis" in a study file: a numerical design, certified, as a JointController."""

from __future__ import annotations

from hinfdesign.paper.controllers import JointController
from hinfdesign.synthesis.problem import mixed_sensitivity_problem
from hinfdesign.paper.plant import joint_plant
from hinfdesign.paper.weights import sensitivity_weight

__all__ = ["synthesised_controller"]


#: The loop rate a study's synthesised controller runs at unless told otherwise: the simulator's.
DEFAULT_RATE_HZ = 1000.0


def synthesised_controller(spec, inertia_est: float, *, plant: str = "", rate_hz: float | None = DEFAULT_RATE_HZ,
                           gamma_tol: float | None = None) -> JointController:
    """Design ``spec`` (method, weights W1, W2, W3 as expressions in s) for its own plant, else ``plant``
    (the study's ``[plant]`` expression), else G = 1/(I_hat s^2) (Eq. 11).

    W1 defaults to the Eq. 20 weight at ``spec.omega_a`` when no weight is given at all. The lowest-order
    controller within ``gamma_tol`` of the full-order design is used (:mod:`hinfdesign.synthesis.order`), its
    poles inside the band where Tustin at ``rate_hz`` is faithful and its sampled loop certified
    (``design.sampled``).

    Parameters
    ----------
    spec : ControllerConfig
        A synthesis table of the study file.
    inertia_est : float
        I_hat.
    plant : str
        The study's plant expression (empty: the joint's).
    rate_hz : float or None
        The loop's sample rate (None: no rate constraint or sampled certificate).
    gamma_tol : float, optional
        Relative tolerance of the lowest-order search (default
        :data:`hinfdesign.synthesis.order.DEFAULT_GAMMA_TOL`).

    Returns
    -------
    JointController
    """
    from hinfdesign.synthesis.order import DEFAULT_GAMMA_TOL, at_rate
    from hinfdesign.synthesis.registry import synthesize

    w1 = spec.w1_expression or None
    w2, w3 = spec.w2 or None, spec.w3 or None
    if w1 is None and w2 is None and w3 is None:
        w1 = sensitivity_weight(spec.omega_a)
    problem = mixed_sensitivity_problem(spec.plant or plant or joint_plant(inertia_est), w1=w1, w2=w2, w3=w3,
                                        label=f"study controller {spec.name}")
    gamma_tol = DEFAULT_GAMMA_TOL if gamma_tol is None else gamma_tol
    options = {"basis_size": spec.basis} if spec.method == "youla" else {}
    if spec.method != "analytic":
        options["reduction_rtol"] = gamma_tol
    result = synthesize(problem, method=spec.method, **options)
    if rate_hz is not None:
        result = at_rate(result, rate_hz=rate_hz, gamma_tol=gamma_tol)
    return JointController(spec.name, result.reduced.system, inertia_est, design=result)
