"""The checks of a design file's record: every key the toolkit reads, typed and sized, naming the key at fault.

A design file is untrusted input. Before anything is built from it, each key
that :func:`studies.design_file.load_design` uses is checked here: numbers are
JSON numbers (not booleans, not strings) and finite; polynomials are non-empty
lists with a nonzero leading denominator coefficient; the controller's A, B, C,
D have the shapes its order implies (a SISO realisation) and that order is at
most :data:`~hinfdesign.validation.MAX_CONTROLLER_ORDER`; the weights are among
w1, w2, w3. The plant and weights are then built as a mixed-sensitivity
problem, which refuses an improper or too large one, and its message is given
under the key. Every refusal is one
:class:`~hinfdesign.errors.InvalidArgumentError` on the file's argument, with
the key in the message.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import MAX_CONTROLLER_ORDER

__all__ = ["CheckedRecord", "check_inertia", "check_record", "joint_inertia", "WEIGHT_KEYS"]

#: The weights a design file may hold: on S, on C S and on T.
WEIGHT_KEYS = ("w1", "w2", "w3")
#: Relative difference allowed between a stored I_hat and the one its plant 1/(I_hat s^2) implies
#: (both are one division of the same two stored doubles, so they agree to rounding).
_INERTIA_RTOL = 1e-9


@dataclass(frozen=True)
class CheckedRecord:
    """What a design file holds, checked: the arrays and numbers its keys give.

    Attributes
    ----------
    plant : tuple of ndarray
        (num, den) of G(s).
    weights : dict of str to tuple of ndarray
        (num, den) of each weight present.
    controller : tuple of ndarray
        (A, B, C, D), with A of shape (n, n), B (n, 1), C (1, n), D (1, 1).
    gamma : float
        The stored certified gamma.
    gamma_lower : float or None
    inertia_est : float or None
    omega0 : float or None
    """

    plant: tuple
    weights: dict
    controller: tuple
    gamma: float
    gamma_lower: float | None
    inertia_est: float | None
    omega0: float | None


class _Refusal:
    """Builds the refusals of one file: the file's argument and path, the key in the message."""

    def __init__(self, name: str, path: str):
        self.name, self.path = name, path

    def __call__(self, key: str, allowed: str, got: object = None) -> InvalidArgumentError:
        shown = "" if got is None else f" (it is {_describe(got)})"
        return InvalidArgumentError(self.name, self.path, f"a design file whose key {key!r} is {allowed}{shown}")


def _describe(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _require(record: dict, key: str, bad: _Refusal):
    if key not in record:
        raise bad(key, "present (files are written by 'jointdesign synth --save')")
    return record[key]


def _positive(value: object, key: str, bad: _Refusal, *, optional: bool = False) -> float | None:
    if value is None and optional:
        return None
    if not _is_number(value) or not math.isfinite(value) or not value > 0:
        raise bad(key, "a finite number > 0" + (" or null" if optional else ""), value)
    return float(value)


def _polynomial(value: object, key: str, bad: _Refusal, *, leading_nonzero: bool) -> np.ndarray:
    if not isinstance(value, list) or not value:
        raise bad(key, "a non-empty list of numbers (coefficients, highest power first)", value)
    if not all(_is_number(x) for x in value):
        raise bad(key, "a list of numbers (coefficients, highest power first)", value)
    coefficients = np.array(value, dtype=float)
    if not np.all(np.isfinite(coefficients)):
        raise bad(key, "a list of finite numbers", value)
    if leading_nonzero and coefficients[0] == 0.0:
        raise bad(key, "a polynomial with a nonzero leading coefficient", value)
    if not np.any(coefficients):
        raise bad(key, "a nonzero polynomial", value)
    return coefficients


def _transfer_function(value: object, key: str, bad: _Refusal) -> tuple[np.ndarray, np.ndarray]:
    if not isinstance(value, dict):
        raise bad(key, "an object with 'num' and 'den'", value)
    num = _polynomial(_require(value, "num", _Nested(bad, key)), f"{key}.num", bad, leading_nonzero=False)
    den = _polynomial(_require(value, "den", _Nested(bad, key)), f"{key}.den", bad, leading_nonzero=True)
    return num, den


class _Nested(_Refusal):
    """The refusals of keys inside the object at ``prefix``."""

    def __init__(self, parent: _Refusal, prefix: str):
        super().__init__(parent.name, parent.path)
        self.prefix = prefix

    def __call__(self, key: str, allowed: str, got: object = None) -> InvalidArgumentError:
        return super().__call__(f"{self.prefix}.{key}", allowed, got)


def _matrix(value: object, key: str, rows: int, cols: int, bad: _Refusal) -> np.ndarray:
    """A ``rows`` x ``cols`` matrix from lists of rows (numpy's ``tolist`` of an empty one is [] or [[]])."""
    allowed = f"a {rows} x {cols} matrix of finite numbers (a list of {rows} rows)"
    if rows == 0 or cols == 0:
        if isinstance(value, list) and len(value) in (0, rows) and all(row == [] for row in value):
            return np.zeros((rows, cols))
        raise bad(key, allowed, value)
    if not isinstance(value, list) or len(value) != rows or \
            any(not isinstance(row, list) or len(row) != cols for row in value):
        raise bad(key, allowed, value)
    if not all(_is_number(x) for row in value for x in row):
        raise bad(key, allowed, value)
    out = np.array(value, dtype=float)
    if not np.all(np.isfinite(out)):
        raise bad(key, allowed + ", no NaN or inf", value)
    return out


def _controller(value: object, bad: _Refusal) -> tuple:
    if not isinstance(value, dict):
        raise bad("controller", "an object with 'order', 'A', 'B', 'C', 'D'", value)
    nested = _Nested(bad, "controller")
    order = _require(value, "order", nested)
    if not isinstance(order, int) or isinstance(order, bool) or not 0 <= order <= MAX_CONTROLLER_ORDER:
        raise bad("controller.order", f"an integer in [0, {MAX_CONTROLLER_ORDER}] (the largest order the "
                                      f"certificate handles)", order)
    shapes = {"A": (order, order), "B": (order, 1), "C": (1, order), "D": (1, 1)}
    return tuple(_matrix(_require(value, k, nested), f"controller.{k}", *shapes[k], bad) for k in "ABCD")


def check_record(record: object, *, name: str, path: str, format_: str) -> CheckedRecord:
    """Check the parsed JSON ``record`` of the design file ``path`` (module docstring).

    Parameters
    ----------
    record : object
        The parsed file.
    name : str
        The argument that gave the file ("--controller-file"), for the message.
    path : str
    format_ : str
        The required value of the ``format`` key.

    Raises
    ------
    InvalidArgumentError
        Naming the first key that is missing or malformed.
    """
    bad = _Refusal(name, path)
    if not isinstance(record, dict):
        raise InvalidArgumentError(name, path, f"a design file (a JSON object with format {format_!r})")
    if record.get("format") != format_:
        raise bad("format", repr(format_), record.get("format"))
    for key in ("name", "label", "method"):
        if key in record and record[key] is not None and not isinstance(record[key], str):
            raise bad(key, "a string", record[key])
    plant = _transfer_function(_require(record, "plant", bad), "plant", bad)
    weights_record = _require(record, "weights", bad)
    if not isinstance(weights_record, dict) or not weights_record:
        raise bad("weights", "an object with at least one of " + ", ".join(WEIGHT_KEYS), weights_record)
    unknown = sorted(set(weights_record) - set(WEIGHT_KEYS))
    if unknown:
        raise bad(f"weights.{unknown[0]}", "absent: the weights are " + ", ".join(WEIGHT_KEYS))
    weights = {k: _transfer_function(v, f"weights.{k}", bad) for k, v in weights_record.items()}
    controller = _controller(_require(record, "controller", bad), bad)
    gamma = _positive(_require(record, "gamma", bad), "gamma", bad)
    gamma_lower = record.get("gamma_lower")
    if gamma_lower is not None and (not _is_number(gamma_lower) or not math.isfinite(gamma_lower)
                                    or not 0 <= gamma_lower):
        raise bad("gamma_lower", "a finite number >= 0 or null", gamma_lower)
    inertia = _positive(record.get("inertia_est"), "inertia_est", bad, optional=True)
    omega0 = _positive(record.get("omega0"), "omega0", bad, optional=True)
    return CheckedRecord(plant=plant, weights=weights, controller=controller, gamma=gamma,
                         gamma_lower=None if gamma_lower is None else float(gamma_lower), inertia_est=inertia,
                         omega0=omega0)


def check_inertia(checked: CheckedRecord, *, name: str, path: str) -> None:
    """Refuse an ``inertia_est`` that is not the I of a plant 1/(I s^2), or that is given for another plant.

    Called once the plant is known to be a valid one, so that a malformed plant is refused as such first.
    """
    inertia, joint = checked.inertia_est, joint_inertia(*checked.plant)
    if inertia is not None and (joint is None or abs(inertia - joint) > _INERTIA_RTOL * joint):
        implied = "null (the plant is not 1/(I s^2))" if joint is None else f"{joint:.10g}, the I of its plant 1/(I s^2)"
        raise _Refusal(name, path)("inertia_est", implied, inertia)


def joint_inertia(num: np.ndarray, den: np.ndarray) -> float | None:
    """I when num/den is the joint's 1/(I s^2) (Eq. 11), else None."""
    num, den = np.trim_zeros(np.asarray(num, dtype=float), "f"), np.asarray(den, dtype=float)
    if num.size == 1 and den.size == 3 and den[1] == 0.0 and den[2] == 0.0 and num[0] != 0.0:
        return float(den[0] / num[0])
    return None
