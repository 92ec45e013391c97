"""The exception hierarchy shared by ``hinfdesign``, ``allocation`` and ``studies``.

Every error the toolkit raises on purpose derives from :class:`JointDesignError`
and also from the built-in exception a caller would naturally catch, in the
manner of python-control's ``ControlDimension(ValueError)``:

- :class:`InvalidArgumentError` (``ValueError``): bad input at a public boundary.
  The message names the argument, the value given and the allowed range.
- :class:`InfeasibleDesignError` (``ArithmeticError``): the request is valid but
  has no solution (an unattainable specification, an unstable closed loop).
- :class:`SolverError` (``RuntimeError``): a numerical solver failed or returned
  an inaccurate answer; carries the solver's own ``status``.

The command line maps the first to exit status 2 and the other two to 1.
"""

from __future__ import annotations

__all__ = [
    "JointDesignError",
    "InvalidArgumentError",
    "InfeasibleDesignError",
    "SolverError",
]


class JointDesignError(Exception):
    """Base class of every error raised on purpose by the toolkit."""


class InvalidArgumentError(JointDesignError, ValueError):
    """An argument is outside its allowed range.

    Parameters
    ----------
    name : str
        Name of the offending argument, as the caller spelled it.
    value : object
        The value that was given.
    allowed : str
        Human-readable description of what is allowed ("a finite number > 0").
    """

    def __init__(self, name: str, value: object, allowed: str):
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"{name}={_short_repr(value)} is invalid: must be {allowed}")


class InfeasibleDesignError(JointDesignError, ArithmeticError):
    """A well-posed request that has no solution."""


class SolverError(JointDesignError, RuntimeError):
    """A numerical solver failed; ``status`` is the solver's own status string."""

    def __init__(self, message: str, *, solver: str = "", status: str = ""):
        self.solver = solver
        self.status = status
        detail = ", ".join(p for p in (f"solver {solver}" if solver else "",
                                       f"status {status}" if status else "") if p)
        super().__init__(f"{message} ({detail})" if detail else message)


def _short_repr(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
