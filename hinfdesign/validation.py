"""Argument checks used at the public boundary of every package.

Each helper returns the validated value (converted to ``float`` or a float
array) or raises :class:`~hinfdesign.errors.InvalidArgumentError` naming the
argument, its value and the allowed range.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np

from hinfdesign.errors import InvalidArgumentError

__all__ = [
    "require_finite",
    "require_positive",
    "require_in_range",
    "require_finite_array",
    "require_choice",
    "require_continuous_time",
    "require_order",
    "require_count",
    "require_instance",
    "MAX_SYSTEM_ORDER",
    "MAX_CONTROLLER_ORDER",
]

#: Highest order of a plant or weight given as a transfer function. Synthesis and analysis work on polynomial
#: coefficients, and a root of multiplicity m of a polynomial with double-precision coefficients is determined only
#: to about eps^(1/m) (Wilkinson 1963, Ch. 2): at order 20, 16 % for a 20-fold root such as 1/(s + 1)^20, which no
#: certificate can rest on.
MAX_SYSTEM_ORDER = 20
#: Highest order of a controller given as a state space (a design file's A, B, C, D): a full-order Youla design on
#: a problem of plant and weights at MAX_SYSTEM_ORDER with the largest basis stays below it, and the certificate's
#: Hamiltonian (twice the closed loop's order) is still a dense eigenvalue problem of a few hundred.
MAX_CONTROLLER_ORDER = 200


def require_finite(name: str, value: object) -> float:
    """``value`` as a float, if it is a finite real number.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    value : object
        The argument (bools are refused; a 0-d numpy array is its number).

    Returns
    -------
    float

    Raises
    ------
    InvalidArgumentError
        If ``value`` is not a finite real number.
    """
    if not _is_real(value):
        raise InvalidArgumentError(name, value, "a finite real number")
    out = float(value)
    if not math.isfinite(out):
        raise InvalidArgumentError(name, value, "a finite real number")
    return out


def require_positive(name: str, value: object) -> float:
    """``value`` as a float, if it is finite and > 0.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    value : object
        The argument.

    Returns
    -------
    float

    Raises
    ------
    InvalidArgumentError
        If ``value`` is not a finite number > 0.
    """
    out = require_finite(name, value) if _is_real(value) else None
    if out is None or not out > 0:
        raise InvalidArgumentError(name, value, "a finite number > 0")
    return out


def require_in_range(name: str, value: object, low: float, high: float, *,
                     low_open: bool = False, high_open: bool = False) -> float:
    """``value`` as a float, if it lies in the interval from ``low`` to ``high``.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    value : object
        The argument.
    low, high : float
        The interval's ends.
    low_open, high_open : bool, optional
        Exclude that end (default: closed).

    Returns
    -------
    float

    Raises
    ------
    InvalidArgumentError
        If ``value`` is not a finite number in the interval (the message states it).
    """
    left = "(" if low_open else "["
    right = ")" if high_open else "]"
    allowed = f"a finite number in {left}{low:g}, {high:g}{right}"
    if not _is_real(value) or not math.isfinite(float(value)):
        raise InvalidArgumentError(name, value, allowed)
    out = float(value)
    below = out <= low if low_open else out < low
    above = out >= high if high_open else out > high
    if below or above:
        raise InvalidArgumentError(name, value, allowed)
    return out


def require_finite_array(name: str, value: object, *, ndim: tuple[int, ...] | None = None) -> np.ndarray:
    """``value`` as a float array, if it holds finite numbers only and has an allowed rank.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    value : object
        Anything :func:`numpy.asarray` converts to floats.
    ndim : tuple of int, optional
        The allowed numbers of dimensions.

    Returns
    -------
    numpy.ndarray

    Raises
    ------
    InvalidArgumentError
        If ``value`` is not numeric, holds NaN or inf, or has another rank.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgumentError(name, value, "an array of finite real numbers") from None
    if ndim is not None and arr.ndim not in ndim:
        dims = " or ".join(str(d) for d in ndim)
        raise InvalidArgumentError(name, value, f"an array with {dims} dimension(s), got {arr.ndim}")
    if not np.all(np.isfinite(arr)):
        raise InvalidArgumentError(name, value, "an array of finite real numbers (no NaN or inf)")
    return arr


def require_choice(name: str, value: object, choices: tuple[str, ...] | list[str]) -> str:
    """``value``, if it is one of ``choices``.

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    value : object
        The argument.
    choices : sequence of str
        The allowed values, listed in the message.

    Returns
    -------
    str

    Raises
    ------
    InvalidArgumentError
        If ``value`` is not one of ``choices``.
    """
    if value not in choices:
        raise InvalidArgumentError(name, value, "one of " + ", ".join(repr(c) for c in choices))
    return value  # type: ignore[return-value]


def _is_real(value: object) -> bool:
    """A real number (not a bool), also as a 0-d numpy array of integer or float dtype."""
    if isinstance(value, np.ndarray):
        return value.ndim == 0 and value.dtype.kind in "iuf"
    return not isinstance(value, bool) and isinstance(value, (Real, np.floating, np.integer))


def require_continuous_time(name: str, system: object) -> object:
    """Return ``system`` if it is a continuous-time LTI system (python-control ``dt`` 0 or unset), else raise.

    Every design and analysis here is in continuous time (s-domain, Eqs. 11-22); a
    discrete-time system (``dt`` > 0 or True) is refused instead of being read as
    continuous. Discretise designs with :mod:`studies.export` instead.

    Parameters
    ----------
    name : str
        The argument's name in the error message.
    system : object
        A python-control system (anything with a ``dt`` attribute is checked).

    Returns
    -------
    object
        ``system`` unchanged.
    """
    dt = getattr(system, "dt", 0)
    if dt not in (0, None) and dt is not False:
        raise InvalidArgumentError(name, f"a discrete-time system (dt={dt})", "a continuous-time system (dt = 0)")
    return system


def require_order(name: str, order: object, maximum: int, *, what: str = "system") -> int:
    """``order`` as an int, if it is an integer in [0, ``maximum``].

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    order : int
        The order of the system the argument gives (its denominator degree or state count).
    maximum : int
        :data:`MAX_SYSTEM_ORDER` or :data:`MAX_CONTROLLER_ORDER`, stated in the message.
    what : str, optional
        What has the order ("plant", "controller"), for the message.

    Raises
    ------
    InvalidArgumentError
        If the order is above ``maximum``; the value shown is the order.
    """
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 0:
        raise InvalidArgumentError(name, order, f"a {what} order (an integer >= 0)")
    if order > maximum:
        raise InvalidArgumentError(name, f"order {int(order)}", f"a {what} of order at most {maximum} "
                                                                f"(the highest the numerics resolve)")
    return int(order)


def require_count(name: str, value: object, *, minimum: int = 1) -> int:
    """``value`` as an int, if it is an integer (not a bool) >= ``minimum``.

    Raises
    ------
    InvalidArgumentError
        For a bool, a float, any other type, or an integer below ``minimum``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InvalidArgumentError(name, value, f"an integer >= {minimum}")
    return int(value)


def require_instance(name: str, value: object, kind: type | tuple[type, ...], allowed: str) -> object:
    """``value``, if it is an instance of ``kind``; else an error naming ``name`` with ``allowed``.

    For the objects a public function takes (a problem, a controller), so that a wrong type is
    refused by the argument's name instead of failing on a missing attribute later.
    """
    if not isinstance(value, kind):
        raise InvalidArgumentError(name, value, f"{allowed} (got {type(value).__name__})")
    return value
