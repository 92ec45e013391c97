"""Certified designs as files: a synthesis result written to strict JSON, read back as a controller.

A design file holds what is needed to use a controller again and to check it:
the plant and weights (coefficients, and the expressions they came from), the
deployed controller (the performance-preserving reduction of the synthesised
one) as A, B, C, D and num/den, its certified gamma with the certificate, the
lower bound on the optimum, the method and solver, and the versions of the
packages that produced it. ``load_design`` rebuilds the controller from A, B,
C, D (num/den can lose accuracy at high order) and checks the file's shape,
naming the first missing or malformed key.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hinfdesign.errors import InvalidArgumentError

from studies.versions import package_versions

__all__ = ["FORMAT", "SavedDesign", "design_record", "save_design", "load_design"]

#: The ``format`` key of every design file.
FORMAT = "jointdesign-design/1"

def _tf_record(system, expression: str | None) -> dict:
    from hinfdesign.numerics.polynomials import tf_coefficients

    num, den = tf_coefficients(system)
    return {"expression": expression, "num": num.tolist(), "den": den.tolist()}


def _joint_inertia(plant) -> float | None:
    """I when the plant is 1/(I s^2) (Eq. 11), else None."""
    from hinfdesign.numerics.polynomials import tf_coefficients

    num, den = tf_coefficients(plant)
    if num.size == 1 and den.size == 3 and den[1] == 0.0 and den[2] == 0.0 and num[0] != 0.0:
        return float(den[0] / num[0])
    return None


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


def _number(x) -> float:
    if isinstance(x, str) and x in ("inf", "-inf"):
        return float(x)
    return float(x)


def _require(record: dict, key: str, path) -> object:
    if key not in record:
        raise InvalidArgumentError("--controller-file", str(path), f"a design file with the key {key!r} "
                                   f"(written by 'jointdesign synth --save')")
    return record[key]


def load_design(path) -> SavedDesign:
    """Read a design file written by :func:`save_design`.

    Raises
    ------
    InvalidArgumentError
        When the file is missing, not JSON, not a design file, or malformed (naming the key).
    """
    import control

    path = Path(path)
    try:
        record = json.loads(path.read_text())
    except OSError as exc:
        raise InvalidArgumentError("--controller-file", str(path), f"a readable design file ({exc.strerror})") \
            from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InvalidArgumentError("--controller-file", str(path), f"a JSON design file ({exc})") from None
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise InvalidArgumentError("--controller-file", str(path), f"a design file with format {FORMAT!r}")
    try:
        ctrl = _require(record, "controller", path)
        if int(ctrl["order"]) > 0:
            a, b, c, d = (np.atleast_2d(np.asarray(ctrl[k], dtype=float)) for k in ("A", "B", "C", "D"))
            controller = control.ss(a, b, c, d)
        else:
            controller = control.ss([], [], [], np.atleast_2d(np.asarray(ctrl["D"], dtype=float)))
        plant_rec = _require(record, "plant", path)
        plant = control.tf(np.asarray(plant_rec["num"], dtype=float), np.asarray(plant_rec["den"], dtype=float))
        weights = {k: control.tf(np.asarray(v["num"], dtype=float), np.asarray(v["den"], dtype=float))
                   for k, v in _require(record, "weights", path).items()}
        gamma = _number(_require(record, "gamma", path))
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidArgumentError("--controller-file", str(path), f"a well-formed design file (bad entry {exc})") \
            from None
    inertia = record.get("inertia_est")
    return SavedDesign(name=str(record.get("name") or path.stem), plant=plant, weights=weights,
                       controller=controller, gamma=gamma, inertia_est=None if inertia is None else float(inertia),
                       record=record)
