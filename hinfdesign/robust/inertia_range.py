"""A closed interval of true inertias [I_min, I_max], and the gain-centre quantities of robust design.

A mis-estimated inertia acts as a loop-gain factor g = I_hat/I; the interval's
centre gain g_0 corresponds to the harmonic mean I_0 of its ends, and its gain
radius r = (I_max - I_min)/(I_max + I_min) < 1 (:mod:`hinfdesign.robust.robust_youla`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_positive

__all__ = ["InertiaRange"]


@dataclass(frozen=True)
class InertiaRange:
    """A closed interval [minimum, maximum] of true inertias, 0 < minimum <= maximum."""

    minimum: float
    maximum: float

    def __post_init__(self):
        lo = require_positive("inertia_min", self.minimum)
        hi = require_positive("inertia_max", self.maximum)
        if hi < lo:
            raise InvalidArgumentError("inertia_max", hi, f"a number >= inertia_min={lo:g}")

    @classmethod
    def of(cls, value) -> "InertiaRange":
        """Accept an ``InertiaRange`` or a pair ``(I_min, I_max)``.

        Parameters
        ----------
        value : InertiaRange or (float, float)
            The interval.

        Returns
        -------
        InertiaRange

        Raises
        ------
        InvalidArgumentError
            If ``value`` is not a pair, or not 0 < I_min <= I_max (finite).
        """
        if isinstance(value, InertiaRange):
            return value
        if isinstance(value, str):
            raise InvalidArgumentError("inertia_range", value, "an InertiaRange or a pair (I_min, I_max); "
                                       "InertiaRange.from_text reads 'I_MIN:I_MAX'")
        try:
            lo, hi = value
        except (TypeError, ValueError):
            raise InvalidArgumentError("inertia_range", value, "an InertiaRange or a pair (I_min, I_max)") from None
        return cls(lo, hi)

    @classmethod
    def from_text(cls, text: str) -> "InertiaRange":
        """Read the text ``"I_MIN:I_MAX"`` (the command line's and study files' form).

        Parameters
        ----------
        text : str
            Two numbers separated by a colon.

        Returns
        -------
        InertiaRange

        Raises
        ------
        InvalidArgumentError
            If the text does not have that form or the numbers are not 0 < I_min <= I_max.
        """
        try:
            lo, hi = (float(part) for part in str(text).split(":"))
        except ValueError:
            raise InvalidArgumentError("inertia_range", text, "'I_MIN:I_MAX' with two numbers > 0") from None
        return cls(lo, hi)

    @property
    def geometric_mean(self) -> float:
        return math.sqrt(self.minimum * self.maximum)

    @property
    def centre_gain_inertia(self) -> float:
        """I_0 = 2 I_min I_max/(I_min + I_max): the inertia of the centre gain g_0 (harmonic mean)."""
        return 2.0 * self.minimum * self.maximum / (self.minimum + self.maximum)

    @property
    def gain_radius(self) -> float:
        """r = (g_max - g_min)/(g_max + g_min) = (I_max - I_min)/(I_max + I_min) < 1."""
        return (self.maximum - self.minimum) / (self.maximum + self.minimum)

    def __str__(self) -> str:
        return f"[{self.minimum:g}, {self.maximum:g}]"
