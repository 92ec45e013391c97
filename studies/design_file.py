"""Certified designs as files: a synthesis result written to strict JSON, read back as a controller.

A design file holds what is needed to use a controller again and to check it:
the plant and weights (coefficients, and the expressions they came from), the
deployed controller (the performance-preserving reduction of the synthesised
one) as A, B, C, D and num/den, its certified gamma with the certificate, the
lower bound on the optimum, the method and solver, and the versions of the
packages that produced it. ``load_design`` reads the file as untrusted input:
a regular file of bounded size (:mod:`studies.files`), strict JSON, every key
checked (:mod:`studies.design_record`), the controller rebuilt from A, B, C, D
(num/den can lose accuracy at high order) and certified again on the file's
own plant and weights; a stored gamma that is not the certified one is refused.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path


from hinfdesign.errors import InvalidArgumentError

from studies.versions import package_versions

__all__ = ["FORMAT", "DESIGN_FILE_MAX_BYTES", "GAMMA_RTOL", "SavedDesign", "certified_gamma", "design_record",
           "save_design", "save_controller", "load_design"]

#: The ``format`` key of every design file.
FORMAT = "jointdesign-design/1"
#: Largest design file read (an order-100 controller's file is about 0.3 MB).
DESIGN_FILE_MAX_BYTES = 4 * 1024**2
#: Largest relative difference between a file's stored gamma and the gamma its controller certifies on load: the
#: certifier's own consistency tolerance (Hamiltonian against grid, :mod:`hinfdesign.numerics.norms`).
GAMMA_RTOL = 1e-6

def _tf_record(system, expression: str | None) -> dict:
    from hinfdesign.numerics.polynomials import tf_coefficients

    num, den = tf_coefficients(system)
    return {"expression": expression, "num": num.tolist(), "den": den.tolist()}


def _joint_inertia(plant) -> float | None:
    """I when the plant is 1/(I s^2) (Eq. 11), else None."""
    from hinfdesign.numerics.polynomials import tf_coefficients
    from studies.design_record import joint_inertia

    return joint_inertia(*tf_coefficients(plant))


def design_record(result, *, name: str = "design", expressions: dict | None = None) -> dict:
    """The JSON object of a design file for a :class:`~hinfdesign.synthesis.result.SynthesisResult`.

    ``expressions`` maps "plant", "w1", "w2", "w3" to the text each came from (optional).
    """
    from studies.jsonio import to_jsonable
    from hinfdesign.synthesis.result import controller_to_dict

    expressions = expressions or {}
    problem = result.problem
    weights = {name_: _tf_record(w, expressions.get(name_[:2])) for name_, w in problem.weights().items()}
    controller = controller_to_dict(result.reduced.system)
    record = {
        "format": FORMAT, "name": name, "label": problem.label,
        "plant": _tf_record(problem.plant, expressions.get("plant")),
        "inertia_est": _joint_inertia(problem.plant),
        "weights": {k[:2]: v for k, v in weights.items()}, "omega0": problem.omega0,
        "method": result.method, "solver": result.solver, "solver_status": result.solver_status,
        "gamma": result.certificate_reduced.gamma, "gamma_lower": result.gamma_lower,
        "gamma_lower_source": result.gamma_lower_source,
        "gamma_full_order": result.gamma, "order_full": result.order,
        "rate_hz": None if result.sampled is None else result.sampled.rate_hz,
        "gamma_sampled": None if result.sampled is None else result.sampled.gamma,
        "certificate": result.certificate_reduced.to_dict(),
        "controller": controller, "options": result.options, "notes": list(result.notes),
        "versions": package_versions(),
    }
    return to_jsonable(record)


def save_design(result, path, *, name: str | None = None, expressions: dict | None = None) -> Path:
    """Write the design file of ``result`` to ``path`` (strict JSON); return the path."""
    from studies.jsonio import dumps

    path = Path(path)
    record = design_record(result, name=name or path.stem, expressions=expressions)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(dumps(record) + "\n")
    except OSError as exc:
        raise InvalidArgumentError("--save", str(path), f"a writable file path ({exc.strerror})") from None
    return path


def save_controller(path, problem, controller, *, method: str, name: str | None = None,
                    options: dict | None = None) -> Path:
    """Write a design file for a controller designed without synthesis (a closed form, robust, structured).

    Same keys as :func:`design_record`: the controller is certified on ``problem`` here
    (:func:`hinfdesign.synthesis.result.certify`), and it is its own full-order design.
    """
    import control

    from hinfdesign.synthesis.result import certify, controller_to_dict
    from studies.jsonio import dumps, to_jsonable

    path = Path(path)
    system = controller if isinstance(controller, control.StateSpace) else control.ss(controller)
    cert = certify(problem, system)
    record = to_jsonable({
        "format": FORMAT, "name": name or path.stem, "label": problem.label,
        "plant": _tf_record(problem.plant, None), "inertia_est": _joint_inertia(problem.plant),
        "weights": {k[:2]: _tf_record(w, None) for k, w in problem.weights().items()}, "omega0": problem.omega0,
        "method": method, "solver": "none", "solver_status": "none", "gamma": cert.gamma, "gamma_lower": 0.0,
        "gamma_lower_source": "none", "gamma_full_order": cert.gamma, "order_full": int(system.nstates),
        "certificate": cert.to_dict(), "controller": controller_to_dict(system), "options": options or {},
        "notes": [], "versions": package_versions()})
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(dumps(record) + "\n")
    except OSError as exc:
        raise InvalidArgumentError("--save", str(path), f"a writable file path ({exc.strerror})") from None
    return path


@dataclass(frozen=True)
class SavedDesign:
    """A design read from a file.

    Attributes
    ----------
    name : str
    plant : control.TransferFunction
    weights : dict of str to control.TransferFunction
        "w1", "w2", "w3" as present.
    controller : control.StateSpace
        C(s) for u = C (r - y), rebuilt from A, B, C, D.
    gamma : float
        The certified gamma stored with it.
    inertia_est : float or None
        I_hat when the plant is the joint's 1/(I_hat s^2).
    record : dict
        The whole file.
    """

    name: str
    plant: object
    weights: dict
    controller: object
    gamma: float
    inertia_est: float | None
    record: dict = field(repr=False, compare=False)

    def problem(self):
        """The mixed-sensitivity problem the design was certified on."""
        from hinfdesign.synthesis.problem import mixed_sensitivity_problem

        return mixed_sensitivity_problem(self.plant, **self.weights, omega0=self.record.get("omega0"),
                                         label=self.record.get("label", ""))

    def joint_controller(self, inertia_est: float | None = None):
        """The controller as a :class:`~hinfdesign.paper.controllers.JointController` for the joint's loop.

        Its feedback is fixed (a saved design is not redesigned); ``inertia_est``
        (default: the design's I_hat, else 0.71) scales the acceleration feedforward.
        """
        from hinfdesign.paper.controllers import JointController
        from hinfdesign.paper.plant import PAPER_INERTIA_ESTIMATE

        estimate = inertia_est if inertia_est is not None else self.inertia_est or PAPER_INERTIA_ESTIMATE
        return JointController(name=self.name, feedback=self.controller, inertia_est=float(estimate),
                               design=self)

    def __str__(self) -> str:
        order = self.record["controller"]["order"]
        return f"design {self.name}: order {order}, certified gamma {self.gamma:.6g} ({self.record['method']})"


def certified_gamma(problem, controller) -> float:
    """The certified gamma of ``controller`` on ``problem``: the one call into the certifier a load makes."""
    from hinfdesign.synthesis.result import certify

    return float(certify(problem, controller).gamma)


def _require_certified(design: "SavedDesign", *, name: str, path: str) -> None:
    """Refuse a file whose stored gamma is not what its controller certifies on its plant and weights."""
    import math

    recomputed = certified_gamma(design.problem(), design.controller)
    stored = design.gamma
    if not math.isfinite(recomputed):
        raise InvalidArgumentError(name, path, f"a design file whose controller stabilises its plant (it stores "
                                               f"gamma {stored:.10g}; certified: the loop is unstable)")
    if abs(stored - recomputed) > GAMMA_RTOL * recomputed:
        raise InvalidArgumentError(name, path, f"a design file whose stored gamma is certified: it stores "
                                               f"{stored:.10g}, its controller certifies {recomputed:.10g} on its "
                                               f"plant and weights (relative tolerance {GAMMA_RTOL:g})")
    lower = design.record.get("gamma_lower")
    if lower is not None and lower > recomputed * (1.0 + GAMMA_RTOL):
        raise InvalidArgumentError(name, path, f"a design file whose lower bound gamma_lower {lower:.10g} is not "
                                               f"above its certified gamma {recomputed:.10g}")


def load_design(path, *, argument: str = "--controller-file") -> SavedDesign:
    """Read a design file written by :func:`save_design`, checked and re-certified.

    The file must be a regular file of at most :data:`DESIGN_FILE_MAX_BYTES`, strict
    JSON, with every key it uses well formed (:mod:`studies.design_record`); its
    controller is then certified again on its own plant and weights
    (:func:`certified_gamma`), and the file is refused when that gamma and the stored
    one differ by more than :data:`GAMMA_RTOL`, relative.

    Parameters
    ----------
    path : str or os.PathLike
    argument : str, optional
        The argument or flag that gave the path, named in every refusal.

    Raises
    ------
    InvalidArgumentError
        When the path is malformed, the file is missing, not a regular file, too large, not strict JSON, not a
        design file, malformed (naming the key) or its gamma is not the certified one (stating both).
    """
    import control

    from studies.design_record import check_inertia, check_record
    from studies.files import checked_path, read_bounded_text
    from studies.jsonio import loads_strict

    path = checked_path(path, name=argument)
    text = read_bounded_text(path, cap_bytes=DESIGN_FILE_MAX_BYTES, what="a design file", name=argument)
    record = loads_strict(text, name=argument, value=str(path))
    checked = check_record(record, name=argument, path=str(path), format_=FORMAT)
    a, b, c, d = checked.controller
    controller = control.ss(a, b, c, d) if a.size else control.ss([], [], [], d)
    plant = control.tf(*checked.plant)
    weights = {k: control.tf(num, den) for k, (num, den) in checked.weights.items()}
    design = SavedDesign(name=str(record.get("name") or path.stem), plant=plant, weights=weights,
                         controller=controller, gamma=checked.gamma, inertia_est=checked.inertia_est, record=record)
    try:
        design.problem()
    except InvalidArgumentError as exc:
        key = "plant" if exc.name == "plant" else f"weights.{exc.name}"
        raise InvalidArgumentError(argument, str(path), f"a design file whose key {key!r} is {exc.allowed} "
                                                        f"(it is {exc.value})") from None
    check_inertia(checked, name=argument, path=str(path))
    _require_certified(design, name=argument, path=str(path))
    return design
